//! The figures a sweep (or a merge) writes beside `sweep.csv`:
//!
//! - `e_p_ss_histogram.png`: the steady-state ||e_p|| of every run, per follower, against the
//!   certified bound (e_p_bar of (38), or r of (15)) as a vertical line;
//! - `worst_seed/`: the run with the largest e_p_ss / bound made again with its time series
//!   (`testbench run`'s figures from `crate::plots::write_all`, among them each follower's
//!   ||e_p||(t) against the bound, and its `summary.json`). The re-run must reproduce the
//!   sweep's record of that seed exactly (every run depends only on its seed), else it is an
//!   error: the scenario or the FMU is not the one the sweep ran.

use super::error::{SweepError, invalid};
use super::plan::Plan;
use super::plots::{self, Sample};
use super::record::RunRecord;
use super::runner::{SweepOptions, run_options, scenario_for};
use super::stats::SweepStats;
use crate::plots::Figure;
use crate::run::run;
use formation_sim::error::output_error;
use formation_sim::scenario::Scenario;
use std::path::{Path, PathBuf};

/// The histogram's file name in a sweep directory.
pub const HISTOGRAM: &str = "e_p_ss_histogram.png";
/// The worst seed's folder in a sweep directory.
pub const WORST_DIR: &str = "worst_seed";
/// Samples per robot kept for the worst seed's time-series figures (as `testbench run`).
const SERIES_POINTS: usize = 4000;

/// Follower names in order of first appearance.
fn follower_names(records: &[RunRecord]) -> Vec<&str> {
    let mut names: Vec<&str> = Vec::new();
    for f in records.iter().flat_map(|r| &r.followers) {
        if !names.contains(&f.name.as_str()) {
            names.push(&f.name);
        }
    }
    names
}

/// Writes the histogram of e_p_ss against the bounds; returns its path.
pub fn histogram(dir: &Path, title: &str, records: &[RunRecord]) -> Result<PathBuf, SweepError> {
    let names = follower_names(records);
    let samples: Vec<Sample> = names
        .iter()
        .map(|n| Sample {
            name: n,
            values: records
                .iter()
                .flat_map(|r| r.followers.iter().filter(|f| f.name == *n))
                .filter_map(|f| f.e_p_ss)
                .collect(),
        })
        .collect();
    let stats = SweepStats::of(records);
    let mut bounds: Vec<(String, f64)> = Vec::new();
    for f in &stats.followers {
        let mut own: Vec<f64> = [f.bound_min, f.bound_max].into_iter().flatten().collect();
        own.dedup();
        for b in own {
            match bounds.iter_mut().find(|(_, x)| *x == b) {
                Some((label, _)) => label.push_str(&format!(", {}", f.name)),
                None => bounds.push((format!("certified bound {b:.4e} m: {}", f.name), b)),
            }
        }
    }
    let path = dir.join(HISTOGRAM);
    plots::histogram(&path, title, &samples, &bounds)?;
    Ok(path)
}

/// The worst seed of a sweep, made again with its figures.
#[derive(Debug, Clone)]
pub struct WorstSeed {
    pub index: usize,
    pub seed: u64,
    pub follower: String,
    pub dir: PathBuf,
    pub figures: Vec<Figure>,
}

/// Re-runs the sweep's worst seed (largest e_p_ss / bound) with its time series into
/// `dir/worst_seed`; None when no run has a ratio.
pub fn worst_seed(
    dir: &Path,
    sc: &Scenario,
    plan: &Plan,
    records: &[RunRecord],
    opt: &SweepOptions,
) -> Result<Option<WorstSeed>, SweepError> {
    let stats = SweepStats::of(records);
    let (Some(seed), Some(follower)) = (stats.worst_seed, stats.worst_follower) else {
        return Ok(None);
    };
    let Some(record) = records.iter().find(|r| r.seed == seed) else {
        return Ok(None);
    };
    let s = scenario_for(sc, plan, record.index);
    let mut o = run_options(opt);
    o.series_points = SERIES_POINTS;
    let out = run(&s, &o).map_err(|source| SweepError::Run { seed, source })?;
    let again = RunRecord::from_summary(record.index, &out.summary);
    if &again != record {
        return Err(invalid(
            &sc.file,
            format!("seed {seed}"),
            again
                .max_ratio()
                .map_or("none".into(), |r| format!("{:?}", r.0)),
            format!(
                "re-running the sweep's worst seed gave another result than its record (e_p_ss \
                 / bound {}): this scenario (or FMU) is not the one the sweep ran",
                record
                    .max_ratio()
                    .map_or("none".into(), |r| format!("{:?}", r.0))
            ),
        ));
    }
    let wdir = dir.join(WORST_DIR);
    std::fs::create_dir_all(&wdir).map_err(|e| output_error(&wdir, e))?;
    out.summary.write(&wdir.join("summary.json"))?;
    let figures = crate::plots::write_all(&s, &out, &wdir)?;
    Ok(Some(WorstSeed {
        index: record.index,
        seed,
        follower,
        dir: wdir,
        figures,
    }))
}
