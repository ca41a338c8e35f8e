//! The designer's one error type (thiserror): every variant says what was wrong and where, and
//! keeps the error it came from as its source.

use crate::lmi::Status;

/// Why a design, certification or spec could not be had.
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    /// A file (spec or gains) could not be read; `origin` is the file name.
    #[error("{origin}: cannot read the {what}: {source}")]
    Read {
        origin: String,
        /// "spec" or "gains".
        what: &'static str,
        #[source]
        source: std::io::Error,
    },
    /// The spec is not valid TOML for the spec's keys (unknown key, wrong type, ...).
    #[error("{origin}: {}", .source.to_string().trim_end())]
    Toml {
        origin: String,
        #[source]
        source: toml::de::Error,
    },
    /// A gains file is not valid JSON.
    #[error("{origin}: not valid JSON: {source}")]
    Json {
        origin: String,
        #[source]
        source: serde_json::Error,
    },
    /// The spec (or gains) could not be parsed; `origin` is the file name.
    #[error("{origin}: {message}")]
    Parse { origin: String, message: String },
    /// A key has a value outside its domain: `key = value` and why.
    #[error("{origin}: `{key}` = {value}: {reason}")]
    InvalidValue {
        origin: String,
        key: String,
        value: String,
        reason: String,
    },
    /// The problem as posed has no finite optimum (the solver's dual infeasibility).
    #[error("unbounded: {reason}")]
    Unbounded { reason: String },
    /// The LMIs have no solution (the solver's primal infeasibility).
    #[error("infeasible: {reason}")]
    Infeasible { reason: String },
    /// The gains K cannot be certified under the spec: the LMI has no solution for this K at
    /// this b (or at any b). Decided from K before any solve, never from an iteration count.
    #[error("{reason}")]
    NotCertified {
        /// The b asked for (Theorem 2), None for Theorem 1.
        b: Option<f64>,
        /// (29) with S = K R has a solution exactly for b above this (None: for no b).
        b_threshold: Option<f64>,
        reason: String,
    },
    /// The solver returned an optimum that is degenerate (R at the margin, K meaningless).
    #[error("degenerate optimum: {reason}")]
    Degenerate { reason: String },
    /// The solver stopped without a usable solution (iteration limit, numerical error, ...).
    #[error("solver status {status}: {reason}")]
    Solver {
        status: Status,
        iterations: u32,
        reason: String,
    },
    /// The gains are certified but the wheels cannot follow their commands: the binding limit,
    /// its numbers and the smallest change that makes it feasible ([`crate::actuators`]; the
    /// check is [`crate::actuator_check`]'s).
    #[error("{origin}: {message}")]
    ActuatorLimit {
        origin: String,
        message: String,
        check: Box<crate::actuator_check::ActuatorCheck>,
    },
    /// No point at this b meets Theorem 2's input bound `theorem2.u_max` on its certified set
    /// ([`crate::theorem2::with_input_bound`]); `free_peak` is sup ||K e|| of the design without
    /// the bound (any u_max above it is met).
    #[error("infeasible: {reason}")]
    InputBound {
        u_max: f64,
        free_peak: f64,
        reason: String,
    },
    /// The returned point does not pass its own re-check in f64.
    #[error("certificate failed: {reason}")]
    CertificateFailed { reason: String },
}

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
            DesignError::NotCertified {
                b,
                b_threshold,
                reason,
            } => DesignError::NotCertified {
                b,
                b_threshold,
                reason: tag(reason),
            },
            DesignError::Degenerate { reason } => DesignError::Degenerate {
                reason: tag(reason),
            },
            DesignError::Solver {
                status,
                iterations,
                reason,
            } => DesignError::Solver {
                status,
                iterations,
                reason: tag(reason),
            },
            DesignError::CertificateFailed { reason } => DesignError::CertificateFailed {
                reason: tag(reason),
            },
            DesignError::InputBound {
                u_max,
                free_peak,
                reason,
            } => DesignError::InputBound {
                u_max,
                free_peak,
                reason: tag(reason),
            },
            e @ (DesignError::Read { .. }
            | DesignError::Toml { .. }
            | DesignError::Json { .. }
            | DesignError::Parse { .. }
            | DesignError::InvalidValue { .. }
            | DesignError::ActuatorLimit { .. }) => e,
        }
    }

    /// Whether the error is about the input (spec or gains), not about one solve.
    pub fn is_input_error(&self) -> bool {
        match self {
            DesignError::Read { .. }
            | DesignError::Toml { .. }
            | DesignError::Json { .. }
            | DesignError::Parse { .. }
            | DesignError::InvalidValue { .. } => true,
            DesignError::Unbounded { .. }
            | DesignError::Infeasible { .. }
            | DesignError::NotCertified { .. }
            | DesignError::Degenerate { .. }
            | DesignError::Solver { .. }
            | DesignError::ActuatorLimit { .. }
            | DesignError::InputBound { .. }
            | DesignError::CertificateFailed { .. } => false,
        }
    }
}

/// A spec, body or gains file error of formation-spec: the variant of the same name and text.
impl From<formation_spec::SpecError> for DesignError {
    fn from(e: formation_spec::SpecError) -> Self {
        use formation_spec::SpecError;
        match e {
            SpecError::Read {
                origin,
                what,
                source,
            } => DesignError::Read {
                origin,
                what,
                source,
            },
            SpecError::Toml { origin, source } => DesignError::Toml { origin, source },
            SpecError::Json { origin, source } => DesignError::Json { origin, source },
            SpecError::Parse { origin, message } => DesignError::Parse { origin, message },
            SpecError::Invalid(e) => e.into(),
        }
    }
}

/// The same, boxed (the testbench keeps a designer error boxed in its sweep errors).
impl From<formation_spec::SpecError> for Box<DesignError> {
    fn from(e: formation_spec::SpecError) -> Self {
        Box::new(e.into())
    }
}

impl From<formation_spec::check::Invalid> for DesignError {
    fn from(e: formation_spec::check::Invalid) -> Self {
        DesignError::InvalidValue {
            origin: e.origin,
            key: e.key,
            value: e.value,
            reason: e.reason,
        }
    }
}
