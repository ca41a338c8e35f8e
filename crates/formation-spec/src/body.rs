//! The robot: the scenarios' differential-drive body (`[body]`), read in one place for the
//! designer's actuator check and the testbench's plant, and the torque rule that ties a wheel
//! torque to a longitudinal acceleration (two wheels: a = 2 tau_max / (m r_w)).
//!
//! The check itself (do the commands u = K e of (9) stay inside what the wheels deliver?) needs
//! the sampled loop and stays in the designer (`designer::actuators`).

use crate::check::Invalid;
use crate::error::SpecError;
use serde::{Deserialize, Serialize};

/// The scenarios' `[body]` table, key for key (the testbench's scenario reads the same table), plus
/// the operating speed range (`speed_min`, `speed_max`) that only the check needs.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBody {
    /// Footprint length (m).
    pub length: Option<f64>,
    /// Footprint width (m).
    pub width: Option<f64>,
    /// Mass (kg).
    pub mass: Option<f64>,
    /// Wheel radius r_w (m).
    pub wheel_radius: Option<f64>,
    /// Distance between the two wheels (m).
    pub track: Option<f64>,
    /// Lateral friction coefficient of the wheels (the plant's no-slip).
    pub lateral_friction: Option<f64>,
    /// Longitudinal acceleration limit (m/s^2), the other way to give tau_max.
    pub accel_limit: Option<f64>,
    /// Wheel torque limit per wheel (N m).
    pub tau_max: Option<f64>,
    /// Yaw-rate limit of the law (rad/s), default the law's own.
    pub omega_max: Option<f64>,
    /// Gain of the inner loop's speed servo (1/s).
    pub k_v: Option<f64>,
    /// Gain of the inner loop's yaw-rate servo (1/s).
    pub k_omega: Option<f64>,
    /// The FMU's speed guard v_min of the inversion of (6) (m/s), Remark 2.
    pub v_min: Option<f64>,
    /// The lowest speed the follower operates at (m/s); default v_min (then the figure holds at
    /// every speed, through the FMU's guard).
    pub speed_min: Option<f64>,
    /// The highest speed (m/s), for the speed servo's share of the torque; default none (the share
    /// is then left out and an assumption line says so).
    pub speed_max: Option<f64>,
}

/// The built-in robot of the scenarios: a 0.2 m x 0.15 m, 1 kg base with 3 cm wheels 0.14 m
/// apart, inner-loop gains 100 1/s, the FMU's guard v_min = 0.01 m/s.
pub const DEFAULT_BODY: [(&str, f64); 9] = [
    ("length", 0.2),
    ("width", 0.15),
    ("mass", 1.0),
    ("wheel_radius", 0.03),
    ("track", 0.14),
    ("lateral_friction", 0.8),
    ("k_v", 100.0),
    ("k_omega", 100.0),
    ("v_min", 0.01),
];

/// The longitudinal acceleration two wheels at torque `tau_max` each give a body of `mass` on
/// wheels of `wheel_radius`: a_long,max = 2 tau_max / (m r_w) (N m, kg, m -> m/s^2). The one home
/// of this rule: the designer's checks and the testbench's plant both use it.
pub fn accel_for_tau_max(tau_max: f64, mass: f64, wheel_radius: f64) -> f64 {
    2.0 * tau_max / (mass * wheel_radius)
}

/// The wheel torque per wheel that gives the longitudinal acceleration `accel`:
/// tau_max = a m r_w / 2, the inverse of [`accel_for_tau_max`].
pub fn tau_max_for_accel(accel: f64, mass: f64, wheel_radius: f64) -> f64 {
    accel * mass * wheel_radius / 2.0
}

/// A validated body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Body {
    /// Footprint length (m).
    pub length: f64,
    /// Footprint width (m).
    pub width: f64,
    /// Mass (kg).
    pub mass: f64,
    /// Wheel radius r_w (m).
    pub wheel_radius: f64,
    /// Distance between the two wheels (m).
    pub track: f64,
    /// Lateral friction coefficient of the wheels (the plant's no-slip).
    pub lateral_friction: f64,
    /// Wheel torque limit per wheel (N m); None when the body leaves it to be designed (a chain).
    pub tau_max: Option<f64>,
    /// Yaw-rate limit of the law (rad/s), default the law's own.
    pub omega_max: f64,
    /// Gain of the inner loop's speed servo (1/s).
    pub k_v: f64,
    /// Gain of the inner loop's yaw-rate servo (1/s).
    pub k_omega: f64,
    /// The FMU's speed guard v_min of the inversion of (6) (m/s), Remark 2.
    pub v_min: f64,
    /// The lowest operating speed (m/s), at least v_min.
    pub speed_min: f64,
    /// The highest operating speed (m/s), when given.
    pub speed_max: Option<f64>,
}

