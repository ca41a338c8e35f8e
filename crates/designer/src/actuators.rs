//! The actuator-aware check: do the commands of a certified follower stay inside what its wheels
//! deliver, everywhere on the certified set, with the worst noise its Deltas admit?
//!
//! The robot is the scenarios' differential-drive body (`[body]`: the same keys, the same
//! defaults). The loop is the one the FMU closes: per axis `x_{k+1} = M x_k + Gamma K1 delta_k -
//! int_0^h v(sigma) s(kh + sigma) dsigma` (the zero-order hold of (30), M = Phi + Gamma K1,
//! v(sigma) = e^(A1 (h - sigma)) B1), the command `u_k = K1 (x_k + delta_k)` of (9) held for a
//! period, every delta_k anywhere with ||delta_ep||^2 <= Delta_ep, ||delta_ev||^2 <= Delta_ev, and
//! ||s^l(t)|| <= rho at every instant. Each figure below is an upper bound over all of these in the
//! steady state while nothing saturates:
//!
//! - `u` >= sup ||u_k||: the L1 sum of the kernels from each lag's noise and leader to u_k
//!   (a sum of norms bounds the norm of the sum; each 2-D noise vector contributes
//!   |kernel| sqrt(Delta)), plus a proven tail (Lyapunov matrix of M) and the quadrature remainder of
//!   the leader's integrals (midpoint rule, |f'| ell^2 / 4 per cell).
//! - `a` >= |a| = |cos(theta) u1 + sin(theta) u2| <= ||u|| (the inversion of (6)).
//! - `omega` >= |omega| = |-sin(theta) u1 + cos(theta) u2| / v_eff <= ||u|| / v_lo, with v_lo the
//!   lowest operating speed (`speed_min`, at least the FMU's guard v_min: Remark 2).
//! - `delta_u` >= sup ||u_{k+1} - u_k||, the same L1 sum for the kernels of the difference
//!   (delta_{k+1} and delta_k are independent: the noise changes arbitrarily between samples).
//! - `delta_omega` >= |omega_{k+1} - omega_k| <= (delta_u + 2 u^2 h / v_lo) / v_lo: the change of
//!   u, of the heading (|dtheta| <= omega h) and of 1/v (|dv| <= u h) over a period.
//! - `torque` >= the larger wheel torque of the inner loop: F = m (a + k_v (v_ref - v)) and
//!   M = I k_omega (omega_cmd - omega) at wheels +-track/2, |tau| <= r_w (|F| / 2 + |M| / track).
//!   The yaw servo's error peaks at delta_omega / (1 - e^(-k_omega h)) (a jump of at most
//!   delta_omega a period, decaying by (1 - k_omega dt)^(h/dt) <= e^(-k_omega h) in between); the
//!   speed servo carries what the no-slip projection takes, v (1 - cos(omega dt)) <= v omega^2
//!   dt^2 / 2 a step, so k_v |v_ref - v| <= speed_max omega^2 h / 2 (dt <= h).
//!
//! A limit that binds gets a computed remedy: the tau_max (and accel_limit) that the figures need,
//! the largest scale of the noise bounds that passes, and the lowest operating speed that passes.

/// What the check reports (a leaf module, so that the error type can carry a refusal's check).
pub use crate::actuator_check::{ActuatorCheck, InputPeaks, Remedy, Verdict};
use crate::error::DesignError;
use crate::sampled::{AxisLoop, LyapunovNorm};
/// The robot and its torque rule (moved to [`formation_spec::body`]; re-exported here for the
/// callers of `designer::actuators::{Body, RawBody, ...}`).
use formation_spec::body::{Body, accel_for_tau_max};
use nalgebra::{DMatrix, Matrix2, RowVector2, Vector2};

const SIGMA_NODES: usize = 16;
const TAIL_FRACTION: f64 = 1e-9;
const MAX_HORIZON: usize = 2_000_000;

/// The per-axis sampled loop of the check ([`AxisLoop`]: M = Phi + Gamma K1 over one period,
/// the noise input Gamma K1) and the rows whose L1 sums are the figures: w_u = K1 (u_k) and
/// w_d = K1 (M - I) (u_(k+1) - u_k).
struct InputLoop {
    axis: AxisLoop,
    wd: RowVector2<f64>,
}

impl InputLoop {
    fn new(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        k: &DMatrix<f64>,
        h: f64,
    ) -> Result<InputLoop, DesignError> {
        let axis = AxisLoop::new(a, b, k, h)?;
        Ok(InputLoop {
            axis,
            wd: axis.k1 * (axis.m - Matrix2::identity()),
        })
    }

    /// w_u = K1: u_k's row.
    fn wu(&self) -> RowVector2<f64> {
        self.axis.k1
    }
}

