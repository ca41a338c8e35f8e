//! Reading a spec: the TOML keys as serde reads them ([`RawSpec`]), then every key checked
//! once, in the order of the file's documentation, into a typed [`Spec`].

use super::{
    BChoice, DEFAULT_MARGIN, DEFAULT_MAX_ITER, Method, MethodSpec, MinBoundOptions, PAPER_OMEGA,
    Problem, SolverSettings, Spec, Target, Theorem1Options, Theorem2Options, double_integrator,
};
use crate::error::SpecError;
use crate::noise::{Convention, Noise};
use crate::ranges;
use nalgebra::DMatrix;
use serde::Deserialize;

/// The spec's value checks (the one home of the rules: [`crate::check`]).
pub(super) type Checker<'a> = crate::check::Checker<'a, SpecError>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSpec {
    // The four required keys are options here so that a missing one is reported by name with
    // where it goes (the top level), not as toml's "missing field" at line 1.
    method: Option<String>,
    alpha: Option<f64>,
    rho: Option<f64>,
    lambda: Option<f64>,
    eps0: Option<f64>,
    eps0_cap: Option<f64>,
    margin: Option<f64>,
    control_period: Option<f64>,
    #[serde(rename = "A")]
    a: Option<Vec<Vec<f64>>>,
    #[serde(rename = "B")]
    b: Option<Vec<Vec<f64>>>,
    theorem1: Option<RawTheorem1>,
    theorem2: Option<RawTheorem2>,
    noise: Option<RawNoise>,
    min_bound: Option<RawMinBound>,
    solver: Option<RawSolver>,
    reduce_axes: Option<bool>,
    body: Option<crate::body::RawBody>,
    u_max: Option<f64>,
    /// Free text the user keeps with the spec.
    #[allow(dead_code)]
    description: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTheorem1 {
    s_max: Option<f64>,
    u_max: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTheorem2 {
    b: Option<f64>,
    b_from: Option<f64>,
    b_to: Option<f64>,
    b_points: Option<i64>,
    omega: Option<Vec<f64>>,
    target: Option<String>,
    u_max: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawNoise {
    pos_bound: Option<f64>,
    vel_bound: Option<f64>,
    convention: Option<String>,
    delta_ep: Option<f64>,
    delta_ev: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMinBound {
    s_max: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSolver {
    max_iter: Option<i64>,
}

/// Validates the keys of a spec read by serde; `origin` names it in errors.
pub(super) fn from_raw(raw: RawSpec, origin: &str) -> Result<Spec, SpecError> {
    let c = Checker::new(origin);
    let method = parse_method(&c, &required(&c, "method", raw.method)?)?;
    let alpha = c.in_range("alpha", required(&c, "alpha", raw.alpha)?, &ranges::ALPHA)?;
    let rho = c.in_range("rho", required(&c, "rho", raw.rho)?, &ranges::RHO)?;
    let lambda = optional(&c, "lambda", raw.lambda, &ranges::LAMBDA)?;
    let eps0 = parse_eps0(&c, required(&c, "eps0", raw.eps0)?, alpha, lambda)?;
    let eps0_cap = parse_eps0_cap(&c, raw.eps0_cap, eps0, method)?;
    let solver = parse_settings(&c, raw.margin, raw.solver.as_ref())?;
    let control_period = optional(
        &c,
        "control_period",
        raw.control_period,
        &ranges::CONTROL_PERIOD,
    )?;
    let (a, b) = parse_dynamics(&c, raw.a.as_deref(), raw.b.as_deref())?;
    // Every table is checked whatever the method (a wrong value is an error in any spec); the
    // typed spec keeps the options of its method only.
    let theorem1 = match &raw.theorem1 {
        Some(t) => Theorem1Options {
            s_max: optional(&c, "theorem1.s_max", t.s_max, &ranges::S_MAX)?,
            u_max: optional(&c, "theorem1.u_max", t.u_max, &ranges::U_MAX)?,
        },
        None => Theorem1Options::default(),
    };
    let (b_choice, omega, target, theorem2_u_max) = match &raw.theorem2 {
        Some(t) => (
            parse_b_choice(&c, t)?,
            parse_omega(&c, t.omega.as_deref())?,
            parse_target(&c, t.target.as_deref())?,
            optional(&c, "theorem2.u_max", t.u_max, &ranges::U_MAX)?,
        ),
        None => (None, PAPER_OMEGA, Target::Position, None),
    };
    let noise = raw.noise.as_ref().map(|n| noise(&c, n)).transpose()?;
    let min_bound_s_max = match &raw.min_bound {
        Some(m) => optional(&c, "min_bound.s_max", m.s_max, &ranges::S_MAX)?,
        None => None,
    };
    let reduce_axes = raw.reduce_axes.unwrap_or(true);
    let body = raw
        .body
        .as_ref()
        .map(|b| crate::body::Body::from_raw(b, origin, "body"))
        .transpose()?;
    let u_limit = optional(&c, "u_max", raw.u_max, &ranges::U_MAX)?;
    let problem = Problem {
        alpha,
        rho,
        lambda,
        eps0,
        control_period,
        a,
        b,
        noise,
        reduce_axes,
        u_limit,
    };
    check_method_keys(&c, method, &problem)?;
    let design = match method {
        Method::Theorem1 => MethodSpec::Theorem1(theorem1),
        Method::Theorem2 => MethodSpec::Theorem2(Theorem2Options {
            b: required_b(&c, b_choice)?,
            omega,
            target,
            eps0_cap,
            u_max: theorem2_u_max,
        }),
        Method::MinBound => MethodSpec::MinBound(MinBoundOptions {
            b: required_b(&c, b_choice)?,
            s_max: min_bound_s_max,
            eps0_cap,
            u_max: theorem2_u_max,
        }),
    };
    Ok(Spec {
        origin: origin.to_string(),
        problem,
        design,
        solver,
        body,
    })
}

/// What the method needs beyond its keys' ranges: Theorem 2 and the minimum-bound design need
/// position states and `[noise]` (and their b, [`required_b`]).
pub(super) fn check_method_keys(c: &Checker, method: Method, p: &Problem) -> Result<(), SpecError> {
    match method {
        Method::Theorem1 => Ok(()),
        Method::Theorem2 | Method::MinBound => {
            if p.n() <= p.m() {
                return Err(c.err(
                    "B",
                    format!("{} x {}", p.b.nrows(), p.b.ncols()),
                    "Theorem 2 needs position states: the first n - m states are positions, the \
                     last m (driven by B) velocities, so B must have fewer columns than rows",
                ));
            }
            if p.noise.is_none() {
                return Err(c.err(
                    "noise",
                    "(absent)",
                    "Theorem 2 needs the noise bounds of table [noise]",
                ));
            }
            Ok(())
        }
    }
}

/// Theorem 2's b, which Theorem 2 and the minimum-bound design need.
fn required_b(c: &Checker, b_choice: Option<BChoice>) -> Result<BChoice, SpecError> {
    b_choice.ok_or_else(|| {
        c.err(
            "theorem2.b",
            "(absent)",
            "Theorem 2 needs b (or b_from, b_to) in table [theorem2]",
        )
    })
}

fn noise(c: &Checker, n: &RawNoise) -> Result<Noise, SpecError> {
    match (n.pos_bound, n.vel_bound, n.delta_ep, n.delta_ev) {
        (Some(p), Some(v), None, None) => {
            let p = c.in_range("noise.pos_bound", p, &ranges::POS_BOUND)?;
            let v = c.in_range("noise.vel_bound", v, &ranges::VEL_BOUND)?;
            let convention = match n.convention.as_deref() {
                Some("norm2") => Convention::Norm2,
                Some("per-component") => Convention::PerComponent,
                Some(other) => {
                    return Err(c.err(
                        "noise.convention",
                        format!("\"{other}\""),
                        "must be \"norm2\" or \"per-component\"",
                    ));
                }
                None => {
                    return Err(c.err(
                        "noise.convention",
                        "(absent)",
                        "per-component bounds need an explicit convention: \"norm2\" (the paper's \
                         Delta = max ||delta||^2, a certificate) or \"per-component\" (not one)",
                    ));
                }
            };
            // Two components per channel (x and y): ||delta_ep||^2 <= 2 pos_bound^2 (norm2).
            let factor = match convention {
                Convention::Norm2 => 2.0,
                Convention::PerComponent | Convention::Direct => 1.0,
            };
            Ok(Noise {
                delta_ep: factor * p * p,
                delta_ev: factor * v * v,
                convention,
            })
        }
        (None, None, Some(dp), Some(dv)) => {
            if n.convention.is_some() {
                return Err(c.err(
                    "noise.convention",
                    format!("{:?}", n.convention.as_deref().unwrap_or_default()),
                    "applies to pos_bound/vel_bound, not to delta_ep/delta_ev given directly",
                ));
            }
            Ok(Noise {
                delta_ep: c.in_range("noise.delta_ep", dp, &ranges::DELTA_EP)?,
                delta_ev: c.in_range("noise.delta_ev", dv, &ranges::DELTA_EV)?,
                convention: Convention::Direct,
            })
        }
        _ => Err(c.err(
            "noise",
            "(incomplete)",
            "give pos_bound, vel_bound and convention, or delta_ep and delta_ev",
        )),
    }
}

/// A required top-level key: its value, or an error that names the key and where it goes.
fn required<T>(c: &Checker, key: &str, v: Option<T>) -> Result<T, SpecError> {
    v.ok_or_else(|| {
        c.err(
            key,
            "(absent)",
            "is required: give it at the top level of the spec, before the first [table] \
             (method, alpha, rho and eps0 are required; docs/designer.md, spec keys)",
        )
    })
}

/// An optional numeric key: absent, or inside its range.
pub(super) fn optional(
    c: &Checker,
    key: &str,
    v: Option<f64>,
    range: &ranges::Range,
) -> Result<Option<f64>, SpecError> {
    v.map(|v| c.in_range(key, v, range)).transpose()
}

fn parse_method(c: &Checker, method: &str) -> Result<Method, SpecError> {
    Method::from_key(method).ok_or_else(|| {
        c.err(
            "method",
            format!("\"{method}\""),
            "must be one of \"theorem1\", \"theorem2\", \"min-bound\"",
        )
    })
}

/// eps0 of (16) must lie in its range below min(alpha, 2 lambda) (or alpha) so that xi > 0.
pub(super) fn parse_eps0(
    c: &Checker,
    eps0: f64,
    alpha: f64,
    lambda: Option<f64>,
) -> Result<f64, SpecError> {
    let eps0 = c.finite("eps0", eps0)?;
    let xi_cap = match lambda {
        Some(l) => alpha.min(2.0 * l),
        None => alpha,
    };
    let range = ranges::EPS0.capped_below(xi_cap);
    if range.contains(eps0) {
        return Ok(eps0);
    }
    let cap = match lambda {
        Some(_) => "min(alpha, 2 lambda)",
        None => "alpha",
    };
    Err(c.err(
        "eps0",
        ranges::number(eps0),
        &format!(
            "must lie in {range}: below {cap} = {} so that xi of (16) is > 0 (the ranges of \
             docs/designer.md)",
            ranges::number(xi_cap)
        ),
    ))
}

/// The velocity cap of (28b): `eps0_cap`, default eps0, inside its range when Theorem 2 or the
/// minimum-bound design uses it (Theorem 1 has no cap: an eps0 below the cap's range is fine).
fn parse_eps0_cap(
    c: &Checker,
    given: Option<f64>,
    eps0: f64,
    method: Method,
) -> Result<f64, SpecError> {
    match given {
        Some(cap) => c.in_range("eps0_cap", cap, &ranges::EPS0_CAP),
        None if method == Method::Theorem1 || ranges::EPS0_CAP.contains(eps0) => Ok(eps0),
        None => Err(c.err(
            "eps0_cap",
            format!("(absent, so eps0 = {})", ranges::number(eps0)),
            &format!(
                "{}: give eps0_cap, the velocity cap 1/eps0_cap of (28b)",
                ranges::EPS0_CAP.rule()
            ),
        )),
    }
}

/// The solver's settings: `margin` (top level) and `[solver] max_iter`.
fn parse_settings(
    c: &Checker,
    margin: Option<f64>,
    solver: Option<&RawSolver>,
) -> Result<SolverSettings, SpecError> {
    let margin = c.in_range("margin", margin.unwrap_or(DEFAULT_MARGIN), &ranges::MARGIN)?;
    let max_iter = match solver.and_then(|s| s.max_iter) {
        None => DEFAULT_MAX_ITER,
        Some(n) => c.count_in_range("solver.max_iter", n, &ranges::MAX_ITER)? as u32,
    };
    Ok(SolverSettings { max_iter, margin })
}

/// A (n x n) and B (n x m) of (8): both given, or the paper's double integrator.
fn parse_dynamics(
    c: &Checker,
    a: Option<&[Vec<f64>]>,
    b: Option<&[Vec<f64>]>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), SpecError> {
    let (a_default, b_default) = double_integrator();
    let a_mat = match a {
        Some(rows) => c.matrix_in("A", rows, Some(&ranges::DYNAMICS_ENTRY))?,
        None => a_default,
    };
    if a_mat.nrows() != a_mat.ncols() {
        return Err(c.err(
            "A",
            format!("{} x {}", a_mat.nrows(), a_mat.ncols()),
            "must be square (n x n)",
        ));
    }
    let b_mat = match (b, a) {
        (Some(rows), _) => c.matrix_in("B", rows, Some(&ranges::DYNAMICS_ENTRY))?,
        (None, Some(_)) => return Err(c.err("B", "(absent)", "must be given when A is given")),
        (None, None) => b_default,
    };
    if b_mat.nrows() != a_mat.nrows() {
        return Err(c.err(
            "B",
            format!("{} x {}", b_mat.nrows(), b_mat.ncols()),
            &format!("must have as many rows as A ({})", a_mat.nrows()),
        ));
    }
    Ok((a_mat, b_mat))
}

/// Theorem 2's b: `b`, or `b_from`, `b_to` (and `b_points`), or none.
fn parse_b_choice(c: &Checker, t: &RawTheorem2) -> Result<Option<BChoice>, SpecError> {
    match (t.b, t.b_from, t.b_to) {
        (Some(b), None, None) => Ok(Some(BChoice::One(c.in_range(
            "theorem2.b",
            b,
            &ranges::B,
        )?))),
        (None, Some(from), Some(to)) => {
            let from = c.in_range("theorem2.b_from", from, &ranges::B)?;
            let to = c.in_range("theorem2.b_to", to, &ranges::B)?;
            if to <= from {
                return Err(c.err(
                    "theorem2.b_to",
                    ranges::number(to),
                    &format!("must be > b_from = {}", ranges::number(from)),
                ));
            }
            let points = c.count_in_range(
                "theorem2.b_points",
                t.b_points.unwrap_or(50),
                &ranges::B_POINTS,
            )?;
            Ok(Some(BChoice::Range { from, to, points }))
        }
        (None, None, None) => Ok(None),
        (Some(_), _, _) => Err(c.err(
            "theorem2.b",
            "given with b_from/b_to",
            "give either b or b_from and b_to",
        )),
        (None, _, _) => Err(c.err(
            "theorem2.b_from",
            "given alone",
            "b_from and b_to go together",
        )),
    }
}

/// Theorem 2's weights: four, with the signs the theorem needs; the paper's by default.
fn parse_omega(c: &Checker, w: Option<&[f64]>) -> Result<[f64; 4], SpecError> {
    let Some(w) = w else {
        return Ok(PAPER_OMEGA);
    };
    if w.len() != 4 {
        return Err(c.err(
            "theorem2.omega",
            format!("{w:?}"),
            "must have four weights (Omega_beta1, Omega_beta2, Omega_gamma1, Omega_delta)",
        ));
    }
    for (i, v) in w.iter().enumerate() {
        let key = format!("theorem2.omega[{i}]");
        if !ranges::OMEGA.contains(c.finite(&key, *v)?.abs()) {
            return Err(c.err(
                &key,
                ranges::number(*v),
                &format!(
                    "its magnitude {} (the sign is Theorem 2's)",
                    ranges::OMEGA.rule()
                ),
            ));
        }
    }
    if !(w[0] < 0.0 && w[1] < 0.0 && w[2] > 0.0 && w[3] < 0.0) {
        return Err(c.err(
            "theorem2.omega",
            format!("{w:?}"),
            "Theorem 2 needs Omega_beta1, Omega_beta2 < 0, Omega_gamma1 > 0, Omega_delta < 0",
        ));
    }
    Ok([w[0], w[1], w[2], w[3]])
}

fn parse_target(c: &Checker, target: Option<&str>) -> Result<Target, SpecError> {
    match target {
        None | Some("position") => Ok(Target::Position),
        Some("velocity") => Ok(Target::Velocity),
        Some(other) => Err(c.err(
            "theorem2.target",
            format!("\"{other}\""),
            "must be \"position\" ((28b), (38)) or \"velocity\" (Remark 5)",
        )),
    }
}
