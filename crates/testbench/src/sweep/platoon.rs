//! The platoon study (Remark 3, `testbench platoon`): in a chain where follower i follows robot
//! i-1, the steady-state ||e_p|| of each follower against its position in the chain, without
//! noise and with noise, and how fast it grows along the chain (a linear and a geometric fit,
//! [`super::fit`]).
//!
//! The noise-free case is the scenario with every robot's noise set to none (in memory). The
//! noisy case is the scenario's own noise when a follower has some, else (or with
//! `--noise-pos` / `--noise-vel`) uniform noise on every follower, [`DEFAULT_POS`] /
//! [`DEFAULT_VEL`] unless given. Noise added this way bypasses the scenario check that the
//! certify spec covers it: a Theorem 1 bound certifies perfect sensing only, and the study
//! says so (`noise_certified`). The noisy case is swept over seeds with the sweep runner; each
//! follower's figure is the max (and the median) over the seeds.
//!
//! Two figures per follower: `e_p_ss`, the summary's steady-state max ||e_p|| over the final
//! unsaturated stretch after `steady_from` (the quantity the certificate bounds; none when the
//! run ends saturated), and `e_p_settled`, the max ||e_p|| over every control step from
//! `steady_from` on, saturated or not (always defined; equal to e_p_ss when nothing saturates).

use super::error::SweepError;
use super::fit::{self, Growth};
use super::plan::Plan;
use super::plots::{self, Curve};
use super::record::RunRecord;
use super::runner::{SweepOptions, run_plan_map};
use super::stats::{FollowerStats, SweepStats, quantile};
use crate::run::RunOutput;
use crate::summary::RunMeta;
use formation_sim::error::output_error;
use formation_sim::noise::{ChannelNoise, NoiseModel};
use formation_sim::scenario::Scenario;
use serde::Serialize;
use std::path::Path;

pub const CSV: &str = "platoon_study.csv";
/// The same rows as Parquet ([`super::columnar`]).
pub const PARQUET: &str = "platoon_study.parquet";
pub const JSON: &str = "platoon_study.json";
pub const PLOT: &str = "platoon_study.png";

/// Default position noise when the scenario has none: Example 2's uniform (0, 8e-4) m scaled
/// by 1/10. Example 2's full noise cannot be used with the platoon's K1 = (-19.72, -47.17):
/// its velocity bias alone, kv `E[delta_v]` = 47.17 * 5e-4 = 2.4e-2 m/s^2 per axis, plus
/// kp `E[delta_p]` = 7.9e-3 per axis, gives ||u|| = 4.5e-2 > rho = u_max = 0.04 of every leader,
/// so every link would saturate (no steady window, the loop not linear); at 1/10 the noise's
/// share of ||u|| is at most sqrt 2 (19.72 * 8e-5 + 47.17 * 1e-4) = 9e-3 m/s^2.
pub const DEFAULT_POS: NoiseModel = NoiseModel::Uniform { lo: 0.0, hi: 8e-5 };
/// Default velocity noise: Example 2's (0, 1e-3) m/s scaled by 1/10 (see [`DEFAULT_POS`]).
pub const DEFAULT_VEL: NoiseModel = NoiseModel::Uniform { lo: 0.0, hi: 1e-4 };

/// Parses `LO:HI` into uniform noise on (LO, HI); `flag` names it in errors.
pub fn parse_uniform(flag: &str, text: &str) -> Result<NoiseModel, SweepError> {
    let bad = |why: &str| SweepError::Usage(format!("{flag} `{text}`: {why}"));
    let (lo, hi) = text.split_once(':').ok_or_else(|| bad("expected LO:HI"))?;
    let num = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad(&format!("`{s}` is not a finite number")))
    };
    let (lo, hi) = (num(lo)?, num(hi)?);
    if hi < lo {
        return Err(bad("need LO <= HI"));
    }
    Ok(NoiseModel::Uniform { lo, hi })
}

/// The noise of the noisy case, given on the command line (None: the scenario's, or the
/// default when it has none).
#[derive(Debug, Clone, Copy, Default)]
pub struct NoiseOverride {
    pub pos: Option<NoiseModel>,
    pub vel: Option<NoiseModel>,
}