/// The midpoint rule over [0, h] for the leader's int |w v(sigma)|, v(sigma) = e^(A1 (h - sigma))
/// B1: per cell the error is at most ell^2 / 4 sup |f'|, |f'| <= ||w|| sup ||A1 e^(A1 s) B1||
/// <= ||w|| d_v. Also v_sup >= sup ||v|| (the tail's leader share).
struct LeaderIntegral {
    ell: f64,
    v: Vec<Vector2<f64>>,
    d_v: f64,
    v_sup: f64,
}

impl LeaderIntegral {
    fn new(lp: &InputLoop, h: f64) -> LeaderIntegral {
        let (a1, b1) = (lp.axis.a1, lp.axis.b1);
        let ell = h / SIGMA_NODES as f64;
        let ab = a1 * b1;
        LeaderIntegral {
            ell,
            v: (0..SIGMA_NODES)
                .map(|i| (a1 * (h - (i as f64 + 0.5) * ell)).exp() * b1)
                .collect(),
            d_v: ab.norm() + h * a1.norm() * (a1.norm() * h).exp() * ab.norm(),
            v_sup: b1.norm() + h * a1.norm() * (a1.norm() * h).exp() * b1.norm(),
        }
    }

    fn of(&self, w: RowVector2<f64>) -> f64 {
        let ell = self.ell;
        self.v.iter().map(|vi| ell * (w * vi)[0].abs()).sum::<f64>()
            + SIGMA_NODES as f64 * ell * ell / 4.0 * w.norm() * self.d_v
    }
}

/// The L1 figures of u_k and u_{k+1} - u_k for gains K (A = A1 (x) I2, ...), control period h,
/// noise radii `sqrt_deltas` = (sqrt(Delta_ep), sqrt(Delta_ev)) and leader bound rho.
pub fn input_peaks(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    h: f64,
    sqrt_deltas: [f64; 2],
    rho: f64,
) -> Result<InputPeaks, DesignError> {
    let unstable = |why: String| DesignError::CertificateFailed {
        reason: format!("actuator check at control_period = {h} s: {why}"),
    };
    let lp = InputLoop::new(a, b, k, h)?;
    let contraction = LyapunovNorm::of_matrix(&lp.axis.m).map_err(unstable)?;
    let integral = LeaderIntegral::new(&lp, h);
    let [sp, sv] = sqrt_deltas;
    let noise_of = |c: RowVector2<f64>| c[0].abs() * sp + c[1].abs() * sv;
    // Lags 0 and -1 (feedthrough): u_k gets K1 delta_k; u_{k+1} - u_k gets K1 delta_{k+1},
    // K1 (Gamma K1 - I) delta_k and -K1 v(sigma) s over the current period.
    let k1 = lp.axis.k1;
    let mut sums = L1Sums {
        u_noise: noise_of(k1),
        u_leader: 0.0,
        du_noise: noise_of(k1) + noise_of(k1 * (lp.axis.gk - Matrix2::identity())),
        du_leader: integral.of(k1),
    };
    let (horizon, tu, tdu) = sums
        .add_lags(&lp, &integral, contraction, sqrt_deltas, rho, h)
        .map_err(unstable)?;
    // The tails are charged to the noise share (they scale at most like the whole figure).
    Ok(InputPeaks {
        u_noise: sums.u_noise + tu,
        u_leader: rho * sums.u_leader,
        delta_u_noise: sums.du_noise + tdu,
        delta_u_leader: rho * sums.du_leader,
        horizon,
    })
}

/// The running L1 sums of u_k and u_(k+1) - u_k (leader shares without rho).
struct L1Sums {
    u_noise: f64,
    u_leader: f64,
    du_noise: f64,
    du_leader: f64,
}

