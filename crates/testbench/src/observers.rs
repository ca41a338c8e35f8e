//! The outputs of a run as observers of one step of the loop (rapier's event-handler manner):
//! the run loop hands each a [`Step`] after the plant held the commands; each keeps its own job
//! (the noise file, `trajectory.csv`, the per-robot metrics of the summary, the decimated series
//! for the plots, the progress bar).

use crate::controller::Limits;
use crate::metrics::{SteadyWindow, accel_tolerance};
use crate::trajectory::{RobotField, Row, TrajectoryWriter};
use formation_law::Outputs;
use formation_sim::error::SimError;
use formation_sim::noise::NoiseWriter;
use formation_sim::plant::PlantKind;
use formation_sim::plant::{Actuation, RobotState};
use formation_sim::reference::RefState;
use formation_sim::scenario::Scenario;
use formation_sim::world::Measurement;
use std::path::Path;
use std::time::Instant;

/// A decimated sample for the plots and the report's replay: the robot's state at t_k and its
/// controller's commands at t_k (what trajectory.csv's row at t_k holds).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeriesPoint {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    /// Heading (rad), continuous.
    pub theta: f64,
    /// Relative position to the leader (or reference) and the desired offset d(t).
    pub rel: [f64; 2],
    pub d: [f64; 2],
    pub e_v: [f64; 2],
    /// The commands: acceleration (m/s^2) and turn rate (rad/s).
    pub a: f64,
    pub omega: f64,
    /// The controller's limit flags ([`formation_law::Active::bits`]: 1 u bounded, 2 a
    /// clipped, 4 omega clipped, 8 v guard).
    pub limited: i32,
}

impl SeriesPoint {
    /// The true position error e_p = rel - d of (2) (trajectory.csv's `e_px`, `e_py`, which the
    /// world computes the same way).
    pub fn e_p(&self) -> [f64; 2] {
        [self.rel[0] - self.d[0], self.rel[1] - self.d[1]]
    }
}

/// One control step k as the outputs see it, after the plant held the commands over
/// [t_k, t_k + h].
pub struct Step<'a> {
    pub k: usize,
    pub t: f64,
    pub reference: RefState,
    /// The states at t_k (measured) and at t_k + h.
    pub before: &'a [RobotState],
    pub after: &'a [RobotState],
    pub measurement: &'a [Measurement],
    /// The controllers' outputs at t_k.
    pub outputs: &'a [Outputs],
    pub actuation: &'a [Actuation],
    /// The realized Cartesian acceleration over the period, from the plant's velocities.
    pub accel: &'a [[f64; 2]],
}

/// An output of the run: sees every step, then finishes.
pub trait StepObserver {
    fn observe(&mut self, step: &Step) -> Result<(), SimError>;
}

/// The noise samples drawn, to a file replayable with `--noise-in`.
pub struct NoiseLog(pub NoiseWriter);

impl StepObserver for NoiseLog {
    fn observe(&mut self, s: &Step) -> Result<(), SimError> {
        for (i, m) in s.measurement.iter().enumerate() {
            self.0.write(s.k, i, &m.delta)?;
        }
        Ok(())
    }
}

/// `trajectory.csv`: one row per step and robot.
pub struct Trajectory {
    pub writer: TrajectoryWriter,
    pub names: Vec<String>,
    /// The names as CSV fields, escaped once.
    fields: Vec<RobotField>,
}

impl Trajectory {
    pub fn create(path: &Path, sc: &Scenario) -> Result<Self, SimError> {
        Ok(Trajectory {
            writer: TrajectoryWriter::create(path)?,
            names: sc.robots.iter().map(|r| r.name.clone()).collect(),
            fields: sc.robots.iter().map(|r| RobotField::new(&r.name)).collect(),
        })
    }
}

