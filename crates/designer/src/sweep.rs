//! Theorem 2 over a range of b: e_p_bar_min = min over 0 < b < b_f of e_p_bar (after (38)).
//! Every point is solved per axis where possible and certified; the points run in parallel (rayon).

use crate::assemble::{Family, theorem2_point, theorem2_result};
use crate::error::DesignError;
use crate::result::{DesignResult, SweepPoint, SweepResult};
use formation_spec::ranges;
use formation_spec::spec::{BChoice, Method, MethodSpec, Spec, Target};
use nalgebra::DMatrix;
use rayon::prelude::*;
use std::time::Instant;

/// One b and what it gave.
type PointOutcome = (f64, Result<DesignResult, DesignError>);

/// `points` values of b evenly spread over [from, to].
fn grid(from: f64, to: f64, points: usize) -> Vec<f64> {
    if points == 1 {
        return vec![from];
    }
    (0..points)
        .map(|i| from + (to - from) * i as f64 / (points - 1) as f64)
        .collect()
}

/// Solves and certifies at one b; a point-local failure (degenerate, infeasible, solver, certificate)
/// is kept as the point's note, a spec error is returned.
fn at_b(
    spec: &Spec,
    b: f64,
    k: Option<&DMatrix<f64>>,
) -> Result<Result<DesignResult, DesignError>, DesignError> {
    let outcome = theorem2_point(spec, b, k)
        .and_then(|(pt, bounds, reduced)| {
            theorem2_result(spec, b, k, &pt, &bounds, reduced, &[&pt.solved])
        })
        // With a [body], a point whose commands the wheels cannot follow is no candidate: the
        // design returns the best b whose actuator check holds, or the refusal (issue 10).
        .and_then(|res| crate::with_actuators(spec, res));
    match outcome {
        Err(e) if e.is_input_error() => Err(e),
        other => Ok(other),
    }
}

/// The library's guard on a b range (the command line checks its flags first, naming them):
/// the spec's keys' ranges ([`formation_spec::ranges`]), `to > from`, and a Theorem 2 method.
fn check_range(spec: &Spec, from: f64, to: f64, points: usize) -> Result<(), DesignError> {
    let c = formation_spec::check::Checker::<DesignError>::new(&spec.origin);
    c.in_range("theorem2.b_from", from, &ranges::B)?;
    c.in_range("theorem2.b_to", to, &ranges::B)?;
    if to <= from {
        return Err(c.err(
            "theorem2.b_to",
            ranges::number(to),
            &format!("must be > b_from = {}", ranges::number(from)),
        ));
    }
    if !ranges::B_POINTS.contains(points as f64) {
        return Err(c.err("theorem2.b_points", points, &ranges::B_POINTS.rule()));
    }
    if spec.method() == Method::Theorem1 {
        return Err(c.err(
            "method",
            "\"theorem1\"",
            "the b sweep is for theorem2 or min-bound",
        ));
    }
    Ok(())
}

fn sweep_points(
    spec: &Spec,
    bs: &[f64],
    k: Option<&DMatrix<f64>>,
) -> Result<Vec<PointOutcome>, DesignError> {
    bs.par_iter()
        .map(|&b| at_b(spec, b, k).map(|r| (b, r)))
        .collect()
}