impl L1Sums {
    /// Adds lags 1, 2, ... until the proven tail falls below TAIL_FRACTION of the partial sum;
    /// returns the horizon and the two tails (u, delta_u).
    fn add_lags(
        &mut self,
        lp: &InputLoop,
        integral: &LeaderIntegral,
        lyap: LyapunovNorm,
        [sp, sv]: [f64; 2],
        rho: f64,
        h: f64,
    ) -> Result<(usize, f64, f64), String> {
        let noise_of = |c: RowVector2<f64>| c[0].abs() * sp + c[1].abs() * sv;
        let (wu, wd, gk) = (lp.wu(), lp.wd, lp.axis.gk);
        let tail_gain = 1.0 / lyap.lmin.sqrt() / (1.0 - lyap.q);
        let mut pw = Matrix2::identity(); // M^(j-1)
        let mut horizon = 0;
        let mut next_check = 1; // the lag at which the tail is next evaluated
        loop {
            let y = pw * gk;
            self.u_noise += noise_of(wu * y);
            self.du_noise += noise_of(wd * y);
            self.u_leader += integral.of(wu * pw);
            self.du_leader += integral.of(wd * pw);
            pw = lp.axis.m * pw;
            horizon += 1;
            if horizon < next_check {
                continue;
            }
            // Lags beyond: sum_i |w M^(N+i) y| <= ||w|| ||L^T M^N y|| q^i / sqrt(lmin).
            let x = lyap.l.transpose() * pw;
            let xg = x * gk;
            let noise_tail = sp * xg.column(0).norm() + sv * xg.column(1).norm();
            let leader_tail = rho * h * integral.v_sup * x.norm();
            let tu = tail_gain * wu.norm() * (noise_tail + leader_tail);
            let tdu = tail_gain * wd.norm() * (noise_tail + leader_tail);
            if !(tu.is_finite() && tdu.is_finite()) {
                return Err("the impulse response does not decay".into());
            }
            let partial = self.u_noise + rho * self.u_leader;
            if tu + tdu <= TAIL_FRACTION * partial || tu + tdu == 0.0 || horizon >= MAX_HORIZON {
                return Ok((horizon, tu, tdu));
            }
            // Every term of the tail falls by at most s a lag, and the partial sum grows by
            // at most tu: the lags until the criterion can hold need no tail (the same stopping
            // lag as checking at every lag).
            let reach = TAIL_FRACTION * (partial + tu);
            let skip = crate::sampled::lags_to_skip(tu + tdu, reach, lyap.s);
            next_check = (horizon + 1 + skip).min(MAX_HORIZON);
        }
    }
}

/// The figures of the body for given input peaks; `u_limit` is the ||u|| bound the follower's
/// own followers assume (their rho), when it leads any.
fn figures(
    peaks: &InputPeaks,
    body: &Body,
    h: f64,
    u_limit: Option<f64>,
) -> (Vec<Verdict>, [f64; 3]) {
    let (u, du) = (peaks.u(), peaks.delta_u());
    let v_lo = body.v_lo();
    let omega = u / v_lo;
    let d_omega = (du + 2.0 * u * u * h / v_lo) / v_lo;
    let decay = 1.0 - (-body.k_omega * h).exp();
    let yaw_err = d_omega / decay;
    let inertia = body.inertia();
    let moment = inertia * body.k_omega * yaw_err;
    let servo = body
        .speed_max
        .map_or(0.0, |vm| vm * omega * omega * h / 2.0);
    let force = body.mass * (u + servo);
    let torque = body.wheel_radius * (force / 2.0 + moment / body.track);
    let accel = body.accel_limit();
    // The delta_omega the yaw servo can follow with the torque left after the longitudinal
    // demand: M_free = (tau_max / r_w - F / 2) track.
    let d_omega_limit = body.tau_max.map(|t| {
        ((t / body.wheel_radius - force / 2.0) * body.track / (inertia * body.k_omega) * decay)
            .max(0.0)
    });
    let verdict = |limit_name, what, value: f64, limit: Option<f64>| Verdict {
        limit_name,
        what,
        value,
        limit,
        margin: limit.map(|l| l - value),
        holds: limit.is_none_or(|l| value <= l),
    };
    let verdicts = vec![
        verdict(
            "u_max",
            "||u|| (the follower's Cartesian acceleration, its followers' rho)",
            u,
            u_limit,
        ),
        verdict("a_max", "|a| (the FMU's a_max is accel_limit)", u, accel),
        verdict(
            "omega_max",
            "|omega| at the lowest operating speed",
            omega,
            Some(body.omega_max),
        ),
        verdict(
            "delta_omega",
            "|omega_(k+1) - omega_k| (the yaw servo's step)",
            d_omega,
            d_omega_limit,
        ),
        verdict("tau_max", "the larger wheel torque", torque, body.tau_max),
    ];
    (verdicts, [yaw_err, moment, force])
}

fn round_up(x: f64, digits: i32) -> f64 {
    if x <= 0.0 {
        return x;
    }
    let e = 10f64.powi(digits - 1 - x.log10().floor() as i32);
    (x * e).ceil() / e
}

/// Checks the actuators of a follower with gains K under the spec's rho, noise Deltas and control
/// period, for `body`; `u_limit` is the ||u|| bound its followers assume (None: it leads none).
pub fn check(
    spec: &formation_spec::Spec,
    k: &DMatrix<f64>,
    body: &Body,
    u_limit: Option<f64>,
) -> Result<ActuatorCheck, DesignError> {
    let h = spec
        .control_period
        .ok_or_else(|| DesignError::InvalidValue {
            origin: spec.origin.clone(),
            key: "control_period".into(),
            value: "(absent)".into(),
            reason: "the actuator check ([body]) is of the sampled loop: give control_period"
                .into(),
        })?;
    let radius = spec
        .noise
        .map_or([0.0; 2], |n| [n.delta_ep.sqrt(), n.delta_ev.sqrt()]);
    let peaks = input_peaks(&spec.a, &spec.b, k, h, radius, spec.rho)?;
    Ok(check_peaks(peaks, spec.rho, radius, h, body, u_limit))
}

