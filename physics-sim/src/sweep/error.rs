//! The sweep's error type: what went wrong, and which seed, file, key or value it was.

use crate::error::SimError;
use std::fmt;

/// Why a sweep, a merge or a worst-case study could not complete.
#[derive(Debug, Clone, PartialEq)]
pub enum SweepError {
    /// A command-line argument is missing or malformed.
    Usage(String),
    /// Loading the scenario, reading or writing a file failed (the error names the file).
    Sim(SimError),
    /// One run of the sweep failed: its seed and the run's error.
    Run { seed: u64, source: SimError },
    /// The designer could not compute the worst case for a follower.
    Designer { follower: String, message: String },
    /// A design spec (at one point of a parameter sweep) is not valid: the designer's message,
    /// which names the spec file, the key and the value.
    Spec { point: String, message: String },
}

impl fmt::Display for SweepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SweepError::Usage(m) => write!(f, "{m}"),
            SweepError::Sim(e) => write!(f, "{e}"),
            SweepError::Run { seed, source } => write!(f, "run with seed {seed}: {source}"),
            SweepError::Designer { follower, message } => {
                write!(f, "worst case of {follower}: {message}")
            }
            SweepError::Spec { point, message } => write!(f, "{point}: {message}"),
        }
    }
}

impl std::error::Error for SweepError {}

impl From<SimError> for SweepError {
    fn from(e: SimError) -> Self {
        SweepError::Sim(e)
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
