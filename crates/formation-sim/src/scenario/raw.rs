//! The scenario's tables as serde reads them, before any check (docs/testbench.md lists the keys).

use super::PaperFigures;
use crate::noise::NoiseModel;
use serde::Deserialize;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawScenario {
    pub(super) name: Option<String>,
    pub(super) description: Option<String>,
    pub(super) seed: i64,
    pub(super) duration: f64,
    pub(super) physics_step: Option<f64>,
    pub(super) control_period: Option<f64>,
    pub(super) plant: Option<String>,
    pub(super) steady_from: Option<f64>,
    pub(super) proximity: Option<f64>,
    pub(super) reference: toml::Table,
    /// `certify` as written: a table of designer keys, or the path of a `*.design.toml`.
    #[serde(rename = "certify")]
    pub(super) certify_given: Option<toml::Value>,
    /// `certify` as a table (read from its file when it is a path): [`resolve_certify`].
    #[serde(skip)]
    pub(super) certify: Option<toml::Table>,
    /// The spec file `certify` names, when it is a path (errors name it).
    #[serde(skip)]
    pub(super) certify_file: Option<String>,
    pub(super) body: Option<RawBody>,
    pub(super) paper: Option<PaperFigures>,
    pub(super) robots: Vec<RawRobot>,
}

/// `[reference]`: its `kind` selects the variant ([`raw_reference`]); serde refuses an unknown
/// kind, a missing key and a key the kind does not use, naming it. The values are checked in
/// [`reference`]. Deserialized externally tagged (`{kind: {keys}}`): an internally tagged enum
/// buffers its fields and its errors lose the key (`invalid type ...` at `[reference]`).
#[derive(Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub(super) enum RawReference {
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
use formation_spec::body::RawBody;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRobot {
    pub(super) name: String,
    pub(super) leader: Option<String>,
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) theta: f64,
    pub(super) v: f64,
    #[serde(rename = "K")]
    pub(super) k: Option<Vec<Vec<f64>>>,
    /// A designer result (`designer design ... -o gains.json`), relative to the scenario.
    pub(super) gains: Option<String>,
    pub(super) d0: Option<[f64; 2]>,
    pub(super) df: Option<[f64; 2]>,
    pub(super) lambda_d: Option<f64>,
    pub(super) u_max: Option<f64>,
    pub(super) body: Option<RawBody>,
    pub(super) noise: Option<RawChannels>,
    /// As [`RawScenario::certify_given`]: the robot's keys over the scenario's, or its own spec
    /// file.
    #[serde(rename = "certify")]
    pub(super) certify_given: Option<toml::Value>,
    #[serde(skip)]
    pub(super) certify: Option<toml::Table>,
    #[serde(skip)]
    pub(super) certify_file: Option<String>,
}

/// A robot's `noise`: each channel a table whose `kind` selects a [`RawNoise`] (read as the
/// reference is, externally tagged, by [`tagged`]).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawChannels {
    pub(super) pos: Option<toml::Table>,
    pub(super) vel: Option<toml::Table>,
}

/// One channel's `{ kind = ..., keys }`, deserialized externally tagged (`{kind: {keys}}`) so
/// that serde's errors keep the key (the internally tagged [`NoiseModel`] buffers its fields and
/// loses it). `none` is a struct variant: it reads `{ none = {} }`.
#[derive(Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub(super) enum RawNoise {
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
