//! The certificate's envelope: the conditions under which the designer's bounds hold, and a
//! monitor that watches them at every communication step (issue: the controller carries its
//! certificate).
//!
//! A certificate of the designer holds for the sampled loop at one control period `h`
//! (zero-order hold, the sampled-loop bound), inside an operating speed range (the actuator check
//! bounds |omega| and the wheel torques from the lowest speed), with no command limit engaged
//! (the loop is then the linear one the LMIs certify), for a leader within rho and noise inside
//! its box. Those last two cannot be measured by the follower; their breach shows as the measured
//! error leaving the set the certificate allows: the certified bound on the true ||e_p||,
//! widened by the largest position noise (the measured e_p is the true one plus the noise):
//!
//! ```text
//! ||e_p measured|| <= e_p_bound + noise_p
//! ```
//!
//! The certificate is for the steady state, so the speed, limit and error conditions are watched
//! from the first instant ("entry") at which the measured error is inside that set *and* the
//! desired offset has settled (a transient is not a violation); the step size is watched from the
//! first step. [`Verdict::in_envelope`] is false until entry.
//!
//! Why the offset: the error of (2)-(4) is `e_p = p_rel - d(t)`, `e_v = v_rel` (not
//! `v_rel - d'(t)`), so while d(t) moves the error obeys `e_p' = e_v - d'(t)`: the offset's motion
//! is a disturbance the steady-state bound does not cover. With d(t) = d_f + (d_0 - d_f)
//! exp(-lambda_d t) it decays with the offset's remaining travel, `||d'(t)|| = lambda_d
//! ||d(t) - d_f||`, and the loop's forced response to it is a fixed multiple of that travel
//! (`e = -(A_cl + lambda_d I)^-1 [-d'; 0]`: 1.44 times the travel for K2, 1.75 times for K1, at
//! lambda_d = 1 /s). The offset counts as settled once its travel is a small fraction of the
//! certified bound ([`Envelope::OFFSET_TOLERANCE`], 1 %),
//!
//! ```text
//! ||d(t) - d_f|| <= 0.01 e_p_bound
//! ```
//!
//! (always, without a bound), so what it still adds to the error is a few percent of the bound.
//! An error that is small at t = 0 while the offset still travels (Example 2's followers start
//! on d_0) is then not mistaken for the steady state. (At a travel equal to the bound, the
//! forced 1.44 e_p_bound takes Example 2's error out of its set again at t = 2.9 s.)
//!
//! The monitor is pure: [`Monitor::verdict`] is a function of the monitor's state, the envelope,
//! the inputs and the law's outputs at one instant, so an FMU can answer `in_envelope` and
//! `envelope_flags` after any `SetReal`; [`Monitor::commit`] records one communication step
//! (the instant whose commands are applied over the step, and the step's size).

use crate::{Active, Inputs, Outputs, Params};

/// The conditions of one certificate (the FMU's envelope parameters).
///
/// A condition whose parameters are 0 is not part of the certificate and never fails (finite
/// sentinels, so every start value is a plain number in the model description): `h = 0` (no
/// certified period: the step is not watched), `speed_max = 0` (no speed range), `e_p_bound = 0`
/// (no certified bound: the error set is the whole plane). [`Envelope::UNCERTIFIED`] is all of
/// them, the FMU's defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Envelope {
    /// The certified control period h (s) of the sampled-loop certificate; 0: not watched.
    pub h: f64,
    /// The lowest speed v the certificate assumed (m/s), the actuator check's `speed_min`.
    pub speed_min: f64,
    /// The highest speed v the certificate assumed (m/s); 0: no speed range is watched.
    pub speed_max: f64,
    /// The certified bound on the true steady-state ||e_p|| (m): the sampled-loop bound, or the
    /// continuous one where no period is certified; 0: no bound (the error set is the plane).
    pub e_p_bound: f64,
    /// The largest ||n_p|| of the position noise box (m): the corner of the box.
    pub noise_p: f64,
}

impl Default for Envelope {
    fn default() -> Self {
        Envelope::UNCERTIFIED
    }
}

