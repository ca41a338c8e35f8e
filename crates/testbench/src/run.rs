//! The run loop: measure, control through the controllers, hold the commands over a period,
//! record. One function over plain data; outputs stream to `trajectory.csv` and into the online
//! metrics, so memory stays flat in the number of steps.
//!
//! Control step k at t = k h (h the control period): every robot's measurement is taken at t
//! (follower minus leader, or minus the reference for a robot that tracks it, plus delta_e of
//! (25)), its controller gives (a, omega) (law (9) and the inversion (6)), the plant holds them
//! over [t, t + h], and each controller completes `do_step(t_c, h)` on its own clock.

use crate::bound;
use crate::controller::{Controller, ControllerKind, FmiController, FmuLibrary, LawController};
use crate::mcap_log::McapLog;
use crate::observers::{
    Metrics, NoiseLog, Progress, RobotStats, Series, SeriesPoint, Step, StepObserver, Trajectory,
};
use crate::summary::*;
use formation_sim::error::SimError;
use formation_sim::noise::{NoiseSource, NoiseWriter};
use formation_sim::plant::PlantKind;
use formation_sim::plant::{Collision, Command, Plant, RobotState};
use formation_sim::scenario::Scenario;
use formation_sim::world::World;
use std::path::PathBuf;

/// How to run a scenario.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub controller: ControllerKind,
    /// Overrides the scenario's `plant`.
    pub plant: Option<PlantKind>,
    /// Where `trajectory.csv` goes; None: no CSV.
    pub trajectory: Option<PathBuf>,
    /// Where `run.mcap` goes (`testbench run --mcap`, [`crate::mcap_log`]); None: no MCAP.
    pub mcap: Option<PathBuf>,
    /// Write the noise samples used to this file.
    pub noise_out: Option<PathBuf>,
    /// Replay the noise from this file instead of the seeded generators.
    pub noise_in: Option<PathBuf>,
    /// Show a progress bar once the run has taken a second.
    pub progress: bool,
    /// Keep a decimated copy of the samples for plots (at most this many per robot; 0: none).
    pub series_points: usize,
    /// Import the FMU once per thread and reuse it (`FmuLibrary::load_shared`): for sweeps,
    /// whose worker threads end with the sweep. Off: each run imports (and cleans up) its own.
    pub share_fmu: bool,
    /// The scenario's certificates, computed once when it was prepared (a sweep certifies
    /// once for all its runs); None: the run certifies its followers itself.
    pub certificates: Option<std::sync::Arc<bound::Certificates>>,
}

impl RunOptions {
    pub fn new(controller: ControllerKind) -> Self {
        RunOptions {
            controller,
            plant: None,
            trajectory: None,
            mcap: None,
            noise_out: None,
            noise_in: None,
            progress: false,
            series_points: 0,
            share_fmu: false,
            certificates: None,
        }
    }
}

/// What a run produced besides the files.
#[derive(Debug, Clone)]
pub struct RunOutput {
    pub summary: Summary,
    /// Per robot, when asked for.
    pub series: Vec<Vec<SeriesPoint>>,
    /// The reference's path (decimated like the series).
    pub reference_path: Vec<[f64; 2]>,
}

/// One controller per robot and the FMU's path (when they are the FMU's).
type Controllers = (Vec<Box<dyn Controller>>, Option<String>);

/// The controllers of a run: one per robot, and the FMU's path when they are the FMU's.
fn controllers(
    sc: &Scenario,
    opt: &RunOptions,
    envelopes: &crate::envelope::Watcher,
) -> Result<Controllers, SimError> {
    match &opt.controller {
        ControllerKind::Law => Ok((
            sc.robots
                .iter()
                .map(|r| Box::new(LawController::new(r.params, 0.0)) as Box<dyn Controller>)
                .collect(),
            None,
        )),
        ControllerKind::Fmi(path) => {
            let lib = if opt.share_fmu {
                FmuLibrary::load_shared(path)?
            } else {
                FmuLibrary::load(path)?
            };
            let mut v: Vec<Box<dyn Controller>> = Vec::with_capacity(sc.robots.len());
            for (i, r) in sc.robots.iter().enumerate() {
                v.push(Box::new(FmiController::new(
                    lib.clone(),
                    &r.name,
                    r.params,
                    envelopes.envelope(i),
                    0.0,
                )?));
            }
            Ok((v, Some(lib.path().to_string())))
        }
    }
}

