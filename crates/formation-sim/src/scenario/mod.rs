//! The scenario file (`models/*.toml`) read into a validated [`Scenario`].
//!
//! Every key is checked here, once; a bad value is an error that names the file, the key and
//! the value ([`SimError::Invalid`]), an unknown or mistyped key is the TOML parser's error with
//! its line. The keys are listed in docs/testbench.md.

//!
//! By job: `raw` (the tables as read), `ranges` (the physical ranges), `tagged` (the
//! reference and noise tables by their `kind`), `graph` (who follows whom), `robots` (each
//! robot's state, gains and noise), `body` (bodies and the torque rule), `certify` (the
//! certificate policy), `hash` (the content hash).

mod body;
mod certify;
mod graph;
mod hash;
mod named;
mod ranges;
mod raw;
mod robots;
mod tagged;

use formation_spec::body::{Body, TorqueLimit};
pub use hash::sha256_hex;
pub use named::{FileKind, NamedFile};
pub use ranges::{
    MAX_ACCEL, MAX_ANGLE, MAX_CONTROL_PERIOD, MAX_NOISE, MAX_POSITION, MAX_RATE, MAX_SPEED,
    MAX_STEPS, PHYSICS_STEP,
};

use crate::error::SimError;
use crate::noise::ChannelNoise;
use crate::plant::PlantKind;
use crate::reference::Reference;
use certify::resolve_certify;
use hash::content_hash;
use ranges::PhysicalRange;
use raw::RawScenario;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use tagged::raw_reference;
use tagged::reference;

/// Initial pose and speed of a robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialState {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub v: f64,
}

/// One robot of the scenario.
#[derive(Debug, Clone)]
pub struct Robot {
    pub name: String,
    /// The robot's name as a file name (output-guard's slug, unique within the scenario by its
    /// collision rule): what its figures are called (`STEM_error_norm.png`). Never a path.
    pub file_stem: String,
    /// Index of the robot it follows; None: it tracks the scenario's reference (a leader).
    pub leader: Option<usize>,
    pub init: InitialState,
    /// The body (formation-spec's one [`Body`]; its `tau_max` is the resolved limit's).
    pub body: Body,
    /// The wheel-torque limit the plant enforces, resolved from `tau_max` or `accel_limit`.
    pub torque: TorqueLimit,
    /// The FMU parameters: K, d(t), v_min, u_max, a_max, omega_max.
    pub params: formation_law::Params,
    pub noise: ChannelNoise,
    /// The design spec whose certify mode gives this follower's bound (followers only).
    pub certify: Option<formation_spec::Spec>,
}

impl Robot {
    /// rho that this follower's certificate assumes for its leader (Assumption 2).
    pub fn rho(&self) -> Option<f64> {
        self.certify.as_ref().map(|s| s.rho)
    }
}

/// The paper's own figures for a scenario, shown beside the measured ones in the report.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperFigures {
    /// The bound the paper states (m).
    pub bound: Option<f64>,
    /// The steady-state ||e_p|| the paper reports from its simulation (m).
    pub e_p_ss: Option<f64>,
    /// Where the numbers come from and what docs/paper.md says about them.
    pub note: Option<String>,
}

/// A validated scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The file it came from (for messages) and its folder (for relative paths).
    pub file: String,
    pub dir: PathBuf,
    pub name: String,
    /// The scenario's name as a file name (output-guard's slug): the default output folders
    /// `run/STEM`, `sweep/STEM`, ... Never a path.
    pub file_stem: String,
    pub description: String,
    pub seed: u64,
    pub duration: f64,
    pub physics_step: f64,
    pub control_period: f64,
    pub plant: PlantKind,
    /// A follower counts as settled from this time on (s).
    pub steady_from: f64,
    /// Robots closer than this (m) are candidate pairs of the smallest-distance query.
    pub proximity: f64,
    pub reference: Reference,
    pub robots: Vec<Robot>,
    pub paper: Option<PaperFigures>,
    /// SHA-256 (hex) of what the scenario was read from: its TOML text and every file it
    /// names (path as written, then bytes), so a sweep's shards can prove they ran one input.
    pub content_sha256: String,
    /// The files the scenario names beside it (design specs, gains files), with their keys.
    pub named_files: Vec<NamedFile>,
}

impl Scenario {
    /// Number of control steps.
    pub fn steps(&self) -> usize {
        (self.duration / self.control_period).round() as usize
    }
    /// Physics steps per control period.
    pub fn substeps(&self) -> usize {
        (self.control_period / self.physics_step).round() as usize
    }
    /// Indices of the robots that follow robot `i`.
    pub fn followers_of(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        (0..self.robots.len()).filter(move |&j| self.robots[j].leader == Some(i))
    }

    /// The rho robot `i`'s followers are certified for: the smallest (the bound its realized
    /// acceleration is checked against, and its FMU's u_max); None when it leads no certified
    /// follower. (While the scenario is parsed, `followers_rho` below answers the same from the
    /// raw tables and also names the follower.)
    pub fn followers_rho(&self, i: usize) -> Option<f64> {
        self.followers_of(i)
            .filter_map(|j| self.robots[j].rho())
            .reduce(f64::min)
    }
}