/// Follower `i`'s position in the chain: hops to the robot that tracks the reference.
pub fn position(sc: &Scenario, i: usize) -> usize {
    let (mut j, mut hops) = (i, 0);
    while let Some(l) = sc.robots[j].leader {
        j = l;
        hops += 1;
    }
    hops
}

/// The two scenarios: noise-free, and noisy with a description of its noise and where it
/// came from.
pub fn cases(sc: &Scenario, over: NoiseOverride) -> (Scenario, Scenario, String) {
    let mut free = sc.clone();
    for r in &mut free.robots {
        r.noise = ChannelNoise::default();
    }
    let has_noise = sc
        .robots
        .iter()
        .any(|r| r.leader.is_some() && r.noise != ChannelNoise::default());
    let given = over.pos.is_some() || over.vel.is_some();
    let (models, source) = if given {
        let m = (
            over.pos.unwrap_or(NoiseModel::None),
            over.vel.unwrap_or(NoiseModel::None),
        );
        (Some(m), "--noise-pos / --noise-vel")
    } else if has_noise {
        (None, "the scenario's own")
    } else {
        (
            Some((DEFAULT_POS, DEFAULT_VEL)),
            "default (Example 2's uniform noise / 10: the scenario has none)",
        )
    };
    let mut noisy = sc.clone();
    if let Some((pos, vel)) = models {
        for r in noisy.robots.iter_mut().filter(|r| r.leader.is_some()) {
            r.noise = ChannelNoise { pos, vel };
        }
    }
    (free, noisy, source.to_string())
}

/// One follower of the chain.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Hops from the head (1: follows the head).
    pub position: usize,
    pub name: String,
    pub leader: String,
    /// Steady-state max ||e_p|| without noise (m).
    pub e_p_ss_free: Option<f64>,
    /// Over the noisy seeds: max and median of the steady-state max ||e_p|| (m).
    pub e_p_ss_noisy_max: Option<f64>,
    pub e_p_ss_noisy_median: Option<f64>,
    /// Noisy runs without a steady window for this follower.
    pub noisy_no_window: usize,
    /// max ||e_p|| over t >= steady_from, saturated or not (m): noise-free, and max / median
    /// over the noisy seeds.
    pub e_p_settled_free: Option<f64>,
    pub e_p_settled_noisy_max: Option<f64>,
    pub e_p_settled_noisy_median: Option<f64>,
    pub e_v_ss_free: Option<f64>,
    pub e_v_ss_noisy_max: Option<f64>,
    /// The certified bound (m) of the follower's spec (certifies the noise-free case; the
    /// noisy one only when `noise_certified`).
    pub bound: Option<f64>,
    pub saturated_fraction_free: f64,
    pub saturated_fraction_noisy_max: f64,
}

/// Growth along the chain of one column.
#[derive(Debug, Clone, Serialize)]
pub struct ColumnGrowth {
    pub column: String,
    pub fit: Option<Growth>,
}

/// `platoon_study.json`.
#[derive(Debug, Clone, Serialize)]
pub struct PlatoonStudy {
    #[serde(flatten)]
    pub meta: RunMeta,
    /// Noisy seeds (run i: the scenario's seed + i).
    pub seeds: usize,
    pub noise_source: String,
    /// The first follower's noise models in the noisy case (`{"pos": {"kind": "uniform", "lo":
    /// 0.0, "hi": 8e-5}, "vel": ...}`, the scenario's form); null without followers.
    pub noise: Option<ChannelNoise>,
    /// Every follower's spec covers the noisy case's box (else the bound is not a certificate
    /// for it).
    pub noise_certified: bool,
    pub rows: Vec<Row>,
    pub growth: Vec<ColumnGrowth>,
}

fn stats_of<'a>(s: &'a SweepStats, name: &str) -> Option<&'a FollowerStats> {
    s.followers.iter().find(|f| f.name == name)
}

