//! The scenario file (`models/*.toml`) read into a validated [`Scenario`].
//!
//! Every key is checked here, once; a bad value is an error that names the file, the key and
//! the value ([`SimError::Invalid`]), an unknown or mistyped key is the TOML parser's error with
//! its line. The keys are listed in docs/testbench.md.

use crate::error::SimError;
use crate::noise::{ChannelNoise, NoiseModel};
use crate::reference::Reference;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Which plant integrates the robots.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlantKind {
    /// rapier2d differential-drive rigid bodies (the default).
    Rapier,
    /// Model (1) integrated with RK4, commands held over each control period.
    Unicycle,
}

impl PlantKind {
    /// The plant named `rapier` or `unicycle` (scenario key `plant`, option `--plant`).
    pub fn from_name(name: &str) -> Option<PlantKind> {
        match name {
            "rapier" => Some(PlantKind::Rapier),
            "unicycle" => Some(PlantKind::Unicycle),
            _ => None,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            PlantKind::Rapier => "rapier",
            PlantKind::Unicycle => "unicycle",
        }
    }
}

/// Initial pose and speed of a robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialState {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub v: f64,
}

/// Where a robot's wheel-torque limit came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitSource {
    /// `tau_max` derived so that the largest longitudinal acceleration is `accel_limit`.
    FromAccel,
    /// `tau_max` given; `accel_limit` is the one it implies.
    FromTorque,
}

/// Geometry, mass, wheels and limits of a differential-drive robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Footprint (a rectangle) length along the heading and width (m).
    pub length: f64,
    pub width: f64,
    pub mass: f64,
    pub wheel_radius: f64,
    /// Distance between the wheels (m); wheels at +-track/2 from the centre.
    pub track: f64,
    /// Lateral friction coefficient mu: the no-side-slip impulse is at most mu m g dt a step.
    pub lateral_friction: f64,
    /// Wheel torque limit |tau| <= tau_max (N m), per wheel.
    pub tau_max: f64,
    /// Largest longitudinal acceleration, 2 tau_max / (m r_w) (m/s^2).
    pub accel_limit: f64,
    pub limit_source: LimitSource,
    /// Inner loop: speed-error gain k_v and yaw-rate bandwidth k_omega (1/s).
    pub k_v: f64,
    pub k_omega: f64,
    /// The operating speed range the pre-flight actuator check assumes (m/s; the designer's
    /// `body.speed_min`, default v_min, and `body.speed_max`); the plant does not use them.
    pub speed_min: Option<f64>,
    pub speed_max: Option<f64>,
}

impl Body {
    /// Largest longitudinal force of one wheel (N).
    pub fn wheel_force_max(&self) -> f64 {
        self.tau_max / self.wheel_radius
    }
    /// Yaw inertia of the uniform rectangular footprint, m (L^2 + W^2) / 12.
    pub fn inertia(&self) -> f64 {
        self.mass * (self.length * self.length + self.width * self.width) / 12.0
    }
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
    pub body: Body,
    /// The FMU parameters: K, d(t), v_min, u_max, a_max, omega_max.
    pub params: formation_law::Params,
    pub noise: ChannelNoise,
    /// The design spec whose certify mode gives this follower's bound (followers only).
    pub certify: Option<designer::Spec>,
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
    /// SHA-256 (hex) of what the scenario was read from: its TOML text and every gains file it
    /// names (path as written, then bytes), so a sweep's shards can prove they ran one input.
    pub content_sha256: String,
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

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: Option<String>,
    description: Option<String>,
    seed: i64,
    duration: f64,
    physics_step: Option<f64>,
    control_period: Option<f64>,
    plant: Option<String>,
    steady_from: Option<f64>,
    proximity: Option<f64>,
    reference: toml::Table,
    /// `certify` as written: a table of designer keys, or the path of a `*.design.toml`.
    #[serde(rename = "certify")]
    certify_given: Option<toml::Value>,
    /// `certify` as a table (read from its file when it is a path): [`resolve_certify`].
    #[serde(skip)]
    certify: Option<toml::Table>,
    /// The spec file `certify` names, when it is a path (errors name it).
    #[serde(skip)]
    certify_file: Option<String>,
    body: Option<RawBody>,
    paper: Option<PaperFigures>,
    robots: Vec<RawRobot>,
}

/// `[reference]`: its `kind` selects the variant ([`raw_reference`]); serde refuses an unknown
/// kind, a missing key and a key the kind does not use, naming it. The values are checked in
/// [`reference`]. Deserialized externally tagged (`{kind: {keys}}`): an internally tagged enum
/// buffers its fields and its errors lose the key (`invalid type ...` at `[reference]`).
#[derive(Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
enum RawReference {
    Circle {
        center: [f64; 2],
        radius: f64,
        rate: f64,
        #[serde(default)]
        phase: f64,
    },
    Ramp {
        start: [f64; 2],
        velocity: [f64; 2],
    },
    FigureEight {
        center: [f64; 2],
        a: f64,
        b: f64,
        rate: f64,
    },
    Waypoints {
        points: Vec<[f64; 2]>,
        speed: f64,
    },
}

/// A `[body]` table (the scenario's defaults and each robot's): the designer's reader, so the
/// actuator check and the plant read the same keys.
use designer::actuators::RawBody;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRobot {
    name: String,
    leader: Option<String>,
    x: f64,
    y: f64,
    theta: f64,
    v: f64,
    #[serde(rename = "K")]
    k: Option<Vec<Vec<f64>>>,
    /// A designer result (`designer design ... -o gains.json`), relative to the scenario.
    gains: Option<String>,
    d0: Option<[f64; 2]>,
    df: Option<[f64; 2]>,
    lambda_d: Option<f64>,
    u_max: Option<f64>,
    body: Option<RawBody>,
    noise: Option<RawChannels>,
    /// As [`RawScenario::certify_given`]: the robot's keys over the scenario's, or its own spec
    /// file.
    #[serde(rename = "certify")]
    certify_given: Option<toml::Value>,
    #[serde(skip)]
    certify: Option<toml::Table>,
    #[serde(skip)]
    certify_file: Option<String>,
}

/// A robot's `noise`: each channel a table whose `kind` selects a [`RawNoise`] (read as the
/// reference is, externally tagged, by [`tagged`]).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawChannels {
    pos: Option<toml::Table>,
    vel: Option<toml::Table>,
}

/// One channel's `{ kind = ..., keys }`, deserialized externally tagged (`{kind: {keys}}`) so
/// that serde's errors keep the key (the internally tagged [`NoiseModel`] buffers its fields and
/// loses it). `none` is a struct variant: it reads `{ none = {} }`.
#[derive(Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
enum RawNoise {
    None {},
    Uniform { lo: f64, hi: f64 },
    Symmetric { bound: f64 },
    Gaussian { sigma: f64, clip: f64 },
    Constant { value: [f64; 2] },
}

impl From<RawNoise> for NoiseModel {
    fn from(n: RawNoise) -> NoiseModel {
        match n {
            RawNoise::None {} => NoiseModel::None,
            RawNoise::Uniform { lo, hi } => NoiseModel::Uniform { lo, hi },
            RawNoise::Symmetric { bound } => NoiseModel::Symmetric { bound },
            RawNoise::Gaussian { sigma, clip } => NoiseModel::Gaussian { sigma, clip },
            RawNoise::Constant { value } => NoiseModel::Constant { value },
        }
    }
}

