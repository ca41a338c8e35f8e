//! The certificate's envelope watched over a run (issue 20 section 3): per follower the
//! conditions its certificate assumed ([`formation_law::envelope::Envelope`]: the scenario's
//! control period h, the operating speed range of its `[body]`, the certified bound on ||e_p||
//! and the corner of its noise box), checked at every control step by the same
//! [`Monitor`] the FMU runs, on the measured inputs and the controller's outputs. When the
//! controllers are the FMU, each carries the same envelope as parameters and the testbench reads
//! its `in_envelope` and `envelope_flags` at every step: [`Watcher::check_fmu`] refuses a run
//! where the two monitors disagree, so summary.json's envelope is the FMU's.

use crate::bound::Certificates;
use crate::observers::{Step, StepObserver};
use crate::verdict::num;
use formation_law::envelope::{Envelope, Monitor, Verdict, flag};
use formation_law::{Inputs, Outputs, Params};
use formation_sim::error::SimError;
use formation_sim::scenario::Scenario;
use serde::Serialize;

/// The conditions of one follower's envelope, as summary.json states them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Conditions {
    /// The certified control period (s).
    pub h: f64,
    /// The operating speed range (m/s); null: unbounded on that side.
    pub speed_min: Option<f64>,
    pub speed_max: Option<f64>,
    /// The certified bound on the true steady-state ||e_p|| (m): the sampled-loop bound, or the
    /// continuous one where there is none; null: no bound (the error condition is not watched).
    pub e_p_bound: Option<f64>,
    /// The corner of the position noise box, max ||n_p|| (m).
    pub noise_p: f64,
}

/// `followers[].envelope` of summary.json.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnvelopeSummary {
    /// No condition failed during the run (`flags` is 0).
    pub held: bool,
    /// The time of the first failure of any condition (s); null if held.
    pub left_at: Option<f64>,
    /// The bits of `formation_law::envelope::flag` set during the run (the FMU's
    /// `envelope_flags`).
    pub flags: i32,
    /// Per bit set, in the order they first failed: its name, when and the values then.
    pub reasons: Vec<String>,
    /// Entry happened at some step: the measured error inside its certified set with the offset
    /// settled (the speed, limit and error conditions are watched from then on).
    pub entered: bool,
    /// The time of entry (s); null if it never happened.
    pub entered_at: Option<f64>,
    pub conditions: Conditions,
}

impl EnvelopeSummary {
    /// The after-run clause of the console line: `stayed inside the envelope` or `left the
    /// envelope at t = 12.34 s (speed 0.056 m/s < speed_min 0.1098 m/s)`.
    pub fn clause(&self) -> String {
        match self.left_at {
            Some(t) => format!(
                "left the envelope at t = {t:.2} s ({})",
                self.reasons.first().map_or("", |r| first_values(r))
            ),
            None if !self.entered => format!(
                "never entered the envelope (||e_p|| never within {} m once the offset settled)",
                self.conditions
                    .e_p_bound
                    .map_or("inf".into(), |b| num(b + self.conditions.noise_p))
            ),
            None => "stayed inside the envelope".into(),
        }
    }
}

/// The values part of a reason (`speed at t = 1 s: v 0.05 m/s < ...` -> `v 0.05 m/s < ...`).
fn first_values(reason: &str) -> &str {
    reason.split_once(": ").map_or(reason, |(_, v)| v)
}

/// The envelope of robot `i` of `sc` (None: no follower with a certify spec).
pub fn of(sc: &Scenario, certs: &Certificates, i: usize) -> Option<Conditions> {
    let r = &sc.robots[i];
    r.leader?;
    let spec = r.certify.as_ref()?;
    let sampled = certs.sampled(i, spec, &r.params.k).and_then(|s| s.bound);
    let continuous = certs.get(i, spec, &r.params.k).and_then(|c| c.bound);
    let bx = spec.noise_box();
    let corner = |c: usize| bx.lo[c].abs().max(bx.hi[c].abs());
    Some(Conditions {
        h: sc.control_period,
        // The actuator check's speed range: body.speed_min, else the law's floor v_min.
        speed_min: Some(r.body.speed_min),
        speed_max: r.body.speed_max,
        e_p_bound: sampled.or(continuous),
        noise_p: corner(0).hypot(corner(1)),
    })
}

impl Conditions {
    /// The monitor's envelope, in the FMU's parameters (an absent side or bound is never
    /// failed: [`Envelope::speed_parameters`], `e_p_bound = 0`).
    pub fn envelope(&self) -> Envelope {
        let (speed_min, speed_max) = Envelope::speed_parameters(self.speed_min, self.speed_max);
        Envelope {
            h: self.h,
            speed_min,
            speed_max,
            e_p_bound: self.e_p_bound.unwrap_or(0.0),
            noise_p: self.noise_p,
        }
    }
}