/// One run of the study: its record, and per robot the max ||e_p|| over t >= steady_from
/// (None for a robot that tracks the reference).
struct PlatoonRun {
    record: RunRecord,
    settled: Vec<Option<f64>>,
}

/// max ||e_p|| = ||rel - d(t)|| over the control steps from `steady_from` on (the run keeps
/// every step: series_points = steps).
fn settled_max(sc: &Scenario, out: &RunOutput) -> Vec<Option<f64>> {
    sc.robots
        .iter()
        .zip(&out.series)
        .map(|(r, s)| {
            r.leader?;
            s.iter()
                .filter(|p| p.t >= sc.steady_from)
                .map(|p| (p.rel[0] - p.d[0]).hypot(p.rel[1] - p.d[1]))
                .reduce(f64::max)
        })
        .collect()
}

fn runs(sc: &Scenario, seeds: usize, opt: &SweepOptions) -> Result<Vec<PlatoonRun>, SweepError> {
    let plan = Plan::new(sc.seed, seeds, None)?;
    let (runs, _) = run_plan_map(sc, &plan, opt, sc.steps(), |i, s, out| PlatoonRun {
        record: RunRecord::from_summary(i, &out.summary),
        settled: settled_max(s, out),
    })?;
    Ok(runs)
}

/// (max, median) of robot `i`'s settled figures over the runs.
fn settled(runs: &[PlatoonRun], i: usize) -> (Option<f64>, Option<f64>) {
    let mut v: Vec<f64> = runs.iter().filter_map(|r| r.settled[i]).collect();
    v.sort_by(f64::total_cmp);
    (
        v.last().copied(),
        (!v.is_empty()).then(|| quantile(&v, 0.5)),
    )
}

fn rows(sc: &Scenario, free: &[PlatoonRun], noisy: &[PlatoonRun]) -> Vec<Row> {
    let records = |runs: &[PlatoonRun]| runs.iter().map(|r| r.record.clone()).collect::<Vec<_>>();
    let (sf, sn) = (
        SweepStats::of(&records(free)),
        SweepStats::of(&records(noisy)),
    );
    let mut out: Vec<Row> = sc
        .robots
        .iter()
        .enumerate()
        .filter_map(|(i, r)| {
            let j = r.leader?;
            let (f, n) = (stats_of(&sf, &r.name), stats_of(&sn, &r.name));
            let (noisy_max, noisy_median) = settled(noisy, i);
            Some(Row {
                position: position(sc, i),
                name: r.name.clone(),
                leader: sc.robots[j].name.clone(),
                e_p_ss_free: f.and_then(|f| f.e_p_ss.map(|q| q.max)),
                e_p_ss_noisy_max: n.and_then(|f| f.e_p_ss.map(|q| q.max)),
                e_p_ss_noisy_median: n.and_then(|f| f.e_p_ss.map(|q| q.p50)),
                noisy_no_window: n.map_or(noisy.len(), |f| f.no_window),
                e_p_settled_free: settled(free, i).0,
                e_p_settled_noisy_max: noisy_max,
                e_p_settled_noisy_median: noisy_median,
                e_v_ss_free: f.and_then(|f| f.e_v_ss.map(|q| q.max)),
                e_v_ss_noisy_max: n.and_then(|f| f.e_v_ss.map(|q| q.max)),
                bound: f.and_then(|f| f.bound_max),
                saturated_fraction_free: f.map_or(0.0, |f| f.max_saturated_fraction),
                saturated_fraction_noisy_max: n.map_or(0.0, |f| f.max_saturated_fraction),
            })
        })
        .collect();
    out.sort_by_key(|r| r.position);
    out
}

fn column(rows: &[Row], name: &str, y: fn(&Row) -> Option<f64>) -> ColumnGrowth {
    let (xs, ys): (Vec<f64>, Vec<f64>) = rows
        .iter()
        .filter_map(|r| Some((r.position as f64, y(r)?)))
        .unzip();
    ColumnGrowth {
        column: name.to_string(),
        fit: fit::growth(&xs, &ys),
    }
}

