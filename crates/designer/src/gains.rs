//! The gains file, read by formation-spec's one reader ([`formation_spec::gains`]) with the
//! designer's error type: the `K` of a designer result (`designer design SPEC -o gains.json`) or
//! of any JSON object `{"K": [[...], ...]}`, as the [`Gain`] of u = K e (9).

use crate::error::DesignError;
use formation_spec::Gain;
use std::path::Path;

/// Reads `K` from a gains file; errors name the file and the key.
pub fn read_gains(path: &Path) -> Result<Gain, DesignError> {
    Ok(formation_spec::gains::read_gains(path)?)
}

/// Reads a gains file once: its `K` and the whole JSON document (a designer result's bounds,
/// for the FMU's documentation).
pub fn read_gains_file(path: &Path) -> Result<(Gain, serde_json::Value), DesignError> {
    Ok(formation_spec::gains::read_gains_file(path)?)
}

/// `K` from the text of a gains file; `origin` names it in errors (its shape against a spec is
/// checked by `certify`).
pub fn gains_from_json(text: &str, origin: &str) -> Result<Gain, DesignError> {
    Ok(formation_spec::gains::gains_from_json(text, origin)?)
}
