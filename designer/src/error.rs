//! The designer's one error type: every variant says what was wrong and where.

use std::fmt;

/// Why a design, certification or spec could not be had.
#[derive(Debug, Clone, PartialEq)]
pub enum DesignError {
    /// The spec (or gains) file could not be read or parsed; `origin` is the file name.
    Parse { origin: String, message: String },
    /// A key has a value outside its domain: `key = value` and why.
    InvalidValue {
        origin: String,
        key: String,
        value: String,
        reason: String,
    },
    /// The problem as posed has no finite optimum (the solver's dual infeasibility).
    Unbounded { reason: String },
    /// The LMIs have no solution (the solver's primal infeasibility).
    Infeasible { reason: String },
    /// The solver returned an optimum that is degenerate (R at the margin, K meaningless).
    Degenerate { reason: String },
    /// The solver stopped without a usable solution.
    Solver { status: String, reason: String },
    /// The returned point does not pass its own re-check in f64.
    CertificateFailed { reason: String },
}

impl fmt::Display for DesignError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DesignError::Parse { origin, message } => write!(f, "{origin}: {message}"),
            DesignError::InvalidValue {
                origin,
                key,
                value,
                reason,
            } => {
                write!(f, "{origin}: `{key}` = {value}: {reason}")
            }
            DesignError::Unbounded { reason } => write!(f, "unbounded: {reason}"),
            DesignError::Infeasible { reason } => write!(f, "infeasible: {reason}"),
            DesignError::Degenerate { reason } => write!(f, "degenerate optimum: {reason}"),
            DesignError::Solver { status, reason } => write!(f, "solver status {status}: {reason}"),
            DesignError::CertificateFailed { reason } => write!(f, "certificate failed: {reason}"),
        }
    }
}

impl std::error::Error for DesignError {}

impl DesignError {
    /// Names the spec a solver-side error came from (spec errors already carry it).
    pub fn in_spec(self, origin: &str) -> DesignError {
        let tag = |reason: String| format!("{origin}: {reason}");
        match self {
            DesignError::Unbounded { reason } => DesignError::Unbounded {
                reason: tag(reason),
            },
            DesignError::Infeasible { reason } => DesignError::Infeasible {
                reason: tag(reason),
            },
            DesignError::Degenerate { reason } => DesignError::Degenerate {
                reason: tag(reason),
            },
            DesignError::Solver { status, reason } => DesignError::Solver {
                status,
                reason: tag(reason),
            },
            DesignError::CertificateFailed { reason } => DesignError::CertificateFailed {
                reason: tag(reason),
            },
            e @ (DesignError::Parse { .. } | DesignError::InvalidValue { .. }) => e,
        }
    }
}
