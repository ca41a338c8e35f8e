//! Small dense linear algebra the certificates need (nalgebra, f64).

use nalgebra::DMatrix;

/// The Kronecker product `a (x) b`.
pub fn kron(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    a.kronecker(b)
}

/// Iteration limit of the eigen-solvers: nalgebra's plain `symmetric_eigenvalues` and
/// `complex_eigenvalues` iterate without one and never return on a matrix with NaN or inf.
const EIGEN_MAX_ITER: usize = 10_000;

/// The eigenvalues of the symmetric part of `m`, or None when an entry is not finite or the
/// iteration does not converge.
fn symmetric_eigenvalues(m: &DMatrix<f64>) -> Option<nalgebra::DVector<f64>> {
    if m.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let s = (m + m.transpose()) * 0.5;
    nalgebra::SymmetricEigen::try_new(s, f64::EPSILON, EIGEN_MAX_ITER).map(|e| e.eigenvalues)
}

/// Largest eigenvalue of the symmetric part of `m` (NaN when it cannot be computed).
pub fn max_eigenvalue_sym(m: &DMatrix<f64>) -> f64 {
    symmetric_eigenvalues(m).map_or(f64::NAN, |e| e.max())
}

/// Smallest eigenvalue of the symmetric part of `m` (NaN when it cannot be computed).
pub fn min_eigenvalue_sym(m: &DMatrix<f64>) -> f64 {
    symmetric_eigenvalues(m).map_or(f64::NAN, |e| e.min())
}

/// The eigenvalues of a general square matrix, or None when an entry is not finite or the Schur
/// iteration does not converge.
fn complex_eigenvalues(m: &DMatrix<f64>) -> Option<Vec<nalgebra::Complex<f64>>> {
    if m.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let schur = nalgebra::Schur::try_new(m.clone(), f64::EPSILON, EIGEN_MAX_ITER)?;
    Some(schur.complex_eigenvalues().iter().copied().collect())
}

/// Eigenvalues of a general square matrix as (re, im), sorted by real part, then imaginary part
/// (every pair NaN when they cannot be computed).
pub fn eigenvalues(m: &DMatrix<f64>) -> Vec<[f64; 2]> {
    let Some(z) = complex_eigenvalues(m) else {
        return vec![[f64::NAN, f64::NAN]; m.nrows()];
    };
    let mut ev: Vec<[f64; 2]> = z.iter().map(|z| [z.re, z.im]).collect();
    ev.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    ev
}

/// The largest modulus of the eigenvalues (NaN when they cannot be computed).
pub fn spectral_radius(m: &DMatrix<f64>) -> f64 {
    complex_eigenvalues(m).map_or(f64::NAN, |z| z.iter().map(|z| z.norm()).fold(0.0, f64::max))
}

/// The zero-order-hold discretisation of `x' = A x + B u` over a period h: `(Phi, Gamma)` with
/// `[[Phi, Gamma], [0, I]] = exp([[A, B], [0, 0]] h)`, so `x_{k+1} = Phi x_k + Gamma u_k`.
pub fn zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, h: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, m) = (a.nrows(), b.ncols());
    let mut aug = DMatrix::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * h));
    aug.view_mut((0, n), (n, m)).copy_from(&(b * h));
    let e = aug.exp();
    (
        e.view((0, 0), (n, n)).clone_owned(),
        e.view((0, n), (n, m)).clone_owned(),
    )
}

/// The sampled closed loop with `u = K x(t_k)` held over each period: `Phi + Gamma K`.
pub fn zoh_closed_loop(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    h: f64,
) -> DMatrix<f64> {
    let (phi, gamma) = zoh(a, b, h);
    phi + gamma * k
}

/// Rows of a matrix, for JSON.
pub fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| m.row(i).iter().copied().collect())
        .collect()
}

/// A matrix from rows (all rows of equal length, at least one).
pub fn from_rows(rows: &[Vec<f64>]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), rows.first().map_or(0, |r| r.len()), |i, j| {
        rows[i][j]
    })
}

/// `diag(x I_p, y I_(n - p))`.
pub fn block_diag2(x: f64, y: f64, p: usize, n: usize) -> DMatrix<f64> {
    DMatrix::from_fn(n, n, |i, j| {
        if i != j {
            0.0
        } else if i < p {
            x
        } else {
            y
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zoh_of_double_integrator_matches_closed_form() {
        // x' = [[0,1],[0,0]] x + [0,1]' u: Phi = [[1,h],[0,1]], Gamma = [h^2/2, h]'.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let k = DMatrix::from_row_slice(1, 2, &[-2.0, -3.0]);
        let h = 0.1;
        let got = zoh_closed_loop(&a, &b, &k, h);
        let want = DMatrix::from_row_slice(2, 2, &[1.0, h, 0.0, 1.0])
            + DMatrix::from_row_slice(2, 1, &[h * h / 2.0, h]) * &k;
        assert!((got - want).amax() < 1e-14);
    }

    #[test]
    fn eigenvalues_of_a_rotation_generator() {
        let m = DMatrix::from_row_slice(2, 2, &[-1.0, 2.0, -2.0, -1.0]);
        let ev = eigenvalues(&m);
        assert!((ev[0][0] + 1.0).abs() < 1e-12 && (ev[0][1] + 2.0).abs() < 1e-12);
        assert!((spectral_radius(&m) - 5f64.sqrt()).abs() < 1e-12);
    }
}