/// The scenario's value checks, naming the scenario file (the designer's one home of the rules:
/// finite, > 0, >= 0, the 2 x 4 K), with the testbench's physical ranges beside them.
type Checker<'a> = designer::check::Checker<'a, SimError>;

/// The physical ranges of a scenario's values.
trait PhysicalRange {
    fn position(&self, key: &str, v: f64) -> Result<f64, SimError>;
    fn position_pair(&self, key: &str, v: [f64; 2]) -> Result<[f64; 2], SimError>;
    fn speed(&self, key: &str, v: f64) -> Result<f64, SimError>;
    fn accel(&self, key: &str, v: f64) -> Result<f64, SimError>;
    fn within(&self, key: &str, v: f64, lo: f64, hi: f64, what: &str) -> Result<f64, SimError>;
}

impl PhysicalRange for Checker<'_> {
    /// A position or length (m): finite and |v| <= [`MAX_POSITION`].
    fn position(&self, key: &str, v: f64) -> Result<f64, SimError> {
        if self.finite(key, v)?.abs() <= MAX_POSITION {
            Ok(v)
        } else {
            Err(self.err(
                key,
                format!("{v:?}"),
                &format!("is not a physical position: |value| must be <= {MAX_POSITION:e} m"),
            ))
        }
    }
    fn position_pair(&self, key: &str, v: [f64; 2]) -> Result<[f64; 2], SimError> {
        self.position(&format!("{key}[0]"), v[0])?;
        self.position(&format!("{key}[1]"), v[1])?;
        Ok(v)
    }
    /// An acceleration bound (m/s^2): finite, > 0 and <= [`MAX_ACCEL`].
    fn accel(&self, key: &str, v: f64) -> Result<f64, SimError> {
        if self.positive(key, v)? <= MAX_ACCEL {
            Ok(v)
        } else {
            Err(self.err(
                key,
                format!("{v:?}"),
                &format!("is not a robot's acceleration: it must be <= {MAX_ACCEL:e} m/s^2"),
            ))
        }
    }
    /// `v` finite and in `[lo, hi]`; `what` says what the range is (with its unit).
    fn within(&self, key: &str, v: f64, lo: f64, hi: f64, what: &str) -> Result<f64, SimError> {
        if (lo..=hi).contains(&self.finite(key, v)?) {
            Ok(v)
        } else {
            Err(self.err(
                key,
                format!("{v:?}"),
                &format!("must lie in [{lo:e}, {hi:e}] {what}"),
            ))
        }
    }
    /// A speed (m/s): finite and |v| <= [`MAX_SPEED`].
    fn speed(&self, key: &str, v: f64) -> Result<f64, SimError> {
        if self.finite(key, v)?.abs() <= MAX_SPEED {
            Ok(v)
        } else {
            Err(self.err(
                key,
                format!("{v:?}"),
                &format!("is not a robot's speed: |value| must be <= {MAX_SPEED:e} m/s"),
            ))
        }
    }
}

/// Largest |position| or length a scenario may give (m). The errors e_p are differences of
/// positions: at |p| = 1e6 m their rounding is ulp(1e6) = 1.2e-10 m, still 6 orders below the
/// smallest bound of interest (Example 2's noise, 8e-4 m); 1e308 m would make every e_p noise.
pub const MAX_POSITION: f64 = 1e6;
/// Largest |speed| a scenario may give (m/s): 1 km/s is far beyond a wheeled robot, and keeps a
/// run's travel (speed x duration) within [`MAX_POSITION`] for runs up to 1000 s.
pub const MAX_SPEED: f64 = 1e3;
/// Largest acceleration bound a scenario may give or imply (m/s^2: `u_max`, `accel_limit`, the
/// `rho` a leader's u_max comes from): 100 g, the designer's top of u_max and accel_limit.
pub const MAX_ACCEL: f64 = 1e3;
/// The physics step's range (s): below 1e-5 s a run of minutes is 10^7 rapier steps per robot;
/// above 0.1 s the inner servo loops and the contacts are not resolved.
pub const PHYSICS_STEP: (f64, f64) = (1e-5, 0.1);
/// Largest control period (s), the designer's: the FMU samples at 1 Hz or faster.
pub const MAX_CONTROL_PERIOD: f64 = 1.0;
/// Largest |heading| (rad): beyond 1e6 rad an f64 angle keeps less than 1e-10 rad of precision.
pub const MAX_ANGLE: f64 = 1e6;
/// Largest formation-offset rate lambda_d (1/s), the designer's top of lambda.
pub const MAX_RATE: f64 = 1e3;
/// Largest measurement noise (its bound, sigma, clip or constant): 10 m on a position, 100 m/s
/// on a velocity; a sensor that errs by more measures nothing.
pub const MAX_NOISE: (f64, f64) = (10.0, 100.0);

/// Most control periods a run may have (duration / control_period): a run keeps a few f64
/// per robot and period (metrics, series), so 1e8 periods (11.6 days at h = 0.01 s) is the
/// most that fits in memory; more is refused at load, not found out by an allocation failure.
pub const MAX_STEPS: f64 = 1e8;

/// Built-in robot and the wheel rule a_long,max = 2 tau_max / (m r_w): the designer's (one
/// home, so the actuator check and the plant agree).
use designer::actuators::{DEFAULT_BODY, accel_for_tau_max, tau_max_for_accel};

