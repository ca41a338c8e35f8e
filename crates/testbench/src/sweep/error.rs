//! The sweep's error type: what went wrong, and which seed, file, key or value it was.

use formation_sim::error::{SimError, Source};
use std::fmt;

/// Why a sweep, a merge or a worst-case study could not complete.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A command-line argument is missing or malformed (exit 2).
    #[error("{0}")]
    Usage(String),
    /// Well-formed inputs that do not make a whole, e.g. shards that miss some runs (exit 1:
    /// refused, not a usage error).
    #[error("{0}")]
    Refused(String),
    /// Loading the scenario, reading or writing a file failed (the error names the file).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// One run of the sweep failed: its seed and the run's error.
    #[error("run with seed {seed}: {source}")]
    Run { seed: u64, source: SimError },
    /// The designer could not compute the worst case for a follower (its error is the source,
    /// boxed: it is larger than the other variants).
    #[error("worst case of {follower}: {source}")]
    Designer {
        follower: String,
        source: Box<designer::DesignError>,
    },
    /// A design spec (at one point of a parameter sweep) is not valid: the designer's or the
    /// TOML parser's error (which names the spec file, the key and the value) is the source.
    #[error("{point}: {}", formation_sim::error::trimmed(&**.source))]
    Spec { point: String, source: Source },
}

/// An output path refused by the output-path rule, or a staged write that failed.
impl From<output_guard::GuardError> for SweepError {
    fn from(e: output_guard::GuardError) -> Self {
        SweepError::Sim(e.into())
    }
}

/// An `Invalid` error on `file`: `key` = `value`: `reason`.
pub fn invalid(
    file: &str,
    key: impl Into<String>,
    value: impl fmt::Display,
    reason: impl Into<String>,
) -> SweepError {
    SweepError::Sim(SimError::Invalid {
        file: file.to_string(),
        key: key.into(),
        value: value.to_string(),
        reason: reason.into(),
    })
}