/// The run's optional file outputs.
struct Files {
    noise: Option<NoiseLog>,
    csv: Option<Trajectory>,
    mcap: Option<McapLog>,
}

impl Files {
    fn open(
        sc: &Scenario,
        opt: &RunOptions,
        certs: &bound::Certificates,
    ) -> Result<Files, SimError> {
        Ok(Files {
            noise: opt
                .noise_out
                .as_deref()
                .map(NoiseWriter::create)
                .transpose()?
                .map(NoiseLog),
            csv: opt
                .trajectory
                .as_deref()
                .map(|p| Trajectory::create(p, sc))
                .transpose()?,
            mcap: opt
                .mcap
                .as_deref()
                .map(|p| McapLog::create(p, sc, certs))
                .transpose()?,
        })
    }

    /// Closes the files; the MCAP gets the run's `collisions` first.
    fn finish(self, collisions: &[Collision]) -> Result<(), SimError> {
        if let Some(m) = self.mcap {
            m.finish(collisions)?;
        }
        if let Some(t) = self.csv {
            t.writer.finish()?;
        }
        if let Some(n) = self.noise {
            n.0.finish()?;
        }
        Ok(())
    }
}

/// Runs a scenario to its end: build the world, the controllers and the observers, then per
/// step measure, evaluate, hold and observe.
pub fn run(sc: &Scenario, opt: &RunOptions) -> Result<RunOutput, SimError> {
    let n = sc.robots.len();
    let steps = sc.steps();
    let h = sc.control_period;
    let plant_kind = opt.plant.unwrap_or(sc.plant);
    let noise = match &opt.noise_in {
        Some(p) => NoiseSource::replay(p, n, steps)?,
        None => NoiseSource::seeded(sc.seed, sc.robots.iter().map(|r| r.noise).collect()),
    };
    let mut world = World::new(sc, plant_kind, noise);
    let mut metrics = Metrics::new(sc, plant_kind);
    let mut series = Series::new(n, steps, opt.series_points);
    let mut progress = Progress::new(steps, opt.progress, &sc.name);
    // Certified once per scenario: the prepared certificates, else made here (one solve per
    // distinct spec and K, not one per follower).
    let certs = match &opt.certificates {
        Some(c) => c.clone(),
        None => std::sync::Arc::new(bound::Certificates::of(sc)),
    };
    let mut files = Files::open(sc, opt, &certs)?;
    let mut envelopes = crate::envelope::Watcher::new(sc, &certs);
    let (mut controllers, fmu_path) = controllers(sc, opt, &envelopes)?;

    let mut commands = vec![Command::default(); n];
    let mut outputs = Vec::with_capacity(n);
    let mut before: Vec<RobotState> = Vec::with_capacity(n);
    let mut accel = vec![[0.0; 2]; n];
    let mut controller_time = 0.0_f64;
    for k in 0..steps {
        let t = k as f64 * h;
        before.clear();
        before.extend_from_slice(world.states());
        outputs.clear();
        for (i, m) in world.measure(k).iter().enumerate() {
            let y = controllers[i].evaluate(&m.inputs)?;
            commands[i] = Command {
                a: y.a,
                omega: y.omega,
            };
            outputs.push(y);
        }
        world.hold(t, &commands);
        for ((acc, b), a) in accel.iter_mut().zip(&before).zip(world.states()) {
            *acc = [(a.vx - b.vx) / h, (a.vy - b.vy) / h];
        }
        let step = Step {
            k,
            t,
            reference: world.reference_now(),
            before: &before,
            after: world.states(),
            measurement: world.measurement(),
            outputs: &outputs,
            actuation: world.actuation(),
            accel: &accel,
        };
        if let Some(o) = files.noise.as_mut() {
            o.observe(&step)?;
        }
        metrics.observe(&step)?;
        if let Some(o) = files.csv.as_mut() {
            o.observe(&step)?;
        }
        if let Some(o) = files.mcap.as_mut() {
            o.observe(&step)?;
        }
        series.observe(&step)?;
        envelopes.observe(&step)?;
        for (i, c) in controllers.iter_mut().enumerate() {
            if let Some(fmu) = c.envelope() {
                envelopes.check_fmu(i, t, fmu).map_err(|m| {
                    SimError::fmu_message(fmu_path.as_deref().unwrap_or("(FMU)"), m)
                })?;
            }
            c.do_step(controller_time, h)?;
        }
        controller_time += h;
        progress.observe(&step)?;
    }
    let wall = progress.finish();
    files.finish(world.plant().collisions())?;
    Ok(RunOutput {
        summary: summarize(
            sc,
            plant_kind,
            opt,
            fmu_path,
            Certified {
                stats: &metrics.stats,
                certs: &certs,
                envelopes: &envelopes,
            },
            world.plant(),
            wall,
        ),
        series: series.series,
        reference_path: series.reference_path,
    })
}