fn default_of(key: &str) -> f64 {
    DEFAULT_BODY
        .iter()
        .find(|(k, _)| *k == key)
        .map(|(_, v)| *v)
        .expect("every body key with a default is listed")
}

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
        let Some(plant) = PlantKind::from_name(plant_name) else {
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
        let spec_files = resolve_certify(&c, &mut raw, control_period, dir)?;
        let robots = robots(&c, &raw, control_period, dir)?;
        let content_sha256 = content_hash(&c, text, &raw, &spec_files, dir)?;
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

/// SHA-256 (hex) of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// A design spec a `certify` names by path: the path as written and the file's text.
struct SpecFile {
    given: String,
    text: String,
}

/// Every `certify` that is a path (the scenario's, then each robot's) read into its table, so
/// that the certificate policy sees tables only. A path is relative to the scenario; the file is
/// a design spec ([`designer::input::read_input`]: a regular file of bounded size) whose
/// `control_period`, when it names one, must be the scenario's (the certificate holds at one
/// period). A value that is neither a table nor a string is refused.
fn resolve_certify(
    c: &Checker,
    raw: &mut RawScenario,
    control_period: f64,
    dir: &Path,
) -> Result<Vec<SpecFile>, SimError> {
    let mut files = Vec::new();
    let mut one = |key: &str, given: Option<toml::Value>| -> Result<_, SimError> {
        let Some(given) = given else {
            return Ok((None, None));
        };
        let path = match given {
            toml::Value::Table(t) => return Ok((Some(t), None)),
            toml::Value::String(path) => path,
            other => {
                return Err(c.err(
                    key,
                    other,
                    "must be a table of designer keys or the path of a *.design.toml",
                ));
            }
        };
        let file = dir.join(&path);
        let shown = format!("\"{path}\"");
        let text = designer::input::read_input(&file, "design spec")
            .map_err(|e| c.err(key, &shown, &e.to_string()))?;
        let table: toml::Table = text
            .parse()
            .map_err(|e| SimError::parse(file.display().to_string(), "", e))?;
        let spec_period = table.get("control_period").and_then(|v| match v {
            toml::Value::Float(x) => Some(*x),
            toml::Value::Integer(n) => Some(*n as f64),
            _ => None,
        });
        if let Some(h) = spec_period
            && (h - control_period).abs() > 1e-9 * control_period
        {
            return Err(c.err(
                key,
                &shown,
                &format!(
                    "the spec's control_period = {h} s differs from the scenario's \
                     control_period = {control_period} s: the certificate holds at the spec's \
                     period only, so run at it (or design for this one)"
                ),
            ));
        }
        files.push(SpecFile { given: path, text });
        Ok((Some(table), Some(file.display().to_string())))
    };
    (raw.certify, raw.certify_file) = one("certify", raw.certify_given.take())?;
    for (i, r) in raw.robots.iter_mut().enumerate() {
        (r.certify, r.certify_file) = one(&format!("robots[{i}].certify"), r.certify_given.take())?;
    }
    Ok(files)
}

/// [`Scenario::content_sha256`]: the text, then per robot with a gains file its path as written
/// and the file's bytes, then each design spec a `certify` names by path (each length-prefixed,
/// so no two inputs hash alike by concatenation).
fn content_hash(
    c: &Checker,
    text: &str,
    raw: &RawScenario,
    spec_files: &[SpecFile],
    dir: &Path,
) -> Result<String, SimError> {
    let mut all = Vec::new();
    let mut part = |bytes: &[u8]| {
        all.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
        all.extend_from_slice(bytes);
    };
    part(text.as_bytes());
    for f in spec_files {
        part(f.given.as_bytes());
        part(f.text.as_bytes());
    }
    for (i, r) in raw.robots.iter().enumerate() {
        if let Some(g) = &r.gains {
            let bytes = std::fs::read(dir.join(g)).map_err(|e| {
                c.err(
                    &format!("robots[{i}].gains"),
                    format!("\"{g}\""),
                    &format!("cannot read: {e}"),
                )
            })?;
            part(g.as_bytes());
            part(&bytes);
        }
    }
    Ok(sha256_hex(&all))
}

/// `[reference]` as the variant its `kind` names; errors name `reference`, the key and value.
fn raw_reference(c: &Checker, t: &toml::Table) -> Result<RawReference, SimError> {
    tagged(c, "reference", t)
}

/// The table `t` at `key` (`reference`, `robots[1].noise.pos`) read as the enum variant its
/// `kind` names: `{kind = k, keys}` becomes `{k: {keys}}`, externally tagged, so that serde's
/// error names the key and value (`invalid type: string "zz", expected f64 for key `lo``);
/// the message is prefixed with `[key] (kind = "k")`.
fn tagged<T: serde::de::DeserializeOwned>(
    c: &Checker,
    key: &str,
    t: &toml::Table,
) -> Result<T, SimError> {
    let mut keys = t.clone();
    let kind = match keys.remove("kind") {
        Some(toml::Value::String(k)) => k,
        Some(other) => return Err(c.err(&format!("{key}.kind"), other, "must be a string")),
        None => return Err(c.err(&format!("{key}.kind"), "(absent)", "names the variant")),
    };
    let tagged = toml::Table::from_iter([(kind.clone(), toml::Value::Table(keys))]);
    toml::Value::Table(tagged).try_into().map_err(|e| {
        SimError::parse(
            c.origin(),
            format!("[{key}] (kind = \"{kind}\"): "),
            crate::error::OneLine(e),
        )
    })
}

/// The reference with its values checked (finite, positive where a length or speed).
fn reference(c: &Checker, r: &RawReference) -> Result<Reference, SimError> {
    let pair = |key: &str, v: [f64; 2]| c.position_pair(&format!("reference.{key}"), v);
    Ok(match r {
        RawReference::Circle {
            center,
            radius,
            rate,
            phase,
        } => {
            let radius =
                c.position("reference.radius", c.positive("reference.radius", *radius)?)?;
            Reference::Circle {
                center: pair("center", *center)?,
                radius,
                rate: rate_for_speed(c, *rate, radius)?,
                phase: c.within("reference.phase", *phase, -MAX_ANGLE, MAX_ANGLE, "rad")?,
            }
        }
        RawReference::Ramp { start, velocity } => Reference::Ramp {
            start: pair("start", *start)?,
            velocity: [
                c.speed("reference.velocity[0]", velocity[0])?,
                c.speed("reference.velocity[1]", velocity[1])?,
            ],
        },
        RawReference::FigureEight { center, a, b, rate } => {
            let a = c.position("reference.a", c.positive("reference.a", *a)?)?;
            let b = c.position("reference.b", c.positive("reference.b", *b)?)?;
            Reference::FigureEight {
                center: pair("center", *center)?,
                a,
                b,
                rate: rate_for_speed(c, *rate, a.hypot(b))?,
            }
        }
        RawReference::Waypoints { points, speed } => {
            if points.len() < 2 {
                return Err(c.err(
                    "reference.points",
                    format!("{} point(s)", points.len()),
                    "needs at least two points",
                ));
            }
            for (i, p) in points.iter().enumerate() {
                c.position_pair(&format!("reference.points[{i}]"), *p)?;
            }
            Reference::Waypoints {
                points: points.clone(),
                speed: c.speed("reference.speed", c.positive("reference.speed", *speed)?)?,
            }
        }
    })
}

/// `reference.rate` (rad/s) of a path whose speed is at most |rate| * `reach` (m): finite, and
/// the speed within [`MAX_SPEED`].
fn rate_for_speed(c: &Checker, rate: f64, reach: f64) -> Result<f64, SimError> {
    if c.finite("reference.rate", rate)?.abs() * reach <= MAX_SPEED {
        Ok(rate)
    } else {
        Err(c.err(
            "reference.rate",
            format!("{rate:?}"),
            &format!(
                "the reference would move at up to {:e} m/s (|rate| x {reach} m), more than \
                 {MAX_SPEED:e} m/s",
                rate.abs() * reach
            ),
        ))
    }
}

/// A channel's noise model with its values checked (finite; hi >= lo; bounds >= 0).
fn noise_model(c: &Checker, key: &str, t: Option<&toml::Table>) -> Result<NoiseModel, SimError> {
    let Some(t) = t else {
        return Ok(NoiseModel::None);
    };
    let n: NoiseModel = tagged::<RawNoise>(c, key, t)?.into();
    // An error of a position (m) or of a velocity (m/s): the same physical limits as they.
    let num = |k: &str, v: f64| {
        let (max, unit) = if key.ends_with(".vel") {
            (MAX_NOISE.1, "m/s (MAX_NOISE)")
        } else {
            (MAX_NOISE.0, "m (MAX_NOISE)")
        };
        c.within(&format!("{key}.{k}"), v, -max, max, unit)
    };
    let non_negative = |k: &str, v: f64| {
        num(k, v)?;
        c.non_negative(&format!("{key}.{k}"), v)
    };
    match n {
        NoiseModel::None => {}
        NoiseModel::Uniform { lo, hi } => {
            let (lo, hi) = (num("lo", lo)?, num("hi", hi)?);
            if hi < lo {
                return Err(c.err(&format!("{key}.hi"), hi, &format!("must be >= lo = {lo}")));
            }
        }
        NoiseModel::Symmetric { bound } => {
            non_negative("bound", bound)?;
        }
        NoiseModel::Gaussian { sigma, clip } => {
            non_negative("sigma", sigma)?;
            non_negative("clip", clip)?;
        }
        NoiseModel::Constant { value } => {
            num("value[0]", value[0])?;
            num("value[1]", value[1])?;
        }
    }
    Ok(n)
}

/// Merges the robot's body table over the scenario's `[body]` defaults.
fn merged(robot: &Option<RawBody>, defaults: &Option<RawBody>) -> RawBody {
    let r = robot.clone().unwrap_or_default();
    let d = defaults.clone().unwrap_or_default();
    RawBody {
        length: r.length.or(d.length),
        width: r.width.or(d.width),
        mass: r.mass.or(d.mass),
        wheel_radius: r.wheel_radius.or(d.wheel_radius),
        track: r.track.or(d.track),
        lateral_friction: r.lateral_friction.or(d.lateral_friction),
        accel_limit: r.accel_limit.or(d.accel_limit),
        tau_max: r.tau_max.or(d.tau_max),
        omega_max: r.omega_max.or(d.omega_max),
        k_v: r.k_v.or(d.k_v),
        k_omega: r.k_omega.or(d.k_omega),
        v_min: r.v_min.or(d.v_min),
        speed_min: r.speed_min.or(d.speed_min),
        speed_max: r.speed_max.or(d.speed_max),
    }
}

/// The robots of a scenario: the TOML validated ([`leader_indices`], [`robot_gain`], the
/// formation offsets, [`robot_noise`]), the certificate policy ([`certify_specs`],
/// `check_noise_certified`) and the physics policy ([`leader_u_max`]: u_max from the followers'
/// rho; [`robot_body`]: tau_max from accel_limit, a_max, the servo check).
fn robots(
    c: &Checker,
    raw: &RawScenario,
    control_period: f64,
    dir: &Path,
) -> Result<Vec<Robot>, SimError> {
    let leaders = leader_indices(c, raw)?;
    // Certify specs first: a leader's u_max is the rho its followers assume.
    let certify = certify_specs(c, raw, &leaders, control_period)?;
    let mut out = Vec::with_capacity(leaders.len());
    let mut stems = output_guard::Slugs::new();
    for (i, r) in raw.robots.iter().enumerate() {
        let key = |k: &str| format!("robots[{i}].{k}");
        let init = InitialState {
            x: c.position(&key("x"), r.x)?,
            y: c.position(&key("y"), r.y)?,
            theta: c.within(&key("theta"), r.theta, -MAX_ANGLE, MAX_ANGLE, "rad")?,
            v: c.speed(&key("v"), r.v)?,
        };
        let k = robot_gain(c, i, r, dir)?;
        let d0 = c.position_pair(&key("d0"), r.d0.unwrap_or([0.0, 0.0]))?;
        let df = c.position_pair(&key("df"), r.df.unwrap_or(d0))?;
        let lambda_d = c.positive(&key("lambda_d"), r.lambda_d.unwrap_or(1.0))?;
        if lambda_d > MAX_RATE {
            return Err(c.err(
                &key("lambda_d"),
                lambda_d,
                &format!("must be <= {MAX_RATE} 1/s"),
            ));
        }
        if leaders[i].is_none() && (r.d0.is_some() || r.df.is_some()) {
            return Err(c.err(
                &key("d0"),
                "(given)",
                "this robot has no `leader`, so it tracks the reference, with d = 0: give \
                 `leader = \"...\"` for a follower, or drop d0 and df",
            ));
        }
        let followers_rho = followers_rho(i, &leaders, &certify);
        let u_max = leader_u_max(c, raw, i, followers_rho, &certify)?;
        let body = robot_body(c, raw, i, u_max, followers_rho.is_some())?;
        let noise = robot_noise(c, i, r)?;
        if let Some(spec) = &certify[i] {
            check_noise_certified(c, i, spec, &noise, &certify_noise_source(i, raw, r))?;
        }
        out.push(Robot {
            name: r.name.clone(),
            file_stem: stems.unique(&r.name),
            leader: leaders[i],
            init,
            params: formation_law::Params {
                k,
                d0,
                df,
                lambda_d,
                v_min: body.v_min,
                u_max,
                a_max: body.body.accel_limit,
                omega_max: body.omega_max,
            },
            body: body.body,
            noise,
            certify: certify[i].clone(),
        });
    }
    Ok(out)
}

/// Each robot's leader by index: names non-empty and unique, every `leader` names another robot,
/// and every chain ends at a robot that tracks the reference (no cycles).
fn leader_indices(c: &Checker, raw: &RawScenario) -> Result<Vec<Option<usize>>, SimError> {
    if raw.robots.is_empty() {
        return Err(c.err("robots", "[]", "needs at least one robot"));
    }
    let names: Vec<&str> = raw.robots.iter().map(|r| r.name.as_str()).collect();
    for (i, n) in names.iter().enumerate() {
        // A name becomes part of file names, CSV headers and FMI variable names.
        if let Some(why) = output_guard::name_problem(n) {
            return Err(c.err(
                &format!("robots[{i}].name"),
                format!("{n:?}"),
                &format!("cannot be a name: {why}"),
            ));
        }
        if names[..i].contains(n) {
            return Err(c.err(
                &format!("robots[{i}].name"),
                format!("\"{n}\""),
                "is used by an earlier robot",
            ));
        }
    }
    let mut leaders = Vec::with_capacity(names.len());
    for (i, r) in raw.robots.iter().enumerate() {
        let leader = match &r.leader {
            None => None,
            Some(l) => match names.iter().position(|n| n == l) {
                Some(j) if j == i => {
                    return Err(c.err(
                        &format!("robots[{i}].leader"),
                        format!("\"{l}\""),
                        "a robot cannot follow itself",
                    ));
                }
                Some(j) => Some(j),
                None => {
                    return Err(c.err(
                        &format!("robots[{i}].leader"),
                        format!("\"{l}\""),
                        &format!("no robot has that name (robots: {})", names.join(", ")),
                    ));
                }
            },
        };
        leaders.push(leader);
    }
    for i in 0..leaders.len() {
        let (mut j, mut hops) = (i, 0);
        while let Some(l) = leaders[j] {
            j = l;
            hops += 1;
            if hops > leaders.len() {
                return Err(c.err(
                    &format!("robots[{i}].leader"),
                    format!("\"{}\"", raw.robots[i].leader.as_deref().unwrap_or("")),
                    "the leader chain is a cycle: some robot must track the reference",
                ));
            }
        }
    }
    Ok(leaders)
}

/// The certificate policy: every follower's certify spec (its own table over the scenario's,
/// [`certify_spec`]); a robot that tracks the reference has none and may not give one.
fn certify_specs(
    c: &Checker,
    raw: &RawScenario,
    leaders: &[Option<usize>],
    control_period: f64,
) -> Result<Vec<Option<designer::Spec>>, SimError> {
    let mut certify = Vec::with_capacity(leaders.len());
    for (i, r) in raw.robots.iter().enumerate() {
        certify.push(match leaders[i] {
            None => {
                if r.certify.is_some() {
                    return Err(c.err(
                        &format!("robots[{i}].certify"),
                        "(given)",
                        "only followers have a certified bound; this robot has no `leader`, \
                         so it tracks the reference",
                    ));
                }
                None
            }
            Some(_) => Some(certify_spec(c, i, raw, r, control_period)?),
        });
    }
    Ok(certify)
}

/// Robot `i`'s K: inline `K` or a designer `gains` file, exactly one of them.
fn robot_gain(c: &Checker, i: usize, r: &RawRobot, dir: &Path) -> Result<[[f64; 4]; 2], SimError> {
    let key = |k: &str| format!("robots[{i}].{k}");
    match (&r.k, &r.gains) {
        (Some(k), None) => c.follower_gain(&key("K"), k),
        (None, Some(path)) => gains_file(c, &key("gains"), &dir.join(path), path),
        (Some(_), Some(_)) => Err(c.err(
            &key("gains"),
            format!("\"{}\"", r.gains.as_deref().unwrap_or_default()),
            "give either K or gains (a designer gains.json), not both",
        )),
        (None, None) => Err(c.err(
            &key("K"),
            "(absent)",
            "every robot needs its gains: K = [[...], [...]] or gains = \"gains.json\"",
        )),
    }
}

/// The smallest rho assumed by the followers of robot `i` and which follower assumes it (the
/// first of equals): its u_max (docs/fmu.md, u_max).
fn followers_rho(
    i: usize,
    leaders: &[Option<usize>],
    certify: &[Option<designer::Spec>],
) -> Option<(usize, f64)> {
    leaders
        .iter()
        .enumerate()
        .filter(|(_, l)| **l == Some(i))
        .filter_map(|(j, _)| certify[j].as_ref().map(|s| (j, s.rho)))
        .fold(None, |acc: Option<(usize, f64)>, (j, rho)| match acc {
            Some((_, best)) if best <= rho => acc,
            _ => Some((j, rho)),
        })
}

/// The physics policy for robot `i`'s u_max: the rho of its followers (the smallest), a given
/// u_max no larger than it (designer's `covers_leader_input`), or the law's default without
/// followers.
fn leader_u_max(
    c: &Checker,
    raw: &RawScenario,
    i: usize,
    followers_rho: Option<(usize, f64)>,
    certify: &[Option<designer::Spec>],
) -> Result<f64, SimError> {
    let key = format!("robots[{i}].u_max");
    Ok(match (raw.robots[i].u_max, followers_rho) {
        (Some(u), Some((j, rho))) => {
            let u = c.accel(&key, u)?;
            if !certify[j]
                .as_ref()
                .is_some_and(|spec| spec.covers_leader_input(u))
            {
                return Err(c.err(
                    &key,
                    u,
                    &format!(
                        "exceeds the rho = {rho} that follower \"{}\" is certified for",
                        raw.robots[j].name
                    ),
                ));
            }
            u
        }
        (Some(u), None) => c.accel(&key, u)?,
        // The leader's u_max (and, without a body limit, its wheels) come from this rho.
        (None, Some((j, rho))) => c.accel(&rho_key(raw, j), rho)?,
        (None, None) => formation_law::Params::default().u_max,
    })
}

/// The key a follower's rho is read from: its own `certify.rho`, else the scenario's.
fn rho_key(raw: &RawScenario, j: usize) -> String {
    match &raw.robots[j].certify {
        Some(t) if t.contains_key("rho") => format!("robots[{j}].certify.rho"),
        _ => "certify.rho".into(),
    }
}

/// A robot's body with the law parameters that come from the `body` table.
struct BodyParams {
    body: Body,
    v_min: f64,
    omega_max: f64,
}

/// Robot `i`'s body: its `body` table over the scenario's `[body]`, checked, with the physics
/// policy: the inner-loop servo check ([`servo_check`]) and the wheel torque limit
/// ([`torque_limit`]).
fn robot_body(
    c: &Checker,
    raw: &RawScenario,
    i: usize,
    u_max: f64,
    leads_followers: bool,
) -> Result<BodyParams, SimError> {
    let b = merged(&raw.robots[i].body, &raw.body);
    let bkey = |k: &str| format!("robots[{i}].body.{k}");
    let val = |k: &str, v: Option<f64>| -> Result<f64, SimError> {
        c.positive(&bkey(k), v.unwrap_or_else(|| default_of(k)))
    };
    let length = val("length", b.length)?;
    let width = val("width", b.width)?;
    let mass = val("mass", b.mass)?;
    let wheel_radius = val("wheel_radius", b.wheel_radius)?;
    let track = val("track", b.track)?;
    let lateral_friction = val("lateral_friction", b.lateral_friction)?;
    let k_v = val("k_v", b.k_v)?;
    let k_omega = val("k_omega", b.k_omega)?;
    let v_min = val("v_min", b.v_min)?;
    servo_check(c, raw, i, k_v, k_omega)?;
    let (tau_max, accel_limit, limit_source) =
        torque_limit(c, i, &b, mass, wheel_radius, u_max, leads_followers)?;
    let omega_max = c.positive(
        &bkey("omega_max"),
        b.omega_max
            .unwrap_or(formation_law::Params::default().omega_max),
    )?;
    let speed = |k: &str, v: Option<f64>| {
        v.map(|v| c.speed(&bkey(k), c.positive(&bkey(k), v)?))
            .transpose()
    };
    let body = Body {
        length,
        width,
        mass,
        wheel_radius,
        track,
        lateral_friction,
        tau_max,
        accel_limit,
        limit_source,
        k_v,
        k_omega,
        speed_min: speed("speed_min", b.speed_min)?,
        speed_max: speed("speed_max", b.speed_max)?,
    };
    Ok(BodyParams {
        body,
        v_min,
        omega_max,
    })
}

/// The inner loops are discrete first-order servos at the physics step dt:
/// e_{n+1} = (1 - k dt) e_n, monotone for k dt <= 1 (k = k_v, k_omega).
fn servo_check(
    c: &Checker,
    raw: &RawScenario,
    i: usize,
    k_v: f64,
    k_omega: f64,
) -> Result<(), SimError> {
    let dt = raw.physics_step.unwrap_or(1e-3);
    for (name, gain) in [("k_v", k_v), ("k_omega", k_omega)] {
        if gain * dt > 1.0 {
            return Err(c.err(
                &format!("robots[{i}].body.{name}"),
                gain,
                &format!(
                    "k * physics_step must be <= 1 (1 / physics_step = {})",
                    1.0 / dt
                ),
            ));
        }
    }
    Ok(())
}

/// The wheel torque limit and the longitudinal acceleration it allows, 2 wheels:
/// a_long,max = 2 tau_max / (m r_w). One of `tau_max` / `accel_limit` is given, or, for a robot
/// that leads others, the accel limit is its u_max (the rho its followers assume).
fn torque_limit(
    c: &Checker,
    i: usize,
    b: &RawBody,
    mass: f64,
    wheel_radius: f64,
    u_max: f64,
    leads_followers: bool,
) -> Result<(f64, f64, LimitSource), SimError> {
    let bkey = |k: &str| format!("robots[{i}].body.{k}");
    Ok(match (b.tau_max, b.accel_limit) {
        (Some(_), Some(_)) => {
            return Err(c.err(
                &bkey("tau_max"),
                "(given with accel_limit)",
                "give either tau_max or accel_limit (the other follows)",
            ));
        }
        (Some(t), None) => {
            let t = c.positive(&bkey("tau_max"), t)?;
            let a = accel_for_tau_max(t, mass, wheel_radius);
            (t, a, LimitSource::FromTorque)
        }
        (None, Some(a)) => {
            let a = c.accel(&bkey("accel_limit"), a)?;
            (
                tau_max_for_accel(a, mass, wheel_radius),
                a,
                LimitSource::FromAccel,
            )
        }
        (None, None) if leads_followers => (
            tau_max_for_accel(u_max, mass, wheel_radius),
            u_max,
            LimitSource::FromAccel,
        ),
        (None, None) => {
            return Err(c.err(
                &bkey("accel_limit"),
                "(absent)",
                "give accel_limit or tau_max (only a leader of others defaults to its rho)",
            ));
        }
    })
}

/// Robot `i`'s noise: a model per channel, none where not given.
fn robot_noise(c: &Checker, i: usize, r: &RawRobot) -> Result<ChannelNoise, SimError> {
    Ok(match &r.noise {
        None => ChannelNoise::default(),
        Some(n) => ChannelNoise {
            pos: noise_model(c, &format!("robots[{i}].noise.pos"), n.pos.as_ref())?,
            vel: noise_model(c, &format!("robots[{i}].noise.vel"), n.vel.as_ref())?,
        },
    })
}

/// K from a designer result file: its top-level `K` (rows of u = K e), read by the designer's
/// one reader (`designer::read_gains`) and checked 2 x 4 here.
fn gains_file(c: &Checker, key: &str, path: &Path, given: &str) -> Result<[[f64; 4]; 2], SimError> {
    let k = designer::read_gains(path)
        .map_err(|e| c.err(key, format!("\"{given}\""), &e.to_string()))?;
    c.follower_gain(&format!("{key} ({given}).K"), &designer::linalg::rows(&k))
}

/// The follower's design spec: the scenario's `[certify]` with the robot's `certify` keys over
/// it, and the scenario's control period when the spec names none (the ZOH check).
fn certify_spec(
    c: &Checker,
    i: usize,
    raw: &RawScenario,
    r: &RawRobot,
    control_period: f64,
) -> Result<designer::Spec, SimError> {
    // A robot's own spec file is its whole spec; its keys go over the scenario's otherwise.
    let own_file = r.certify_file.is_some();
    let mut table = match &r.certify {
        Some(own) if own_file => own.clone(),
        _ => raw.certify.clone().ok_or_else(|| {
            c.err(
                "certify",
                "(absent)",
                &format!(
                    "follower \"{}\" needs the designer keys of its bound (a [certify] table, \
                     or certify = \"its.design.toml\")",
                    r.name
                ),
            )
        })?,
    };
    if let (Some(over), false) = (&r.certify, own_file) {
        for (k, v) in over {
            table.insert(k.clone(), v.clone());
        }
    }
    if !table.contains_key("control_period") {
        table.insert("control_period".into(), toml::Value::Float(control_period));
    }
    // The merged table is validated as it is (no round trip through text).
    let origin = match (&r.certify_file, &raw.certify_file) {
        (Some(f), _) => format!(
            "{f} (certify of robots[{i}] (\"{}\") in {})",
            r.name,
            c.origin()
        ),
        (None, Some(f)) => format!(
            "{f} ([certify] of {}, for robots[{i}] (\"{}\"))",
            c.origin(),
            r.name
        ),
        (None, None) => format!("{} [certify] of robots[{i}] (\"{}\")", c.origin(), r.name),
    };
    designer::Spec::from_table(&table, &origin).map_err(|e| SimError::Invalid {
        file: c.origin().to_string(),
        key: if r.certify.is_some() {
            format!("robots[{i}].certify")
        } else {
            "certify".into()
        },
        value: "(table)".into(),
        reason: e.to_string(),
    })
}

/// Where a follower's certify spec took its noise bounds from: `robots[i].certify.noise` when
/// the robot's own table gives them, else the scenario's `certify.noise` (None: neither).
struct DeltaSource {
    key: String,
    table: Option<toml::Table>,
}

fn certify_noise_source(i: usize, raw: &RawScenario, r: &RawRobot) -> DeltaSource {
    let noise = |t: &toml::Table| t.get("noise").and_then(toml::Value::as_table).cloned();
    match r.certify.as_ref().and_then(noise) {
        Some(t) => DeltaSource {
            key: format!("robots[{i}].certify.noise"),
            table: Some(t),
        },
        None => DeltaSource {
            key: "certify.noise".into(),
            table: raw.certify.as_ref().and_then(noise),
        },
    }
}

impl DeltaSource {
    /// ` (from certify.noise.pos_bound = 0)`: the key the channel's Delta was made from.
    fn of(&self, channel: &str) -> String {
        let Some(t) = &self.table else {
            return String::new();
        };
        let keys = match channel {
            "pos" => ["pos_bound", "delta_ep"],
            _ => ["vel_bound", "delta_ev"],
        };
        keys.iter()
            .find_map(|k| t.get(*k).map(|v| format!(" (from {}.{k} = {v})", self.key)))
            .unwrap_or_default()
    }
}

/// A bound is only a certificate when the spec's noise covers the noise the run draws: the
/// designer's rule (`Spec::covers_noise_box`, the box's farthest corner inside the Deltas),
/// checked per channel so that the error names the channel.
fn check_noise_certified(
    c: &Checker,
    i: usize,
    spec: &designer::Spec,
    noise: &ChannelNoise,
    source: &DeltaSource,
) -> Result<(), SimError> {
    let bx = noise.noise_box();
    if spec.covers_noise_box(&bx) {
        return Ok(());
    }
    let Some(n) = &spec.noise else {
        return Err(c.err(
            &format!("robots[{i}].noise"),
            format!("box {:?} .. {:?}", bx.lo, bx.hi),
            "the certify spec has no [noise] (Theorem 1 certifies perfect sensing): \
             use method = \"theorem2\" with the noise bounds",
        ));
    };
    // The channel whose part of the box (the other channel zeroed) the Deltas do not cover.
    for (name, ch, delta) in [("pos", 0, n.delta_ep), ("vel", 2, n.delta_ev)] {
        let mut part = designer::worst_case::NoiseBox {
            lo: [0.0; 4],
            hi: [0.0; 4],
        };
        for j in ch..ch + 2 {
            (part.lo[j], part.hi[j]) = (bx.lo[j], bx.hi[j]);
        }
        if !n.covers_box(&part) {
            let far = |j: usize| part.lo[j].abs().max(part.hi[j].abs());
            return Err(c.err(
                &format!("robots[{i}].noise.{name}"),
                format!(
                    "box [{}, {}] x [{}, {}]",
                    part.lo[ch],
                    part.hi[ch],
                    part.lo[ch + 1],
                    part.hi[ch + 1]
                ),
                &format!(
                    "its farthest corner has ||delta||^2 = {}, over the certify spec's \
                     Delta = {delta}{}: the bound would not cover this noise",
                    far(ch).powi(2) + far(ch + 1).powi(2),
                    source.of(name)
                ),
            ));
        }
    }
    // Covered channel by channel is covered as a whole; kept as an error, never a panic.
    Err(c.err(
        &format!("robots[{i}].noise"),
        format!("box {:?} .. {:?}", bx.lo, bx.hi),
        "the certify spec's Deltas do not cover this noise",
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"
seed = 1
duration = 2.0
[reference]
kind = "ramp"
start = [0.0, 0.0]
velocity = [0.04, 0.04]
[certify]
method = "theorem1"
alpha = 0.8
rho = 0.04
lambda = 1.0
eps0 = 1e-3
[[robots]]
name = "leader"
x = 0.0
y = 0.0
theta = 0.785
v = 0.05
K = [[-1.0, 0.0, -2.0, 0.0], [0.0, -1.0, 0.0, -2.0]]
[[robots]]
name = "f"
leader = "leader"
x = -0.4
y = 0.0
theta = 0.785
v = 0.05
K = [[-1.0, 0.0, -2.0, 0.0], [0.0, -1.0, 0.0, -2.0]]
d0 = [-0.4, 0.0]
body = { accel_limit = 0.5 }
"#;

    fn load(text: &str) -> Result<Scenario, SimError> {
        Scenario::from_toml_str(text, "test.toml", Path::new("."))
    }

    #[test]
    fn minimal_scenario_loads_with_derived_limits() {
        let s = load(MINIMAL).unwrap();
        assert_eq!(s.steps(), 200);
        assert_eq!(s.substeps(), 10);
        let leader = &s.robots[0];
        // The leader's u_max is its follower's rho, and its torque gives exactly rho.
        assert_eq!(leader.params.u_max, 0.04);
        assert_eq!(leader.body.accel_limit, 0.04);
        let b = leader.body;
        assert!((2.0 * b.tau_max / (b.mass * b.wheel_radius) - 0.04).abs() < 1e-15);
        assert_eq!(s.robots[1].leader, Some(0));
        assert_eq!(s.robots[1].params.df, [-0.4, 0.0]);
        assert_eq!(
            s.robots[1].certify.as_ref().unwrap().control_period,
            Some(0.01)
        );
    }

    fn expect_err(text: &str, needles: &[&str]) {
        let e = load(text).expect_err("must fail").to_string();
        assert!(e.starts_with("test.toml"), "{e}");
        for n in needles {
            assert!(e.contains(n), "`{n}` not in: {e}");
        }
    }

    #[test]
    fn bad_values_name_file_key_and_value() {
        expect_err(
            &MINIMAL.replace("duration = 2.0", "duration = -2.0"),
            &["`duration`", "-2"],
        );
        expect_err(
            &MINIMAL.replace("kind = \"ramp\"", "kind = \"spiral\""),
            &[
                "kind = \"spiral\"",
                "unknown variant",
                "circle",
                "waypoints",
            ],
        );
        // A key the kind does not use, a missing key, a channel's unknown kind and key.
        expect_err(
            &MINIMAL.replace("kind = \"ramp\"", "kind = \"ramp\"\nradius = 2.0"),
            &["[reference]", "unknown field `radius`", "start", "velocity"],
        );
        expect_err(
            &MINIMAL.replace("velocity = [0.04, 0.04]\n", ""),
            &["[reference]", "missing field `velocity`"],
        );
        let noisy = |n: &str| {
            MINIMAL.replace(
                "body = { accel_limit = 0.5 }",
                &format!("body = {{ accel_limit = 0.5 }}\nnoise = {{ pos = {n} }}"),
            )
        };
        expect_err(
            &noisy("{ kind = \"laplace\", bound = 1e-3 }"),
            &["noise", "laplace", "uniform", "gaussian"],
        );
        expect_err(
            &noisy("{ kind = \"symmetric\", bound = 1e-3, lo = 0.0 }"),
            &["noise", "unknown field `lo`", "bound"],
        );
        expect_err(
            &noisy("{ kind = \"uniform\", lo = 1e-3, hi = 0.0 }"),
            &["`robots[1].noise.pos.hi`", "0", "lo = 0.001"],
        );
        expect_err(
            &MINIMAL.replace("leader = \"leader\"", "leader = \"nobody\""),
            &["`robots[1].leader`", "\"nobody\""],
        );
        expect_err(
            &MINIMAL.replace("[0.0, -1.0, 0.0, -2.0]]\nd0", "[0.0, -1.0, 0.0]]\nd0"),
            &["`robots[1].K`"],
        );
        expect_err(
            &MINIMAL.replace("accel_limit = 0.5", "accel_limit = 0.5, tau_max = 1.0"),
            &["`robots[1].body.tau_max`"],
        );
        expect_err(
            &MINIMAL.replace("name = \"leader\"\n", "name = \"leader\"\nu_max = 0.1\n"),
            &["`robots[0].u_max`", "0.1", "rho = 0.04"],
        );
        expect_err(
            &MINIMAL.replace("rho = 0.04", "rho = -0.04"),
            &["`certify`", "rho", "-0.04"],
        );
        expect_err(
            &MINIMAL
                .replace("control_period", "x")
                .replace("duration = 2.0", "duration = 2.0\ncontrol_period = 0.0105"),
            &["`control_period`", "0.0105", "whole multiple"],
        );
    }

    #[test]
    fn non_physical_magnitudes_are_refused_naming_the_limit() {
        expect_err(
            &MINIMAL.replace("x = -0.4", "x = 1e308"),
            &["`robots[1].x`", "1e308", "1e6 m"],
        );
        expect_err(
            &MINIMAL.replace("velocity = [0.04, 0.04]", "velocity = [0.04, -2e3]"),
            &["`reference.velocity[1]`", "-2000", "1e3 m/s"],
        );
        expect_err(
            &MINIMAL.replace("d0 = [-0.4, 0.0]", "d0 = [-0.4, 2e6]"),
            &["`robots[1].d0[1]`", "2000000"],
        );
        expect_err(
            &MINIMAL.replace("duration = 2.0", "duration = 1e7"),
            &["`duration`", "1e8 control periods"],
        );
        // At the limits, a scenario loads.
        assert!(load(&MINIMAL.replace("x = -0.4", "x = -1e6")).is_ok());
    }

    #[test]
    fn unknown_keys_and_uncertified_noise_are_refused() {
        expect_err(&MINIMAL.replace("seed = 1", "seed = 1\nsed = 2"), &["sed"]);
        expect_err(
            &MINIMAL.replace(
                "body = { accel_limit = 0.5 }",
                "body = { accel_limit = 0.5 }\nnoise = { pos = { kind = \"symmetric\", bound = 1e-3 } }",
            ),
            &["`robots[1].noise`", "theorem2"],
        );
        let noisy = MINIMAL
            .replace("method = \"theorem1\"", "method = \"theorem2\"\ntheorem2 = { b = 20.0 }\nnoise = { pos_bound = 8e-4, vel_bound = 1e-3, convention = \"norm2\" }")
            .replace(
                "body = { accel_limit = 0.5 }",
                "body = { accel_limit = 0.5 }\nnoise = { pos = { kind = \"uniform\", lo = 0.0, hi = 9e-4 } }",
            );
        expect_err(&noisy, &["`robots[1].noise.pos`", "9"]);
        assert!(load(&noisy.replace("hi = 9e-4", "hi = 8e-4")).is_ok());
        // The corner rule (the designer's): a constant error (1.1e-3, 0) has ||delta_p||^2 =
        // 1.21e-6 within Delta_ep = 2 (8e-4)^2 = 1.28e-6, so it is certified. The rule this
        // replaced, 2 max|component|^2 <= Delta, refused it (2.42e-6): it took the larger
        // component for both, which only a box symmetric in x and y justifies.
        let constant = |v: &str| {
            noisy.replace(
                "noise = { pos = { kind = \"uniform\", lo = 0.0, hi = 9e-4 } }",
                &format!("noise = {{ pos = {{ kind = \"constant\", value = {v} }} }}"),
            )
        };
        assert!(load(&constant("[1.1e-3, 0.0]")).is_ok());
        expect_err(
            &constant("[1.1e-3, 5e-4]"),
            &["`robots[1].noise.pos`", "0.0011"],
        );
    }

    #[test]
    fn gains_come_from_a_designer_result_relative_to_the_scenario() {
        let dir = std::env::temp_dir().join(format!("scenario-gains-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("g.json"),
            r#"{"method": "theorem1", "K": [[-3.0, 0.0, -4.0, 0.0], [0.0, -3.0, 0.0, -4.0]]}"#,
        )
        .unwrap();
        let text = MINIMAL.replacen(
            "K = [[-1.0, 0.0, -2.0, 0.0], [0.0, -1.0, 0.0, -2.0]]\nd0",
            "gains = \"g.json\"\nd0",
            1,
        );
        let s = Scenario::from_toml_str(&text, "test.toml", &dir).unwrap();
        assert_eq!(s.robots[1].params.k[1][3], -4.0);
        // The content hash covers the gains file: the same gains written with one more space
        // is another input (a sweep's shards must have read the same bytes), the same bytes
        // read again the same one.
        let again = Scenario::from_toml_str(&text, "test.toml", &dir).unwrap();
        assert_eq!(again.content_sha256, s.content_sha256);
        assert_eq!(s.content_sha256.len(), 64, "{}", s.content_sha256);
        std::fs::write(
            dir.join("g.json"),
            r#"{"method": "theorem1", "K": [[-3.0, 0.0, -4.0, 0.0], [0.0, -3.0, 0.0, -4.0]] }"#,
        )
        .unwrap();
        let spaced = Scenario::from_toml_str(&text, "test.toml", &dir).unwrap();
        assert_eq!(spaced.robots[1].params.k, s.robots[1].params.k);
        assert_ne!(spaced.content_sha256, s.content_sha256);
        std::fs::write(dir.join("g.json"), r#"{"K": [[1.0]]}"#).unwrap();
        let e = Scenario::from_toml_str(&text, "test.toml", &dir)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`robots[1].gains (g.json).K`"), "{e}");
        let e = Scenario::from_toml_str(&text, "test.toml", Path::new("/nonexistent"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`robots[1].gains`") && e.contains("cannot read"),
            "{e}"
        );
    }

    #[test]
    fn certify_may_name_a_design_spec_relative_to_the_scenario() {
        let dir = std::env::temp_dir().join(format!("scenario-certify-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let keys = "method = \"theorem1\"\nalpha = 0.8\nrho = 0.04\nlambda = 1.0\neps0 = 1e-3\n";
        let spec = |period: &str| format!("description = \"f\"\n{keys}control_period = {period}\n");
        std::fs::write(dir.join("f.design.toml"), spec("0.01")).unwrap();
        let inline = load(MINIMAL).unwrap();
        let without = MINIMAL.replace(&format!("[certify]\n{keys}"), "");
        assert_ne!(without, MINIMAL);
        let load_in = |text: &str| Scenario::from_toml_str(text, "test.toml", &dir);
        // The scenario's certify as a path: the same spec as the inline keys.
        let top = without.replacen(
            "duration = 2.0\n",
            "duration = 2.0\ncertify = \"f.design.toml\"\n",
            1,
        );
        let by_path = load_in(&top).unwrap();
        let (a, b) = (
            inline.robots[1].certify.as_ref().unwrap(),
            by_path.robots[1].certify.as_ref().unwrap(),
        );
        assert_eq!(
            (a.method, a.alpha, a.rho, a.eps0),
            (b.method, b.alpha, b.rho, b.eps0)
        );
        assert_eq!(
            (a.control_period, b.control_period),
            (Some(0.01), Some(0.01))
        );
        assert!(b.origin.contains("f.design.toml"), "{}", b.origin);
        // A robot's own spec file, with no [certify] in the scenario.
        let own = without.replacen(
            "d0 = [-0.4, 0.0]",
            "d0 = [-0.4, 0.0]\ncertify = \"f.design.toml\"",
            1,
        );
        let s = load_in(&own).unwrap();
        assert_eq!(s.robots[1].certify.as_ref().unwrap().rho, 0.04);
        // The content hash covers the spec file.
        std::fs::write(dir.join("f.design.toml"), spec("0.01") + "# edited\n").unwrap();
        assert_ne!(
            load_in(&top).unwrap().content_sha256,
            by_path.content_sha256
        );
        // Another period than the scenario's is refused, naming both.
        std::fs::write(dir.join("f.design.toml"), spec("0.02")).unwrap();
        let e = load_in(&top).unwrap_err().to_string();
        assert!(
            e.starts_with("test.toml: `certify` = \"f.design.toml\": the spec's control_period = 0.02 s differs from the scenario's control_period = 0.01 s"),
            "{e}"
        );
        let e = load_in(&own).unwrap_err().to_string();
        assert!(e.contains("`robots[1].certify` = \"f.design.toml\""), "{e}");
        // A missing file, a folder and a number are named.
        let e = load_in(&top.replace("f.design.toml", "nope.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`certify` = \"nope.toml\"") && e.contains("nope.toml"),
            "{e}"
        );
        let e = load_in(&top.replace("f.design.toml", "."))
            .unwrap_err()
            .to_string();
        assert!(e.contains("regular file"), "{e}");
        let e = load_in(&top.replace("\"f.design.toml\"", "3"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`certify` = 3: must be a table of designer keys or the path"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn leader_without_followers_needs_a_limit() {
        let text = MINIMAL.replace("body = { accel_limit = 0.5 }", "");
        expect_err(&text, &["`robots[1].body.accel_limit`", "(absent)"]);
    }
}
