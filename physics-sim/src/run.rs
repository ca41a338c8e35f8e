//! The run loop: measure, control through the controllers, hold the commands over a period,
//! record. One function over plain data; outputs stream to `trajectory.csv` and into the online
//! metrics, so memory stays flat in the number of steps.
//!
//! Control step k at t = k h (h the control period): every robot's measurement is taken at t
//! (follower minus leader, or minus the reference for a robot that tracks it, plus delta_e of
//! (25)), its controller gives (a, omega) (law (9) and the inversion (6)), the plant holds them
//! over [t, t + h], and each controller completes `do_step(t_c, h)` on its own clock.

use crate::bound;
use crate::controller::{Controller, FmiController, FmuLibrary, LawController, Limits};
use crate::error::SimError;
use crate::metrics::{SteadyWindow, accel_tolerance};
use crate::noise::{NoiseSource, NoiseWriter};
use crate::plant::rapier::RapierPlant;
use crate::plant::unicycle::UnicyclePlant;
use crate::plant::{Command, Plant, RobotState};
use crate::scenario::{LimitSource, PlantKind, Scenario};
use crate::summary::*;
use crate::trajectory::{Row, TrajectoryWriter};
use formation_law::Inputs;
use std::path::PathBuf;
use std::time::Instant;

/// Which controller implementation drives the robots.
#[derive(Debug, Clone, PartialEq)]
pub enum ControllerKind {
    /// The packed FMU at this path, through the `fmi` crate (the default).
    Fmi(PathBuf),
    /// `formation_law` in process (for comparison).
    Law,
}

impl ControllerKind {
    /// `fmi` (the FMU at `fmu`, else [`crate::controller::default_fmu`]) or `law` (option
    /// `--controller`).
    pub fn from_name(name: &str, fmu: Option<&str>) -> Option<ControllerKind> {
        match name {
            "fmi" => Some(ControllerKind::Fmi(
                fmu.map(PathBuf::from)
                    .unwrap_or_else(crate::controller::default_fmu),
            )),
            "law" => Some(ControllerKind::Law),
            _ => None,
        }
    }

    /// `fmi` or `law`, as summaries and sweeps name the controller.
    pub fn name(&self) -> &'static str {
        match self {
            ControllerKind::Fmi(_) => "fmi",
            ControllerKind::Law => "law",
        }
    }
}

/// How to run a scenario.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub controller: ControllerKind,
    /// Overrides the scenario's `plant`.
    pub plant: Option<PlantKind>,
    /// Where `trajectory.csv` goes; None: no CSV.
    pub trajectory: Option<PathBuf>,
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
            noise_out: None,
            noise_in: None,
            progress: false,
            series_points: 0,
            share_fmu: false,
            certificates: None,
        }
    }
}

/// A decimated sample for the plots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeriesPoint {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    /// Relative position to the leader (or reference) and the desired offset d(t).
    pub rel: [f64; 2],
    pub d: [f64; 2],
    pub e_v: [f64; 2],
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

struct RobotStats {
    max_accel: f64,
    /// max over steps of ||s_k|| - rho - tol_k, and the tol at that step.
    worst_excess: Option<(f64, f64)>,
    limited_periods: usize,
    saturated_periods: usize,
    wheel_sat_steps: usize,
    slip_steps: usize,
    guard_periods: usize,
    e_p_max_run: f64,
    window: SteadyWindow,
    prev_omega_cmd: f64,
}

fn norm(a: f64, b: f64) -> f64 {
    a.hypot(b)
}

