//! Parameter sweeps over gains (`testbench sweep-gains`): at each point a gain K, either from a
//! designer result file (`gains.json`, its `K`) or designed by `designer::design` from a spec
//! with one key set (Theorem 2's b, the gain budget s_max, or the decay rate alpha of (14) and
//! (29)); the scenario's followers get that K, `designer::certify` (in each run's summary, as
//! `testbench run` does) gives the certified bound, and N seeds are simulated with the sweep
//! runner. Each point reports the bound, the worst simulated steady-state ||e_p|| and their
//! ratio (>= 1 would be a counterexample to the certificate).
//!
//! Which spec certifies: with `--design SPEC` the spec of the point (so the bound at b is the
//! one (38) gives at that b); with gains files and no spec, each follower's own `[certify]`.
//! A spec that does not cover the scenario (its noise outside the spec's Deltas, or a leader
//! allowed more acceleration than its rho) is refused with the file, key and value.

use super::error::{SweepError, invalid};
use super::plan::Plan;
use super::runner::{SweepOptions, run_plan};
use super::stats::SweepStats;
use formation_sim::error::{SimError, output_error};
use formation_sim::scenario::Scenario;
use formation_spec::Method;
use formation_spec::{Gain, Spec};
use serde::Serialize;
use std::path::{Path, PathBuf};

pub const CSV: &str = "gains_sweep.csv";
/// The same rows as Parquet ([`super::columnar`]).
pub const PARQUET: &str = "gains_sweep.parquet";
pub const JSON: &str = "gains_sweep.json";
pub const PLOT: &str = "gains_sweep.png";

/// The spec key a grid sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum GridKey {
    /// Theorem 2's b (`theorem2.b`; methods theorem2 and min-bound).
    #[serde(rename = "b")]
    B,
    /// The gain budget ||S||_2 <= s_max (`theorem1.s_max` or `min_bound.s_max`).
    #[serde(rename = "s_max")]
    SMax,
    /// The decay-rate parameter alpha of (14) / (29).
    #[serde(rename = "alpha")]
    Alpha,
}

impl GridKey {
    pub fn as_str(self) -> &'static str {
        match self {
            GridKey::B => "b",
            GridKey::SMax => "s_max",
            GridKey::Alpha => "alpha",
        }
    }
}

/// `KEY=FROM:TO:N`: N equally spaced values from FROM to TO inclusive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    pub key: GridKey,
    pub from: f64,
    pub to: f64,
    pub points: usize,
}

impl Grid {
    /// Parses `--grid KEY=FROM:TO:N` (N >= 2, FROM < TO; or N = 1 and FROM = TO).
    pub fn parse(text: &str) -> Result<Grid, SweepError> {
        let bad = |why: &str| SweepError::Usage(format!("--grid `{text}`: {why}"));
        let (key, range) = text
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=FROM:TO:N"))?;
        let key = match key.trim() {
            "b" => GridKey::B,
            "s_max" => GridKey::SMax,
            "alpha" => GridKey::Alpha,
            k => return Err(bad(&format!("KEY `{k}` must be b, s_max or alpha"))),
        };
        let parts: Vec<&str> = range.split(':').collect();
        let [from, to, n] = parts.as_slice() else {
            return Err(bad("expected KEY=FROM:TO:N"));
        };
        let num = |s: &str, what: &str| -> Result<f64, SweepError> {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && *v > 0.0)
                .ok_or_else(|| bad(&format!("{what} `{s}` is not a positive number")))
        };
        let (from, to) = (num(from, "FROM")?, num(to, "TO")?);
        let points: usize = n
            .trim()
            .parse()
            .map_err(|_| bad(&format!("N `{n}` is not a count")))?;
        match points {
            0 => Err(bad("N must be at least 1")),
            1 if from != to => Err(bad("N = 1 needs FROM = TO")),
            p if p >= 2 && to <= from => Err(bad("need FROM < TO")),
            _ => Ok(Grid {
                key,
                from,
                to,
                points,
            }),
        }
    }

    /// The values, FROM first and TO last exactly.
    pub fn values(&self) -> Vec<f64> {
        let n = self.points;
        (0..n)
            .map(|i| match i {
                0 => self.from,
                i if i == n - 1 => self.to,
                i => self.from + (self.to - self.from) * i as f64 / (n - 1) as f64,
            })
            .collect()
    }
}

/// A design spec file, validated once, whose grid key each point sets through the spec's typed
/// setters ([`Spec::with_alpha`], [`Spec::with_b`], [`Spec::with_s_max`]), each re-validating
/// as parsing the edited file would.
#[derive(Debug, Clone)]
pub struct DesignSpec {
    pub file: String,
    spec: Spec,
}

