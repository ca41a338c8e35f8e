//! Solving a [`Program`] and turning the solver's failures into the designer's errors, one typed
//! error per way a solve can fail.

use crate::error::DesignError;
use crate::lmi::{Program, SolveFailure, Solved, SolverSettings};

/// Solves `p`; `what` names the problem in errors, `unbounded_why` explains a dual infeasibility.
pub fn solve_or_explain(
    p: &Program,
    settings: &SolverSettings,
    what: &str,
    unbounded_why: impl FnOnce() -> String,
) -> Result<Solved, DesignError> {
    p.solve(settings).map_err(|u| {
        let (status, iterations) = (u.status, u.iterations);
        let solver = |reason: String| DesignError::Solver {
            status,
            iterations,
            reason: format!("{what}: {reason}"),
        };
        match u.failure {
            SolveFailure::Unbounded => DesignError::Unbounded {
                reason: format!(
                    "{what}: the solver reports {status} after {iterations} iterations: {}",
                    unbounded_why()
                ),
            },
            SolveFailure::Infeasible => DesignError::Infeasible {
                reason: format!(
                    "{what}: the solver reports {status} after {iterations} iterations: no R, S, \
                     delta satisfy the LMIs (try a smaller alpha, Remark 4, or a larger budget)"
                ),
            },
            SolveFailure::IterationLimit => solver(format!(
                "neither a solution nor an infeasibility certificate within the iteration limit \
                 max_iter = {} (raise `[solver] max_iter` in the spec or pass --max-iter)",
                settings.max_iter
            )),
            SolveFailure::TimeLimit => solver("the solver's time limit was reached".to_string()),
            SolveFailure::NoProgress => solver(format!(
                "the iterates stopped making progress after {iterations} iterations (a problem at \
                 the edge of feasibility: a larger `margin`, or a b or alpha further from the \
                 threshold, may help)"
            )),
            SolveFailure::Numerical => solver(format!(
                "a factorisation failed after {iterations} iterations (badly scaled data?)"
            )),
            SolveFailure::NotRun => solver(format!(
                "the solver did not run{}",
                u.detail.map(|d| format!(": {d}")).unwrap_or_default()
            )),
        }
    })
}
