//! From a solved point to a [`DesignResult`]: lift the per-axis solution, form K = S R^-1, compute
//! the bounds, and re-check everything in f64 ([`certificate`]).

use crate::certificate::{self, Check, lmi14, lmi29};
use crate::error::DesignError;
use crate::linalg::{block_diag2, rows};
use crate::lmi::{Solved, Status};
use crate::result::{Bounds, DesignResult, ResultMethod, SolverInfo};
use crate::symmetry::{self, Reduction};
use crate::theorem2::{BoundData, Budget, Dynamics, InputLevel, PointBounds};
use crate::{theorem1, theorem2};
use formation_spec::Gain;
use formation_spec::spec::{
    BChoice, Convention, MethodSpec, MinBoundOptions, Spec, Target, Theorem1Options,
    Theorem2Options,
};
use nalgebra::DMatrix;

/// K = S R^-1 of a solved program as the result's [`Gain`]: finite by the certificate's checks,
/// an error naming `K` otherwise (never a result with a NaN gain).
fn gain_of(k: &DMatrix<f64>) -> Result<Gain, DesignError> {
    Gain::from_matrix(k.clone()).map_err(|e| DesignError::CertificateFailed {
        reason: format!("K: {e}"),
    })
}

/// The Theorem 2 family of a spec: Theorem 2 or the minimum-bound design, with its options.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Family<'a> {
    Theorem2(&'a Theorem2Options),
    MinBound(&'a MinBoundOptions),
}

impl<'a> Family<'a> {
    /// The family of `spec`; Theorem 1 has none (an error naming `method`).
    pub fn of(spec: &'a Spec) -> Result<Family<'a>, DesignError> {
        match &spec.design {
            MethodSpec::Theorem2(o) => Ok(Family::Theorem2(o)),
            MethodSpec::MinBound(o) => Ok(Family::MinBound(o)),
            MethodSpec::Theorem1(_) => Err(DesignError::InvalidValue {
                origin: spec.origin.clone(),
                key: "method".to_string(),
                value: "\"theorem1\"".to_string(),
                reason: "a Theorem 2 solve needs method \"theorem2\" or \"min-bound\"".to_string(),
            }),
        }
    }

    /// Theorem 2's b.
    pub fn b(self) -> BChoice {
        match self {
            Family::Theorem2(o) => o.b,
            Family::MinBound(o) => o.b,
        }
    }

    /// Theorem 2's input bound `theorem2.u_max`.
    fn input_bound(self) -> Option<f64> {
        match self {
            Family::Theorem2(o) => o.u_max,
            Family::MinBound(o) => o.u_max,
        }
    }

    /// eps0_cap of the velocity cap of (28b).
    fn eps0_cap(self) -> f64 {
        match self {
            Family::Theorem2(o) => o.eps0_cap,
            Family::MinBound(o) => o.eps0_cap,
        }
    }
}

/// A Theorem 1 solution: K = S R^-1 with the R, S and delta of (14).
struct Solution {
    k: DMatrix<f64>,
    r: DMatrix<f64>,
    s: DMatrix<f64>,
    delta: f64,
}

/// The (A, B) the programs are solved on: per axis when the spec allows the reduction.
pub(crate) struct Axes {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    red: Option<Reduction>,
}

impl Axes {
    pub fn of(spec: &Spec) -> Axes {
        match spec
            .reduce_axes
            .then(|| symmetry::reduce(&spec.a, &spec.b))
            .flatten()
        {
            Some(red) => Axes {
                a: red.a1.clone(),
                b: red.b1.clone(),
                red: Some(red),
            },
            None => Axes {
                a: spec.a.clone(),
                b: spec.b.clone(),
                red: None,
            },
        }
    }

    /// A per-axis matrix lifted to the full problem (`m1 (x) I_q`), or itself.
    pub fn lift(&self, m: &DMatrix<f64>) -> DMatrix<f64> {
        match &self.red {
            Some(red) => red.lift(m),
            None => m.clone(),
        }
    }

    /// The per-axis gain K1 when K = K1 (x) I_q; None when K couples the axes.
    pub fn reduce_gain(&self, k: &DMatrix<f64>) -> Option<DMatrix<f64>> {
        match &self.red {
            Some(red) => symmetry::factor(k, red.q),
            None => Some(k.clone()),
        }
    }

    pub fn reduced(&self) -> bool {
        self.red.is_some()
    }
}

/// K = S R^-1 (R symmetric positive definite).
pub(crate) fn gain(r: &DMatrix<f64>, s: &DMatrix<f64>) -> Result<DMatrix<f64>, DesignError> {
    let chol = r
        .clone()
        .cholesky()
        .ok_or_else(|| DesignError::CertificateFailed {
            reason: "the returned R is not positive definite: K = S R^-1 is undefined".to_string(),
        })?;
    Ok(chol.solve(&s.transpose()).transpose())
}

/// The solver summary of the solves behind a result: AlmostSolved if any of them is.
pub(crate) fn solver_info(solved: &[&Solved]) -> SolverInfo {
    let almost = solved.iter().any(|s| inexact(s.status));
    SolverInfo {
        status: if almost {
            Status::AlmostSolved
        } else {
            Status::Solved
        },
        iterations: solved.iter().map(|s| s.iterations).sum(),
        milliseconds: solved.iter().map(|s| s.milliseconds).sum(),
        solves: solved.len(),
    }
}

/// Whether an accepted solve met only Clarabel's reduced tolerances.
fn inexact(status: Status) -> bool {
    match status {
        Status::AlmostSolved => true,
        Status::Solved => false,
        // Program::solve returns no other status with a point.
        Status::Unsolved
        | Status::PrimalInfeasible
        | Status::DualInfeasible
        | Status::AlmostPrimalInfeasible
        | Status::AlmostDualInfeasible
        | Status::MaxIterations
        | Status::MaxTime
        | Status::NumericalError
        | Status::InsufficientProgress
        | Status::CallbackTerminated
        | Status::SetupError => true,
    }
}

/// The assumption a result carries when a solve behind it was AlmostSolved: the bounds hold
/// (they are computed from the returned point, which passed the f64 certificate), but the point
/// may be short of the optimum.
fn inexact_note(solved: &[&Solved]) -> Option<String> {
    solved.iter().any(|s| inexact(s.status)).then(|| {
        "the solver met only its reduced tolerances (AlmostSolved): the bounds hold for the \
         returned point, whose certificate passed in f64, but may lie above the optimum (raise \
         `[solver] max_iter`)"
            .to_string()
    })
}

fn scalar_check(name: &str, value: f64, margin: f64) -> Check {
    Check::new(name, DMatrix::from_element(1, 1, -value), margin)
}

fn axes_note(axes: &Axes) -> String {
    if axes.reduced() {
        "solved per axis (A = A1 (x) I, B = B1 (x) I) and lifted; certificate checked on the full problem".to_string()
    } else {
        "solved on the full (A, B)".to_string()
    }
}

/// Theorem 1 design: max delta with R >= I and the gain budget (`options`, the spec's).
pub(crate) fn theorem1_design(
    spec: &Spec,
    options: &Theorem1Options,
) -> Result<DesignResult, DesignError> {
    let axes = Axes::of(spec);
    let pt = theorem1::design(
        &axes.a,
        &axes.b,
        spec.alpha,
        options.s_max,
        options.u_max,
        &spec.solver,
    )?;
    let (r, s) = (axes.lift(&pt.r), axes.lift(&pt.s));
    let k = gain(&r, &s)?;
    let mut assumptions = vec![
        "normalisation R >= I".to_string(),
        format!(
            "gain budget ||S||_2 <= s_max = {}",
            options.s_max.map_or("none".into(), |v| v.to_string())
        ),
    ];
    if let Some(u) = options.u_max {
        assumptions.push(format!(
            "input bound on the invariant ellipsoid: [[R, S^T], [S, u_max^2 I]] >= 0, u_max = {u}"
        ));
    }
    let solution = Solution {
        k,
        r,
        s,
        delta: pt.delta,
    };
    theorem1_result(
        spec,
        ResultMethod::Theorem1,
        solution,
        &[&pt.solved],
        assumptions,
        &axes,
    )
}

/// Theorem 1 certification of a user's K. (14) with S = K R and delta = 1 has a solution exactly
/// when F = A + BK + (alpha/2) I is Hurwitz (a Lyapunov inequality): anything else is reported as
/// K not certifying, before any solve.
pub(crate) fn theorem1_certify(spec: &Spec, k: &DMatrix<f64>) -> Result<DesignResult, DesignError> {
    let f = &spec.a + &spec.b * k + DMatrix::identity(spec.n(), spec.n()) * (spec.alpha / 2.0);
    let abscissa = theorem2::spectral_abscissa(&f);
    if abscissa.is_nan() || abscissa >= 0.0 {
        return Err(DesignError::NotCertified {
            b: None,
            b_threshold: None,
            reason: format!(
                "K does not certify (LMI (14) infeasible for this K at alpha = {}): A + BK + \
                 (alpha/2) I has an eigenvalue with real part {abscissa:.4e} >= 0 (the closed loop \
                 decays slower than alpha/2), and (14) with S = K R needs it Hurwitz: a smaller \
                 alpha (Remark 4) or other gains",
                spec.alpha
            ),
        });
    }
    let axes = Axes::of(spec);
    let (pt, axes) = match axes.reduce_gain(k) {
        Some(k1) => (
            theorem1::certify(&axes.a, &axes.b, &k1, spec.alpha, &spec.solver)?,
            axes,
        ),
        None => {
            let full = Axes {
                a: spec.a.clone(),
                b: spec.b.clone(),
                red: None,
            };
            (
                theorem1::certify(&full.a, &full.b, k, spec.alpha, &spec.solver)?,
                full,
            )
        }
    };
    let r = axes.lift(&pt.r);
    let s = k * &r;
    let assumptions = vec![
        "K fixed; delta = 1 (the LMI is homogeneous in (R, delta)); smallest lambda_max(R)"
            .to_string(),
        "r is an infimum over strict LMIs: the margin inflates it slightly".to_string(),
    ];
    let solution = Solution {
        k: k.clone(),
        r,
        s,
        delta: pt.delta,
    };
    theorem1_result(
        spec,
        ResultMethod::CertifyTheorem1,
        solution,
        &[&pt.solved],
        assumptions,
        &axes,
    )
}

/// The result of a Theorem 1 solution: its certificate re-checked in f64 and the radius r of (15).
fn theorem1_result(
    spec: &Spec,
    method: ResultMethod,
    solution: Solution,
    solved: &[&Solved],
    mut assumptions: Vec<String>,
    axes: &Axes,
) -> Result<DesignResult, DesignError> {
    let Solution { k, r, s, delta } = solution;
    let k = &k;
    let xi = spec.xi();
    let checks = vec![
        Check::new(
            "(14) at S = K R",
            lmi14(&spec.a, &spec.b, k, &r, spec.alpha, delta),
            spec.solver.margin,
        ),
        Check::new("R > 0", -r.clone(), 0.0),
        scalar_check("delta > 0", delta, 0.0),
    ];
    let (certificate, eigs) =
        certificate::certify(checks, &spec.a, &spec.b, k, spec.control_period)?;
    let lambda_max_r = crate::linalg::max_eigenvalue_sym(&r);
    // (15): r = sqrt(rho^2 lambda_max(R) / (delta xi)).
    let radius = (spec.rho * spec.rho * lambda_max_r / (delta * xi)).sqrt();
    assumptions.push(format!(
        "||s^l|| <= rho = {} m/s^2 (Assumption 2); xi = {xi} of (16)",
        spec.rho
    ));
    assumptions.push("r bounds ||e|| = ||(e_p, e_v)|| in steady state (15)".to_string());
    assumptions.push(axes_note(axes));
    assumptions.extend(inexact_note(solved));
    Ok(DesignResult {
        method,
        k: gain_of(k)?,
        r: rows(&r),
        s: rows(&s),
        delta,
        xi,
        beta1: None,
        beta2: None,
        gamma1: None,
        bounds: Bounds {
            r: Some(radius),
            ..Bounds::default()
        },
        certified: true,
        certificate,
        closed_loop_eigenvalues: eigs,
        solver: solver_info(solved),
        assumptions,
        sampled: None,
        actuators: None,
    })
}

/// The bound data of a Theorem 2 spec at one b.
pub(crate) fn bound_data(spec: &Spec, b: f64) -> BoundData {
    let noise = spec.noise.expect("validated: Theorem 2 specs have [noise]");
    BoundData {
        b,
        delta_ep: noise.delta_ep,
        delta_ev: noise.delta_ev,
        rho: spec.rho,
        xi: spec.xi(),
    }
}

/// Refuses, before any solve, a K that (29) cannot certify at b: b at or below the threshold
/// b_K of [`theorem2::certify_threshold`], or no threshold at all.
fn check_certifiable(spec: &Spec, b: f64, k: &DMatrix<f64>) -> Result<(), DesignError> {
    match theorem2::certify_threshold(&spec.a, &spec.b, k, spec.alpha) {
        Some(b_k) if b > b_k => Ok(()),
        Some(b_k) => Err(DesignError::NotCertified {
            b: Some(b),
            b_threshold: Some(b_k),
            reason: format!(
                "K does not certify at b = {b} (LMI (29) infeasible for this K at this b): (29) with \
                 S = K R has a solution exactly for b > b_K = {b_k:.4} (the mean-square threshold \
                 of A + BK + (alpha/2) I with the noise coupling BK), so this K certifies at every \
                 b > b_K, with a bound (38) that grows without limit as b -> b_K: set \
                 `[theorem2] b` above b_K, or `b_from = {:.2}`, `b_to = {:.2}` for the best over \
                 a range",
                1.05 * b_k,
                4.0 * b_k
            ),
        }),
        None => Err(DesignError::NotCertified {
            b: Some(b),
            b_threshold: None,
            reason: format!(
                "K does not certify at b = {b}, nor at any b (LMI (29) infeasible for this K): \
                 A + BK + (alpha/2) I is not Hurwitz (the closed loop decays slower than \
                 alpha/2 = {}), which (29) needs at every b: a smaller alpha (Remark 4) or other \
                 gains",
                spec.alpha / 2.0
            ),
        }),
    }
}

/// A Theorem 2-family solve at b on (a, b) of the axes, with the input bound of
/// `theorem2.u_max` when the spec has it; a point of the level search counts only if (29) at
/// S = K R passes its f64 re-check there (the full certificate follows on the lifted point).
fn with_input(
    spec: &Spec,
    family: Family,
    dynamics: Dynamics,
    data: &BoundData,
    what: &str,
    solve: impl Fn(Option<InputLevel>) -> Result<theorem2::Point, DesignError>,
) -> Result<theorem2::Point, DesignError> {
    let Dynamics { a, b, alpha } = dynamics;
    let sound = |pt: &theorem2::Point| {
        gain(&pt.r, &pt.s).is_ok_and(|k| {
            let m = lmi29(a, b, &k, &pt.r, alpha, pt.delta, data.b);
            crate::linalg::max_eigenvalue_sym(&m) < -certificate::rounding_floor(&m)
        })
    };
    match family.input_bound() {
        None => solve(None),
        Some(u) => theorem2::with_input_bound(u, data, spec.solver.margin, what, solve, sound),
    }
}

/// Theorem 2's design or the minimum-bound design at b, on the axes of the spec.
fn theorem2_design_point(
    spec: &Spec,
    family: Family,
    axes: &Axes,
    data: &BoundData,
) -> Result<theorem2::Point, DesignError> {
    let dynamics = Dynamics {
        a: &axes.a,
        b: &axes.b,
        alpha: spec.alpha,
    };
    match family {
        Family::MinBound(o) => {
            let s_max = o.s_max.ok_or_else(|| DesignError::InvalidValue {
                origin: spec.origin.clone(),
                key: "min_bound.s_max".to_string(),
                value: "(absent)".to_string(),
                reason: "the minimum-bound design is ill-conditioned without a gain budget \
                         (docs/paper.md): give [min_bound] s_max"
                    .to_string(),
            })?;
            let what = format!("minimum-bound design at b = {}", data.b);
            let budget = Budget {
                s_max,
                eps0_cap: o.eps0_cap,
            };
            with_input(spec, family, dynamics, data, &what, |il| {
                theorem2::min_bound(dynamics, data, budget, &spec.solver, il)
            })
        }
        Family::Theorem2(o) => {
            let what = format!("Theorem 2 at b = {}", data.b);
            with_input(spec, family, dynamics, data, &what, |il| {
                theorem2::design(dynamics, data.b, o, &spec.solver, il.map(|il| (data, il)))
            })
        }
    }
}

/// One Theorem 2-family solve at b (design, minimum-bound design, or certification of `k`),
/// lifted to the full problem, with its bounds.
pub(crate) fn theorem2_point(
    spec: &Spec,
    b: f64,
    k: Option<&DMatrix<f64>>,
) -> Result<(theorem2::Point, PointBounds, bool), DesignError> {
    let family = Family::of(spec)?;
    let axes = Axes::of(spec);
    let data = bound_data(spec, b);
    let (mut pt, reduced) = match k {
        Some(k) => {
            check_certifiable(spec, b, k)?;
            let what = format!("Theorem 2 certification at b = {b}");
            let (a, bb, k, reduced) = match axes.reduce_gain(k) {
                Some(k1) => (&axes.a, &axes.b, k1, axes.reduced()),
                None => (&spec.a, &spec.b, k.clone(), false),
            };
            let dynamics = Dynamics {
                a,
                b: bb,
                alpha: spec.alpha,
            };
            let pt = with_input(spec, family, dynamics, &data, &what, |il| {
                theorem2::certify(dynamics, &k, &data, &spec.solver, il)
            })?;
            (pt, reduced)
        }
        None => (
            theorem2_design_point(spec, family, &axes, &data)?,
            axes.reduced(),
        ),
    };
    if reduced {
        pt.r = axes.lift(&pt.r);
        pt.s = axes.lift(&pt.s);
    }
    let bounds = data.bounds(&pt, spec.n() - spec.m());
    Ok((pt, bounds, reduced))
}

/// What a Theorem 2-family result is: its method, the level of its strict inequalities and the
/// velocity cap 1/eps0_cap of R_r (None: certify, where gamma1 = 1 caps R_pp instead).
fn theorem2_kind(spec: &Spec, family: Family, certify: bool) -> (ResultMethod, f64, Option<f64>) {
    let cap = 1.0 / family.eps0_cap();
    match (certify, family) {
        (true, _) => (ResultMethod::CertifyTheorem2, spec.solver.margin, None),
        (false, Family::MinBound(_)) => (ResultMethod::MinBound, spec.solver.margin, Some(cap)),
        (false, Family::Theorem2(o)) => (
            ResultMethod::Theorem2,
            spec.solver.margin / o.eps0_cap,
            Some(cap),
        ),
    }
}

/// How a Theorem 2-family point is re-checked: the level of its strict inequalities, the
/// velocity cap 1/eps0_cap of R_r (None: certify, where gamma1 = 1 caps R_pp instead) and which
/// error gamma1 of R_r bounds (28b, or Remark 5's R_r).
#[derive(Debug, Clone, Copy)]
struct Checked {
    level: f64,
    cap: Option<f64>,
    target: Target,
}

/// The inequalities of Theorem 2 re-assembled at the point: (29), (28a), (28b), the scalars.
fn theorem2_checks(
    spec: &Spec,
    family: Family,
    b: f64,
    k: &DMatrix<f64>,
    pt: &theorem2::Point,
    checked: Checked,
) -> Vec<Check> {
    let Checked { level, cap, target } = checked;
    let (n, m) = (spec.n(), spec.m());
    let p = n - m;
    let r_l = block_diag2(pt.beta1, pt.beta2, p, n);
    let mut checks = vec![
        Check::new(
            "(29) at S = K R",
            lmi29(&spec.a, &spec.b, k, &pt.r, spec.alpha, pt.delta, b),
            level,
        ),
        Check::new("R > R_l (28a)", &r_l - &pt.r, level),
    ];
    match cap {
        Some(cap) => checks.push(Check::new(
            "R < R_r (28b)",
            &pt.r - theorem2::r_r(target, pt.gamma1, cap, p, n),
            level,
        )),
        None => {
            let r_pp = pt.r.view((0, 0), (p, p)).clone_owned();
            checks.push(Check::new(
                "R_pp < gamma1 I (28b)",
                r_pp - DMatrix::identity(p, p) * pt.gamma1,
                level,
            ));
        }
    }
    if let Some(u) = family.input_bound() {
        // sup ||K e|| <= u_max on {e^T R^-1 e <= c}: c K R K^T < u_max^2 I, with c of this point.
        let c = bound_data(spec, b).level(pt);
        let n_u = k.nrows();
        checks.push(Check::new(
            "input bound c K R K^T < u_max^2 I (theorem2.u_max)",
            (k * &pt.r * k.transpose()) * c - DMatrix::identity(n_u, n_u) * (u * u),
            spec.solver.margin,
        ));
    }
    for (name, v) in [
        ("beta1 > 0", pt.beta1),
        ("beta2 > 0", pt.beta2),
        ("gamma1 > 0", pt.gamma1),
        ("delta > 0", pt.delta),
    ] {
        checks.push(scalar_check(name, v, 0.0));
    }
    checks
}

/// The assumptions behind a Theorem 2-family result, in words.
fn theorem2_assumptions(
    spec: &Spec,
    family: Family,
    b: f64,
    certify: bool,
    reduced: bool,
) -> Vec<String> {
    let noise = spec.noise.expect("validated: Theorem 2 specs have [noise]");
    let convention = match noise.convention {
        Convention::Norm2 => {
            "norm2: the paper's Delta = max ||delta||^2 of per-component bounds, a certificate"
        }
        Convention::PerComponent => {
            "per-component: Delta = a^2, reproduces the paper's reading but is NOT a certificate for box noise"
        }
        Convention::Direct => "given directly as max ||delta||^2",
    };
    let mut assumptions = vec![
        format!(
            "noise: Delta_ep = {:.6e}, Delta_ev = {:.6e} ({convention})",
            noise.delta_ep, noise.delta_ev,
        ),
        format!(
            "||s^l|| <= rho = {} m/s^2 (Assumption 2); xi = {} of (16); b = {b}",
            spec.rho,
            spec.xi()
        ),
        "e_p_bar of (38) bounds lim ||e_p||; e_v_bar = sqrt(lambda_max(R_vv) c), Remark 5 with xi, for the same R".to_string(),
    ];
    assumptions.push(match (certify, family) {
        (true, _) => "K fixed; gamma1 = 1 (homogeneous); smallest e_p_bar of (38)".to_string(),
        (false, Family::MinBound(o)) => format!(
            "minimum-bound design: gamma1 = 1, gain budget ||S||_2 <= {}, velocity cap R_vv < {} I",
            o.s_max.unwrap_or(f64::NAN),
            1.0 / o.eps0_cap
        ),
        (false, Family::Theorem2(o)) => format!(
            "Omega = {:?}, velocity cap 1/eps0_cap = {}",
            o.omega,
            1.0 / o.eps0_cap
        ),
    });
    assumptions.push(if reduced {
        axes_note(&Axes::of(spec))
    } else {
        "solved on the full (A, B)".to_string()
    });
    assumptions
}

/// The full result of a Theorem 2-family point at b.
pub(crate) fn theorem2_result(
    spec: &Spec,
    b: f64,
    k_given: Option<&DMatrix<f64>>,
    pt: &theorem2::Point,
    bounds: &PointBounds,
    reduced: bool,
    solved: &[&Solved],
) -> Result<DesignResult, DesignError> {
    let k = match k_given {
        Some(k) => k.clone(),
        None => gain(&pt.r, &pt.s)?,
    };
    let family = Family::of(spec)?;
    let certify = k_given.is_some();
    let (method, level, cap) = theorem2_kind(spec, family, certify);
    // Remark 5's R_r applies to the Theorem 2 design only; certify and min-bound bound ||e_p||.
    let target = match (certify, family) {
        (false, Family::Theorem2(o)) => o.target,
        (true, _) | (false, Family::MinBound(_)) => Target::Position,
    };
    let (e_p_bar, e_v_bar) = match target {
        Target::Position => (bounds.gamma1_bound, bounds.e_v_a_posteriori),
        Target::Velocity => (bounds.e_p_a_posteriori, bounds.gamma1_bound),
    };
    let checked = Checked { level, cap, target };
    let checks = theorem2_checks(spec, family, b, &k, pt, checked);
    let (certificate, eigs) =
        certificate::certify(checks, &spec.a, &spec.b, &k, spec.control_period)?;
    let noise = spec.noise.expect("validated: Theorem 2 specs have [noise]");
    let mut assumptions = theorem2_assumptions(spec, family, b, certify, reduced);
    if let Some(u) = family.input_bound() {
        assumptions.push(format!(
            "input bound theorem2.u_max = {u}: ||K e|| <= u_max on the certified set              {{e^T R^-1 e <= c}} (sup = sqrt(c lambda_max(K R K^T)), bounds.u_bar), imposed as              c <= c0 and [[R, S^T], [S, (u_max^2 / c0) I]] >= 0 at a searched level c0; the              noise adds ||K delta|| to the command u = K (e + delta)"
        ));
    }
    assumptions.extend(inexact_note(solved));
    Ok(DesignResult {
        method,
        k: gain_of(&k)?,
        r: rows(&pt.r),
        s: rows(&pt.s),
        delta: pt.delta,
        xi: spec.xi(),
        beta1: Some(pt.beta1),
        beta2: Some(pt.beta2),
        gamma1: Some(pt.gamma1),
        bounds: Bounds {
            r: None,
            e_p_bar: Some(e_p_bar),
            e_v_bar: Some(e_v_bar),
            b: Some(b),
            e_p_bar_a_posteriori: Some(bounds.e_p_a_posteriori),
            e_v_bar_a_posteriori: Some(bounds.e_v_a_posteriori),
            level: Some(bounds.level),
            u_bar: family.input_bound().map(|_| {
                (bounds.level * crate::linalg::max_eigenvalue_sym(&(&k * &pt.r * k.transpose())))
                    .sqrt()
            }),
        },
        certified: noise.certifies(),
        certificate,
        closed_loop_eigenvalues: eigs,
        solver: solver_info(solved),
        assumptions,
        sampled: None,
        actuators: None,
    })
}