/// Why condition `bit` failed at (x, out): its name, the time and the values.
pub fn reason(bit: i32, t: f64, env: &Envelope, x: &Inputs, out: &Outputs, h_step: f64) -> String {
    let name = flag::ALL
        .iter()
        .find(|(b, _)| *b == bit)
        .map_or("?", |(_, n)| n);
    let values = match bit {
        flag::STEP => format!("step {} s != h {} s", num(h_step), num(env.h)),
        flag::SPEED if x.v < env.speed_min => {
            format!(
                "speed {} m/s < speed_min {} m/s",
                num(x.v),
                num(env.speed_min)
            )
        }
        flag::SPEED => format!(
            "speed {} m/s > speed_max {} m/s",
            num(x.v),
            num(env.speed_max)
        ),
        flag::U_BOUNDED => format!(
            "||u|| bounded to u_max {} m/s^2",
            num(out.u[0].hypot(out.u[1]))
        ),
        flag::A_SATURATED => format!("|a| clipped to {} m/s^2", num(out.a.abs())),
        flag::OMEGA_SATURATED => format!("|omega| clipped to {} rad/s", num(out.omega.abs())),
        _ => format!(
            "||e_p|| {} m > {} m",
            num(out.e[0].hypot(out.e[1])),
            num(env.radius())
        ),
    };
    format!("{name} at t = {t:.2} s: {values}")
}

/// One follower's watch.
struct Watch {
    conditions: Conditions,
    env: Envelope,
    /// The follower's law parameters (the offset d(t) decides entry).
    params: Params,
    monitor: Monitor,
    /// The monitor's answer at the instant the last step started (before its commit): what the
    /// FMU's outputs read there must equal.
    last: Verdict,
    entered_at: Option<f64>,
    left_at: Option<f64>,
    /// (bit, reason) in the order they first failed.
    reasons: Vec<(i32, String)>,
}

/// Every follower's envelope over a run (an observer of the run loop).
pub struct Watcher {
    h: f64,
    /// The controllers' clock: their start time plus the completed steps, summed as the run
    /// loop sums it (the time the law evaluates d(t) at).
    time: f64,
    per_robot: Vec<Option<Watch>>,
}

impl Watcher {
    pub fn new(sc: &Scenario, certs: &Certificates) -> Watcher {
        Watcher {
            h: sc.control_period,
            time: 0.0,
            per_robot: (0..sc.robots.len())
                .map(|i| {
                    of(sc, certs, i).map(|c| Watch {
                        conditions: c,
                        env: c.envelope(),
                        params: sc.robots[i].params,
                        monitor: Monitor::new(),
                        last: Verdict {
                            watched: false,
                            in_envelope: false,
                            failing: 0,
                            flags: 0,
                        },
                        entered_at: None,
                        left_at: None,
                        reasons: Vec::new(),
                    })
                })
                .collect(),
        }
    }

    /// Robot `i`'s envelope (None: it has no envelope): the parameters its FMU instance gets.
    pub fn envelope(&self, i: usize) -> Option<Envelope> {
        Some(self.per_robot.get(i)?.as_ref()?.env)
    }

    /// Checks robot `i`'s FMU outputs `(in_envelope, envelope_flags)`, read at the instant `t`
    /// the last [`StepObserver::observe`] watched (the inputs set, before the step), against the
    /// testbench's monitor there: the two run the same rule on the same values, so a difference
    /// is an error of the FMU or of its parameters, not a verdict.
    pub fn check_fmu(&self, i: usize, t: f64, fmu: (bool, i32)) -> Result<(), String> {
        let Some(Some(w)) = self.per_robot.get(i) else {
            return Ok(());
        };
        let ours = (w.last.in_envelope, w.last.flags);
        if ours == fmu {
            return Ok(());
        }
        Err(format!(
            "(in_envelope, envelope_flags) = {fmu:?} of robot {i} at t = {t} s differ from the \
             testbench's monitor {ours:?} on the same inputs and outputs"
        ))
    }

    /// Robot `i`'s `envelope` of summary.json (None: it has no envelope).
    pub fn summary(&self, i: usize) -> Option<EnvelopeSummary> {
        let w = self.per_robot.get(i)?.as_ref()?;
        Some(EnvelopeSummary {
            held: w.monitor.flags == 0,
            left_at: w.left_at,
            flags: w.monitor.flags,
            reasons: w.reasons.iter().map(|(_, r)| r.clone()).collect(),
            entered: w.monitor.entered,
            entered_at: w.entered_at,
            conditions: w.conditions,
        })
    }
}

impl StepObserver for Watcher {
    fn observe(&mut self, s: &Step) -> Result<(), SimError> {
        for (i, w) in self.per_robot.iter_mut().enumerate() {
            let Some(w) = w else { continue };
            let (x, out) = (&s.measurement[i].inputs, &s.outputs[i]);
            w.last = w.monitor.verdict(&w.env, &w.params, self.time, x, out);
            let new = w.monitor.commit_verdict(&w.env, &w.last, self.h);
            if w.monitor.entered {
                w.entered_at.get_or_insert(s.t);
            }
            if new == 0 {
                continue;
            }
            w.left_at.get_or_insert(s.t);
            for (bit, _) in flag::ALL.iter().filter(|(b, _)| new & b != 0) {
                w.reasons
                    .push((*bit, reason(*bit, s.t, &w.env, x, out, self.h)));
            }
        }
        self.time += self.h;
        Ok(())
    }
}