impl DesignSpec {
    pub fn read(path: &Path) -> Result<DesignSpec, SweepError> {
        let file = path.display().to_string();
        let spec = Spec::from_file(path).map_err(|e| SweepError::Spec {
            point: file.clone(),
            source: e.into(),
        })?;
        Ok(DesignSpec { file, spec })
    }

    /// The spec with `key` = `value` (and the scenario's control period when the spec names
    /// none, as the scenario's `[certify]` does), validated; errors name the point
    /// (`FILE with KEY = VALUE`).
    pub fn at(
        &self,
        key: Option<GridKey>,
        value: f64,
        control_period: f64,
    ) -> Result<Spec, SweepError> {
        let point = match key {
            Some(k) => format!("{} with {} = {value}", self.file, k.as_str()),
            None => self.file.clone(),
        };
        let mut base = self.spec.clone();
        base.origin = point.clone();
        let set = match key {
            None => Ok(base),
            Some(GridKey::Alpha) => base.with_alpha(value),
            Some(GridKey::B) => base.with_b(value),
            Some(GridKey::SMax) => base.with_s_max(value),
        };
        set.and_then(|s| s.with_control_period_default(control_period))
            .map_err(|e| SweepError::Spec {
                point,
                source: e.into(),
            })
    }
}

/// K checked 2 x 4 (rows u1, u2; columns e_px, e_py, e_vx, e_vy) and finite by the one rule
/// (`formation_spec::check`), naming `file` and `key`: the follower's gain as a [`Gain`].
fn gain_of(rows: &[Vec<f64>], file: &str, key: &str) -> Result<Gain, SweepError> {
    let c = formation_spec::check::Checker::<SimError>::new(file);
    let k = c.follower_gain(key, rows).map_err(SweepError::Sim)?;
    Gain::from_follower(k).map_err(|e| invalid(file, key, format!("{rows:?}"), e.to_string()))
}

/// The follower's K as the scenario's FMU parameters take it (2 x 4, as [`gain_of`] checked).
fn follower_k(k: &Gain) -> Result<[[f64; 4]; 2], SweepError> {
    k.follower()
        .ok_or_else(|| invalid("K", "K", format!("{:?}", k.rows()), "must be 2 x 4"))
}

/// The top-level `K` of a designer result file (`designer design ... -o gains.json`), read by
/// the one reader of gains files (`formation_spec::gains`) and checked 2 x 4 here.
pub fn read_gains(path: &Path) -> Result<Gain, SweepError> {
    let file = path.display().to_string();
    let k = formation_spec::gains::read_gains(path).map_err(|e| {
        let key = match &e {
            formation_spec::SpecError::Invalid(i) => i.key.clone(),
            _ => "(file)".to_string(),
        };
        invalid(&file, key, &file, e.to_string())
    })?;
    gain_of(&k.rows(), &file, "K")
}

/// The scenario with every follower on gain `k`, certified by `spec` when given (else by its
/// own `[certify]`). Refuses a spec that does not cover the scenario: a follower's noise box
/// outside the spec's Deltas, or a leader whose u_max exceeds the spec's rho.
pub fn with_gain(sc: &Scenario, k: &Gain, spec: Option<&Spec>) -> Result<Scenario, SweepError> {
    let mut out = sc.clone();
    for i in 0..out.robots.len() {
        let Some(j) = out.robots[i].leader else {
            continue;
        };
        out.robots[i].params.k = follower_k(k)?;
        let Some(spec) = spec else { continue };
        let r = &out.robots[i];
        let bx = r.noise.noise_box();
        if !spec.covers_noise_box(&bx) {
            return Err(invalid(
                &spec.origin,
                "noise",
                format!("box {:?} .. {:?} of follower \"{}\"", bx.lo, bx.hi, r.name),
                "the spec's Deltas do not cover the scenario's noise: its bound would certify \
                 nothing",
            ));
        }
        let leader = &sc.robots[j];
        if !spec.covers_leader_input(leader.params.u_max) {
            return Err(invalid(
                &spec.origin,
                "rho",
                spec.rho,
                format!(
                    "below the u_max = {} of \"{}\", the leader of \"{}\": the certificate \
                     assumes the leader's acceleration within rho (Assumption 2)",
                    leader.params.u_max, leader.name, r.name
                ),
            ));
        }
        out.robots[i].certify = Some(spec.clone());
    }
    Ok(out)
}

/// Where a point's K comes from.
#[derive(Debug, Clone)]
pub enum Source {
    /// A designer result file.
    File(PathBuf),
    /// `designer::design` of the spec with the grid's key at this value.
    Design { key: GridKey, value: f64 },
}