impl StepObserver for Trajectory {
    fn observe(&mut self, st: &Step) -> Result<(), SimError> {
        for (i, field) in self.fields.iter().enumerate() {
            let (s, y, act) = (&st.before[i], &st.outputs[i], &st.actuation[i]);
            let row = Row {
                t: st.t,
                x: s.x,
                y: s.y,
                theta: s.theta,
                v: s.v,
                vx: s.vx,
                vy: s.vy,
                omega: s.omega,
                e: st.measurement[i].e,
                e_measured: y.e,
                a: y.a,
                omega_cmd: y.omega,
                u: y.u,
                tau: act.tau,
                wheel_sat: act.saturated_steps,
                limited: y.active.any_limit(),
                v_guard: y.active.v_guard,
                accel: st.accel[i],
            };
            self.writer.write_field(field, &row)?;
        }
        Ok(())
    }
}

/// What the summary reports of one robot, accumulated over the run.
pub struct RobotStats {
    pub max_accel: f64,
    /// max over steps of ||s_k|| - rho - tol_k, and the tol at that step.
    pub worst_excess: Option<(f64, f64)>,
    pub limited_periods: usize,
    pub saturated_periods: usize,
    pub wheel_sat_steps: usize,
    pub slip_steps: usize,
    pub guard_periods: usize,
    pub e_p_max_run: f64,
    pub window: SteadyWindow,
    prev_omega_cmd: f64,
}

/// The per-robot metrics: the leader's realized acceleration against its followers' rho
/// (Assumption 2, with the tolerance of [`accel_tolerance`]), saturation fractions, and each
/// follower's steady window (settled, unsaturated, unguarded, leader within rho).
pub struct Metrics {
    pub stats: Vec<RobotStats>,
    leaders: Vec<Option<usize>>,
    rho_of_followers: Vec<Option<f64>>,
    k_omega: Vec<Option<f64>>,
    within: Vec<bool>,
    h: f64,
}

impl Metrics {
    pub fn new(sc: &Scenario, plant: PlantKind) -> Metrics {
        let n = sc.robots.len();
        Metrics {
            stats: (0..n)
                .map(|_| RobotStats {
                    max_accel: 0.0,
                    worst_excess: None,
                    limited_periods: 0,
                    saturated_periods: 0,
                    wheel_sat_steps: 0,
                    slip_steps: 0,
                    guard_periods: 0,
                    e_p_max_run: 0.0,
                    window: SteadyWindow::new(sc.steady_from),
                    prev_omega_cmd: 0.0,
                })
                .collect(),
            leaders: sc.robots.iter().map(|r| r.leader).collect(),
            rho_of_followers: (0..n).map(|i| sc.followers_rho(i)).collect(),
            k_omega: sc
                .robots
                .iter()
                .map(|r| (plant == PlantKind::Rapier).then_some(r.body.k_omega))
                .collect(),
            within: vec![true; n],
            h: sc.control_period,
        }
    }

    /// Robot i's acceleration, saturation and error counters for this step.
    fn accumulate(&mut self, s: &Step, i: usize) {
        let (b, y, act) = (&s.before[i], &s.outputs[i], &s.actuation[i]);
        let st = &mut self.stats[i];
        let s_norm = s.accel[i][0].hypot(s.accel[i][1]);
        st.max_accel = st.max_accel.max(s_norm);
        let tol = accel_tolerance(
            self.h,
            y.a,
            y.omega,
            b.v,
            st.prev_omega_cmd,
            self.k_omega[i],
        );
        st.prev_omega_cmd = y.omega;
        self.within[i] = match self.rho_of_followers[i] {
            Some(rho) => {
                let excess = s_norm - rho - tol;
                if st.worst_excess.is_none_or(|(w, _)| excess > w) {
                    st.worst_excess = Some((excess, tol));
                }
                excess <= 0.0
            }
            None => true,
        };
        let limited = y.active.any_limit();
        let wheel = act.saturated_steps;
        st.limited_periods += limited as usize;
        st.wheel_sat_steps += wheel;
        st.slip_steps += act.slip_steps;
        st.saturated_periods += (limited || wheel > 0) as usize;
        st.guard_periods += y.active.v_guard as usize;
        let e = s.measurement[i].e;
        st.e_p_max_run = st.e_p_max_run.max(e[0].hypot(e[1]));
    }
}

