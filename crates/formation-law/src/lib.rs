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
//!
//! [`envelope`] holds the certificate's conditions and the monitor that watches them at every
//! communication step; [`names`] holds the FMU's variable names (docs/fmu.md), one home for every crate that names them.

pub mod envelope;
pub mod names;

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

impl Params {
    /// K1 and Example 1's offset d(t) = (0.4 + (1 - e^-t), 0.5 - 0.1 (1 - e^-t)); limits that never
    /// engage in the paper's examples (the FMU's start values, [`Params::default`]).
    pub const EXAMPLE1: Params = Params {
        k: K1,
        d0: [0.4, 0.5],
        df: [1.4, 0.4],
        lambda_d: 1.0,
        v_min: 0.01,
        u_max: 1.0e6,
        a_max: 1.0e6,
        omega_max: 1.0e6,
    };
}

impl Default for Params {
    /// [`Params::EXAMPLE1`].
    fn default() -> Self {
        Params::EXAMPLE1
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

impl Active {
    /// Bit of [`Active::u_bounded`] in the FMU's `limited` output: ||K e||_2 > u_max.
    pub const U_BOUNDED: i32 = 1;
    /// Bit of [`Active::a_saturated`]: |a| clipped to a_max.
    pub const A_SATURATED: i32 = 2;
    /// Bit of [`Active::omega_saturated`]: |omega| clipped to omega_max.
    pub const OMEGA_SATURATED: i32 = 4;
    /// Bit of [`Active::v_guard`]: |v| < v_min, Remark 2.
    pub const V_GUARD: i32 = 8;
    /// The four bits together.
    pub const ALL: i32 =
        Self::U_BOUNDED | Self::A_SATURATED | Self::OMEGA_SATURATED | Self::V_GUARD;

    /// The bit set of the FMU's Integer output `limited`: 1 u bounded, 2 a clipped, 4 omega
    /// clipped, 8 v guard; 0 when nothing engaged. This layout is the FMU's contract.
    pub fn bits(self) -> i32 {
        let bit = |on: bool, bit: i32| if on { bit } else { 0 };
        bit(self.u_bounded, Self::U_BOUNDED)
            | bit(self.a_saturated, Self::A_SATURATED)
            | bit(self.omega_saturated, Self::OMEGA_SATURATED)
            | bit(self.v_guard, Self::V_GUARD)
    }

    /// The flags of a `limited` bit set (the inverse of [`Active::bits`]); bits outside
    /// [`Active::ALL`] are ignored.
    pub const fn from_bits(bits: i32) -> Active {
        Active {
            v_guard: bits & Self::V_GUARD != 0,
            u_bounded: bits & Self::U_BOUNDED != 0,
            a_saturated: bits & Self::A_SATURATED != 0,
            omega_saturated: bits & Self::OMEGA_SATURATED != 0,
        }
    }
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

/// The intermediate quantities of one evaluation, shared by [`evaluate`] and [`jacobian`] so both
/// follow exactly the same branches.
struct Forward {
    e: [f64; 4],
    /// u = K e (9) before the u_max bound.
    u_raw: [f64; 2],
    /// ||K e||_2.
    norm_u: f64,
    /// u after the u_max bound.
    u: [f64; 2],
    sin: f64,
    cos: f64,
    v_eff: f64,
    omega_raw: f64,
    a: f64,
    omega: f64,
    active: Active,
}

fn forward(p: &Params, t: f64, x: &Inputs) -> Forward {
    let d = offset(p, t);
    let e = [x.rel_x - d[0], x.rel_y - d[1], x.rel_vx, x.rel_vy];
    let mut u_raw = [0.0; 2];
    for (ui, row) in u_raw.iter_mut().zip(p.k.iter()) {
        *ui = row.iter().zip(e.iter()).map(|(k, e)| k * e).sum();
    }
    let mut active = Active::default();
    let norm_u = u_raw[0].hypot(u_raw[1]);
    let mut u = u_raw;
    if norm_u > p.u_max {
        let scale = p.u_max / norm_u;
        u = [u_raw[0] * scale, u_raw[1] * scale];
        active.u_bounded = true;
    }
    let (sin, cos) = x.theta.sin_cos();
    let (v_eff, guard) = v_eff(x.v, p.v_min);
    active.v_guard = guard;
    let a_raw = cos * u[0] + sin * u[1];
    let omega_raw = (-sin * u[0] + cos * u[1]) / v_eff;
    let a = a_raw.clamp(-p.a_max, p.a_max);
    let omega = omega_raw.clamp(-p.omega_max, p.omega_max);
    active.a_saturated = a != a_raw;
    active.omega_saturated = omega != omega_raw;
    Forward {
        e,
        u_raw,
        norm_u,
        u,
        sin,
        cos,
        v_eff,
        omega_raw,
        a,
        omega,
        active,
    }
}

/// Evaluates the law at time t (the FMU's own time) for the given inputs.
pub fn evaluate(p: &Params, t: f64, x: &Inputs) -> Outputs {
    let f = forward(p, t, x);
    Outputs {
        a: f.a,
        omega: f.omega,
        e: f.e,
        u: f.u,
        active: f.active,
    }
}

/// Number of inputs, in the order `[rel_x, rel_y, rel_vx, rel_vy, theta, v]` of every row of a
/// [`Jacobian`].
pub const N_INPUTS: usize = 6;

/// The exact partial derivatives of the outputs w.r.t. the inputs at one instant. Every row is
/// ordered `[rel_x, rel_y, rel_vx, rel_vy, theta, v]`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Jacobian {
    pub a: [f64; N_INPUTS],
    pub omega: [f64; N_INPUTS],
    /// d e / d x: the identity on the four measurements (e of (2)-(4) is the measurement minus
    /// the offset, which depends on time only).
    pub e: [[f64; N_INPUTS]; 4],
    pub u: [[f64; N_INPUTS]; 2],
}

/// The partial derivatives of [`evaluate`]'s outputs w.r.t. its inputs, analytically.
///
/// Branches follow [`evaluate`] exactly: where a bound engages, the derivative of the branch that
/// was taken is returned. So a saturated `a` or `omega` has zero derivatives; a u on the u_max
/// circle has `du/du_raw = (u_max/||u_raw||) (I - u_hat u_hat^T)` (only the direction moves); with
/// the v_min guard engaged `v_eff` is constant, so `d omega / d v = 0`. At a kink itself
/// (`||K e|| = u_max`, `|a_raw| = a_max`, `|v| = v_min`) the law is not differentiable and the
/// one-sided derivative of the branch `evaluate` takes is returned.
pub fn jacobian(p: &Params, t: f64, x: &Inputs) -> Jacobian {
    let f = forward(p, t, x);
    let mut jac = Jacobian::default();
    for (i, row) in jac.e.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    // du_raw/dx_j = K[:, j] for the four measurements (de_j/dx_j = 1), zero for theta and v.
    let mut du = [[0.0; N_INPUTS]; 2];
    for (row, k_row) in du.iter_mut().zip(p.k.iter()) {
        row[..4].copy_from_slice(k_row);
    }
    if f.active.u_bounded {
        // u = u_max u_raw / n: du = (u_max / n) (I - w w^T) du_raw with w = u_raw / n.
        let s = p.u_max / f.norm_u;
        let w = [f.u_raw[0] / f.norm_u, f.u_raw[1] / f.norm_u];
        let m = [
            [s * (1.0 - w[0] * w[0]), -s * w[0] * w[1]],
            [-s * w[1] * w[0], s * (1.0 - w[1] * w[1])],
        ];
        let raw = du;
        for (r, m_row) in du.iter_mut().zip(m.iter()) {
            for (j, val) in r.iter_mut().enumerate() {
                *val = m_row[0] * raw[0][j] + m_row[1] * raw[1][j];
            }
        }
    }
    jac.u = du;
    let (s, c) = (f.sin, f.cos);
    if !f.active.a_saturated {
        for (j, d) in jac.a[..4].iter_mut().enumerate() {
            *d = c * du[0][j] + s * du[1][j];
        }
        // d a_raw / d theta = -sin u1 + cos u2 (u does not depend on theta).
        jac.a[4] = -s * f.u[0] + c * f.u[1];
    }
    if !f.active.omega_saturated {
        for (j, d) in jac.omega[..4].iter_mut().enumerate() {
            *d = (-s * du[0][j] + c * du[1][j]) / f.v_eff;
        }
        jac.omega[4] = (-c * f.u[0] - s * f.u[1]) / f.v_eff;
        // d v_eff / d v is 1 unguarded, 0 guarded (Remark 2).
        if !f.active.v_guard {
            jac.omega[5] = -f.omega_raw / f.v_eff;
        }
    }
    jac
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

    #[test]
    fn active_bits_round_trip_and_keep_the_contract_layout() {
        for bits in 0..16 {
            assert_eq!(Active::from_bits(bits).bits(), bits);
        }
        let one = |f: fn(&mut Active)| {
            let mut a = Active::default();
            f(&mut a);
            a.bits()
        };
        // The layout the FMU's `limited` output promises (docs/fmu.md).
        assert_eq!(one(|a| a.u_bounded = true), 1);
        assert_eq!(one(|a| a.a_saturated = true), 2);
        assert_eq!(one(|a| a.omega_saturated = true), 4);
        assert_eq!(one(|a| a.v_guard = true), 8);
        assert_eq!(Active::default().bits(), 0);
        assert_eq!(Active::from_bits(16 | 2), Active::from_bits(2));
    }

    /// Central differences of `evaluate` w.r.t. input j, step h.
    fn fd(p: &Params, t: f64, x: &Inputs, j: usize, h: f64) -> [f64; 8] {
        let shift = |sign: f64| {
            let mut y = *x;
            let slot = match j {
                0 => &mut y.rel_x,
                1 => &mut y.rel_y,
                2 => &mut y.rel_vx,
                3 => &mut y.rel_vy,
                4 => &mut y.theta,
                _ => &mut y.v,
            };
            *slot += sign * h;
            let o = evaluate(p, t, &y);
            [o.a, o.omega, o.e[0], o.e[1], o.e[2], o.e[3], o.u[0], o.u[1]]
        };
        let (hi, lo) = (shift(1.0), shift(-1.0));
        let mut out = [0.0; 8];
        for i in 0..8 {
            out[i] = (hi[i] - lo[i]) / (2.0 * h);
        }
        out
    }

    fn rows(jac: &Jacobian) -> [[f64; N_INPUTS]; 8] {
        [
            jac.a, jac.omega, jac.e[0], jac.e[1], jac.e[2], jac.e[3], jac.u[0], jac.u[1],
        ]
    }

    /// The analytic Jacobian against central differences with h = 1e-6: the truncation error is
    /// O(h^2 f''') and the rounding error about eps |f| / h, i.e. about 1e-8 relative for the
    /// O(1..1e3) quantities here; 1e-6 relative (plus 1e-6 absolute) leaves two orders of margin
    /// while a wrong sign or a dropped term (errors of order 1) cannot pass.
    fn check_against_fd(p: &Params, x: &Inputs, t: f64, want: Active) {
        let y = evaluate(p, t, x);
        assert_eq!(
            y.active, want,
            "the test point must exercise the intended branch"
        );
        let jac = rows(&jacobian(p, t, x));
        for j in 0..N_INPUTS {
            let num = fd(p, t, x, j, 1e-6);
            for (i, (row, n)) in jac.iter().zip(num).enumerate() {
                let tol = 1e-6 * (1.0 + n.abs());
                assert!(
                    (row[j] - n).abs() <= tol,
                    "output {i} input {j}: analytic {} numeric {n}",
                    row[j]
                );
            }
        }
    }

    fn general_k() -> Params {
        Params {
            k: [[-3.0, 0.5, -2.0, 0.25], [0.75, -4.0, -0.5, -1.5]],
            ..Params::default()
        }
    }

    #[test]
    fn jacobian_unbounded() {
        let x = Inputs {
            rel_x: 0.9,
            rel_y: 0.3,
            rel_vx: 0.02,
            rel_vy: -0.01,
            theta: 0.7,
            v: 0.3,
        };
        check_against_fd(&general_k(), &x, 0.4, Active::default());
    }

    #[test]
    fn jacobian_u_bounded() {
        let p = Params {
            u_max: 0.5,
            ..general_k()
        };
        let x = Inputs {
            rel_x: 1.9,
            rel_y: 0.1,
            rel_vx: 0.2,
            rel_vy: -0.3,
            theta: -2.1,
            v: -0.4,
        };
        let want = Active {
            u_bounded: true,
            ..Active::default()
        };
        check_against_fd(&p, &x, 1.3, want);
    }

    #[test]
    fn jacobian_guarded_speed() {
        let x = Inputs {
            rel_x: 0.5,
            rel_y: 0.6,
            rel_vx: 0.01,
            rel_vy: 0.02,
            theta: 2.5,
            v: 0.004,
        };
        let want = Active {
            v_guard: true,
            ..Active::default()
        };
        check_against_fd(&general_k(), &x, 0.0, want);
        assert_eq!(jacobian(&general_k(), 0.0, &x).omega[5], 0.0);
    }

    #[test]
    fn jacobian_saturated_commands_are_flat() {
        let p = Params {
            a_max: 0.01,
            omega_max: 0.02,
            ..general_k()
        };
        let x = Inputs {
            rel_x: 1.0,
            rel_y: 0.1,
            rel_vx: 0.0,
            rel_vy: 0.0,
            theta: 0.3,
            v: 0.2,
        };
        let want = Active {
            a_saturated: true,
            omega_saturated: true,
            ..Active::default()
        };
        check_against_fd(&p, &x, 2.0, want);
        let jac = jacobian(&p, 2.0, &x);
        assert_eq!(jac.a, [0.0; N_INPUTS]);
        assert_eq!(jac.omega, [0.0; N_INPUTS]);
    }
}
