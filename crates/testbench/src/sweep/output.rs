//! The files a sweep writes: `sweep.csv` (one row per run and follower, [`super::record`]), the
//! same rows as `sweep.parquet` ([`super::columnar`]), and `sweep.json` (the scenario, the plan
//! and [`SweepStats`]). Neither holds a time or a path that
//! depends on the machine, so a sweep and its merged shards write the same bytes.

use super::error::SweepError;
use super::plan::Plan;
use super::record::{RunRecord, csv_text, parse_csv};
use super::stats::SweepStats;
use crate::summary::RunMeta;
use formation_sim::error::{SimError, output_error};
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const CSV: &str = "sweep.csv";
pub const JSON: &str = "sweep.json";
pub const PARQUET: &str = "sweep.parquet";

/// What was swept: the same in every shard of one sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepMeta {
    /// scenario, file, plant, controller (`sweep.json`'s first keys).
    #[serde(flatten)]
    pub run: RunMeta,
    /// [`formation_sim::scenario::Scenario::content_sha256`]: the scenario's text and the gains files
    /// it names (empty in a shard written before the hash existed).
    #[serde(default)]
    pub scenario_sha256: String,
    /// SHA-256 (hex) of the `.fmu` file's bytes with `--controller fmi` (the archive as
    /// packed: its binary, its modelDescription.xml); None with `--controller law`.
    #[serde(default)]
    pub fmu_sha256: Option<String>,
    /// Seed of run i = plan.base_seed + i.
    pub plan: Plan,
}

impl SweepMeta {
    /// The meta of sweeping `sc` with `plan` on `plant` by `controller` (which reads the FMU
    /// to hash it).
    pub fn new(
        sc: &formation_sim::scenario::Scenario,
        plant: formation_sim::plant::PlantKind,
        controller: &crate::controller::ControllerKind,
        plan: Plan,
    ) -> Result<SweepMeta, SweepError> {
        let fmu_sha256 = match controller {
            crate::controller::ControllerKind::Fmi(path) => {
                let bytes = std::fs::read(path).map_err(|e| {
                    SimError::fmu(path.display().to_string(), "cannot read it to hash it: ", e)
                })?;
                Some(formation_sim::scenario::sha256_hex(&bytes))
            }
            crate::controller::ControllerKind::Law => None,
        };
        Ok(SweepMeta {
            run: RunMeta::new(sc, Some(plant), controller),
            scenario_sha256: sc.content_sha256.clone(),
            fmu_sha256,
            plan,
        })
    }
}

/// `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepJson {
    #[serde(flatten)]
    pub meta: SweepMeta,
    #[serde(flatten)]
    pub stats: SweepStats,
}

/// Writes both files into `dir` (created if needed); `records` in index order.
pub fn write(dir: &Path, meta: &SweepMeta, records: &[RunRecord]) -> Result<SweepJson, SweepError> {
    std::fs::create_dir_all(dir).map_err(|e| output_error(dir, e))?;
    let csv = dir.join(CSV);
    std::fs::write(&csv, csv_text(records)?).map_err(|e| output_error(&csv, e))?;
    let rows: Vec<_> = records.iter().flat_map(RunRecord::csv_rows).collect();
    super::columnar::write_parquet(&dir.join(PARQUET), &rows)?;
    let json = SweepJson {
        meta: meta.clone(),
        stats: SweepStats::of(records),
    };
    let path = dir.join(JSON);
    let text = serde_json::to_string_pretty(&json).map_err(|e| output_error(&path, e))?;
    std::fs::write(&path, text + "\n").map_err(|e| output_error(&path, e))?;
    Ok(json)
}

/// Reads a sweep directory back: its meta from `sweep.json`, its runs from `sweep.csv`.
pub fn read(dir: &Path) -> Result<(SweepMeta, Vec<RunRecord>), SweepError> {
    let read = |name: &str| {
        let p = dir.join(name);
        std::fs::read_to_string(&p)
            .map_err(|e| SimError::parse(p.display().to_string(), "cannot read: ", e))
    };
    let json_path = dir.join(JSON).display().to_string();
    let json: SweepJson =
        serde_json::from_str(&read(JSON)?).map_err(|e| SimError::parse(json_path, "", e))?;
    let records = parse_csv(&read(CSV)?, &dir.join(CSV).display().to_string())?;
    Ok((json.meta, records))
}
