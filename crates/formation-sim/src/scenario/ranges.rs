//! The physical ranges every scenario number is checked against: positions, speeds,
//! accelerations, steps and noise within bounds a simulation of wheeled robots can mean.

use super::Checker;
use crate::error::SimError;

/// The physical ranges of a scenario's values.
pub(super) trait PhysicalRange {
    fn position(&self, key: &str, v: f64) -> Result<f64, SimError>;
    fn position_pair(&self, key: &str, v: [f64; 2]) -> Result<[f64; 2], SimError>;
    fn speed(&self, key: &str, v: f64) -> Result<f64, SimError>;
    fn accel(&self, key: &str, v: f64) -> Result<f64, SimError>;
    fn within(&self, key: &str, v: f64, lo: f64, hi: f64, what: &str) -> Result<f64, SimError>;
}

impl PhysicalRange for Checker<'_> {
    /// A position or length (m): finite and |v| <= [`MAX_POSITION`].
    fn position(&self, key: &str, v: f64) -> Result<f64, SimError> {
        if self.finite(key, v)?.abs() <= MAX_POSITION {
            Ok(v)
        } else {
            Err(self.err(
                key,
                format!("{v:?}"),
                &format!("is not a physical position: |value| must be <= {MAX_POSITION:e} m"),
            ))
        }
    }
    fn position_pair(&self, key: &str, v: [f64; 2]) -> Result<[f64; 2], SimError> {
        self.position(&format!("{key}[0]"), v[0])?;
        self.position(&format!("{key}[1]"), v[1])?;
        Ok(v)
    }
    /// An acceleration bound (m/s^2): finite, > 0 and <= [`MAX_ACCEL`].
    fn accel(&self, key: &str, v: f64) -> Result<f64, SimError> {
        if self.positive(key, v)? <= MAX_ACCEL {
            Ok(v)
        } else {
            Err(self.err(
                key,
                format!("{v:?}"),
                &format!("is not a robot's acceleration: it must be <= {MAX_ACCEL:e} m/s^2"),
            ))
        }
    }
    /// `v` finite and in `[lo, hi]`; `what` says what the range is (with its unit).
    fn within(&self, key: &str, v: f64, lo: f64, hi: f64, what: &str) -> Result<f64, SimError> {
        if (lo..=hi).contains(&self.finite(key, v)?) {
            Ok(v)
        } else {
            Err(self.err(
                key,
                format!("{v:?}"),
                &format!("must lie in [{lo:e}, {hi:e}] {what}"),
            ))
        }
    }
    /// A speed (m/s): finite and |v| <= [`MAX_SPEED`].
    fn speed(&self, key: &str, v: f64) -> Result<f64, SimError> {
        if self.finite(key, v)?.abs() <= MAX_SPEED {
            Ok(v)
        } else {
            Err(self.err(
                key,
                format!("{v:?}"),
                &format!("is not a robot's speed: |value| must be <= {MAX_SPEED:e} m/s"),
            ))
        }
    }
}

/// Largest |position| or length a scenario may give (m). The errors e_p are differences of
/// positions: at |p| = 1e6 m their rounding is ulp(1e6) = 1.2e-10 m, still 6 orders below the
/// smallest bound of interest (Example 2's noise, 8e-4 m); 1e308 m would make every e_p noise.
pub const MAX_POSITION: f64 = 1e6;
/// Largest |speed| a scenario may give (m/s): 1 km/s is far beyond a wheeled robot, and keeps a
/// run's travel (speed x duration) within [`MAX_POSITION`] for runs up to 1000 s.
pub const MAX_SPEED: f64 = 1e3;
/// Largest acceleration bound a scenario may give or imply (m/s^2: `u_max`, `accel_limit`, the
/// `rho` a leader's u_max comes from): 100 g, the designer's top of u_max and accel_limit.
pub const MAX_ACCEL: f64 = 1e3;
/// The physics step's range (s): below 1e-5 s a run of minutes is 10^7 rapier steps per robot;
/// above 0.1 s the inner servo loops and the contacts are not resolved.
pub const PHYSICS_STEP: (f64, f64) = (1e-5, 0.1);
/// Largest control period (s), the designer's: the FMU samples at 1 Hz or faster.
pub const MAX_CONTROL_PERIOD: f64 = 1.0;
/// Largest |heading| (rad): beyond 1e6 rad an f64 angle keeps less than 1e-10 rad of precision.
pub const MAX_ANGLE: f64 = 1e6;
/// Largest formation-offset rate lambda_d (1/s), the designer's top of lambda.
pub const MAX_RATE: f64 = 1e3;
/// Largest measurement noise (its bound, sigma, clip or constant): 10 m on a position, 100 m/s
/// on a velocity; a sensor that errs by more measures nothing.
pub const MAX_NOISE: (f64, f64) = (10.0, 100.0);

/// Most control periods a run may have (duration / control_period): a run keeps a few f64
/// per robot and period (metrics, series), so 1e8 periods (11.6 days at h = 0.01 s) is the
/// most that fits in memory; more is refused at load, not found out by an allocation failure.
pub const MAX_STEPS: f64 = 1e8;
