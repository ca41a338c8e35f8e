//! Theorem 1 (perfect sensing): LMI (14), the radius r of (15).
//!
//! As stated, "maximise delta subject to (14)" has no finite optimum ((R, S, delta) feasible implies
//! (cR, cS, c delta) feasible; docs/paper.md). The design here normalises `R >= I` and bounds the gain,
//! `||S||_2 <= s_max`, optionally with the input bound `[[R, S^T], [S, u_max^2 I]] >= 0` on the
//! invariant ellipsoid.

use crate::error::DesignError;
use crate::lmi::{MatExpr, Program, Solved};
use crate::solve::{IfUnbounded, solve_or_explain};
use formation_spec::spec::SolverSettings;
use nalgebra::DMatrix;

/// A Theorem 1 point: R, S, delta of (14).
pub struct Point {
    pub r: DMatrix<f64>,
    pub s: DMatrix<f64>,
    pub delta: f64,
    pub solved: Solved,
}

/// The left side of (14) as an expression: `R A^T + A R + S^T B^T + B S + alpha R + delta B B^T`.
pub fn lmi14_expr(
    a: &DMatrix<f64>,
    r: &MatExpr,
    bs: &MatExpr,
    alpha: f64,
    delta_bbt: &MatExpr,
) -> MatExpr {
    r.pre(a)
        .sym()
        .add(&bs.sym())
        .add(&r.scale(alpha))
        .add(delta_bbt)
}

/// Max delta subject to (14) < 0 (with margin), R >= I, ||S||_2 <= s_max, and the optional input
/// bound. With neither s_max nor u_max the problem is unbounded and is refused as such.
pub fn design(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    alpha: f64,
    s_max: Option<f64>,
    u_max: Option<f64>,
    settings: &SolverSettings,
) -> Result<Point, DesignError> {
    let margin = settings.margin;
    let (n, m) = (a.nrows(), b.ncols());
    let mut p = Program::new();
    let r = p.symmetric(n);
    let s = p.matrix(m, n);
    let delta = p.scalar();
    let bs = s.pre(b);
    let bbt = b * b.transpose();
    p.negative_definite(&lmi14_expr(a, &r, &bs, alpha, &delta.times(&bbt)), margin);
    p.psd(&r.sub(&MatExpr::constant(DMatrix::identity(n, n))));
    if let Some(s_max) = s_max {
        p.spectral_norm_at_most(&s, s_max);
    }
    if let Some(u_max) = u_max {
        let bound = MatExpr::constant(DMatrix::identity(m, m) * (u_max * u_max));
        p.psd(&MatExpr::blocks(&[&[&r, &s.transpose()], &[&s, &bound]]));
    }
    p.at_least(delta, 0.0);
    p.minimize_term(delta, -1.0);
    let what = "Theorem 1 (max delta subject to (14), R >= I)";
    let unbounded = if s_max.is_none() && u_max.is_none() {
        IfUnbounded::Explain(
            "with R >= I alone, (R, S, delta) feasible implies (cR, cS, c delta) feasible for every \
             c > 1 (docs/paper.md): give a gain budget `theorem1.s_max` (||S||_2 <= s_max) or an \
             input bound `theorem1.u_max`",
        )
    } else {
        IfUnbounded::Bounded("the gain budget (or the input bound) bounds delta")
    };
    let solved = solve_or_explain(&p, settings, what, unbounded)?;
    if s_max.is_none() && u_max.is_none() {
        return Err(DesignError::Unbounded {
            reason: format!(
                "{what} has no finite optimum without a gain budget (the solver stopped at delta = {:.3e}, \
                 status {}): give `theorem1.s_max` or `theorem1.u_max`",
                delta.value(&solved.x),
                solved.status
            ),
        });
    }
    Ok(Point {
        r: r.value(&solved.x),
        s: s.value(&solved.x),
        delta: delta.value(&solved.x),
        solved,
    })
}

/// For a fixed K: the smallest lambda_max(R) with (14) < 0 at S = K R and delta = 1 (the problem is
/// homogeneous in (R, delta), so delta = 1 loses nothing). Then r of (15) is
/// `sqrt(rho^2 lambda_max(R) / xi)`; the infimum is `lambda_max(W)`, W the controllability Gramian of
/// `A + BK + (alpha / 2) I` with input B (docs/paper.md).
pub fn certify(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    alpha: f64,
    settings: &SolverSettings,
) -> Result<Point, DesignError> {
    let margin = settings.margin;
    let n = a.nrows();
    let acl = a + b * k;
    let mut p = Program::new();
    let r = p.symmetric(n);
    let t = p.scalar();
    let bbt = MatExpr::constant(b * b.transpose());
    p.negative_definite(&r.pre(&acl).sym().add(&r.scale(alpha)).add(&bbt), margin);
    p.psd(&t.times(&DMatrix::identity(n, n)).sub(&r));
    p.minimize_term(t, 1.0);
    let solved = solve_or_explain(
        &p,
        settings,
        "Theorem 1 certification (min lambda_max(R) with K fixed)",
        IfUnbounded::Bounded("the objective lambda_max(R) is bounded below by 0"),
    )?;
    let rv = r.value(&solved.x);
    Ok(Point {
        s: k * &rv,
        r: rv,
        delta: 1.0,
        solved,
    })
}