/// One point, ready to simulate (or refused by the designer).
#[derive(Debug, Clone)]
pub struct Point {
    pub source: Source,
    /// The spec that certifies (None: the followers' own).
    pub spec: Option<Spec>,
    /// K, or the designer's reason for having none.
    pub k: Result<Gain, String>,
    /// The bound the design itself reports (r of (15) or e_p_bar of (38)).
    pub design_bound: Option<f64>,
}

/// The bound a design result reports for its method.
fn design_bound(spec: &Spec, r: &designer::DesignResult) -> Option<f64> {
    match spec.method() {
        Method::Theorem1 => r.bounds.r,
        Method::Theorem2 | Method::MinBound => r.bounds.e_p_bar,
    }
}

/// The points of a grid: the spec at each value, designed. A spec the designer refuses to
/// read is an error (bad input); a design without a solution is a point without K.
pub fn grid_points(
    grid: &Grid,
    design: &DesignSpec,
    control_period: f64,
) -> Result<Vec<Point>, SweepError> {
    grid.values()
        .into_iter()
        .map(|value| {
            let spec = design.at(Some(grid.key), value, control_period)?;
            let (k, bound) = match designer::design(&spec) {
                Ok(r) => (
                    gain_of(&r.k.rows(), &spec.origin, "K (designed)").map_err(|e| e.to_string()),
                    design_bound(&spec, &r),
                ),
                Err(e) => (Err(e.to_string()), None),
            };
            Ok(Point {
                source: Source::Design {
                    key: grid.key,
                    value,
                },
                spec: Some(spec),
                k,
                design_bound: bound,
            })
        })
        .collect()
}

/// The points of gains files, certified by `design` (validated as is) when given.
pub fn file_points(
    files: &[PathBuf],
    design: Option<&DesignSpec>,
    control_period: f64,
) -> Result<Vec<Point>, SweepError> {
    let spec = design
        .map(|d| d.at(None, 0.0, control_period))
        .transpose()?;
    files
        .iter()
        .map(|f| {
            Ok(Point {
                source: Source::File(f.clone()),
                spec: spec.clone(),
                k: Ok(read_gains(f)?),
                design_bound: None,
            })
        })
        .collect()
}

/// One point's line of `gains_sweep.csv` / `.json`.
#[derive(Debug, Clone, Serialize)]
pub struct PointResult {
    /// `b`, `s_max`, `alpha`, or `gains` (files).
    pub key: String,
    /// The key's value; for gains files the file's position (0-based).
    pub value: f64,
    /// The gains file, or the design spec (with the key set).
    pub source: String,
    #[serde(rename = "K")]
    pub k: Option<Gain>,
    pub design_bound: Option<f64>,
    /// The certified bound of the worst follower (m).
    pub bound: Option<f64>,
    /// Largest e_p_ss over runs and followers (m).
    pub worst_e_p_ss: Option<f64>,
    /// Largest e_p_ss / bound, its seed and follower.
    pub ratio: Option<f64>,
    pub worst_seed: Option<u64>,
    pub worst_follower: Option<String>,
    pub runs: usize,
    /// Runs in which every follower held its bound.
    pub held: usize,
    /// Why the point has no figures (the designer's message), if so.
    pub note: Option<String>,
}

/// Simulates every point with `seeds` seeds.
pub fn simulate(
    sc: &Scenario,
    points: &[Point],
    seeds: usize,
    opt: &SweepOptions,
) -> Result<Vec<PointResult>, SweepError> {
    let plan = Plan::new(sc.seed, seeds, None)?;
    let mut out = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        let (key, value, source) = match &p.source {
            Source::File(f) => ("gains".to_string(), i as f64, f.display().to_string()),
            Source::Design { key, value } => (
                key.as_str().to_string(),
                *value,
                p.spec.as_ref().map_or(String::new(), |s| s.origin.clone()),
            ),
        };
        let mut r = PointResult {
            key,
            value,
            source,
            k: p.k.as_ref().ok().cloned(),
            design_bound: p.design_bound,
            bound: None,
            worst_e_p_ss: None,
            ratio: None,
            worst_seed: None,
            worst_follower: None,
            runs: 0,
            held: 0,
            note: p.k.as_ref().err().cloned(),
        };
        if let Ok(k) = &p.k {
            let scp = with_gain(sc, k, p.spec.as_ref())?;
            let runs = run_plan(&scp, &plan, opt)?;
            let s = SweepStats::of(&runs.records);
            r.bound = s
                .followers
                .iter()
                .find(|f| Some(&f.name) == s.worst_follower.as_ref())
                .and_then(|f| f.bound_max);
            r.worst_e_p_ss = s
                .followers
                .iter()
                .filter_map(|f| f.e_p_ss.map(|q| q.max))
                .reduce(f64::max);
            r.ratio = s.max_ratio;
            r.worst_seed = s.worst_seed;
            r.worst_follower = s.worst_follower;
            r.runs = s.runs;
            r.held = s.held;
        }
        out.push(r);
    }
    Ok(out)
}