/// What a run measured of its robots against their certificates: the per-robot statistics,
/// the certificates and their envelopes as watched over the run.
#[derive(Clone, Copy)]
struct Certified<'a> {
    stats: &'a [RobotStats],
    certs: &'a bound::Certificates,
    envelopes: &'a crate::envelope::Watcher,
}

fn summarize(
    sc: &Scenario,
    plant_kind: PlantKind,
    opt: &RunOptions,
    fmu: Option<String>,
    certified: Certified,
    plant: &dyn Plant,
    wall: f64,
) -> Summary {
    let steps = sc.steps();
    let names: Vec<&str> = sc.robots.iter().map(|r| r.name.as_str()).collect();
    let stats = certified.stats;
    let followers = follower_summaries(sc, certified);
    // Every robot that tracks the reference (no leader), in scenario order; `leader` is the
    // first (the summary's contract), `leaders` all of them.
    let leader_of = |root: usize| LeaderSummary {
        name: names[root].to_string(),
        max_accel: stats[root].max_accel,
        rho: sc.followers_rho(root),
        tolerance: stats[root].worst_excess.map_or(0.0, |(_, t)| t),
        within: stats[root].worst_excess.map(|(e, _)| e <= 0.0),
    };
    let leaders: Vec<LeaderSummary> = (0..sc.robots.len())
        .filter(|&i| sc.robots[i].leader.is_none())
        .map(leader_of)
        .collect();
    let robots = robot_summaries(sc, stats);
    let pair = |p: (usize, usize)| [names[p.0].to_string(), names[p.1].to_string()];
    let md = plant.min_distance();
    Summary {
        meta: RunMeta::new(sc, Some(plant_kind), &opt.controller),
        fmu,
        seed: sc.seed,
        duration: sc.duration,
        physics_step: sc.physics_step,
        control_period: sc.control_period,
        steps,
        followers,
        // The scenario check makes some robot track the reference; robot 0 as before if not.
        leader: leaders.first().cloned().unwrap_or_else(|| leader_of(0)),
        leaders,
        robots,
        collisions: plant
            .collisions()
            .iter()
            .map(|c| CollisionSummary {
                time: c.time,
                pair: pair(c.pair),
                impulse: c.impulse,
            })
            .collect(),
        min_distance: md.map(|m| m.distance),
        min_distance_at: md.map(|m| MinDistanceSummary {
            time: m.time,
            pair: pair(m.pair),
        }),
        proximity: sc.proximity,
        real_time_factor: if wall > 0.0 {
            sc.duration / wall
        } else {
            f64::INFINITY
        },
        wall_seconds: wall,
    }
}

