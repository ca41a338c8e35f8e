//! `testbench merge DIR...`: shard outputs back into the files one unsharded sweep writes.
//!
//! Every directory must come from the same sweep (scenario name and content hash, plant,
//! controller and FMU hash, base seed and number of runs); together they must hold each run index exactly once, with the seed the plan
//! gives it. The runs are put back in index order and the statistics recomputed from them, so
//! the result is byte for byte what the unsharded sweep wrote.

use super::error::{SweepError, invalid};
use super::output::{self, CSV, JSON, SweepMeta};
use super::record::RunRecord;
use std::path::{Path, PathBuf};

/// Reads and checks the shard directories; returns the whole sweep's meta and its runs.
pub fn merge(dirs: &[PathBuf]) -> Result<(SweepMeta, Vec<RunRecord>), SweepError> {
    let Some(first_dir) = dirs.first() else {
        return Err(SweepError::Usage("merge needs at least one DIR".into()));
    };
    let (first, _) = output::read(first_dir)?;
    let total = first.plan.total_runs;
    let mut slots: Vec<Option<(RunRecord, &Path)>> = vec![None; total];
    for dir in dirs {
        let (meta, records) = output::read(dir)?;
        same_sweep(&first, first_dir, &meta, dir)?;
        place_runs(records, &meta, dir, &mut slots)?;
    }
    let missing: Vec<usize> = (0..total).filter(|&i| slots[i].is_none()).collect();
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(10).map(|i| i.to_string()).collect();
        return Err(SweepError::Refused(format!(
            "the shards hold {} of the sweep's {total} runs; missing indices {}{}",
            total - missing.len(),
            shown.join(", "),
            if missing.len() > 10 { ", ..." } else { "" }
        )));
    }
    let meta = SweepMeta {
        plan: first.plan.whole(),
        ..first
    };
    Ok((meta, slots.into_iter().flatten().map(|(r, _)| r).collect()))
}

/// The shard in `dir` (its `meta`) comes from the same sweep as the first one: scenario and its
/// hash, plant, controller, FMU hash, base seed and number of runs.
fn same_sweep(
    first: &SweepMeta,
    first_dir: &Path,
    meta: &SweepMeta,
    dir: &Path,
) -> Result<(), SweepError> {
    let json = dir.join(JSON).display().to_string();
    let same = |key: &str, a: &str, b: &str, what: &str| -> Result<(), SweepError> {
        if a == b {
            Ok(())
        } else {
            Err(invalid(
                &json,
                key,
                format!("\"{b}\""),
                format!(
                    "another shard ({}) has \"{a}\": not the same sweep{what}",
                    first_dir.display()
                ),
            ))
        }
    };
    same("scenario", &first.run.scenario, &meta.run.scenario, "")?;
    same(
        "scenario_sha256",
        &first.scenario_sha256,
        &meta.scenario_sha256,
        " (the scenario's text or a gains file it names differs)",
    )?;
    same(
        "plant",
        first.run.plant.as_str(),
        meta.run.plant.as_str(),
        "",
    )?;
    same(
        "controller",
        &first.run.controller,
        &meta.run.controller,
        "",
    )?;
    let none = || "none".to_string();
    same(
        "fmu_sha256",
        &first.fmu_sha256.clone().unwrap_or_else(none),
        &meta.fmu_sha256.clone().unwrap_or_else(none),
        " (another .fmu file: another build of the controller)",
    )?;
    same(
        "plan.base_seed",
        &first.plan.base_seed.to_string(),
        &meta.plan.base_seed.to_string(),
        "",
    )?;
    same(
        "plan.total_runs",
        &first.plan.total_runs.to_string(),
        &meta.plan.total_runs.to_string(),
        "",
    )
}

/// Puts the shard's runs into their slots: each index inside the sweep, with the plan's seed,
/// and in no other shard.
fn place_runs<'a>(
    records: Vec<RunRecord>,
    meta: &SweepMeta,
    dir: &'a Path,
    slots: &mut [Option<(RunRecord, &'a Path)>],
) -> Result<(), SweepError> {
    let total = slots.len();
    let csv = dir.join(CSV).display().to_string();
    for r in records {
        if r.index >= total {
            return Err(invalid(
                &csv,
                "index",
                r.index,
                format!("outside the sweep's {total} runs"),
            ));
        }
        if r.seed != meta.plan.seed(r.index) {
            return Err(invalid(
                &csv,
                format!("seed of run {}", r.index),
                r.seed,
                format!("the plan gives {}", meta.plan.seed(r.index)),
            ));
        }
        if let Some((_, other)) = &slots[r.index] {
            return Err(invalid(
                &csv,
                "index",
                r.index,
                format!("run {} is also in {}", r.index, other.display()),
            ));
        }
        let index = r.index;
        slots[index] = Some((r, dir));
    }
    Ok(())
}
