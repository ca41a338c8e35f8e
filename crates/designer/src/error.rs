//! The designer's one error type (thiserror): every variant says what was wrong and where, and
//! keeps the error it came from as its source.

use crate::lmi::Status;

/// Why a design, certification or spec could not be had.
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    /// A spec or gains file that could not be read or parsed (formation-spec's error: it names
    /// the file and, for TOML, the line).
    #[error(transparent)]
    Spec(formation_spec::SpecError),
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
            e @ (DesignError::Spec(_)
            | DesignError::InvalidValue { .. }
            | DesignError::ActuatorLimit { .. }) => e,
        }
    }

    /// Whether the error is about the input (spec or gains), not about one solve.
    pub fn is_input_error(&self) -> bool {
        match self {
            DesignError::Spec(_) | DesignError::InvalidValue { .. } => true,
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

/// A spec, body or gains file error of formation-spec: an invalid value as
/// [`DesignError::InvalidValue`] (the variant the designer's own checks give), anything else as
/// [`DesignError::Spec`].
impl From<formation_spec::SpecError> for DesignError {
    fn from(e: formation_spec::SpecError) -> Self {
        match e {
            formation_spec::SpecError::Invalid(e) => e.into(),
            other => DesignError::Spec(other),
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
