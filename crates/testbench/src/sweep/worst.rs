//! Worst-case noise: the measurement error delta_e of (25) that drives each follower's
//! steady-state ||e_p|| highest, from the designer's exact peak-to-peak analysis of the sampled
//! loop (`designer::worst_case`, not re-derived here), written as a noise file that
//! `testbench run --noise-in` replays (the format of [`formation_sim::noise::NoiseSource::replay`],
//! written by its [`NoiseWriter`]), and simulated.
//!
//! The admissible error of a follower is the box its scenario noise model can produce, per
//! channel (e_px, e_py, e_vx, e_vy): uniform (lo, hi) -> [lo, hi], symmetric -> [-bound, bound],
//! clipped Gaussian -> [-clip, clip], constant -> [value, value]. The certificate of Theorem 2
//! covers more: every delta with ||delta_p||^2 <= Delta_ep and ||delta_v||^2 <= Delta_ev; on two
//! identical decoupled axes the worst of that set is the worst over the box
//! |delta_i| <= sqrt(Delta / 2) (the corner on the diagonal), which is reported too.
//!
//! The worst noise is aimed at the run's last control step (the end of the steady window). The
//! leader's part of the worst case (rho sum |g|, a leader acceleration of size rho in the worst
//! direction) is computed but not simulated: the scenario's reference decides what the leader
//! does. Robots without a certificate (the leader) get zero noise in the file.

use super::error::SweepError;
use crate::controller::ControllerKind;
use crate::run::{RunOptions, RunOutput, run};
use designer::worst_case::{WorstCase, worst_case};
use formation_sim::error::output_error;
use formation_sim::noise::NoiseWriter;
use formation_sim::plant::PlantKind;
use formation_sim::scenario::Scenario;
use formation_spec::noise::NoiseBox;
use nalgebra::DMatrix;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The file name of the worst-case noise in a study's directory.
pub const NOISE_FILE: &str = "worst_noise.csv";
/// `worst.json`'s followers as a table ([`WorstRow`], [`super::columnar`]).
pub const PARQUET: &str = "worst.parquet";

/// One follower's worst case.
#[derive(Debug, Clone)]
pub struct Case {
    /// Index of the robot in the scenario.
    pub robot: usize,
    pub name: String,
    pub noise_box: NoiseBox,
    /// Over the scenario's box (noise) and ||s^l|| <= rho (leader), at the scenario's control
    /// period.
    pub worst: WorstCase,
    /// Noise-only worst case over the certificate's box, when the spec has noise bounds.
    pub certificate_noise_only: Option<f64>,
    /// The scenario's box lies inside the set the certificate covers.
    pub box_certified: Option<bool>,
}

/// The worst case of every follower that has a certificate spec.
pub fn cases(sc: &Scenario) -> Result<Vec<Case>, SweepError> {
    let mut out = Vec::new();
    for (i, r) in sc.robots.iter().enumerate() {
        let (Some(_), Some(spec)) = (r.leader, r.certify.as_ref()) else {
            continue;
        };
        let k = DMatrix::from_fn(2, 4, |a, b| r.params.k[a][b]);
        let fail = |e: designer::DesignError| SweepError::Designer {
            follower: r.name.clone(),
            source: Box::new(e),
        };
        let h = sc.control_period;
        let bx = r.noise.noise_box();
        let worst = worst_case(&spec.a, &spec.b, &k, h, &bx, spec.rho).map_err(fail)?;
        let certificate_noise_only = match &spec.noise {
            Some(n) => Some(
                worst_case(&spec.a, &spec.b, &k, h, &n.enclosed_box(), 0.0)
                    .map_err(fail)?
                    .noise_only,
            ),
            None => None,
        };
        out.push(Case {
            robot: i,
            name: r.name.clone(),
            noise_box: bx,
            worst,
            certificate_noise_only,
            box_certified: spec.noise.as_ref().map(|n| n.covers_box(&bx)),
        });
    }
    Ok(out)
}

/// The noise of every robot at every control step, `samples[step][robot]`: each case's
/// attaining sequence aimed at the last step, zeros for robots without a case.
pub fn worst_samples(sc: &Scenario, cases: &[Case]) -> Vec<Vec<[f64; 4]>> {
    let steps = sc.steps();
    let mut samples = vec![vec![[0.0; 4]; sc.robots.len()]; steps];
    for c in cases {
        let seq = c.worst.worst_noise(&c.noise_box, steps - 1);
        for (k, d) in seq.into_iter().enumerate() {
            samples[k][c.robot] = d;
        }
    }
    samples
}

