//! The follower's control law as a pure function: no FMI types, no state.
//!
//! For one instant it evaluates
//! - the error of (2)-(4): `e = [rel_x - d_x(t), rel_y - d_y(t), rel_vx, rel_vy]`, with the desired
//!   offset `d(t) = d_f + (d_0 - d_f) exp(-lambda_d t)` (Assumption 1, Example 1's form);
//! - the Cartesian command of (9)/(25): `u = K e`, scaled down so that `||u||_2 <= u_max`;
//! - the inversion of (6): `a = cos(theta) u1 + sin(theta) u2`,
//!   `omega = (-sin(theta) u1 + cos(theta) u2) / v_eff`, where
//!   `v_eff = sign(v) max(|v|, v_min)` with `sign(0) = +1` keeps the inverse defined (Remark 2);
//! - the actuator saturation `|a| <= a_max`, `|omega| <= omega_max`.

/// Everything the law is parameterised by (the FMU's parameters).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Gain matrix K of u = K e (9), row-major 2 x 4.
    pub k: [[f64; 4]; 2],
    /// Initial desired offset d(0) = (d_x0, d_y0) (m).
    pub d0: [f64; 2],
    /// Final desired offset d(inf) = (d_xf, d_yf) (m).
    pub df: [f64; 2],
    /// Decay rate of the offset, lambda_d (1/s).
    pub lambda_d: f64,
    /// Speed guard of the inversion of (6) (m/s), Remark 2. Must be > 0.
    pub v_min: f64,
    /// Bound on ||u||_2 (m/s^2): a leader's u_max is the rho its followers assume.
    pub u_max: f64,
    /// Saturation of the commanded acceleration (m/s^2).
    pub a_max: f64,
    /// Saturation of the commanded turn rate (rad/s).
    pub omega_max: f64,
}

/// The paper's Example 1 gain K1 (Theorem 1, alpha = 0.8).
pub const K1: [[f64; 4]; 2] = [
    [-19.7203, 0.0, -47.1743, 0.0],
    [0.0, -19.7203, 0.0, -47.1743],
];

impl Default for Params {
    /// K1 and Example 1's offset d(t) = (0.4 + (1 - e^-t), 0.5 - 0.1 (1 - e^-t)); limits that never
    /// engage in the paper's examples.
    fn default() -> Self {
        Params {
            k: K1,
            d0: [0.4, 0.5],
            df: [1.4, 0.4],
            lambda_d: 1.0,
            v_min: 0.01,
            u_max: 1.0e6,
            a_max: 1.0e6,
            omega_max: 1.0e6,
        }
    }
}

/// The measurements at one instant (the FMU's inputs).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inputs {
    /// Measured follower-minus-leader position (m).
    pub rel_x: f64,
    pub rel_y: f64,
    /// Measured follower-minus-leader velocity (m/s).
    pub rel_vx: f64,
    pub rel_vy: f64,
    /// Follower heading (rad).
    pub theta: f64,
    /// Follower speed (m/s).
    pub v: f64,
}

/// Which of the law's guards and limits were active at this evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Active {
    /// |v| < v_min: the inversion used v_eff = sign(v) v_min (Remark 2).
    pub v_guard: bool,
    /// ||K e|| > u_max: u was scaled onto the u_max circle.
    pub u_bounded: bool,
    /// |a| was clipped to a_max.
    pub a_saturated: bool,
    /// |omega| was clipped to omega_max.
    pub omega_saturated: bool,
}

/// The law's result at one instant (the FMU's outputs).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Outputs {
    /// Commanded acceleration (m/s^2), after saturation.
    pub a: f64,
    /// Commanded turn rate (rad/s), after saturation.
    pub omega: f64,
    /// The error e of (2)-(4) as the controller sees it: [e_px, e_py, e_vx, e_vy].
    pub e: [f64; 4],
    /// The Cartesian command u after the u_max bound, before the inversion of (6).
    pub u: [f64; 2],
    pub active: Active,
}

