//! The testbench's error type: every variant says what was wrong and where.

use std::fmt;

/// Why a scenario could not be loaded or run.
#[derive(Debug, Clone, PartialEq)]
pub enum SimError {
    /// The scenario (or another input file) could not be read or parsed. `file` names it;
    /// `message` is the reader's or TOML parser's message (which names the key and line).
    Parse { file: String, message: String },
    /// A key has a value outside its domain: `file: key = value: reason`.
    Invalid {
        file: String,
        key: String,
        value: String,
        reason: String,
    },
    /// The FMU could not be loaded, lacks a variable of the contract, or an FMI call failed.
    Fmu { fmu: String, message: String },
    /// Writing an output file failed.
    Output { path: String, message: String },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::Parse { file, message } => write!(f, "{file}: {message}"),
            SimError::Invalid {
                file,
                key,
                value,
                reason,
            } => write!(f, "{file}: `{key}` = {value}: {reason}"),
            SimError::Fmu { fmu, message } => write!(f, "FMU {fmu}: {message}"),
            SimError::Output { path, message } => write!(f, "cannot write {path}: {message}"),
        }
    }
}

impl std::error::Error for SimError {}

impl From<designer::check::Invalid> for SimError {
    fn from(e: designer::check::Invalid) -> Self {
        SimError::Invalid {
            file: e.origin,
            key: e.key,
            value: e.value,
            reason: e.reason,
        }
    }
}

/// Shorthand for an output error on `path`.
pub fn output_error(path: &std::path::Path, e: impl fmt::Display) -> SimError {
    SimError::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}