impl StepObserver for Metrics {
    fn observe(&mut self, s: &Step) -> Result<(), SimError> {
        for i in 0..self.stats.len() {
            self.accumulate(s, i);
        }
        // The steady window needs every leader's `within` of this step (hence a second pass).
        for i in 0..self.stats.len() {
            let Some(j) = self.leaders[i] else { continue };
            let (y, e) = (&s.outputs[i], s.measurement[i].e);
            let ok = s.actuation[i].saturated_steps == 0
                && !y.active.any_limit()
                && !y.active.v_guard
                && self.within[j];
            self.stats[i]
                .window
                .update(s.t, ok, e[0].hypot(e[1]), e[2].hypot(e[3]));
        }
        Ok(())
    }
}

/// A decimated copy of the samples for the plots (every `decimate`-th step).
pub struct Series {
    pub decimate: usize,
    pub series: Vec<Vec<SeriesPoint>>,
    pub reference_path: Vec<[f64; 2]>,
}

impl Series {
    /// At most `points` samples per robot of a run of `steps` steps (0: none).
    pub fn new(robots: usize, steps: usize, points: usize) -> Series {
        Series {
            decimate: if points > 0 {
                steps.div_ceil(points).max(1)
            } else {
                0
            },
            series: vec![Vec::new(); robots],
            reference_path: Vec::new(),
        }
    }
}

impl StepObserver for Series {
    fn observe(&mut self, s: &Step) -> Result<(), SimError> {
        if self.decimate == 0 || !s.k.is_multiple_of(self.decimate) {
            return Ok(());
        }
        for (i, out) in self.series.iter_mut().enumerate() {
            let (b, m, y) = (&s.before[i], &s.measurement[i], &s.outputs[i]);
            out.push(SeriesPoint {
                t: s.t,
                x: b.x,
                y: b.y,
                theta: b.theta,
                rel: m.rel,
                d: m.d,
                e_v: [m.e[2], m.e[3]],
                a: y.a,
                omega: y.omega,
                limited: y.active.bits(),
            });
        }
        self.reference_path.push(s.reference.p);
        Ok(())
    }
}

/// The progress bar, shown once the run has taken a second.
pub struct Progress {
    bar: indicatif::ProgressBar,
    shown: bool,
    on: bool,
    name: String,
    pub started: Instant,
}

impl Progress {
    pub fn new(steps: usize, on: bool, name: &str) -> Progress {
        Progress {
            bar: indicatif::ProgressBar::with_draw_target(
                Some(steps as u64),
                indicatif::ProgressDrawTarget::hidden(),
            ),
            shown: false,
            on,
            name: name.to_string(),
            started: Instant::now(),
        }
    }

    /// Clears the bar; the wall time of the run (s).
    pub fn finish(&self) -> f64 {
        let wall = self.started.elapsed().as_secs_f64();
        self.bar.finish_and_clear();
        wall
    }
}

impl StepObserver for Progress {
    fn observe(&mut self, s: &Step) -> Result<(), SimError> {
        if !self.on || !s.k.is_multiple_of(64) {
            return Ok(());
        }
        if !self.shown && self.started.elapsed().as_secs_f64() > 1.0 {
            self.bar
                .set_draw_target(indicatif::ProgressDrawTarget::stderr());
            self.bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{msg} [{bar:40}] {pos}/{len} steps, eta {eta}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            self.bar.set_message(self.name.clone());
            self.shown = true;
        }
        self.bar.set_position(s.k as u64);
        Ok(())
    }
}