/// The scenario's value checks, naming the scenario file (the designer's one home of the rules:
/// finite, > 0, >= 0, the 2 x 4 K), with the testbench's physical ranges beside them.
type Checker<'a> = formation_spec::check::Checker<'a, SimError>;

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn from_file(path: &Path) -> Result<Scenario, SimError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| SimError::parse(&file, "cannot read the scenario: ", e))?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Scenario::from_toml_str(&text, &file, &dir)
    }

    /// Parses and validates scenario TOML; `file` names it in errors, `dir` anchors paths.
    pub fn from_toml_str(text: &str, file: &str, dir: &Path) -> Result<Scenario, SimError> {
        let c = Checker::new(file);
        let mut raw: RawScenario = toml::from_str(text).map_err(|e| parse_error(&c, e))?;
        if raw.seed < 0 {
            return Err(c.err("seed", raw.seed, "must be a non-negative integer"));
        }
        let duration = c.positive("duration", raw.duration)?;
        let (lo, hi) = PHYSICS_STEP;
        let physics_step = c.within(
            "physics_step",
            raw.physics_step.unwrap_or(1e-3),
            lo,
            hi,
            "s",
        )?;
        let control_period = c.positive("control_period", raw.control_period.unwrap_or(1e-2))?;
        if control_period > MAX_CONTROL_PERIOD {
            return Err(c.err(
                "control_period",
                control_period,
                &format!("must be <= {MAX_CONTROL_PERIOD} s (the FMU samples at 1 Hz or faster)"),
            ));
        }
        let ratio = control_period / physics_step;
        if ratio < 1.0 - 1e-9 || (ratio - ratio.round()).abs() > 1e-9 * ratio {
            return Err(c.err(
                "control_period",
                control_period,
                &format!("must be a whole multiple of physics_step = {physics_step}"),
            ));
        }
        if duration < control_period {
            return Err(c.err(
                "duration",
                duration,
                &format!("must be at least one control period (control_period = {control_period})"),
            ));
        }
        if duration / control_period > MAX_STEPS {
            return Err(c.err(
                "duration",
                duration,
                &format!(
                    "is more than {MAX_STEPS:e} control periods (control_period = {control_period})"
                ),
            ));
        }
        let plant_name = raw.plant.as_deref().unwrap_or("rapier");
        let Ok(plant) = plant_name.parse::<PlantKind>() else {
            return Err(c.err(
                "plant",
                format!("\"{plant_name}\""),
                "must be \"rapier\" or \"unicycle\"",
            ));
        };
        let steady_from =
            c.non_negative("steady_from", raw.steady_from.unwrap_or(duration / 2.0))?;
        if steady_from >= duration {
            return Err(c.err(
                "steady_from",
                steady_from,
                &format!("must be before the end of the run (duration = {duration})"),
            ));
        }
        let proximity = c.position(
            "proximity",
            c.positive("proximity", raw.proximity.unwrap_or(1.0))?,
        )?;
        let reference = reference(&c, &raw_reference(&c, &raw.reference)?)?;
        let named_files = named::named_files(&raw);
        let spec_files = resolve_certify(&c, &mut raw, control_period, dir)?;
        let robots = robots::robots(&c, &raw, control_period, dir)?;
        let content_sha256 = content_hash(&c, text, &spec_files, &named_files, dir)?;
        let name = raw.name.clone().unwrap_or_else(|| {
            Path::new(file)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scenario".into())
        });
        if let Some(why) = output_guard::name_problem(&name) {
            return Err(c.err(
                "name",
                format!("{name:?}"),
                &format!("cannot be a name: {why}"),
            ));
        }
        Ok(Scenario {
            file: file.to_string(),
            dir: dir.to_path_buf(),
            file_stem: output_guard::slug(&name),
            name,
            description: raw.description.unwrap_or_default(),
            seed: raw.seed as u64,
            duration,
            physics_step,
            control_period,
            plant,
            steady_from,
            proximity,
            reference,
            robots,
            paper: raw.paper,
            content_sha256,
            named_files,
        })
    }
}

/// A TOML error of the whole scenario. A required top-level key that is missing is the whole
/// document's error, which TOML shows at line 1 (often a comment): it is named as the key
/// instead, with where it goes. Every other error keeps TOML's message, line and excerpt.
fn parse_error(c: &Checker, e: toml::de::Error) -> SimError {
    let top_level = e.span().is_none_or(|s| s.start == 0);
    let field = e
        .message()
        .strip_prefix("missing field `")
        .and_then(|m| m.strip_suffix('`'));
    match field {
        Some(key) if top_level => c.err(
            key,
            "(absent)",
            "a required top-level key: write it above the first [table]",
        ),
        _ => SimError::parse(c.origin(), "", e),
    }
}

#[cfg(test)]
mod tests;