impl Body {
    /// Validates a `[body]` table; `origin` and `prefix` (e.g. "body") name the keys in errors.
    pub fn from_raw(raw: &RawBody, origin: &str, prefix: &str) -> Result<Body, SpecError> {
        let err = |key: &str, value: String, reason: &str| {
            SpecError::Invalid(Invalid {
                origin: origin.to_string(),
                key: format!("{prefix}.{key}"),
                value,
                reason: reason.to_string(),
            })
        };
        // Every key inside its documented range ([`crate::ranges::body`]), > 0 and no more than
        // a wheeled robot has.
        let c = crate::check::Checker::<SpecError>::new(origin);
        let positive = |key: &str, v: f64| {
            c.in_range(&format!("{prefix}.{key}"), v, &crate::ranges::body(key))
        };
        let val = |key: &str, v: Option<f64>| {
            let d = DEFAULT_BODY.iter().find(|(k, _)| *k == key).map(|p| p.1);
            match v.or(d) {
                Some(v) => positive(key, v),
                None => Err(err(key, "(absent)".into(), "must be given")),
            }
        };
        let mass = val("mass", raw.mass)?;
        let wheel_radius = val("wheel_radius", raw.wheel_radius)?;
        // 2 wheels: a_long,max = 2 tau_max / (m r_w), as the scenarios derive it.
        let tau_max = match (raw.tau_max, raw.accel_limit) {
            (Some(_), Some(_)) => {
                return Err(err(
                    "tau_max",
                    "(given with accel_limit)".into(),
                    "give either tau_max or accel_limit (the other follows)",
                ));
            }
            (Some(t), None) => Some(positive("tau_max", t)?),
            (None, Some(a)) => Some(tau_max_for_accel(
                positive("accel_limit", a)?,
                mass,
                wheel_radius,
            )),
            (None, None) => None,
        };
        let v_min = val("v_min", raw.v_min)?;
        let speed_min = positive("speed_min", raw.speed_min.unwrap_or(v_min))?;
        let speed_max = raw
            .speed_max
            .map(|s| positive("speed_max", s))
            .transpose()?;
        if let Some(s) = speed_max.filter(|s| *s < speed_min) {
            return Err(err(
                "speed_max",
                s.to_string(),
                &format!("must be >= speed_min = {speed_min}"),
            ));
        }
        Ok(Body {
            length: val("length", raw.length)?,
            width: val("width", raw.width)?,
            mass,
            wheel_radius,
            track: val("track", raw.track)?,
            lateral_friction: val("lateral_friction", raw.lateral_friction)?,
            tau_max,
            omega_max: positive(
                "omega_max",
                raw.omega_max
                    // The FMU's default (the law's own), no clipping in practice.
                    .unwrap_or(formation_law::Params::default().omega_max),
            )?,
            k_v: val("k_v", raw.k_v)?,
            k_omega: val("k_omega", raw.k_omega)?,
            v_min,
            speed_min,
            speed_max,
        })
    }

    /// Parses a `[body]` table given as TOML (a scenario's table, checked as it is).
    pub fn from_table(table: &toml::Table, origin: &str) -> Result<Body, SpecError> {
        let raw: RawBody = table
            .clone()
            .try_into()
            .map_err(|source: toml::de::Error| SpecError::Parse {
                origin: origin.to_string(),
                message: format!("body: {}", source.to_string().trim_end()),
            })?;
        Body::from_raw(&raw, origin, "body")
    }

    /// Yaw inertia of the uniform rectangular footprint, m (L^2 + W^2) / 12 (as the rapier plant).
    pub fn inertia(&self) -> f64 {
        self.mass * (self.length * self.length + self.width * self.width) / 12.0
    }

    /// The longitudinal acceleration both wheels at tau_max give, 2 tau_max / (m r_w).
    pub fn accel_limit(&self) -> Option<f64> {
        self.tau_max
            .map(|t| accel_for_tau_max(t, self.mass, self.wheel_radius))
    }

    /// The speed the inversion of (6) divides by at worst: max(speed_min, v_min).
    pub fn v_lo(&self) -> f64 {
        self.speed_min.max(self.v_min)
    }
}

/// Where a robot's wheel-torque limit came from (a scenario gives one of `tau_max`,
/// `accel_limit`; a leader of others may give neither and runs at its followers' rho).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LimitSource {
    /// `tau_max` derived so that the largest longitudinal acceleration is `accel_limit`.
    FromAccel,
    /// `tau_max` given; `accel_limit` is the one it implies.
    FromTorque,
}

impl LimitSource {
    /// `from-accel` or `from-torque`, as summaries name it.
    pub fn as_str(self) -> &'static str {
        match self {
            LimitSource::FromAccel => "from-accel",
            LimitSource::FromTorque => "from-torque",
        }
    }
}

/// The wheel-torque limit a robot's plant enforces, resolved by the torque rule of
/// [`accel_for_tau_max`]: |tau| <= tau_max per wheel, the largest longitudinal acceleration
/// a_long,max = 2 tau_max / (m r_w) it allows, and the largest force of one wheel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueLimit {
    /// Wheel torque limit per wheel (N m).
    pub tau_max: f64,
    /// Largest longitudinal acceleration, 2 tau_max / (m r_w) (m/s^2).
    pub accel_limit: f64,
    /// Largest longitudinal force of one wheel, tau_max / r_w (N).
    pub wheel_force_max: f64,
    /// Which of the two the scenario gave.
    pub source: LimitSource,
}

impl TorqueLimit {
    /// The limit of a given torque `tau_max` on `body`'s wheels.
    pub fn from_tau_max(tau_max: f64, body: &Body) -> TorqueLimit {
        TorqueLimit {
            tau_max,
            accel_limit: accel_for_tau_max(tau_max, body.mass, body.wheel_radius),
            wheel_force_max: tau_max / body.wheel_radius,
            source: LimitSource::FromTorque,
        }
    }

    /// The torque that gives exactly the longitudinal acceleration `accel` on `body`.
    pub fn from_accel(accel: f64, body: &Body) -> TorqueLimit {
        let tau_max = tau_max_for_accel(accel, body.mass, body.wheel_radius);
        TorqueLimit {
            tau_max,
            accel_limit: accel,
            wheel_force_max: tau_max / body.wheel_radius,
            source: LimitSource::FromAccel,
        }
    }
}
