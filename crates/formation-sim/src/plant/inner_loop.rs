//! The inner wheel loop of a differential-drive robot: from the held (a, omega) of model (1) to
//! the two wheel torques, with the torque limit applied and reported.
//!
//! Longitudinal: F = m (a + k_v (v_ref - v)), where v_ref is the speed the unicycle would have
//! under the commands so far (feed-forward plus a speed servo that also restores what the
//! discrete no-slip projection takes, v (1 - cos(omega dt)) a step).
//! Yaw: M = I k_omega (omega_cmd - omega), a first-order yaw-rate servo of bandwidth k_omega
//! (k_omega = 1 / dt is dead-beat at the physics step).
//! Wheels at +-track/2: F = F_r + F_l, M = (F_r - F_l) track / 2, each |F_i| <= tau_max / r_w.

use formation_spec::body::{Body, TorqueLimit};

/// Wheel forces and torques of one physics step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelOutput {
    /// Longitudinal forces (left, right) at the wheel contact points (N).
    pub force: [f64; 2],
    /// Wheel torques tau = F r_w (left, right) (N m).
    pub tau: [f64; 2],
    /// Some wheel torque was clipped to tau_max.
    pub saturated: bool,
}

/// The inner loop's law for one physics step.
///
/// `v_ref` and `v` are the reference and measured speed along the heading, `omega` the measured
/// yaw rate.
pub fn wheel_torques(
    (body, torque): (&Body, &TorqueLimit),
    a: f64,
    omega_cmd: f64,
    v_ref: f64,
    v: f64,
    omega: f64,
) -> WheelOutput {
    let f = body.mass * (a + body.k_v * (v_ref - v));
    let m = body.inertia() * body.k_omega * (omega_cmd - omega);
    let f_max = torque.wheel_force_max;
    let raw = [0.5 * f - m / body.track, 0.5 * f + m / body.track];
    let force = [raw[0].clamp(-f_max, f_max), raw[1].clamp(-f_max, f_max)];
    WheelOutput {
        force,
        tau: [force[0] * body.wheel_radius, force[1] * body.wheel_radius],
        saturated: force != raw,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(accel_limit: f64) -> (Body, TorqueLimit) {
        crate::plant::test_body(accel_limit, 500.0)
    }

    #[test]
    fn wrench_is_the_commanded_one_when_unsaturated() {
        let (b, t) = body(1.0);
        let w = wheel_torques((&b, &t), 0.1, 0.3, 0.5, 0.5, 0.299);
        let f = w.force[0] + w.force[1];
        let m = (w.force[1] - w.force[0]) * b.track / 2.0;
        assert!((f - b.mass * 0.1).abs() < 1e-15);
        assert!((m - b.inertia() * b.k_omega * (0.3 - 0.299)).abs() < 1e-15);
        assert!(!w.saturated);
    }

    #[test]
    fn torque_limit_gives_exactly_the_accel_limit() {
        // tau_max derived from rho = 0.04: both wheels at the limit give a = rho.
        let (b, t) = body(0.04);
        let w = wheel_torques((&b, &t), 10.0, 0.0, 0.0, 0.0, 0.0);
        assert!(w.saturated);
        let a = (w.force[0] + w.force[1]) / b.mass;
        assert!((a - 0.04).abs() < 1e-15, "{a}");
        assert!((w.tau[0] - t.tau_max).abs() < 1e-18);
    }
}