impl Envelope {
    /// No certificate: no condition's parameters are set, the error set is the whole plane.
    pub const UNCERTIFIED: Envelope = Envelope {
        h: 0.0,
        speed_min: 0.0,
        speed_max: 0.0,
        e_p_bound: 0.0,
        noise_p: 0.0,
    };

    /// The `(speed_min, speed_max)` parameters of a range whose sides may be open: (0, 0) for no
    /// range, `f64::MAX` for an open upper side, 0 for an open lower side (the same parameters in
    /// the FMU and in the testbench's monitor: one rule).
    pub fn speed_parameters(speed_min: Option<f64>, speed_max: Option<f64>) -> (f64, f64) {
        match (speed_min, speed_max) {
            (None, None) => (0.0, 0.0),
            (lo, hi) => (lo.unwrap_or(0.0), hi.unwrap_or(f64::MAX)),
        }
    }

    /// The relative tolerance on the step size: a step `h_step` is the certified one when
    /// `|h_step - h| <= STEP_TOLERANCE * h`.
    pub const STEP_TOLERANCE: f64 = 1e-9;

    /// The radius of the measured-error set: `e_p_bound + noise_p` (infinite without a bound).
    pub fn radius(&self) -> f64 {
        if self.e_p_bound > 0.0 {
            self.e_p_bound + self.noise_p
        } else {
            f64::INFINITY
        }
    }

    /// Whether speed `v` is inside the certified range (always, where no range is certified).
    pub fn speed_holds(&self, v: f64) -> bool {
        self.speed_max <= 0.0 || (self.speed_min..=self.speed_max).contains(&v)
    }

    /// Whether a communication step of size `h_step` is the certified period (always, where no
    /// period is certified).
    pub fn step_holds(&self, h_step: f64) -> bool {
        self.h <= 0.0 || (h_step - self.h).abs() <= Self::STEP_TOLERANCE * self.h
    }

    /// Whether the measured position error `e_p` is inside the set the certificate allows.
    pub fn error_inside(&self, e_p: [f64; 2]) -> bool {
        e_p[0].hypot(e_p[1]) <= self.radius()
    }

    /// The fraction of `e_p_bound` the offset's remaining travel must be within for the offset
    /// to count as settled (module docs).
    pub const OFFSET_TOLERANCE: f64 = 0.01;

    /// Whether the desired offset of `p` has settled at time `t`: its remaining travel
    /// `||d(t) - d_f||` is within [`Envelope::OFFSET_TOLERANCE`] `e_p_bound` (always, without a
    /// bound; module docs).
    pub fn offset_settled(&self, p: &Params, t: f64) -> bool {
        if self.e_p_bound <= 0.0 {
            return true;
        }
        let d = crate::offset(p, t);
        (d[0] - p.df[0]).hypot(d[1] - p.df[1]) <= Self::OFFSET_TOLERANCE * self.e_p_bound
    }

    /// Why the parameters do not describe an envelope, naming the parameter; `None` when they do.
    pub fn invalid(&self) -> Option<String> {
        let Envelope {
            h,
            speed_min,
            speed_max,
            e_p_bound,
            noise_p,
        } = *self;
        if !(h.is_finite() && h >= 0.0) {
            return Some(format!("h = {h} is not a period >= 0 s"));
        }
        if !(speed_min.is_finite() && speed_max.is_finite()) {
            return Some(format!(
                "speed range [speed_min, speed_max] = [{speed_min}, {speed_max}] is not finite"
            ));
        }
        if speed_max > 0.0 && speed_min > speed_max {
            return Some(format!(
                "speed range [speed_min, speed_max] = [{speed_min}, {speed_max}] is empty"
            ));
        }
        if !(e_p_bound.is_finite() && e_p_bound >= 0.0) {
            return Some(format!("e_p_bound = {e_p_bound} is not a bound >= 0 m"));
        }
        if !(noise_p.is_finite() && noise_p >= 0.0) {
            return Some(format!("noise_p = {noise_p} is not a noise norm >= 0 m"));
        }
        None
    }
}