/// Runs both cases and fits the growth.
pub fn study(
    sc: &Scenario,
    over: NoiseOverride,
    seeds: usize,
    opt: &SweepOptions,
) -> Result<PlatoonStudy, SweepError> {
    let (free, noisy, source) = cases(sc, over);
    let rows = rows(sc, &runs(&free, 1, opt)?, &runs(&noisy, seeds, opt)?);
    let growth = vec![
        column(&rows, "e_p_ss_free", |r| r.e_p_ss_free),
        column(&rows, "e_p_ss_noisy_max", |r| r.e_p_ss_noisy_max),
        column(&rows, "e_p_ss_noisy_median", |r| r.e_p_ss_noisy_median),
        column(&rows, "e_p_settled_free", |r| r.e_p_settled_free),
        column(&rows, "e_p_settled_noisy_max", |r| r.e_p_settled_noisy_max),
        column(&rows, "e_p_settled_noisy_median", |r| {
            r.e_p_settled_noisy_median
        }),
    ];
    let first = noisy.robots.iter().find(|r| r.leader.is_some());
    let noise_certified = noisy.robots.iter().all(|r| match (r.leader, &r.certify) {
        (None, _) => true,
        (Some(_), Some(spec)) => spec.covers_noise_box(&r.noise.noise_box()),
        (Some(_), None) => false,
    });
    Ok(PlatoonStudy {
        meta: RunMeta::new(sc, opt.plant, &opt.controller),
        seeds,
        noise_source: source,
        noise: first.map(|r| r.noise),
        noise_certified,
        rows,
        growth,
    })
}

/// One line of `platoon_study.csv` (a [`Row`]; the header is these field names): numbers in
/// [`formation_sim::csvio::debug`] form, an empty field for `None`.
#[derive(Debug, Clone, Default, Serialize)]
pub struct CsvRow<'a> {
    pub position: usize,
    pub follower: &'a str,
    pub leader: &'a str,
    #[serde(serialize_with = "formation_sim::csvio::debug_opt")]
    pub e_p_ss_free: Option<f64>,
    #[serde(serialize_with = "formation_sim::csvio::debug_opt")]
    pub e_p_ss_noisy_max: Option<f64>,
    #[serde(serialize_with = "formation_sim::csvio::debug_opt")]
    pub e_p_ss_noisy_median: Option<f64>,
    pub noisy_no_window: usize,
    #[serde(serialize_with = "formation_sim::csvio::debug_opt")]
    pub e_p_settled_free: Option<f64>,
    #[serde(serialize_with = "formation_sim::csvio::debug_opt")]
    pub e_p_settled_noisy_max: Option<f64>,
    #[serde(serialize_with = "formation_sim::csvio::debug_opt")]
    pub e_p_settled_noisy_median: Option<f64>,
    #[serde(serialize_with = "formation_sim::csvio::debug_opt")]
    pub e_v_ss_free: Option<f64>,
    #[serde(serialize_with = "formation_sim::csvio::debug_opt")]
    pub e_v_ss_noisy_max: Option<f64>,
    #[serde(serialize_with = "formation_sim::csvio::debug_opt")]
    pub bound: Option<f64>,
    #[serde(serialize_with = "formation_sim::csvio::debug")]
    pub saturated_fraction_free: f64,
    #[serde(serialize_with = "formation_sim::csvio::debug")]
    pub saturated_fraction_noisy_max: f64,
}

impl<'a> From<&'a Row> for CsvRow<'a> {
    fn from(r: &'a Row) -> Self {
        CsvRow {
            position: r.position,
            follower: &r.name,
            leader: &r.leader,
            e_p_ss_free: r.e_p_ss_free,
            e_p_ss_noisy_max: r.e_p_ss_noisy_max,
            e_p_ss_noisy_median: r.e_p_ss_noisy_median,
            noisy_no_window: r.noisy_no_window,
            e_p_settled_free: r.e_p_settled_free,
            e_p_settled_noisy_max: r.e_p_settled_noisy_max,
            e_p_settled_noisy_median: r.e_p_settled_noisy_median,
            e_v_ss_free: r.e_v_ss_free,
            e_v_ss_noisy_max: r.e_v_ss_noisy_max,
            bound: r.bound,
            saturated_fraction_free: r.saturated_fraction_free,
            saturated_fraction_noisy_max: r.saturated_fraction_noisy_max,
        }
    }
}