/// Writes the samples in the replay format.
pub fn write_noise(path: &Path, samples: &[Vec<[f64; 4]>]) -> Result<(), SweepError> {
    let mut w = NoiseWriter::create(path)?;
    for (k, row) in samples.iter().enumerate() {
        for (i, s) in row.iter().enumerate() {
            w.write(k, i, s)?;
        }
    }
    Ok(w.finish()?)
}

/// One follower's line of the study.
#[derive(Debug, Clone, Serialize)]
pub struct FollowerWorst {
    pub name: String,
    pub noise_lo: [f64; 4],
    pub noise_hi: [f64; 4],
    /// Worst steady ||e_p|| from noise in the scenario's box (m), exact for the linear loop.
    pub noise_only: f64,
    /// rho sum |g|: from a leader acceleration of size rho (m).
    pub leader_only: f64,
    /// noise_only + leader_only (m).
    pub total: f64,
    /// Noise-only worst over everything the certificate's Deltas admit (m).
    pub certificate_noise_only: Option<f64>,
    pub box_certified: Option<bool>,
    /// The certified bound (m), from the run's summary (designer certify).
    pub bound: Option<f64>,
    /// The simulated steady-state ||e_p|| under the worst noise (m).
    pub simulated: Option<f64>,
    /// simulated / bound.
    pub ratio_simulated: Option<f64>,
    /// total / bound: the tightness of the certificate for the scenario's noise.
    pub ratio_total: Option<f64>,
    /// (certificate_noise_only + leader_only) / bound: over all the certificate admits.
    pub ratio_certificate_total: Option<f64>,
    /// A ratio at or above 1: a counterexample to the certificate.
    pub counterexample: bool,
    pub saturated_fraction: Option<f64>,
}

/// One row of `worst.parquet`: a [`FollowerWorst`] flat, its noise box per channel
/// (`noise_lo_px` .. `noise_hi_vy`: e_px, e_py, e_vx, e_vy).
#[derive(Debug, Clone, Serialize)]
pub struct WorstRow<'a> {
    pub name: &'a str,
    pub noise_lo_px: f64,
    pub noise_lo_py: f64,
    pub noise_lo_vx: f64,
    pub noise_lo_vy: f64,
    pub noise_hi_px: f64,
    pub noise_hi_py: f64,
    pub noise_hi_vx: f64,
    pub noise_hi_vy: f64,
    pub noise_only: f64,
    pub leader_only: f64,
    pub total: f64,
    pub certificate_noise_only: Option<f64>,
    pub box_certified: Option<bool>,
    pub bound: Option<f64>,
    pub simulated: Option<f64>,
    pub ratio_simulated: Option<f64>,
    pub ratio_total: Option<f64>,
    pub ratio_certificate_total: Option<f64>,
    pub counterexample: bool,
    pub saturated_fraction: Option<f64>,
}

impl<'a> From<&'a FollowerWorst> for WorstRow<'a> {
    fn from(f: &'a FollowerWorst) -> Self {
        let ([lo_px, lo_py, lo_vx, lo_vy], [hi_px, hi_py, hi_vx, hi_vy]) = (f.noise_lo, f.noise_hi);
        WorstRow {
            name: &f.name,
            noise_lo_px: lo_px,
            noise_lo_py: lo_py,
            noise_lo_vx: lo_vx,
            noise_lo_vy: lo_vy,
            noise_hi_px: hi_px,
            noise_hi_py: hi_py,
            noise_hi_vx: hi_vx,
            noise_hi_vy: hi_vy,
            noise_only: f.noise_only,
            leader_only: f.leader_only,
            total: f.total,
            certificate_noise_only: f.certificate_noise_only,
            box_certified: f.box_certified,
            bound: f.bound,
            simulated: f.simulated,
            ratio_simulated: f.ratio_simulated,
            ratio_total: f.ratio_total,
            ratio_certificate_total: f.ratio_certificate_total,
            counterexample: f.counterexample,
            saturated_fraction: f.saturated_fraction,
        }
    }
}

/// `worst.json`.
#[derive(Debug, Clone, Serialize)]
pub struct WorstStudy {
    pub scenario: String,
    pub plant: PlantKind,
    pub control_period: f64,
    /// The step the noise is aimed at (the run's last).
    pub at_step: usize,
    pub noise_file: String,
    pub followers: Vec<FollowerWorst>,
}

/// Runs the scenario with the noise replayed from `noise_file` (trajectory to `csv` if given).
pub fn simulate(
    sc: &Scenario,
    controller: &ControllerKind,
    plant: Option<PlantKind>,
    noise_file: &Path,
    csv: Option<PathBuf>,
) -> Result<RunOutput, SweepError> {
    let mut opt = RunOptions::new(controller.clone());
    opt.plant = plant;
    opt.noise_in = Some(noise_file.to_path_buf());
    opt.trajectory = csv;
    Ok(run(sc, &opt)?)
}

