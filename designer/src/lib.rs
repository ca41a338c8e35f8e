//! LMI gain design and certification for leader-follower formation control of unicycles
//! under measurement error (the paper in `shared/paper/`), on the Clarabel conic solver.
//!
//! Entry points: [`design`] (the spec's `method`), [`certify`] (gains a user brings) and
//! [`sweep_b`] (Theorem 2 over a range of b). Every result carries its certificate
//! ([`result::Certificate`]): a result whose certificate fails is returned as an error.

pub mod error;
pub mod result;
pub mod spec;

pub use error::DesignError;
pub use result::{Bounds, DesignResult, SweepResult};
pub use spec::Spec;

use nalgebra::DMatrix;

/// Designs gains with the method named by the spec (`theorem1`, `theorem2`, `min-bound`).
pub fn design(spec: &Spec) -> Result<DesignResult, DesignError> {
    let _ = spec;
    todo!("designer: design")
}

/// Certifies a gain K (m x n) that the user brings: the smallest radius r of Theorem 1, or the
/// smallest e_p_bar of Theorem 2 (at the spec's b, or the best over its b range), that the LMIs
/// can certify with K fixed. The spec's `method` picks which (`theorem1` or `theorem2`).
pub fn certify(spec: &Spec, k: &DMatrix<f64>) -> Result<DesignResult, DesignError> {
    let _ = (spec, k);
    todo!("designer: certify")
}

/// Theorem 2 (or the minimum-bound design) at `points` values of b spread over [from, to].
pub fn sweep_b(spec: &Spec, from: f64, to: f64, points: usize) -> Result<SweepResult, DesignError> {
    let _ = (spec, from, to, points);
    todo!("designer: sweep_b")
}
