//! The certificate of a returned point, re-assembled in f64 from K and R alone (independently of
//! the expressions handed to the solver), with the closed loop and its sampled version.

use crate::error::DesignError;
use crate::linalg::{eigenvalues, max_eigenvalue_sym, spectral_radius, zoh_closed_loop};
use crate::result::{Certificate, LmiCheck, Passed};
use nalgebra::DMatrix;

/// The left side of (14)/(21) with S = K R:
/// `(A + BK) R + R (A + BK)^T + alpha R + delta B B^T` (must be < 0).
pub fn lmi14(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    r: &DMatrix<f64>,
    alpha: f64,
    delta: f64,
) -> DMatrix<f64> {
    let acl = a + b * k;
    &acl * r + r * acl.transpose() + r * alpha + b * b.transpose() * delta
}

/// The matrix of (33), i.e. (29) with S = K R:
/// `[[lmi14, B K R], [(B K R)^T, -b R]]` (must be < 0).
pub fn lmi29(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    r: &DMatrix<f64>,
    alpha: f64,
    delta: f64,
    b_param: f64,
) -> DMatrix<f64> {
    let n = a.nrows();
    let top_left = lmi14(a, b, k, r, alpha, delta);
    let bkr = b * k * r;
    let mut m = DMatrix::zeros(2 * n, 2 * n);
    m.view_mut((0, 0), (n, n)).copy_from(&top_left);
    m.view_mut((0, n), (n, n)).copy_from(&bkr);
    m.view_mut((n, 0), (n, n)).copy_from(&bkr.transpose());
    m.view_mut((n, n), (n, n)).copy_from(&(r * -b_param));
    m
}

/// One inequality to check: `matrix < 0` was imposed as `matrix <= -margin I`.
pub struct Check {
    pub name: String,
    pub matrix: DMatrix<f64>,
    pub margin: f64,
}

impl Check {
    pub fn new(name: &str, matrix: DMatrix<f64>, margin: f64) -> Check {
        Check {
            name: name.to_string(),
            matrix,
            margin,
        }
    }
}

/// How far rounding can move the largest eigenvalue of a matrix assembled in f64: each entry of
/// (14) / (29) is a sum of O(n) products, so it carries an error of about n eps ||M||, and a
/// backward-stable symmetric eigensolver adds about n eps ||M|| more (||M|| the Frobenius norm,
/// an upper bound on the spectral one). A largest eigenvalue within 4 n eps ||M|| of zero proves
/// nothing about the sign; the solver's margin (1e-7 relative) keeps a sound point far below it.
pub fn rounding_floor(m: &DMatrix<f64>) -> f64 {
    4.0 * m.nrows().max(1) as f64 * f64::EPSILON * m.norm()
}

/// Evaluates every check, the closed loop A + BK and (with a control period) its zero-order-hold
/// discretisation. Returns the certificate and the closed-loop eigenvalues, or an error naming the
/// first check that fails.
pub fn certify(
    checks: Vec<Check>,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    control_period: Option<f64>,
) -> Result<(Certificate, Vec<[f64; 2]>), DesignError> {
    let mut lmis = Vec::with_capacity(checks.len());
    for c in checks {
        let max_eigenvalue = max_eigenvalue_sym(&c.matrix);
        let floor = rounding_floor(&c.matrix);
        if !(max_eigenvalue.is_finite() && max_eigenvalue < -floor) {
            return Err(DesignError::CertificateFailed {
                reason: format!(
                    "{} is not negative definite at the returned point: largest eigenvalue {:.3e} \
                     is not below -{floor:.1e}, the rounding of its f64 assembly (margin imposed \
                     {:.1e})",
                    c.name, max_eigenvalue, c.margin
                ),
            });
        }
        lmis.push(LmiCheck {
            name: c.name,
            max_eigenvalue,
            margin: c.margin,
            ok: Passed,
        });
    }
    let acl = a + b * k;
    let eigs = eigenvalues(&acl);
    // NaN eigenvalues (a matrix that is not finite) must fail, not vanish in the max.
    let worst = if eigs.iter().any(|z| z[0].is_nan()) {
        f64::NAN
    } else {
        eigs.iter().map(|z| z[0]).fold(f64::NEG_INFINITY, f64::max)
    };
    if worst.is_nan() || worst >= 0.0 {
        return Err(DesignError::CertificateFailed {
            reason: format!("A + BK is not Hurwitz: an eigenvalue has real part {worst:.3e}"),
        });
    }
    let discrete_spectral_radius = match control_period {
        Some(h) => {
            let rad = spectral_radius(&zoh_closed_loop(a, b, k, h));
            if rad.is_nan() || rad >= 1.0 {
                return Err(DesignError::CertificateFailed {
                    reason: format!(
                        "the sampled closed loop at control_period = {h} s is unstable: \
                         spectral radius {rad:.6} >= 1 (choose a shorter period or smaller gains)"
                    ),
                });
            }
            Some(rad)
        }
        None => None,
    };
    Ok((
        Certificate {
            lmis,
            discrete_spectral_radius,
            control_period,
            ok: Passed,
        },
        eigs,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use formation_spec::spec::double_integrator;

    #[test]
    fn a_largest_eigenvalue_within_rounding_of_zero_is_refused() {
        let (a, b) = double_integrator();
        let k = DMatrix::from_row_slice(2, 4, &[-8.0, 0.0, -6.0, 0.0, 0.0, -8.0, 0.0, -6.0]);
        let check = |lambda: f64| {
            // diag(-1e3, lambda): ||M|| is about 1e3, so the floor is about 4 * 2 * eps * 1e3.
            let m = DMatrix::from_row_slice(2, 2, &[-1e3, 0.0, 0.0, lambda]);
            certify(vec![Check::new("test", m, 0.0)], &a, &b, &k, None)
        };
        assert!(check(-1e-6).is_ok());
        let floor = rounding_floor(&DMatrix::from_row_slice(2, 2, &[-1e3, 0.0, 0.0, 0.0]));
        assert!(floor > 1e-13 && floor < 1e-11, "floor {floor}");
        for lambda in [-floor / 2.0, 0.0, 1e-20] {
            let err = check(lambda).unwrap_err().to_string();
            assert!(err.contains("test is not negative definite"), "{err}");
        }
    }
}