/// Puts the analysis and the simulation side by side.
pub fn compare(sc: &Scenario, cases: &[Case], out: &RunOutput, noise_file: &Path) -> WorstStudy {
    let followers = cases
        .iter()
        .map(|c| {
            let f = out.summary.followers.iter().find(|f| f.name == c.name);
            let bound = f.and_then(|f| f.bound);
            let simulated = f.and_then(|f| f.e_p_ss);
            let over = |x: Option<f64>| Some(x? / bound?);
            let w = &c.worst;
            let ratio_simulated = over(simulated);
            let ratio_total = over(Some(w.total));
            let ratio_certificate_total = over(c.certificate_noise_only.map(|n| n + w.leader_only));
            FollowerWorst {
                name: c.name.clone(),
                noise_lo: c.noise_box.lo,
                noise_hi: c.noise_box.hi,
                noise_only: w.noise_only,
                leader_only: w.leader_only,
                total: w.total,
                certificate_noise_only: c.certificate_noise_only,
                box_certified: c.box_certified,
                bound,
                simulated,
                ratio_simulated,
                ratio_total,
                ratio_certificate_total,
                counterexample: [ratio_simulated, ratio_total, ratio_certificate_total]
                    .iter()
                    .any(|r| r.is_some_and(|r| r >= 1.0)),
                saturated_fraction: f.map(|f| f.saturated_fraction),
            }
        })
        .collect();
    WorstStudy {
        scenario: sc.name.clone(),
        plant: out.summary.meta.plant,
        control_period: sc.control_period,
        at_step: sc.steps() - 1,
        noise_file: noise_file.display().to_string(),
        followers,
    }
}

/// The whole study into `dir`: `worst_noise.csv` (replayable by `testbench run --noise-in`) and
/// `worst.json`.
pub fn study(
    sc: &Scenario,
    controller: &ControllerKind,
    plant: Option<PlantKind>,
    dir: &Path,
) -> Result<WorstStudy, SweepError> {
    std::fs::create_dir_all(dir).map_err(|e| output_error(dir, e))?;
    study_in(sc, controller, plant, dir, dir)
}

/// [`study`] into the existing folder `dir`, whose files will be moved to `shown` (what
/// `worst.json` names as the noise file), as [`crate::staging::Staged`] does.
pub fn study_in(
    sc: &Scenario,
    controller: &ControllerKind,
    plant: Option<PlantKind>,
    dir: &Path,
    shown: &Path,
) -> Result<WorstStudy, SweepError> {
    let cs = cases(sc)?;
    let noise_file = dir.join(NOISE_FILE);
    write_noise(&noise_file, &worst_samples(sc, &cs))?;
    let out = simulate(sc, controller, plant, &noise_file, None)?;
    let s = compare(sc, &cs, &out, &shown.join(NOISE_FILE));
    let path = dir.join("worst.json");
    let text = serde_json::to_string_pretty(&s).map_err(|e| output_error(&path, e))?;
    std::fs::write(&path, text + "\n").map_err(|e| output_error(&path, e))?;
    let rows: Vec<WorstRow> = s.followers.iter().map(WorstRow::from).collect();
    super::columnar::write_parquet(&dir.join(PARQUET), &rows)?;
    Ok(s)
}

/// A table for the terminal.
pub fn text_table(s: &WorstStudy) -> String {
    let e = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.4e}"));
    let r = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.4}"));
    let mut t = format!(
        "{} ({} plant), worst noise aimed at step {} (h = {} s)\n  {:<12}{:>12}{:>12}{:>12}{:>12}{:>12}{:>10}{:>10}\n",
        s.scenario,
        s.plant,
        s.at_step,
        s.control_period,
        "follower",
        "noise [m]",
        "simulated",
        "leader",
        "total",
        "bound",
        "sim/bnd",
        "tot/bnd"
    );
    for f in &s.followers {
        t.push_str(&format!(
            "  {:<12}{:>12}{:>12}{:>12}{:>12}{:>12}{:>10}{:>10}{}\n",
            f.name,
            e(Some(f.noise_only)),
            e(f.simulated),
            e(Some(f.leader_only)),
            e(Some(f.total)),
            e(f.bound),
            r(f.ratio_simulated),
            r(f.ratio_total),
            if f.counterexample {
                "  COUNTEREXAMPLE"
            } else {
                ""
            }
        ));
    }
    t
}