/// `gains_sweep.json`.
#[derive(Debug, Clone, Serialize)]
pub struct GainsSweep {
    #[serde(flatten)]
    pub meta: crate::summary::RunMeta,
    /// Seeds per point (run i of a point has seed scenario.seed + i).
    pub seeds: usize,
    pub design: Option<String>,
    pub points: Vec<PointResult>,
    /// Points whose worst ratio reached 1 (counterexamples to the certificate).
    pub counterexamples: usize,
}

/// One line of `gains_sweep.csv` (a [`PointResult`]; the header is these field names): numbers
/// in [`formation_sim::csvio::debug`] form, an empty field for `None`.
#[derive(Debug, Clone, Default, Serialize)]
pub struct CsvRow<'a> {
    pub key: &'a str,
    #[serde(serialize_with = "formation_sim::csvio::debug")]
    pub value: f64,
    pub source: &'a str,
    #[serde(rename = "K11", serialize_with = "formation_sim::csvio::debug_opt")]
    pub k11: Option<f64>,
    #[serde(rename = "K12", serialize_with = "formation_sim::csvio::debug_opt")]
    pub k12: Option<f64>,
    #[serde(rename = "K13", serialize_with = "formation_sim::csvio::debug_opt")]
    pub k13: Option<f64>,
    #[serde(rename = "K14", serialize_with = "formation_sim::csvio::debug_opt")]
    pub k14: Option<f64>,
    #[serde(rename = "K21", serialize_with = "formation_sim::csvio::debug_opt")]
    pub k21: Option<f64>,
    #[serde(rename = "K22", serialize_with = "formation_sim::csvio::debug_opt")]
    pub k22: Option<f64>,
    #[serde(rename = "K23", serialize_with = "formation_sim::csvio::debug_opt")]
    pub k23: Option<f64>,
    #[serde(rename = "K24", serialize_with = "formation_sim::csvio::debug_opt")]
    pub k24: Option<f64>,
    #[serde(serialize_with = "formation_sim::csvio::debug_opt")]
    pub design_bound: Option<f64>,
    #[serde(serialize_with = "formation_sim::csvio::debug_opt")]
    pub bound: Option<f64>,
    #[serde(serialize_with = "formation_sim::csvio::debug_opt")]
    pub worst_e_p_ss: Option<f64>,
    #[serde(serialize_with = "formation_sim::csvio::debug_opt")]
    pub ratio: Option<f64>,
    pub worst_seed: Option<u64>,
    /// Empty when no follower has a figure.
    pub worst_follower: &'a str,
    pub runs: usize,
    pub held: usize,
    /// `no-design`, `no-window`, `counterexample`, `not-held` or `held`.
    pub status: &'a str,
}

impl<'a> From<&'a PointResult> for CsvRow<'a> {
    fn from(p: &'a PointResult) -> Self {
        let k = |i: usize, j: usize| p.k.as_ref().map(|k| k[(i, j)]);
        let status = match (&p.note, p.ratio) {
            (Some(_), _) => "no-design",
            (None, None) => "no-window",
            (None, Some(r)) if r >= 1.0 => "counterexample",
            _ if p.held < p.runs => "not-held",
            _ => "held",
        };
        CsvRow {
            key: &p.key,
            value: p.value,
            source: &p.source,
            k11: k(0, 0),
            k12: k(0, 1),
            k13: k(0, 2),
            k14: k(0, 3),
            k21: k(1, 0),
            k22: k(1, 1),
            k23: k(1, 2),
            k24: k(1, 3),
            design_bound: p.design_bound,
            bound: p.bound,
            worst_e_p_ss: p.worst_e_p_ss,
            ratio: p.ratio,
            worst_seed: p.worst_seed,
            worst_follower: p.worst_follower.as_deref().unwrap_or(""),
            runs: p.runs,
            held: p.held,
            status,
        }
    }
}

