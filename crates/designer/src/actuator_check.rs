//! What the actuator check ([`crate::actuators`]) reports: the input peaks of the sampled loop,
//! a verdict per limit, the remedies, and the refusal text. Plain data with no dependency on
//! the rest of the designer, so that the error type (`DesignError::ActuatorLimit`) can carry a
//! refusal's check without an import circle.

use serde::Serialize;

/// The loop's L1 figures that do not depend on the body (m/s^2): sup ||u_k|| and
/// sup ||u_{k+1} - u_k||, each split into noise and leader parts (tails and remainders included).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct InputPeaks {
    /// Noise share of sup ||u_k||, per unit noise scale (m/s^2).
    pub u_noise: f64,
    /// Leader share of sup ||u_k||: rho times the L1 norm of the leader-to-u kernel (m/s^2).
    pub u_leader: f64,
    pub delta_u_noise: f64,
    pub delta_u_leader: f64,
    /// Lags summed exactly before the proven tail.
    pub horizon: usize,
}

impl InputPeaks {
    pub fn u(&self) -> f64 {
        self.u_noise + self.u_leader
    }
    pub fn delta_u(&self) -> f64 {
        self.delta_u_noise + self.delta_u_leader
    }
    /// The same figures with the noise bounds scaled by `s` (Deltas by s^2): linear in s.
    pub fn scaled_noise(&self, s: f64) -> InputPeaks {
        InputPeaks {
            u_noise: s * self.u_noise,
            delta_u_noise: s * self.delta_u_noise,
            ..*self
        }
    }
}

/// One limit: the bound on the figure, the limit, limit - value, and whether it holds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verdict {
    /// `u_max`, `a_max`, `omega_max`, `delta_omega`, `tau_max`.
    pub limit_name: &'static str,
    /// What is bounded, in words.
    pub what: &'static str,
    pub value: f64,
    /// None: no limit given for this figure (it holds vacuously and is reported for the record).
    pub limit: Option<f64>,
    pub margin: Option<f64>,
    pub holds: bool,
}

/// What would make a binding limit hold: each computed by the figures, each a minimal change of
/// one input with the others as given (None where that change cannot help).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Remedy {
    /// The smallest tau_max per wheel (N m, rounded up to 4 significant digits) with which
    /// every torque figure holds; None when a limit other than the torque binds.
    pub tau_max: Option<f64>,
    /// The accel_limit that tau_max gives, 2 tau_max / (m r_w).
    pub accel_limit: Option<f64>,
    /// The largest factor on the noise bounds (pos_bound, vel_bound; Deltas times its square)
    /// with which every limit holds, to 3 digits (rounded down); None when even no noise fails.
    pub noise_scale: Option<f64>,
    /// The lowest operating speed (m/s, rounded up to 4 digits) with which every limit holds;
    /// None when the speed cannot help (||u|| or |a| binds).
    pub speed_min: Option<f64>,
    /// The smallest u_max (the followers' rho, rounded up to 4 digits) that covers ||u||, when
    /// ||u|| binds.
    pub u_max: Option<f64>,
}

/// The actuator check of one follower.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ActuatorCheck {
    pub control_period: f64,
    pub rho: f64,
    /// sqrt(Delta_ep), sqrt(Delta_ev): the noise radii the figures range over.
    pub noise_radius: [f64; 2],
    pub peaks: InputPeaks,
    /// The speed the inversion of (6) divides by at worst (m/s).
    pub v_lo: f64,
    /// Peak yaw-rate error of the inner loop's servo (rad/s) and the yaw moment it takes (N m).
    pub yaw_rate_error: f64,
    pub yaw_moment: f64,
    /// Peak longitudinal force of the inner loop (N).
    pub longitudinal_force: f64,
    pub verdicts: Vec<Verdict>,
    /// Every verdict holds.
    pub holds: bool,
    /// Present when a limit binds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub remedy: Option<Remedy>,
    /// What the figures assume, in words.
    pub assumptions: Vec<String>,
}

impl ActuatorCheck {
    /// The first verdict that fails.
    pub fn binding(&self) -> Option<&Verdict> {
        self.verdicts.iter().find(|v| !v.holds)
    }

    /// The refusal text: the binding limit with its numbers and the remedies.
    pub fn refusal(&self) -> Option<String> {
        self.binding()?;
        let binding: Vec<String> = self
            .verdicts
            .iter()
            .filter(|v| !v.holds)
            .map(|v| {
                format!(
                    "{} ({} reaches {:.6e}, above the limit {:.6e})",
                    v.limit_name,
                    v.what,
                    v.value,
                    v.limit.unwrap_or(f64::NAN)
                )
            })
            .collect();
        let mut s = match binding.len() {
            1 => format!("the actuator limit {} binds", binding[0]),
            _ => format!("the actuator limits {} bind", binding.join(" and ")),
        };
        if let Some(r) = &self.remedy {
            let mut fixes = Vec::new();
            if let Some(u) = r.u_max {
                fixes.push(format!("u_max = {u} (the followers' rho)"));
            }
            if let (Some(t), Some(a)) = (r.tau_max, r.accel_limit) {
                fixes.push(format!("body.tau_max = {t} (accel_limit = {a:.6e})"));
            }
            if let Some(n) = r.noise_scale {
                fixes.push(format!(
                    "the noise bounds times {n} (Deltas times {:.4})",
                    n * n
                ));
            }
            if let Some(sp) = r.speed_min {
                fixes.push(format!("body.speed_min = {sp} m/s"));
            }
            if fixes.is_empty() {
                s.push_str("; no change of tau_max, u_max, noise or speed alone makes it hold");
            } else {
                s.push_str(&format!(
                    "; the smallest change that makes it feasible (any one): {}",
                    fixes.join(", or ")
                ));
            }
        }
        Some(s)
    }
}