/// One bit per condition of the envelope, in the FMU's Integer output `envelope_flags`.
/// This layout is the FMU's contract (docs/fmu.md).
pub mod flag {
    /// A communication step differed from the certified period h (relative 1e-9).
    pub const STEP: i32 = 1;
    /// The follower's speed v was outside [speed_min, speed_max].
    pub const SPEED: i32 = 2;
    /// ||K e||_2 exceeded u_max: u was scaled (the loop was not the certified linear one).
    pub const U_BOUNDED: i32 = 4;
    /// |a| was clipped to a_max.
    pub const A_SATURATED: i32 = 8;
    /// |omega| was clipped to omega_max.
    pub const OMEGA_SATURATED: i32 = 16;
    /// The measured error left the set `||e_p|| <= e_p_bound + noise_p` after it had entered it:
    /// an assumption the follower cannot measure broke (noise beyond its box, a leader beyond
    /// rho, a collision).
    pub const ERROR: i32 = 32;
    /// Every condition, in bit order, with the name a log message gives it.
    pub const ALL: [(i32, &str); 6] = [
        (STEP, "step"),
        (SPEED, "speed"),
        (U_BOUNDED, "u_max"),
        (A_SATURATED, "a_max"),
        (OMEGA_SATURATED, "omega_max"),
        (ERROR, "error"),
    ];
}

/// The envelope's answer at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Verdict {
    /// Entry happened, at this instant or before: the measured error inside its set with the
    /// offset settled ([`Envelope::offset_settled`]); the speed, limit and error conditions are
    /// watched.
    pub watched: bool,
    /// Every condition holds at this instant, and entry happened (`watched`).
    pub in_envelope: bool,
    /// The conditions failing at this instant (bits of [`flag`]), among those watched now.
    pub failing: i32,
    /// Every condition that failed at a committed step since initialization, or fails now.
    pub flags: i32,
}

/// The monitor's state since initialization: the flags of the committed steps, whether entry
/// happened (the error inside its set with the offset settled), and whether the last step had the
/// certified size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Monitor {
    /// Bits of [`flag`] set at any committed step.
    pub flags: i32,
    /// Entry happened at a committed step: the measured error was inside its set and the offset
    /// had settled ([`Verdict::watched`]).
    pub entered: bool,
    /// The last committed step had the certified size (true before the first step).
    pub last_step_held: bool,
}

impl Default for Monitor {
    fn default() -> Self {
        Monitor::new()
    }
}

impl Monitor {
    /// The state at initialization: nothing failed, the error not yet inside its set.
    pub const fn new() -> Monitor {
        Monitor {
            flags: 0,
            entered: false,
            last_step_held: true,
        }
    }

    /// The conditions at time `t` under the law's parameters `p`, from the inputs `x` and the
    /// law's outputs `out` there (not recorded: see [`Monitor::commit`]).
    pub fn verdict(
        &self,
        env: &Envelope,
        p: &Params,
        t: f64,
        x: &Inputs,
        out: &Outputs,
    ) -> Verdict {
        let inside = env.error_inside([out.e[0], out.e[1]]);
        let watched = self.entered || (inside && env.offset_settled(p, t));
        let mut failing = if self.last_step_held { 0 } else { flag::STEP };
        if watched {
            let bit = |on: bool, bit: i32| if on { bit } else { 0 };
            let Active {
                u_bounded,
                a_saturated,
                omega_saturated,
                ..
            } = out.active;
            failing |= bit(!env.speed_holds(x.v), flag::SPEED)
                | bit(u_bounded, flag::U_BOUNDED)
                | bit(a_saturated, flag::A_SATURATED)
                | bit(omega_saturated, flag::OMEGA_SATURATED)
                | bit(!inside, flag::ERROR);
        }
        Verdict {
            watched,
            in_envelope: watched && failing == 0,
            failing,
            flags: self.flags | failing,
        }
    }

    /// Records one communication step of size `h_step` whose commands came from the instant
    /// (`t`, `x`, `out`) under `p`; returns the bits this step set for the first time (each
    /// condition's first failure, to be logged once).
    pub fn commit(
        &mut self,
        env: &Envelope,
        p: &Params,
        t: f64,
        x: &Inputs,
        out: &Outputs,
        h_step: f64,
    ) -> i32 {
        let now = self.verdict(env, p, t, x, out);
        self.commit_verdict(env, &now, h_step)
    }