/// Writes the CSV, the JSON and the plot of bound and worst error against the parameter.
pub fn write(dir: &Path, sweep: &GainsSweep) -> Result<(), SweepError> {
    std::fs::create_dir_all(dir).map_err(|e| output_error(dir, e))?;
    let csv = dir.join(CSV);
    let rows = sweep.points.iter().map(CsvRow::from).collect::<Vec<_>>();
    formation_sim::csvio::write_file(&csv, &rows)?;
    super::columnar::write_parquet(&dir.join(PARQUET), &rows)?;
    let json = dir.join(JSON);
    let text = serde_json::to_string_pretty(sweep).map_err(|e| output_error(&json, e))?;
    std::fs::write(&json, text + "\n").map_err(|e| output_error(&json, e))?;
    let files = sweep.points.iter().all(|p| p.key == "gains");
    let key = sweep.points.first().map_or("parameter", |p| p.key.as_str());
    let curve = |label: &str, y: fn(&PointResult) -> Option<f64>| super::plots::Curve {
        label: label.to_string(),
        points: sweep
            .points
            .iter()
            .filter_map(|p| Some((p.value, y(p)?)))
            .collect(),
    };
    let names: Vec<String> = sweep
        .points
        .iter()
        .map(|p| {
            Path::new(&p.source)
                .file_stem()
                .map_or(p.source.clone(), |s| s.to_string_lossy().into_owned())
        })
        .collect();
    super::plots::curves(
        &dir.join(PLOT),
        &format!(
            "{}: certified bound and worst simulated ||e_p|| ({} seeds) against {key}",
            sweep.meta.scenario, sweep.seeds
        ),
        if files { "gains file" } else { key },
        "||e_p|| [m]",
        &[
            curve("certified bound", |p| p.bound),
            curve("worst simulated steady-state ||e_p||", |p| p.worst_e_p_ss),
        ],
        files.then_some(names.as_slice()),
    )?;
    Ok(())
}

/// A table for the terminal.
pub fn text_table(s: &GainsSweep) -> String {
    let e = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.4e}"));
    let mut t = format!(
        "{} ({} plant), {} seeds per point\n  {:<8}{:>10}{:>11}{:>11}{:>12}{:>12}{:>12}{:>8}{:>10}\n",
        s.meta.scenario,
        s.meta.plant,
        s.seeds,
        "key",
        "value",
        "kp",
        "kv",
        "design",
        "bound",
        "worst",
        "ratio",
        "held"
    );
    for p in &s.points {
        t.push_str(&format!(
            "  {:<8}{:>10.4}{:>11}{:>11}{:>12}{:>12}{:>12}{:>8}{:>10}\n",
            p.key,
            p.value,
            p.k.as_ref()
                .map_or("-".into(), |k| format!("{:.4}", k[(0, 0)])),
            p.k.as_ref()
                .map_or("-".into(), |k| format!("{:.4}", k[(0, 2)])),
            e(p.design_bound),
            e(p.bound),
            e(p.worst_e_p_ss),
            p.ratio.map_or("-".into(), |r| format!("{r:.4}")),
            format!("{}/{}", p.held, p.runs),
        ));
        if let Some(n) = &p.note {
            t.push_str(&format!("    no design: {n}\n"));
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_parse_and_span_from_to() {
        let g = Grid::parse("b=5:20:3").unwrap();
        assert_eq!((g.key, g.values()), (GridKey::B, vec![5.0, 12.5, 20.0]));
        assert_eq!(Grid::parse("alpha=0.8:0.8:1").unwrap().values(), vec![0.8]);
        for (bad, needle) in [
            ("q=1:2:3", "KEY `q`"),
            ("b=1:2", "KEY=FROM:TO:N"),
            ("b=2:1:3", "FROM < TO"),
            ("b=1:x:3", "TO `x`"),
            ("b=1:2:0", "at least 1"),
            ("s_max=-1:2:3", "FROM `-1`"),
        ] {
            let e = Grid::parse(bad).unwrap_err().to_string();
            assert!(e.contains(bad) && e.contains(needle), "{e}");
        }
    }

    #[test]
    fn csv_fields_with_commas_quotes_and_newlines_are_quoted() {
        let p = PointResult {
            key: "gains".into(),
            value: 0.0,
            source: "g,1.json".into(),
            k: None,
            design_bound: None,
            bound: Some(0.5),
            worst_e_p_ss: None,
            ratio: None,
            worst_seed: Some(3),
            worst_follower: Some("say \"hi\"\n".into()),
            runs: 1,
            held: 1,
            note: None,
        };
        let text = formation_sim::csvio::to_text(&[CsvRow::from(&p)]).unwrap();
        let line = text.split_once('\n').unwrap().1;
        assert_eq!(
            line,
            "gains,0.0,\"g,1.json\",,,,,,,,,,0.5,,,3,\"say \"\"hi\"\"\n\",1,1,no-window\n"
        );
    }
}
