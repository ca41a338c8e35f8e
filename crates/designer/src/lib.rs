//! LMI gain design and certification for leader-follower formation control of unicycles
//! under measurement error (the paper, in our words in docs/paper.md), on the Clarabel conic solver.
//!
//! Entry points: [`design`] (the spec's `method`), [`certify`] (gains a user brings) and
//! [`sweep_b`] (Theorem 2 over a range of b). Every result carries its certificate
//! ([`result::Certificate`]): a result whose certificate fails is returned as an error.
//!
//! When A = A1 (x) I_q and B = B1 (x) I_q (the paper's two identical axes), the programs are solved
//! per axis and lifted ([`symmetry`]); the certificate is always checked on the full problem.

pub mod actuator_check;
pub mod actuators;
pub mod certificate;
pub mod chain;
pub mod error;
pub mod gains;
pub mod linalg;
pub mod lmi;
pub mod result;
pub mod sampled;
pub mod solve;
pub mod symmetry;
pub mod theorem1;
pub mod theorem2;
pub mod worst_case;

mod assemble;
mod sweep;

// Moved to formation-spec (solver-free); re-exported at their old paths.

pub use chain::{ChainResult, design_chain};
pub use error::DesignError;
pub use gains::read_gains;
pub use lmi::Status;
pub use result::{Bounds, DesignResult, ResultMethod, SweepResult};
pub use sweep::sweep_b;

use formation_spec::spec::{self, MethodSpec, Spec};
use nalgebra::DMatrix;

/// Designs gains with the method named by the spec (`theorem1`, `theorem2`, `min-bound`). For
/// Theorem 2 and the minimum-bound design with a b range, the result is the one at the b with the
/// smallest e_p_bar (e_p_bar_min of Theorem 2).
pub fn design(spec: &Spec) -> Result<DesignResult, DesignError> {
    spec.validate()?;
    match spec.design {
        MethodSpec::Theorem1(o) => assemble::theorem1_design(spec, &o),
        MethodSpec::Theorem2(_) | MethodSpec::MinBound(_) => sweep::best_over_b(spec, None),
    }
    .and_then(|res| with_sampled(spec, res))
    .and_then(|res| with_actuators(spec, res))
    .map_err(|e| e.in_spec(&spec.origin))
}

/// Certifies a gain K (m x n) that the user brings: the smallest radius r of Theorem 1, or the
/// smallest e_p_bar of Theorem 2 (at the spec's b, or the best over its b range), that the LMIs
/// can certify with K fixed. The spec's `method` picks which (`theorem1`, or `theorem2` /
/// `min-bound` for the Theorem 2 bound). A [`formation_spec::Gain`] passes as it is (it reads as its matrix).
pub fn certify(spec: &Spec, k: &DMatrix<f64>) -> Result<DesignResult, DesignError> {
    spec.validate()?;
    check_gain(spec, k)?;
    match spec.design {
        MethodSpec::Theorem1(_) => assemble::theorem1_certify(spec, k),
        MethodSpec::Theorem2(_) | MethodSpec::MinBound(_) => {
            sweep::best_over_b(spec, Some(k)).map(|mut res| {
                res.assumptions.push(b_used(spec, res.bounds.b));
                res
            })
        }
    }
    .and_then(|res| with_sampled(spec, res))
    .and_then(|res| with_actuators(spec, res))
    .map_err(|e| e.in_spec(&spec.origin))
}

/// The start of the assumption that says which b a Theorem 2 certification used (`designer
/// certify` adds it to the result's assumptions: the spec's fixed b, or the best of its b range).
pub const B_USED: &str = "b used:";

/// Which b a certification of given gains used: the spec's fixed b, or the best of its b range
/// (a scenario's `[certify]` may fix another b, so two reports of the same gains can differ).
fn b_used(spec: &Spec, b: Option<f64>) -> String {
    let b = b.map_or("none".to_string(), |b| format!("{b}"));
    match spec.design.b() {
        Some(spec::BChoice::One(_)) => format!("{B_USED} {b}, the spec's fixed b (theorem2.b)"),
        Some(spec::BChoice::Range { from, to, points }) => format!(
            "{B_USED} {b}, the best of the spec's b range [{from}, {to}] ({points} points; \
             theorem2.b_from, b_to, b_points)"
        ),
        None => format!("{B_USED} {b}"),
    }
}

/// Adds the sampled-loop certificate at the spec's control period (when it has one and its
/// axes are two identical decoupled ones; otherwise an assumption line says why there is none).
fn with_sampled(spec: &Spec, mut res: DesignResult) -> Result<DesignResult, DesignError> {
    // Never fatal: the continuous-time result stands; a missing figure is said in words.
    let Some(h) = spec.control_period else {
        return Ok(res);
    };
    let k = res.k.clone();
    if worst_case::per_axis(&spec.a, &spec.b, &k).is_err() {
        res.assumptions.push(
            "no sampled-loop figure: it is computed for two identical decoupled axes only"
                .to_string(),
        );
        return Ok(res);
    }
    let s = match sampled::sampled_bound(&spec.a, &spec.b, &k, h, &spec.noise_box(), spec.rho) {
        Ok(s) => s,
        Err(e) => {
            res.assumptions
                .push(format!("no sampled-loop figure at h = {h} s: {e}"));
            return Ok(res);
        }
    };
    res.assumptions.push(format!(
        "sampled.e_p_sampled = {:.6e} m bounds sup_t ||e_p(t)|| of the sampled loop (zero-order \
         hold at h = {h} s, noise sampled once a period in the box the Deltas enclose, ||s^l|| <= \
         rho at every instant, between the samples included) while nothing saturates; the bounds \
         of Theorems 1 and 2 are of the continuous-time loop",
        s.e_p_sampled
    ));
    res.sampled = Some(s);
    Ok(res)
}

/// Adds the actuator check of the spec's `[body]`; a limit that binds is a refusal
/// ([`DesignError::ActuatorLimit`]) naming the limit and the smallest change that makes it hold.
pub(crate) fn with_actuators(
    spec: &Spec,
    mut res: DesignResult,
) -> Result<DesignResult, DesignError> {
    let Some(body) = &spec.body else {
        return Ok(res);
    };
    if res.actuators.is_some() {
        return Ok(res); // checked already (a point of a b sweep)
    }
    let k = res.k.clone();
    let check = actuators::check(spec, &k, body, spec.u_limit)?;
    if let Some(message) = check.refusal() {
        return Err(DesignError::ActuatorLimit {
            origin: spec.origin.clone(),
            message,
            check: Box::new(check),
        });
    }
    res.actuators = Some(check);
    Ok(res)
}

/// K must be m x n and finite.
fn check_gain(spec: &Spec, k: &DMatrix<f64>) -> Result<(), DesignError> {
    let bad = |value: String, reason: String| DesignError::InvalidValue {
        origin: "gains".to_string(),
        key: "K".to_string(),
        value,
        reason,
    };
    if k.shape() != (spec.m(), spec.n()) {
        return Err(bad(
            format!("{} x {}", k.nrows(), k.ncols()),
            format!(
                "must be m x n = {} x {} for the spec's B and A",
                spec.m(),
                spec.n()
            ),
        ));
    }
    if let Some(v) = k.iter().find(|v| !v.is_finite()) {
        return Err(bad(v.to_string(), "every entry must be finite".to_string()));
    }
    Ok(())
}