/// The desired offset d(t) = d_f + (d_0 - d_f) exp(-lambda_d t) (m).
pub fn offset(p: &Params, t: f64) -> [f64; 2] {
    let decay = (-p.lambda_d * t).exp();
    [
        p.df[0] + (p.d0[0] - p.df[0]) * decay,
        p.df[1] + (p.d0[1] - p.df[1]) * decay,
    ]
}

/// v_eff = sign(v) max(|v|, v_min), sign(0) = +1 (Remark 2). Returns (v_eff, guard engaged).
pub fn v_eff(v: f64, v_min: f64) -> (f64, bool) {
    let sign = if v < 0.0 { -1.0 } else { 1.0 };
    if v.abs() < v_min {
        (sign * v_min, true)
    } else {
        (v, false)
    }
}

/// Evaluates the law at time t (the FMU's own time) for the given inputs.
pub fn evaluate(p: &Params, t: f64, x: &Inputs) -> Outputs {
    let d = offset(p, t);
    let e = [x.rel_x - d[0], x.rel_y - d[1], x.rel_vx, x.rel_vy];
    let mut u = [0.0; 2];
    for (ui, row) in u.iter_mut().zip(p.k.iter()) {
        *ui = row.iter().zip(e.iter()).map(|(k, e)| k * e).sum();
    }
    let mut active = Active::default();
    let norm_u = u[0].hypot(u[1]);
    if norm_u > p.u_max {
        let scale = p.u_max / norm_u;
        u = [u[0] * scale, u[1] * scale];
        active.u_bounded = true;
    }
    let (s, c) = x.theta.sin_cos();
    let (v_eff, guard) = v_eff(x.v, p.v_min);
    active.v_guard = guard;
    let a_raw = c * u[0] + s * u[1];
    let omega_raw = (-s * u[0] + c * u[1]) / v_eff;
    let a = a_raw.clamp(-p.a_max, p.a_max);
    let omega = omega_raw.clamp(-p.omega_max, p.omega_max);
    active.a_saturated = a != a_raw;
    active.omega_saturated = omega != omega_raw;
    Outputs {
        a,
        omega,
        e,
        u,
        active,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_matches_example1() {
        let p = Params::default();
        let t = 0.7_f64;
        let d = offset(&p, t);
        assert!((d[0] - (0.4 + (1.0 - (-t).exp()))).abs() < 1e-15);
        assert!((d[1] - (0.5 - 0.1 * (1.0 - (-t).exp()))).abs() < 1e-15);
    }

    #[test]
    fn inversion_reproduces_u_through_6() {
        // With no limit engaged, (6) applied to (a, omega) must give back u.
        let p = Params::default();
        let x = Inputs {
            rel_x: 1.0,
            rel_y: 0.2,
            rel_vx: 0.01,
            rel_vy: -0.02,
            theta: 0.9,
            v: 0.3,
        };
        let y = evaluate(&p, 2.0, &x);
        let (s, c) = x.theta.sin_cos();
        let u1 = c * y.a - x.v * s * y.omega;
        let u2 = s * y.a + x.v * c * y.omega;
        assert!((u1 - y.u[0]).abs() < 1e-12 && (u2 - y.u[1]).abs() < 1e-12);
        assert_eq!(y.active, Active::default());
    }

    #[test]
    fn guard_uses_positive_sign_at_zero_speed() {
        assert_eq!(v_eff(0.0, 0.01), (0.01, true));
        assert_eq!(v_eff(-0.001, 0.01), (-0.01, true));
        assert_eq!(v_eff(0.5, 0.01), (0.5, false));
    }

    #[test]
    fn u_is_scaled_onto_u_max() {
        let p = Params {
            u_max: 0.04,
            ..Params::default()
        };
        let x = Inputs {
            rel_x: 3.0,
            v: 1.0,
            ..Inputs::default()
        };
        let y = evaluate(&p, 0.0, &x);
        assert!((y.u[0].hypot(y.u[1]) - 0.04).abs() < 1e-15);
        assert!(y.active.u_bounded);
    }
}