/// Each certified follower's steady-state error against its bound.
fn follower_summaries(
    sc: &Scenario,
    Certified {
        stats,
        certs,
        envelopes,
    }: Certified,
) -> Vec<FollowerSummary> {
    let steps = sc.steps();
    let names: Vec<&str> = sc.robots.iter().map(|r| r.name.as_str()).collect();
    let frac = |x: usize, of: usize| if of == 0 { 0.0 } else { x as f64 / of as f64 };
    sc.robots
        .iter()
        .enumerate()
        .filter_map(|(i, r)| {
            let j = r.leader?;
            let spec = r.certify.as_ref()?;
            let st = &stats[i];
            let certify = certs.get_or_certify(i, spec, &r.params.k);
            let w = st.window.result();
            let (e_p_ss, e_v_ss) = match w {
                Some((_, _, ep, ev)) => (Some(ep), Some(ev)),
                None => (None, None),
            };
            let holds = match (e_p_ss, certify.bound) {
                (Some(e), Some(b)) => Some(e < b),
                _ => None,
            };
            let sampled =
                bound::sampled_or_compute(Some(certs), i, spec, &r.params.k, sc.control_period);
            let sampled_holds = match (e_p_ss, sampled.bound) {
                (Some(e), Some(b)) => Some(e < b),
                _ => None,
            };
            Some(FollowerSummary {
                name: r.name.clone(),
                leader: names[j].to_string(),
                e_p_ss,
                e_v_ss,
                bound: certify.bound,
                holds,
                sampled_bound: sampled.bound,
                sampled_holds,
                saturated_fraction: frac(st.saturated_periods, steps),
                steady_window: w.map(|(from, to, _, _)| Window {
                    from,
                    to,
                    samples: st.window.samples(),
                }),
                steady_window_note: w.is_none().then(|| {
                    "the run ended outside a settled, unsaturated, unguarded stretch with the \
                     leader within rho: no steady-state figure"
                        .to_string()
                }),
                certify,
                sampled,
                rho: spec.rho,
                e_p_max_run: st.e_p_max_run,
                actuators: certs
                    .preflight(i, spec, &r.params.k)
                    .cloned()
                    .or_else(|| bound::preflight(sc, i)),
                envelope: envelopes.summary(i),
            })
        })
        .collect()
}

/// Every robot's initial state, parameters, limits and saturation fractions.
fn robot_summaries(sc: &Scenario, stats: &[RobotStats]) -> Vec<RobotSummary> {
    let steps = sc.steps();
    let names: Vec<&str> = sc.robots.iter().map(|r| r.name.as_str()).collect();
    let frac = |x: usize, of: usize| if of == 0 { 0.0 } else { x as f64 / of as f64 };
    sc.robots
        .iter()
        .enumerate()
        .map(|(i, r)| RobotSummary {
            name: r.name.clone(),
            leader: r.leader.map(|j| names[j].to_string()),
            init: Initial {
                x: r.init.x,
                y: r.init.y,
                theta: r.init.theta,
                v: r.init.v,
            },
            params: FmuParams::from(&r.params),
            tau_max: r.torque.tau_max,
            accel_limit: r.torque.accel_limit,
            limit_source: r.torque.source.as_str(),
            u_max: r.params.u_max,
            max_accel: stats[i].max_accel,
            saturated_fraction: frac(stats[i].saturated_periods, steps),
            wheel_saturated_fraction: frac(stats[i].wheel_sat_steps, steps * sc.substeps()),
            limited_fraction: frac(stats[i].limited_periods, steps),
            v_guard_fraction: frac(stats[i].guard_periods, steps),
            slip_fraction: frac(stats[i].slip_steps, steps * sc.substeps()),
        })
        .collect()
}