/// Runs a scenario to its end.
pub fn run(sc: &Scenario, opt: &RunOptions) -> Result<RunOutput, SimError> {
    let n = sc.robots.len();
    let steps = sc.steps();
    let h = sc.control_period;
    let plant_kind = opt.plant.unwrap_or(sc.plant);
    let mut plant: Box<dyn Plant> = match plant_kind {
        PlantKind::Unicycle => Box::new(UnicyclePlant::new(
            &sc.robots.iter().map(|r| r.init).collect::<Vec<_>>(),
            sc.physics_step,
            sc.substeps(),
        )),
        PlantKind::Rapier => Box::new(RapierPlant::new(
            &sc.robots
                .iter()
                .map(|r| (r.init, r.body))
                .collect::<Vec<_>>(),
            sc.physics_step,
            sc.substeps(),
            sc.proximity,
        )),
    };
    let (mut controllers, fmu_path): (Vec<Box<dyn Controller>>, Option<String>) =
        match &opt.controller {
            ControllerKind::Law => (
                sc.robots
                    .iter()
                    .map(|r| Box::new(LawController::new(r.params, 0.0)) as Box<dyn Controller>)
                    .collect(),
                None,
            ),
            ControllerKind::Fmi(path) => {
                let lib = if opt.share_fmu {
                    FmuLibrary::load_shared(path)?
                } else {
                    FmuLibrary::load(path)?
                };
                let mut v: Vec<Box<dyn Controller>> = Vec::with_capacity(n);
                for r in &sc.robots {
                    v.push(Box::new(FmiController::new(
                        lib.clone(),
                        &r.name,
                        r.params,
                        0.0,
                    )?));
                }
                (v, Some(lib.path().to_string()))
            }
        };
    let mut noise = match &opt.noise_in {
        Some(p) => NoiseSource::replay(p, n, steps)?,
        None => NoiseSource::seeded(sc.seed, sc.robots.iter().map(|r| r.noise).collect()),
    };
    let mut noise_out = opt
        .noise_out
        .as_deref()
        .map(NoiseWriter::create)
        .transpose()?;
    let mut csv = opt
        .trajectory
        .as_deref()
        .map(TrajectoryWriter::create)
        .transpose()?;
    let decimate = if opt.series_points > 0 {
        steps.div_ceil(opt.series_points).max(1)
    } else {
        0
    };
    let mut series: Vec<Vec<SeriesPoint>> = vec![Vec::new(); n];
    let mut reference_path = Vec::new();
    let mut stats: Vec<RobotStats> = sc
        .robots
        .iter()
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
        .collect();
    let rho_of_followers: Vec<Option<f64>> = (0..n)
        .map(|i| {
            sc.followers_of(i)
                .filter_map(|j| sc.robots[j].rho())
                .reduce(f64::min)
        })
        .collect();
    let k_omega: Vec<Option<f64>> = sc
        .robots
        .iter()
        .map(|r| (plant_kind == PlantKind::Rapier).then_some(r.body.k_omega))
        .collect();

    let bar = indicatif::ProgressBar::with_draw_target(
        Some(steps as u64),
        indicatif::ProgressDrawTarget::hidden(),
    );
    let mut bar_shown = false;
    let started = Instant::now();

    let mut commands = vec![Command::default(); n];
    let mut inputs = vec![Inputs::default(); n];
    let mut outputs = Vec::with_capacity(n);
    let mut before: Vec<RobotState> = Vec::with_capacity(n);
    let mut e_true = vec![[0.0; 4]; n];
    let mut d_now = vec![[0.0; 2]; n];
    let mut rel_now = vec![[0.0; 2]; n];
    let mut accel = vec![[0.0; 2]; n];
    let mut within = vec![true; n];
    let mut controller_time = 0.0_f64;
    for k in 0..steps {
        let t = k as f64 * h;
        let reference = sc.reference.eval(t);
        before.clear();
        before.extend_from_slice(plant.states());
        outputs.clear();
        for (i, r) in sc.robots.iter().enumerate() {
            let s = &before[i];
            let (p, v) = match r.leader {
                Some(j) => ([before[j].x, before[j].y], [before[j].vx, before[j].vy]),
                None => (reference.p, reference.v),
            };
            let rel = [s.x - p[0], s.y - p[1]];
            let rel_v = [s.vx - v[0], s.vy - v[1]];
            let d = match r.leader {
                Some(_) => formation_law::offset(&r.params, t),
                None => [0.0, 0.0],
            };
            rel_now[i] = rel;
            d_now[i] = d;
            e_true[i] = [rel[0] - d[0], rel[1] - d[1], rel_v[0], rel_v[1]];
            let delta = noise.sample(k, i);
            if let Some(w) = noise_out.as_mut() {
                w.write(k, i, &delta)?;
            }
            inputs[i] = Inputs {
                rel_x: rel[0] + delta[0],
                rel_y: rel[1] + delta[1],
                rel_vx: rel_v[0] + delta[2],
                rel_vy: rel_v[1] + delta[3],
                theta: s.theta,
                v: s.v,
            };
            let y = controllers[i].evaluate(&inputs[i])?;
            commands[i] = Command {
                a: y.a,
                omega: y.omega,
            };
            outputs.push(y);
        }
        plant.advance(t, &commands);
        let after = plant.states();
        let act = plant.actuation();
        for i in 0..n {
            let (b, a) = (&before[i], &after[i]);
            accel[i] = [(a.vx - b.vx) / h, (a.vy - b.vy) / h];
            let y = &outputs[i];
            let st = &mut stats[i];
            let s_norm = norm(accel[i][0], accel[i][1]);
            st.max_accel = st.max_accel.max(s_norm);
            let tol = accel_tolerance(h, y.a, y.omega, b.v, st.prev_omega_cmd, k_omega[i]);
            st.prev_omega_cmd = y.omega;
            within[i] = match rho_of_followers[i] {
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
            let wheel = act[i].saturated_steps;
            st.limited_periods += limited as usize;
            st.wheel_sat_steps += wheel;
            st.slip_steps += act[i].slip_steps;
            st.saturated_periods += (limited || wheel > 0) as usize;
            st.guard_periods += y.active.v_guard as usize;
            let e = e_true[i];
            st.e_p_max_run = st.e_p_max_run.max(norm(e[0], e[1]));
        }
        for (i, r) in sc.robots.iter().enumerate() {
            let y = &outputs[i];
            let e = e_true[i];
            let (ep, ev) = (norm(e[0], e[1]), norm(e[2], e[3]));
            if let Some(j) = r.leader {
                let ok = stats[i].saturated_periods_ok(act[i].saturated_steps, y)
                    && !y.active.v_guard
                    && within[j];
                stats[i].window.update(t, ok, ep, ev);
            }
            let s = &before[i];
            let row = Row {
                t,
                x: s.x,
                y: s.y,
                theta: s.theta,
                v: s.v,
                vx: s.vx,
                vy: s.vy,
                omega: s.omega,
                e,
                e_measured: y.e,
                a: y.a,
                omega_cmd: y.omega,
                u: y.u,
                tau: act[i].tau,
                wheel_sat: act[i].saturated_steps,
                limited: y.active.any_limit(),
                v_guard: y.active.v_guard,
                accel: accel[i],
            };
            if let Some(w) = csv.as_mut() {
                w.write(&r.name, &row)?;
            }
            if decimate > 0 && k % decimate == 0 {
                series[i].push(SeriesPoint {
                    t,
                    x: s.x,
                    y: s.y,
                    rel: rel_now[i],
                    d: d_now[i],
                    e_v: [e[2], e[3]],
                });
            }
        }
        if decimate > 0 && k % decimate == 0 {
            reference_path.push(reference.p);
        }
        for c in controllers.iter_mut() {
            c.do_step(controller_time, h)?;
        }
        controller_time += h;
        if opt.progress && k % 64 == 0 {
            if !bar_shown && started.elapsed().as_secs_f64() > 1.0 {
                bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
                bar.set_style(
                    indicatif::ProgressStyle::with_template(
                        "{msg} [{bar:40}] {pos}/{len} steps, eta {eta}",
                    )
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
                );
                bar.set_message(sc.name.clone());
                bar_shown = true;
            }
            bar.set_position(k as u64);
        }
    }
    let wall = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    if let Some(w) = csv {
        w.finish()?;
    }
    if let Some(w) = noise_out {
        w.finish()?;
    }
    Ok(RunOutput {
        summary: summarize(sc, plant_kind, opt, fmu_path, &stats, plant.as_ref(), wall),
        series,
        reference_path,
    })
}

impl RobotStats {
    /// The follower is unsaturated in this period: no wheel clipped, no controller limit.
    fn saturated_periods_ok(&self, wheel_sat: usize, y: &formation_law::Outputs) -> bool {
        wheel_sat == 0 && !y.active.any_limit()
    }
}

fn summarize(
    sc: &Scenario,
    plant_kind: PlantKind,
    opt: &RunOptions,
    fmu: Option<String>,
    stats: &[RobotStats],
    plant: &dyn Plant,
    wall: f64,
) -> Summary {
    let steps = sc.steps();
    let names: Vec<&str> = sc.robots.iter().map(|r| r.name.as_str()).collect();
    let frac = |x: usize, of: usize| if of == 0 { 0.0 } else { x as f64 / of as f64 };
    let followers = sc
        .robots
        .iter()
        .enumerate()
        .filter_map(|(i, r)| {
            let j = r.leader?;
            let spec = r.certify.as_ref()?;
            let st = &stats[i];
            let certify = match &opt.certificates {
                Some(c) => c.get_or_certify(i, spec, &r.params.k),
                None => bound::certify(spec, &r.params.k),
            };
            let w = st.window.result();
            let (e_p_ss, e_v_ss) = match w {
                Some((_, _, ep, ev)) => (Some(ep), Some(ev)),
                None => (None, None),
            };
            let holds = match (e_p_ss, certify.bound) {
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
                rho: spec.rho,
                e_p_max_run: st.e_p_max_run,
                actuators: opt
                    .certificates
                    .as_ref()
                    .and_then(|c| c.preflight(i, spec, &r.params.k).cloned())
                    .or_else(|| bound::preflight(sc, i)),
            })
        })
        .collect();
    // Every robot that tracks the reference (no leader), in scenario order; `leader` is the
    // first (the summary's contract), `leaders` all of them.
    let leader_of = |root: usize| LeaderSummary {
        name: names[root].to_string(),
        max_accel: stats[root].max_accel,
        rho: sc
            .followers_of(root)
            .filter_map(|j| sc.robots[j].rho())
            .reduce(f64::min),
        tolerance: stats[root].worst_excess.map_or(0.0, |(_, t)| t),
        within: stats[root].worst_excess.map(|(e, _)| e <= 0.0),
    };
    let leaders: Vec<LeaderSummary> = (0..sc.robots.len())
        .filter(|&i| sc.robots[i].leader.is_none())
        .map(leader_of)
        .collect();
    let robots = sc
        .robots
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
            tau_max: r.body.tau_max,
            accel_limit: r.body.accel_limit,
            limit_source: match r.body.limit_source {
                LimitSource::FromAccel => "from-accel",
                LimitSource::FromTorque => "from-torque",
            },
            u_max: r.params.u_max,
            max_accel: stats[i].max_accel,
            saturated_fraction: frac(stats[i].saturated_periods, steps),
            wheel_saturated_fraction: frac(stats[i].wheel_sat_steps, steps * sc.substeps()),
            limited_fraction: frac(stats[i].limited_periods, steps),
            v_guard_fraction: frac(stats[i].guard_periods, steps),
            slip_fraction: frac(stats[i].slip_steps, steps * sc.substeps()),
        })
        .collect();
    let pair = |p: (usize, usize)| [names[p.0].to_string(), names[p.1].to_string()];
    let md = plant.min_distance();
    Summary {
        scenario: sc.name.clone(),
        file: sc.file.clone(),
        plant: plant_kind.as_str(),
        controller: opt.controller.name(),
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
