//! LMI gain design and certification for leader-follower formation control of unicycles
//! under measurement error (the paper, in our words in docs/paper.md), on the Clarabel conic solver.
//!
//! Entry points: [`design`] (the spec's `method`), [`certify`] (gains a user brings) and
//! [`sweep_b`] (Theorem 2 over a range of b). Every result carries its certificate
//! ([`result::Certificate`]): a result whose certificate fails is returned as an error.
//!
//! When A = A1 (x) I_q and B = B1 (x) I_q (the paper's two identical axes), the programs are solved
//! per axis and lifted ([`symmetry`]); the certificate is always checked on the full problem.

pub mod certificate;
pub mod error;
pub mod gains;
pub mod linalg;
pub mod lmi;
pub mod result;
pub mod solve;
pub mod spec;
pub mod symmetry;
pub mod theorem1;
pub mod theorem2;
pub mod worst_case;

mod assemble;
mod sweep;

pub use error::DesignError;
pub use gains::read_gains;
pub use lmi::{SolverSettings, Status};
pub use result::{Bounds, DesignResult, ResultMethod, SweepResult};
pub use spec::{Method, Spec};
pub use sweep::sweep_b;

use nalgebra::DMatrix;

/// Designs gains with the method named by the spec (`theorem1`, `theorem2`, `min-bound`). For
/// Theorem 2 and the minimum-bound design with a b range, the result is the one at the b with the
/// smallest e_p_bar (e_p_bar_min of Theorem 2).
pub fn design(spec: &Spec) -> Result<DesignResult, DesignError> {
    match spec.method {
        Method::Theorem1 => assemble::theorem1_design(spec),
        Method::Theorem2 | Method::MinBound => sweep::best_over_b(spec, None),
    }
    .map_err(|e| e.in_spec(&spec.origin))
}

/// Certifies a gain K (m x n) that the user brings: the smallest radius r of Theorem 1, or the
/// smallest e_p_bar of Theorem 2 (at the spec's b, or the best over its b range), that the LMIs
/// can certify with K fixed. The spec's `method` picks which (`theorem1`, or `theorem2` /
/// `min-bound` for the Theorem 2 bound).
pub fn certify(spec: &Spec, k: &DMatrix<f64>) -> Result<DesignResult, DesignError> {
    check_gain(spec, k)?;
    match spec.method {
        Method::Theorem1 => assemble::theorem1_certify(spec, k),
        Method::Theorem2 | Method::MinBound => sweep::best_over_b(spec, Some(k)),
    }
    .map_err(|e| e.in_spec(&spec.origin))
}

/// K must be m x n and finite.
fn check_gain(spec: &Spec, k: &DMatrix<f64>) -> Result<(), DesignError> {
    let bad = |value: String, reason: String| DesignError::InvalidValue {
        origin: "gains".to_string(),
        key: "K".to_string(),
        value,
        reason,
    };
    if k.shape() != (spec.m(), spec.n()) {
        return Err(bad(
            format!("{} x {}", k.nrows(), k.ncols()),
            format!(
                "must be m x n = {} x {} for the spec's B and A",
                spec.m(),
                spec.n()
            ),
        ));
    }
    if let Some(v) = k.iter().find(|v| !v.is_finite()) {
        return Err(bad(v.to_string(), "every entry must be finite".to_string()));
    }
    Ok(())
}