/// Writes the CSV, the JSON and the plot of the error against the position in the chain.
pub fn write(dir: &Path, s: &PlatoonStudy) -> Result<(), SweepError> {
    std::fs::create_dir_all(dir).map_err(|e| output_error(dir, e))?;
    let csv = dir.join(CSV);
    let rows = s.rows.iter().map(CsvRow::from).collect::<Vec<_>>();
    formation_sim::csvio::write_file(&csv, &rows)?;
    super::columnar::write_parquet(&dir.join(PARQUET), &rows)?;
    let json = dir.join(JSON);
    let text = serde_json::to_string_pretty(s).map_err(|e| output_error(&json, e))?;
    std::fs::write(&json, text + "\n").map_err(|e| output_error(&json, e))?;
    let curve = |label: String, y: fn(&Row) -> Option<f64>| Curve {
        label,
        points: s
            .rows
            .iter()
            .filter_map(|r| Some((r.position as f64, y(r)?)))
            .collect(),
    };
    let last = s.rows.iter().map(|r| r.position).max().unwrap_or(0);
    let mut names = vec![String::new(); last + 1];
    for r in &s.rows {
        names[r.position] = r.name.clone();
    }
    plots::curves(
        &dir.join(PLOT),
        &format!("{}: steady-state ||e_p|| along the chain", s.meta.scenario),
        "follower (position in the chain)",
        "steady-state ||e_p|| [m]",
        &[
            curve("noise-free".into(), |r| r.e_p_ss_free),
            curve(format!("noisy, max over {} seeds", s.seeds), |r| {
                r.e_p_ss_noisy_max
            }),
            curve(format!("noisy, median over {} seeds", s.seeds), |r| {
                r.e_p_ss_noisy_median
            }),
            curve(
                format!(
                    "noisy, settled max over {} seeds (saturated or not)",
                    s.seeds
                ),
                |r| r.e_p_settled_noisy_max,
            ),
            curve("certified bound".into(), |r| r.bound),
        ],
        Some(&names),
    )?;
    Ok(())
}

/// A table for the terminal: the rows and the fits.
pub fn text_table(s: &PlatoonStudy) -> String {
    let e = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.4e}"));
    let mut t = format!(
        "{} ({} plant), noisy case: {} ({}), {} seeds\n  {:<4}{:<10}{:>12}{:>12}{:>12}{:>10}{:>14}{:>12}\n",
        s.meta.scenario,
        s.meta.plant,
        s.noise_source,
        s.noise
            .map_or("-".into(), |n| format!("pos = {}, vel = {}", n.pos, n.vel)),
        s.seeds,
        "pos",
        "follower",
        "free [m]",
        "noisy max",
        "noisy med.",
        "no window",
        "settled max",
        "bound"
    );
    for r in &s.rows {
        t.push_str(&format!(
            "  {:<4}{:<10}{:>12}{:>12}{:>12}{:>10}{:>14}{:>12}\n",
            r.position,
            r.name,
            e(r.e_p_ss_free),
            e(r.e_p_ss_noisy_max),
            e(r.e_p_ss_noisy_median),
            format!("{}/{}", r.noisy_no_window, s.seeds),
            e(r.e_p_settled_noisy_max),
            e(r.bound)
        ));
    }
    for g in &s.growth {
        match &g.fit {
            Some(f) => t.push_str(&format!(
                "  {} ({} of {} followers): x{:.4} per robot (R^2 of ln {:.3}), {:+.3e} m per robot (R^2 {:.3}), last/first {:.3}\n",
                g.column, f.n, s.rows.len(), f.ratio_per_step, f.r2_log, f.linear.slope, f.linear.r2, f.last_over_first
            )),
            None => t.push_str(&format!("  {}: fewer than two values, no fit\n", g.column)),
        }
    }
    if !s.noise_certified {
        t.push_str("  the noisy case is outside what the followers' specs certify\n");
    }
    t
}
