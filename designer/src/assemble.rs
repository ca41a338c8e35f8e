//! From a solved point to a [`DesignResult`]: lift the per-axis solution, form K = S R^-1, compute
//! the bounds, and re-check everything in f64 ([`certificate`]).

use crate::certificate::{self, Check, lmi14, lmi29};
use crate::error::DesignError;
use crate::linalg::{block_diag2, rows};
use crate::lmi::Solved;
use crate::result::{Bounds, DesignResult, SolverInfo};
use crate::spec::{Convention, Method, Spec, Target};
use crate::symmetry::{self, Reduction};
use crate::theorem2::{BoundData, PointBounds};
use crate::{theorem1, theorem2};
use nalgebra::DMatrix;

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

pub(crate) fn solver_info(solved: &[&Solved]) -> SolverInfo {
    SolverInfo {
        status: solved
            .iter()
            .map(|s| s.status.as_str())
            .max_by_key(|s| (*s != "Solved") as u8)
            .unwrap_or("none")
            .to_string(),
        iterations: solved.iter().map(|s| s.iterations).sum(),
        milliseconds: solved.iter().map(|s| s.milliseconds).sum(),
        solves: solved.len(),
    }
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

/// Theorem 1 design: max delta with R >= I and the gain budget.
pub(crate) fn theorem1_design(spec: &Spec) -> Result<DesignResult, DesignError> {
    let axes = Axes::of(spec);
    let pt = theorem1::design(
        &axes.a,
        &axes.b,
        spec.alpha,
        spec.s_max,
        spec.u_max,
        spec.margin,
    )?;
    let (r, s) = (axes.lift(&pt.r), axes.lift(&pt.s));
    let k = gain(&r, &s)?;
    let mut assumptions = vec![
        "normalisation R >= I".to_string(),
        format!(
            "gain budget ||S||_2 <= s_max = {}",
            spec.s_max.map_or("none".into(), |v| v.to_string())
        ),
    ];
    if let Some(u) = spec.u_max {
        assumptions.push(format!(
            "input bound on the invariant ellipsoid: [[R, S^T], [S, u_max^2 I]] >= 0, u_max = {u}"
        ));
    }
    theorem1_result(
        spec,
        "theorem1",
        &k,
        r,
        s,
        pt.delta,
        &[&pt.solved],
        assumptions,
        &axes,
    )
}

/// Theorem 1 certification of a user's K.
pub(crate) fn theorem1_certify(spec: &Spec, k: &DMatrix<f64>) -> Result<DesignResult, DesignError> {
    let axes = Axes::of(spec);
    let (pt, axes) = match axes.reduce_gain(k) {
        Some(k1) => (
            theorem1::certify(&axes.a, &axes.b, &k1, spec.alpha, spec.margin)?,
            axes,
        ),
        None => {
            let full = Axes {
                a: spec.a.clone(),
                b: spec.b.clone(),
                red: None,
            };
            (
                theorem1::certify(&full.a, &full.b, k, spec.alpha, spec.margin)?,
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
    theorem1_result(
        spec,
        "certify-theorem1",
        k,
        r,
        s,
        pt.delta,
        &[&pt.solved],
        assumptions,
        &axes,
    )
}

#[allow(clippy::too_many_arguments)]
fn theorem1_result(
    spec: &Spec,
    method: &str,
    k: &DMatrix<f64>,
    r: DMatrix<f64>,
    s: DMatrix<f64>,
    delta: f64,
    solved: &[&Solved],
    mut assumptions: Vec<String>,
    axes: &Axes,
) -> Result<DesignResult, DesignError> {
    let xi = spec.xi();
    let checks = vec![
        Check::new(
            "(14) at S = K R",
            lmi14(&spec.a, &spec.b, k, &r, spec.alpha, delta),
            spec.margin,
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
    Ok(DesignResult {
        method: method.to_string(),
        k: rows(k),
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

/// One Theorem 2-family solve at b (design, minimum-bound design, or certification of `k`),
/// lifted to the full problem, with its bounds.
pub(crate) fn theorem2_point(
    spec: &Spec,
    b: f64,
    k: Option<&DMatrix<f64>>,
) -> Result<(theorem2::Point, PointBounds, bool), DesignError> {
    let axes = Axes::of(spec);
    let data = bound_data(spec, b);
    let (mut pt, reduced) = match k {
        Some(k) => match axes.reduce_gain(k) {
            Some(k1) => (
                theorem2::certify(&axes.a, &axes.b, &k1, spec.alpha, &data, spec.margin)?,
                axes.reduced(),
            ),
            None => (
                theorem2::certify(&spec.a, &spec.b, k, spec.alpha, &data, spec.margin)?,
                false,
            ),
        },
        None => {
            let pt = match spec.method {
                Method::MinBound => {
                    let s_max = spec.min_bound_s_max.ok_or_else(|| DesignError::InvalidValue {
                        origin: spec.origin.clone(),
                        key: "min_bound.s_max".to_string(),
                        value: "(absent)".to_string(),
                        reason: "the minimum-bound design is ill-conditioned without a gain budget (NOTES.md): \
                                 give [min_bound] s_max"
                            .to_string(),
                    })?;
                    theorem2::min_bound(
                        &axes.a,
                        &axes.b,
                        spec.alpha,
                        &data,
                        s_max,
                        spec.eps0_cap,
                        spec.margin,
                    )?
                }
                _ => theorem2::design(
                    &axes.a,
                    &axes.b,
                    spec.alpha,
                    b,
                    spec.omega,
                    spec.eps0_cap,
                    spec.target,
                    spec.margin,
                )?,
            };
            (pt, axes.reduced())
        }
    };
    if reduced {
        pt.r = axes.lift(&pt.r);
        pt.s = axes.lift(&pt.s);
    }
    let bounds = data.bounds(&pt, spec.n() - spec.m());
    Ok((pt, bounds, reduced))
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
    let (n, m) = (spec.n(), spec.m());
    let p = n - m;
    let k = match k_given {
        Some(k) => k.clone(),
        None => gain(&pt.r, &pt.s)?,
    };
    let (method, level, cap) = match (k_given, spec.method) {
        (Some(_), _) => ("certify-theorem2", spec.margin, None),
        (None, Method::MinBound) => ("min-bound", spec.margin, Some(1.0 / spec.eps0_cap)),
        (None, _) => (
            "theorem2",
            spec.margin / spec.eps0_cap,
            Some(1.0 / spec.eps0_cap),
        ),
    };
    // Remark 5's R_r applies to the Theorem 2 design only; certify and min-bound bound ||e_p||.
    let target = if method == "theorem2" {
        spec.target
    } else {
        Target::Position
    };
    let (e_p_bar, e_v_bar) = match target {
        Target::Position => (bounds.gamma1_bound, bounds.e_v_a_posteriori),
        Target::Velocity => (bounds.e_p_a_posteriori, bounds.gamma1_bound),
    };
    let r_l = block_diag2(pt.beta1, pt.beta2, p, n);
    let mut checks = vec![
        Check::new(
            "(29) at S = K R",
            lmi29(&spec.a, &spec.b, &k, &pt.r, spec.alpha, pt.delta, b),
            level,
        ),
        Check::new("R > R_l (28a)", &r_l - &pt.r, level),
    ];
    match cap {
        Some(cap) => {
            checks.push(Check::new(
                "R < R_r (28b)",
                &pt.r - target.r_r(pt.gamma1, cap, p, n),
                level,
            ));
        }
        None => {
            let r_pp = pt.r.view((0, 0), (p, p)).clone_owned();
            checks.push(Check::new(
                "R_pp < gamma1 I (28b)",
                r_pp - DMatrix::identity(p, p) * pt.gamma1,
                level,
            ));
        }
    }
    for (name, v) in [
        ("beta1 > 0", pt.beta1),
        ("beta2 > 0", pt.beta2),
        ("gamma1 > 0", pt.gamma1),
        ("delta > 0", pt.delta),
    ] {
        checks.push(scalar_check(name, v, 0.0));
    }
    let (certificate, eigs) =
        certificate::certify(checks, &spec.a, &spec.b, &k, spec.control_period)?;
    let noise = spec.noise.expect("validated: Theorem 2 specs have [noise]");
    let xi = spec.xi();
    let mut assumptions = vec![
        format!(
            "noise: Delta_ep = {:.6e}, Delta_ev = {:.6e} ({})",
            noise.delta_ep,
            noise.delta_ev,
            match noise.convention {
                Convention::Norm2 => "norm2: the paper's Delta = max ||delta||^2 of per-component bounds, a certificate",
                Convention::PerComponent =>
                    "per-component: Delta = a^2, reproduces the paper's reading but is NOT a certificate for box noise",
                Convention::Direct => "given directly as max ||delta||^2",
            }
        ),
        format!("||s^l|| <= rho = {} m/s^2 (Assumption 2); xi = {xi} of (16); b = {b}", spec.rho),
        "e_p_bar of (38) bounds lim ||e_p||; e_v_bar = sqrt(lambda_max(R_vv) c), Remark 5 with xi, for the same R".to_string(),
    ];
    match method {
        "certify-theorem2" => assumptions
            .push("K fixed; gamma1 = 1 (homogeneous); smallest e_p_bar of (38)".to_string()),
        "min-bound" => assumptions.push(format!(
            "minimum-bound design: gamma1 = 1, gain budget ||S||_2 <= {}, velocity cap R_vv < {} I",
            spec.min_bound_s_max.unwrap_or(f64::NAN),
            1.0 / spec.eps0_cap
        )),
        _ => assumptions.push(format!(
            "Omega = {:?}, velocity cap 1/eps0_cap = {}",
            spec.omega,
            1.0 / spec.eps0_cap
        )),
    }
    assumptions.push(if reduced {
        axes_note(&Axes::of(spec))
    } else {
        "solved on the full (A, B)".to_string()
    });
    Ok(DesignResult {
        method: method.to_string(),
        k: rows(&k),
        r: rows(&pt.r),
        s: rows(&pt.s),
        delta: pt.delta,
        xi,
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
        },
        certified: noise.certifies(),
        certificate,
        closed_loop_eigenvalues: eigs,
        solver: solver_info(solved),
        assumptions,
    })
}
