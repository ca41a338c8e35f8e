//! Solving a [`Program`] and turning the solver's failures into the designer's errors, one typed
//! error per way a solve can fail.

use crate::error::DesignError;
use crate::lmi::{Program, SolveFailure, Solved};
use formation_spec::spec::SolverSettings;

/// What a dual infeasibility (the solver's "unbounded") means for a program.
pub enum IfUnbounded<'a> {
    /// The program can be unbounded as posed: why, and which key bounds it.
    Explain(&'a str),
    /// The objective is bounded (the reason given): a dual-infeasibility report is the solver's
    /// numerical trouble on badly scaled data, reported as a solver failure with what to change.
    Bounded(&'a str),
}

/// Solves `p`; `what` names the problem in errors, `unbounded` says what a dual infeasibility
/// means for it.
pub fn solve_or_explain(
    p: &Program,
    settings: &SolverSettings,
    what: &str,
    unbounded: IfUnbounded,
) -> Result<Solved, DesignError> {
    p.solve(settings).map_err(|u| {
        let (status, iterations) = (u.status, u.iterations);
        let solver = |reason: String| DesignError::Solver {
            status,
            iterations,
            reason: format!("{what}: {reason}"),
        };
        match (u.failure, &unbounded) {
            (SolveFailure::Unbounded, IfUnbounded::Explain(why)) => DesignError::Unbounded {
                reason: format!(
                    "{what}: the solver reports {status} after {iterations} iterations: {why}"
                ),
            },
            (SolveFailure::Unbounded, IfUnbounded::Bounded(why)) => solver(format!(
                "the solver reports {status} after {iterations} iterations, but {why}: a \
                 numerical failure on badly scaled data, not a property of the spec (values \
                 nearer the middle of their ranges, docs/designer.md, or a larger `margin` may help)"
            )),
            (SolveFailure::Infeasible, _) => DesignError::Infeasible {
                reason: format!(
                    "{what}: the solver reports {status} after {iterations} iterations: no R, S, \
                     delta satisfy the LMIs (try a smaller alpha, Remark 4, or a larger budget)"
                ),
            },
            (SolveFailure::IterationLimit, _) => solver(format!(
                "neither a solution nor an infeasibility certificate within the iteration limit \
                 max_iter = {} (raise `[solver] max_iter` in the spec or pass --max-iter)",
                settings.max_iter
            )),
            (SolveFailure::TimeLimit, _) => solver("the solver's time limit was reached".to_string()),
            (SolveFailure::NoProgress, _) => solver(format!(
                "the iterates stopped making progress after {iterations} iterations (a problem at \
                 the edge of feasibility: a larger `margin`, or a b or alpha further from the \
                 threshold, may help)"
            )),
            (SolveFailure::Numerical, _) => solver(format!(
                "a factorisation failed after {iterations} iterations (badly scaled data?)"
            )),
            (SolveFailure::NotRun, _) => solver(format!(
                "the solver did not run{}",
                u.detail.map(|d| format!(": {d}")).unwrap_or_default()
            )),
        }
    })
}