/// The check from precomputed peaks (the noise share scales linearly: a remedy search needs one
/// L1 sum only).
pub fn check_peaks(
    peaks: InputPeaks,
    rho: f64,
    noise_radius: [f64; 2],
    h: f64,
    body: &Body,
    u_limit: Option<f64>,
) -> ActuatorCheck {
    let (verdicts, [yaw_rate_error, yaw_moment, longitudinal_force]) =
        figures(&peaks, body, h, u_limit);
    let holds = verdicts.iter().all(|v| v.holds);
    let remedy = (!holds).then(|| remedy(&peaks, body, h, u_limit, &verdicts));
    let mut assumptions = vec![format!(
        "figures of the sampled loop at h = {h} s in its steady state while nothing saturates: \
         noise anywhere within the Deltas each period, ||s^l|| <= rho = {rho} at every instant, \
         speed >= v_lo = {} m/s",
        body.v_lo()
    )];
    if body.speed_max.is_none() {
        assumptions.push(
            "the speed servo's share of the torque (speed_max omega^2 h / 2) is left out: give \
             body.speed_max"
                .into(),
        );
    }
    ActuatorCheck {
        control_period: h,
        rho,
        noise_radius,
        peaks,
        v_lo: body.v_lo(),
        yaw_rate_error,
        yaw_moment,
        longitudinal_force,
        verdicts,
        holds,
        remedy,
        assumptions,
    }
}

/// The largest factor s in [0, 1] on the noise bounds with which `passes`, by bisection (every
/// figure grows with s), rounded down to 3 digits; None when even s = 0 fails.
fn largest_noise_scale(
    passes: &dyn Fn(&InputPeaks, &Body) -> bool,
    peaks: &InputPeaks,
    body: &Body,
) -> Option<f64> {
    passes(&peaks.scaled_noise(0.0), body).then(|| {
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if passes(&peaks.scaled_noise(mid), body) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        (lo * 1000.0).floor() / 1000.0
    })
}

/// The lowest speed_min with which `passes` (the omega figures fall as 1/v_lo), by bisection up
/// to 1e4 v_lo, rounded up to 4 digits; None when no speed helps.
fn lowest_speed(
    passes: &dyn Fn(&InputPeaks, &Body) -> bool,
    peaks: &InputPeaks,
    body: &Body,
) -> Option<f64> {
    let at = |s: f64| Body {
        speed_min: s,
        speed_max: body.speed_max.map(|m| m.max(s)),
        ..*body
    };
    let top = body.v_lo() * 1e4;
    passes(peaks, &at(top)).then(|| {
        let (mut lo, mut hi) = (body.v_lo(), top);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if passes(peaks, &at(mid)) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let mut s = round_up(hi, 4);
        while !passes(peaks, &at(s)) {
            s = round_up(s * (1.0 + 1e-4), 4);
        }
        s
    })
}

fn remedy(
    peaks: &InputPeaks,
    body: &Body,
    h: f64,
    u_limit: Option<f64>,
    verdicts: &[Verdict],
) -> Remedy {
    let passes = |p: &InputPeaks, b: &Body| figures(p, b, h, u_limit).0.iter().all(|v| v.holds);
    // tau_max: only the torque-bound verdicts (a_max, delta_omega, tau_max) may fail.
    let torque_only = verdicts
        .iter()
        .filter(|v| !v.holds)
        .all(|v| matches!(v.limit_name, "a_max" | "delta_omega" | "tau_max"));
    let tau_max = torque_only.then(|| {
        let free = Body {
            tau_max: None,
            ..*body
        };
        let need = figures(peaks, &free, h, u_limit).0[4].value;
        // The torque figure covers |a| <= u too: r_w F / 2 >= m r_w u / 2.
        let mut t = round_up(need, 4);
        while !passes(
            peaks,
            &Body {
                tau_max: Some(t),
                ..*body
            },
        ) {
            t = round_up(t * (1.0 + 1e-4), 4);
        }
        t
    });
    let noise_scale = largest_noise_scale(&passes, peaks, body);
    let speed_min = lowest_speed(&passes, peaks, body);
    let u_binds = verdicts.iter().any(|v| v.limit_name == "u_max" && !v.holds);
    let u_max = u_binds
        .then(|| {
            let u = round_up(peaks.u(), 4);
            let others = figures(peaks, body, h, Some(u)).0;
            others.iter().all(|v| v.holds).then_some(u)
        })
        .flatten();
    Remedy {
        u_max,
        tau_max,
        accel_limit: tau_max.map(|t| accel_for_tau_max(t, body.mass, body.wheel_radius)),
        noise_scale,
        speed_min,
    }
}
