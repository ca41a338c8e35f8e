//! The per-axis reduction: when A = A1 (x) I_q and B = B1 (x) I_q (the paper's case, q = 2 axes),
//! every LMI here is invariant under the axis permutations, so an optimum of the per-axis problem
//! (A1, B1), lifted as R = R1 (x) I_q, S = S1 (x) I_q, is an optimum of the full problem.

use crate::linalg::kron;
use nalgebra::DMatrix;

/// A detected Kronecker structure.
#[derive(Debug, Clone, PartialEq)]
pub struct Reduction {
    /// Number of identical axes.
    pub q: usize,
    pub a1: DMatrix<f64>,
    pub b1: DMatrix<f64>,
}

/// Returns `Some(m1)` when `m == m1 (x) I_q` exactly.
pub fn factor(m: &DMatrix<f64>, q: usize) -> Option<DMatrix<f64>> {
    let (r, c) = m.shape();
    if q < 2 || r % q != 0 || c % q != 0 {
        return None;
    }
    let m1 = DMatrix::from_fn(r / q, c / q, |i, j| m[(i * q, j * q)]);
    (kron(&m1, &DMatrix::identity(q, q)) == *m).then_some(m1)
}

/// The largest q >= 2 with A = A1 (x) I_q and B = B1 (x) I_q, if any.
pub fn reduce(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Option<Reduction> {
    let m = b.ncols();
    (2..=m).rev().find_map(|q| {
        let a1 = factor(a, q)?;
        let b1 = factor(b, q)?;
        Some(Reduction { q, a1, b1 })
    })
}

impl Reduction {
    /// `m1 (x) I_q`.
    pub fn lift(&self, m1: &DMatrix<f64>) -> DMatrix<f64> {
        kron(m1, &DMatrix::identity(self.q, self.q))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formation_spec::spec::double_integrator;

    #[test]
    fn finds_the_two_axes_of_the_double_integrator() {
        let (a, b) = double_integrator();
        let red = reduce(&a, &b).expect("the paper's A, B are per-axis");
        assert_eq!(red.q, 2);
        assert_eq!(red.a1, DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]));
        assert_eq!(red.lift(&red.a1), a);
    }

    #[test]
    fn refuses_coupled_axes() {
        let (mut a, b) = double_integrator();
        a[(0, 1)] = 0.1;
        assert!(reduce(&a, &b).is_none());
    }
}
