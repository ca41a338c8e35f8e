//! Runs the seeds of a plan in parallel: one `testbench::run` per seed (the same run as
//! `testbench run` with that seed: no trajectory CSV, no plots, no per-run progress bar), on a
//! rayon pool of `jobs` threads, with one progress bar over the runs.

use super::error::SweepError;
use super::plan::Plan;
use super::record::RunRecord;
use crate::controller::ControllerKind;
use crate::run::{RunOptions, RunOutput, run};
use formation_sim::plant::PlantKind;
use formation_sim::scenario::Scenario;
use rayon::prelude::*;
use std::time::Instant;

/// How the runs are made.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    pub controller: ControllerKind,
    /// Overrides the scenario's plant.
    pub plant: Option<PlantKind>,
    /// Worker threads (>= 1).
    pub jobs: usize,
    /// Draw a progress bar with an ETA on stderr.
    pub progress: bool,
}

impl SweepOptions {
    /// `jobs` = the machine's cores, no progress bar.
    pub fn new(controller: ControllerKind) -> Self {
        SweepOptions {
            controller,
            plant: None,
            jobs: default_jobs(),
            progress: false,
        }
    }
}

/// The number of cores (1 if unknown).
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The scenario with the noise seed of run `index`.
pub fn scenario_for(sc: &Scenario, plan: &Plan, index: usize) -> Scenario {
    let mut s = sc.clone();
    s.seed = plan.seed(index);
    s
}

/// The options of one run of the sweep.
pub fn run_options(opt: &SweepOptions) -> RunOptions {
    let mut o = RunOptions::new(opt.controller.clone());
    o.plant = opt.plant;
    // One FMU import per worker thread of the sweep's own pool, many instances.
    o.share_fmu = true;
    o
}

/// What a sweep produced, in index order, and how long it took.
#[derive(Debug, Clone)]
pub struct SweepRuns {
    pub records: Vec<RunRecord>,
    pub wall_seconds: f64,
}

impl SweepRuns {
    pub fn runs_per_second(&self) -> f64 {
        self.records.len() as f64 / self.wall_seconds
    }
}

/// Runs every index of `plan`. The first failing run's error is returned, with its seed.
pub fn run_plan(sc: &Scenario, plan: &Plan, opt: &SweepOptions) -> Result<SweepRuns, SweepError> {
    let (records, wall_seconds) = run_plan_map(sc, plan, opt, 0, |i, _, out| {
        RunRecord::from_summary(i, &out.summary)
    })?;
    Ok(SweepRuns {
        records,
        wall_seconds,
    })
}

/// Runs every index of `plan` keeping `series_points` samples per robot (0: none), and maps
/// each run (index, its scenario, its output) to what the caller keeps; in index order, with
/// the wall time. The first failing run's error is returned, with its seed.
pub fn run_plan_map<T: Send>(
    sc: &Scenario,
    plan: &Plan,
    opt: &SweepOptions,
    series_points: usize,
    keep: impl Fn(usize, &Scenario, &RunOutput) -> T + Sync,
) -> Result<(Vec<T>, f64), SweepError> {
    run_indices_map(sc, plan, &plan.indices(), opt, series_points, keep, |_| {
        Ok(())
    })
}

/// Runs `indices` (a subset of the plan's, ascending) as [`run_plan_map`] does, handing each
/// kept value to `done` as soon as its run finishes (in completion order, from the worker
/// thread: the sweep's journal appends it there). An error of `done` stops the sweep.
pub fn run_indices_map<T: Send>(
    sc: &Scenario,
    plan: &Plan,
    indices: &[usize],
    opt: &SweepOptions,
    series_points: usize,
    keep: impl Fn(usize, &Scenario, &RunOutput) -> T + Sync,
    done: impl Fn(&T) -> Result<(), SweepError> + Sync,
) -> Result<(Vec<T>, f64), SweepError> {
    if opt.jobs == 0 {
        return Err(SweepError::Usage("--jobs must be at least 1".into()));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opt.jobs)
        .build()
        .map_err(|e| SweepError::Usage(format!("cannot start {} threads: {e}", opt.jobs)))?;
    let bar = progress_bar(indices.len(), opt.progress, &sc.name);
    let mut run_opt = run_options(opt);
    run_opt.series_points = series_points;
    // Certify once for all the runs: the bound depends on the spec and K, not on the seed.
    run_opt.certificates = Some(std::sync::Arc::new(crate::bound::Certificates::of(sc)));
    let started = Instant::now();
    let kept = pool.install(|| {
        indices
            .par_iter()
            .map(|&i| {
                let s = scenario_for(sc, plan, i);
                let out = run(&s, &run_opt).map_err(|source| SweepError::Run {
                    seed: s.seed,
                    source,
                })?;
                let kept = keep(i, &s, &out);
                done(&kept)?;
                bar.inc(1);
                Ok(kept)
            })
            .collect::<Result<Vec<_>, SweepError>>()
    })?;
    bar.finish_and_clear();
    Ok((kept, started.elapsed().as_secs_f64()))
}

fn progress_bar(len: usize, show: bool, name: &str) -> indicatif::ProgressBar {
    if !show {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} runs, {per_sec}, eta {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message(name.to_string());
    bar
}
