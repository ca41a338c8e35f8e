//! The tagged tables: `[reference]` by its `kind` and each noise channel by its `kind`, read into
//! the reference and the noise models.

use super::Checker;
use super::ranges::MAX_ANGLE;
use super::ranges::MAX_NOISE;
use super::ranges::MAX_SPEED;
use super::ranges::PhysicalRange;
use super::raw::RawNoise;
use super::raw::RawReference;
use crate::error::SimError;
use crate::noise::NoiseModel;
use crate::reference::Reference;

/// `[reference]` as the variant its `kind` names; errors name `reference`, the key and value.
pub(super) fn raw_reference(c: &Checker, t: &toml::Table) -> Result<RawReference, SimError> {
    tagged(c, "reference", t)
}

/// The table `t` at `key` (`reference`, `robots[1].noise.pos`) read as the enum variant its
/// `kind` names: `{kind = k, keys}` becomes `{k: {keys}}`, externally tagged, so that serde's
/// error names the key and value (`invalid type: string "zz", expected f64 for key `lo``);
/// the message is prefixed with `[key] (kind = "k")`.
pub(super) fn tagged<T: serde::de::DeserializeOwned>(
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
pub(super) fn reference(c: &Checker, r: &RawReference) -> Result<Reference, SimError> {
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
pub(super) fn rate_for_speed(c: &Checker, rate: f64, reach: f64) -> Result<f64, SimError> {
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
pub(super) fn noise_model(
    c: &Checker,
    key: &str,
    t: Option<&toml::Table>,
) -> Result<NoiseModel, SimError> {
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
