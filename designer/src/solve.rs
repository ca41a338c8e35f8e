//! Solving a [`Program`] and turning the solver's failures into the designer's errors.

use crate::error::DesignError;
use crate::lmi::{Program, SolveFailure, Solved};

/// Solves `p`; `what` names the problem in errors, `unbounded_why` explains a dual infeasibility.
pub fn solve_or_explain(
    p: &Program,
    what: &str,
    unbounded_why: impl FnOnce() -> String,
) -> Result<Solved, DesignError> {
    p.solve().map_err(|(failure, status, iterations)| match failure {
        SolveFailure::Unbounded => DesignError::Unbounded {
            reason: format!("{what}: the solver reports {status} after {iterations} iterations: {}", unbounded_why()),
        },
        SolveFailure::Infeasible => DesignError::Infeasible {
            reason: format!(
                "{what}: the solver reports {status} after {iterations} iterations: no R, S, delta satisfy \
                 the LMIs (try a smaller alpha, Remark 4, or a larger budget)"
            ),
        },
        SolveFailure::Other(_) => DesignError::Solver {
            status,
            reason: format!("{what}: no usable solution after {iterations} iterations"),
        },
    })
}