    /// [`Monitor::commit`] for a caller that already has the instant's verdict `now` (from
    /// [`Monitor::verdict`] on this monitor, unchanged since): records the step of size `h_step`
    /// without evaluating the conditions again.
    pub fn commit_verdict(&mut self, env: &Envelope, now: &Verdict, h_step: f64) -> i32 {
        let step = if env.step_holds(h_step) {
            0
        } else {
            flag::STEP
        };
        // The STEP bit of `now` is the previous step's; this step's size decides it from here.
        let failing = (now.failing & !flag::STEP) | step;
        let new = failing & !self.flags;
        self.flags |= failing;
        self.entered = now.watched;
        self.last_step_held = step == 0;
        new
    }
}

/// Why condition `bit` (one bit of [`flag`]) failed at a committed step of size `h_step` from
/// the instant (`x`, `out`) under `p`: the condition's name and the values that decided it, for
/// the FMU's `logEnvelope` message and the testbench's reasons (units in SI).
pub fn reason(
    bit: i32,
    env: &Envelope,
    p: &Params,
    x: &Inputs,
    out: &Outputs,
    h_step: f64,
) -> String {
    let name = flag::ALL
        .iter()
        .find(|(b, _)| *b == bit)
        .map_or("unknown", |(_, n)| n);
    let detail = match bit {
        flag::STEP => format!("step {h_step} s differs from the certified h = {} s", env.h),
        flag::SPEED => format!(
            "v = {} m/s outside [speed_min, speed_max] = [{}, {}] m/s",
            x.v, env.speed_min, env.speed_max
        ),
        flag::U_BOUNDED => format!(
            "||K e|| > u_max = {} m/s2 (u scaled to ({}, {}) m/s2)",
            p.u_max, out.u[0], out.u[1]
        ),
        flag::A_SATURATED => format!("a clipped to {} m/s2 (a_max = {} m/s2)", out.a, p.a_max),
        flag::OMEGA_SATURATED => format!(
            "omega clipped to {} rad/s (omega_max = {} rad/s)",
            out.omega, p.omega_max
        ),
        flag::ERROR => format!(
            "||e_p|| = {} m > e_p_bound + noise_p = {} m",
            out.e[0].hypot(out.e[1]),
            env.radius()
        ),
        _ => format!("bit {bit} is not a condition of the envelope"),
    };
    format!("{name} (bit {bit}): {detail}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Params, evaluate};

    /// Example 2's envelope: h = 10 ms, speeds 0.05-0.2 m/s, a bound of 9.1e-3 m, noise 1.28e-3 m.
    const ENV: Envelope = Envelope {
        h: 0.01,
        speed_min: 0.05,
        speed_max: 0.2,
        e_p_bound: 9.1e-3,
        noise_p: 1.28e-3,
    };

    /// Example 1's parameters (offset d_0 = (0.4, 0.5) -> d_f = (1.4, 0.4), lambda_d = 1 /s).
    const P: Params = Params::EXAMPLE1;
    /// A time at which that offset has settled (remaining travel 1.005 e^-100 m).
    const T: f64 = 100.0;

    /// Inputs whose error is `e_p` at t = T (the offset has settled to d_f).
    fn at(e_p: [f64; 2], v: f64) -> (Inputs, Outputs) {
        let p = P;
        let x = Inputs {
            rel_x: p.df[0] + e_p[0],
            rel_y: p.df[1] + e_p[1],
            rel_vx: 0.0,
            rel_vy: 0.0,
            theta: 0.0,
            v,
        };
        (x, evaluate(&p, T, &x))
    }

    #[test]
    fn transient_is_not_a_violation_and_in_envelope_waits_for_entry() {
        let mut m = Monitor::new();
        // Far outside the set, slow and saturated-free: nothing watched but the step.
        let (x, out) = at([0.5, 0.0], 0.01);
        let v = m.verdict(&ENV, &P, T, &x, &out);
        assert_eq!((v.in_envelope, v.failing, v.flags), (false, 0, 0));
        assert_eq!(m.commit(&ENV, &P, T, &x, &out, 0.01), 0);
        assert!(!m.entered);
        // Inside: in the envelope from this instant.
        let (x, out) = at([1e-3, 1e-3], 0.1);
        assert!(m.verdict(&ENV, &P, T, &x, &out).in_envelope);
        assert_eq!(m.commit(&ENV, &P, T, &x, &out, 0.01), 0);
        assert!(m.entered);
    }

    #[test]
    fn a_small_error_while_the_offset_travels_is_not_entry() {
        // Example 1's offset travels ||d_0 - d_f|| = 1.005 m; it is settled (within 1 % of
        // e_p_bound = 9.1e-3 m) from t = ln(1.005 / 9.1e-5) = 9.309 s.
        let travel = (P.d0[0] - P.df[0]).hypot(P.d0[1] - P.df[1]);
        let settle = (travel / (Envelope::OFFSET_TOLERANCE * ENV.e_p_bound)).ln();
        assert!((settle - 9.3098).abs() < 1e-3, "{settle}");
        assert!(!ENV.offset_settled(&P, settle - 1e-6));
        assert!(ENV.offset_settled(&P, settle + 1e-6));
        // At t = 0 the follower sits on d_0 exactly: the error is 0, inside its set, yet the
        // offset still travels, so nothing but the step is watched and in_envelope is false.
        let x = Inputs {
            rel_x: P.d0[0],
            rel_y: P.d0[1],
            v: 0.01,
            ..Inputs::default()
        };
        let out = evaluate(&P, 0.0, &x);
        assert_eq!(out.e[0].hypot(out.e[1]), 0.0);
        let mut m = Monitor::new();
        let v = m.verdict(&ENV, &P, 0.0, &x, &out);
        assert_eq!(
            (v.in_envelope, v.failing),
            (false, 0),
            "speed 0.01 < 0.05 not watched yet"
        );
        assert_eq!(m.commit(&ENV, &P, 0.0, &x, &out, 0.01), 0);
        assert!(!m.entered);
        // Once settled, the same small error is entry, and the slow speed now fails.
        let (x, out) = at([0.0, 0.0], 0.01);
        assert_eq!(
            m.commit(&ENV, &P, settle + 1e-6, &x, &out, 0.01),
            flag::SPEED
        );
        assert!(m.entered);
        // Without a bound the offset is not waited for (the error set is the plane).
        let no_bound = Envelope {
            e_p_bound: 0.0,
            ..ENV
        };
        assert!(no_bound.offset_settled(&P, 0.0));
    }

    #[test]
    fn each_condition_sets_its_own_bit_once() {
        let mut m = Monitor::new();
        let (x, out) = at([1e-3, 0.0], 0.1);
        m.commit(&ENV, &P, T, &x, &out, 0.01);
        // Speed below speed_min.
        let (slow, out_slow) = at([1e-3, 0.0], 0.02);
        assert_eq!(
            m.verdict(&ENV, &P, T, &slow, &out_slow).failing,
            flag::SPEED
        );
        assert_eq!(m.commit(&ENV, &P, T, &slow, &out_slow, 0.01), flag::SPEED);
        assert_eq!(
            m.commit(&ENV, &P, T, &slow, &out_slow, 0.01),
            0,
            "logged once"
        );
        // A step twice the period: STEP, set by the commit, seen by the next instant.
        assert_eq!(m.commit(&ENV, &P, T, &x, &out, 0.02), flag::STEP);
        let v = m.verdict(&ENV, &P, T, &x, &out);
        assert_eq!((v.in_envelope, v.failing), (false, flag::STEP));
        m.commit(&ENV, &P, T, &x, &out, 0.01);
        assert!(m.verdict(&ENV, &P, T, &x, &out).in_envelope, "back inside");
        // The error leaves the set after it had entered.
        let (far, out_far) = at([0.02, 0.0], 0.1);
        assert_eq!(m.commit(&ENV, &P, T, &far, &out_far, 0.01), flag::ERROR);
        assert_eq!(m.flags, flag::SPEED | flag::STEP | flag::ERROR);
        let why = reason(flag::ERROR, &ENV, &P, &far, &out_far, 0.01);
        assert!(why.starts_with("error (bit 32): ||e_p|| = 0.02"), "{why}");
        assert!(
            why.ends_with(" m > e_p_bound + noise_p = 0.01038 m"),
            "{why}"
        );
        let why = reason(flag::STEP, &ENV, &P, &x, &out, 0.02);
        assert_eq!(
            why,
            "step (bit 1): step 0.02 s differs from the certified h = 0.01 s"
        );
    }

    #[test]
    fn command_limits_are_their_own_bits() {
        let p = Params {
            u_max: 1e-3,
            a_max: 1e-4,
            omega_max: 1e-4,
            ..Params::default()
        };
        let x = Inputs {
            rel_x: p.df[0] + 5e-3,
            rel_y: p.df[1] + 5e-3,
            v: 0.1,
            ..Inputs::default()
        };
        let out = evaluate(&p, 100.0, &x);
        let mut m = Monitor::new();
        let new = m.commit(&ENV, &P, T, &x, &out, 0.01);
        assert_eq!(
            new,
            flag::U_BOUNDED | flag::A_SATURATED | flag::OMEGA_SATURATED
        );
    }

    #[test]
    fn step_tolerance_is_relative() {
        assert!(ENV.step_holds(0.01 * (1.0 + 0.5e-9)));
        assert!(!ENV.step_holds(0.01 * (1.0 + 2e-9)));
        assert!(Envelope::UNCERTIFIED.step_holds(123.0));
    }

    #[test]
    fn uncertified_watches_nothing_but_is_in_envelope() {
        let mut m = Monitor::new();
        let (x, out) = at([10.0, 0.0], -3.0);
        assert_eq!(m.commit(&Envelope::UNCERTIFIED, &P, T, &x, &out, 0.7), 0);
        assert!(
            m.verdict(&Envelope::UNCERTIFIED, &P, T, &x, &out)
                .in_envelope,
            "no condition can fail"
        );
        assert_eq!(Envelope::UNCERTIFIED.invalid(), None);
    }

    #[test]
    fn invalid_parameters_are_named() {
        let bad = |e: Envelope| e.invalid().expect("invalid");
        assert!(bad(Envelope { h: -1.0, ..ENV }).starts_with("h = -1"));
        assert!(
            bad(Envelope {
                speed_min: 0.3,
                ..ENV
            })
            .contains("speed range")
        );
        assert!(
            bad(Envelope {
                e_p_bound: -1.0,
                ..ENV
            })
            .starts_with("e_p_bound")
        );
        assert!(
            bad(Envelope {
                noise_p: f64::NAN,
                ..ENV
            })
            .starts_with("noise_p")
        );
        assert_eq!(ENV.invalid(), None);
    }

    #[test]
    fn an_open_side_of_the_speed_range_is_never_failed() {
        let env = |lo, hi| {
            let (speed_min, speed_max) = Envelope::speed_parameters(lo, hi);
            Envelope {
                speed_min,
                speed_max,
                ..ENV
            }
        };
        let above_only = env(Some(0.05), None);
        assert!(above_only.speed_holds(1e300) && !above_only.speed_holds(0.049));
        let below_only = env(None, Some(0.2));
        assert!(below_only.speed_holds(0.0) && !below_only.speed_holds(0.21));
        assert!(env(None, None).speed_holds(-1e300));
        assert_eq!(above_only.invalid(), None);
    }

    #[test]
    fn zero_sentinels_switch_their_condition_off() {
        let no_speed = Envelope {
            speed_min: 0.3,
            speed_max: 0.0,
            ..ENV
        };
        assert!(no_speed.speed_holds(-5.0));
        assert_eq!(no_speed.invalid(), None, "speed_max = 0: no range");
        assert!(!ENV.speed_holds(0.3));
        let no_bound = Envelope {
            e_p_bound: 0.0,
            ..ENV
        };
        assert!(no_bound.error_inside([1e9, 0.0]));
        assert!(!ENV.error_inside([ENV.radius() * 1.000001, 0.0]));
        assert!(ENV.error_inside([ENV.radius(), 0.0]));
    }
}