fn best(
    points: Vec<PointOutcome>,
    spec: &Spec,
) -> Result<(Vec<SweepPoint>, DesignResult), DesignError> {
    // The bound being minimised: ||e_p||'s, or ||e_v||'s for Remark 5's design.
    let velocity = match spec.design {
        MethodSpec::Theorem2(o) => o.target == Target::Velocity,
        MethodSpec::MinBound(_) | MethodSpec::Theorem1(_) => false,
    };
    let key = |r: &DesignResult| match velocity {
        true => r.bounds.e_v_bar,
        false => r.bounds.e_p_bar,
    };
    let mut best: Option<DesignResult> = None;
    let mut first_error = None;
    let mut out = Vec::with_capacity(points.len());
    for (b, r) in points {
        match r {
            Ok(res) => {
                let e_p_bar = res.bounds.e_p_bar.expect("Theorem 2 results carry e_p_bar");
                out.push(SweepPoint {
                    b,
                    e_p_bar: Some(e_p_bar),
                    e_v_bar: res.bounds.e_v_bar,
                    k: Some(res.k.clone()),
                    note: None,
                });
                let bound = key(&res).unwrap_or(f64::INFINITY);
                if best
                    .as_ref()
                    .is_none_or(|bst| bound < key(bst).unwrap_or(f64::INFINITY))
                {
                    best = Some(res);
                }
            }
            Err(e) => {
                let note = match &e {
                    DesignError::Degenerate { .. } => format!("no non-trivial optimum: {e}"),
                    _ => e.to_string(),
                };
                out.push(SweepPoint {
                    b,
                    e_p_bar: None,
                    e_v_bar: None,
                    k: None,
                    note: Some(note),
                });
                // A refusal by the actuators, then one by the input bound, says more than a b
                // without an optimum.
                let rank = |e: &DesignError| match e {
                    DesignError::ActuatorLimit { .. } => 2,
                    DesignError::InputBound { .. } => 1,
                    _ => 0,
                };
                let replaces = first_error.as_ref().is_some_and(|f| rank(&e) > rank(f));
                if replaces || first_error.is_none() {
                    first_error = Some(e);
                }
            }
        }
    }
    match best {
        Some(b) => Ok((out, b)),
        None => Err(first_error.unwrap_or_else(|| DesignError::Infeasible {
            reason: format!("{}: no b in the range gives a result", spec.origin),
        })),
    }
}

/// Theorem 2 (or the minimum-bound design, or the certification of `k` when given) at the spec's
/// b, or the best over its b range.
pub(crate) fn best_over_b(
    spec: &Spec,
    k: Option<&DMatrix<f64>>,
) -> Result<DesignResult, DesignError> {
    match Family::of(spec)?.b() {
        BChoice::One(b) => at_b(spec, b, k)?,
        BChoice::Range { from, to, points } => {
            check_range(spec, from, to, points)?;
            let outcome = best(sweep_points(spec, &grid(from, to, points), k)?, spec);
            outcome.map(|(_, r)| r).map_err(|e| over_range(e, from, to))
        }
    }
}

/// A certification that fails at every b of a range is reported for the range.
fn over_range(e: DesignError, from: f64, to: f64) -> DesignError {
    match e {
        DesignError::NotCertified {
            b_threshold: Some(b_k),
            ..
        } => DesignError::NotCertified {
            b: None,
            b_threshold: Some(b_k),
            reason: format!(
                "K does not certify at any b in [{from}, {to}] (LMI (29) infeasible for this K \
                 there): it certifies for b > b_K = {b_k:.4}: move `[theorem2] b_from`, `b_to` above it"
            ),
        },
        other => other,
    }
}

/// The b sweep of `designer sweep-b`: every point (those without a non-trivial optimum marked)
/// and e_p_bar_min with the b that attains it.
pub fn sweep_b(spec: &Spec, from: f64, to: f64, points: usize) -> Result<SweepResult, DesignError> {
    spec.validate()?;
    check_range(spec, from, to, points)?;
    let start = Instant::now();
    let (points, best) = best(sweep_points(spec, &grid(from, to, points), None)?, spec)
        .map_err(|e| e.in_spec(&spec.origin))?;
    Ok(SweepResult {
        method: spec.method(),
        e_p_bar_min: best.bounds.e_p_bar.unwrap_or(f64::NAN),
        b_min: best.bounds.b.unwrap_or(f64::NAN),
        certified: best.certified,
        best,
        points,
        milliseconds: start.elapsed().as_secs_f64() * 1e3,
    })
}
