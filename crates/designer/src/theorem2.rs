//! Theorem 2 (noisy measurements): LMI (29), the bounds R_l < R < R_r of (28), the bound e_p_bar of
//! (38); its certification for a fixed K; and the minimum-bound design (beyond the paper).
//!
//! The states are ordered positions first: p = n - m position states, then m velocity states, so
//! `R_l = diag(beta1 I_p, beta2 I_m)` and `R_r = diag(gamma1 I_p, (1/eps0) I_m)`.

use crate::error::DesignError;
use crate::linalg::{block_diag2, max_eigenvalue_sym};
use crate::lmi::{MatExpr, Program, Scalar, Solved};
use crate::solve::{IfUnbounded, solve_or_explain};
use crate::theorem1::lmi14_expr;
use formation_spec::spec::SolverSettings;
use formation_spec::spec::Target;
use formation_spec::spec::Theorem2Options;
use nalgebra::DMatrix;

/// The error dynamics (8), e' = A e + B u, with the decay-rate parameter alpha of (29): what every
/// program of Theorem 2 is posed on (per axis when the spec's axes reduce).
#[derive(Debug, Clone, Copy)]
pub struct Dynamics<'a> {
    /// A (n x n) of (8).
    pub a: &'a DMatrix<f64>,
    /// B (n x m) of (8).
    pub b: &'a DMatrix<f64>,
    /// alpha of (29).
    pub alpha: f64,
}

/// A Theorem 2 point.
pub struct Point {
    pub r: DMatrix<f64>,
    pub s: DMatrix<f64>,
    pub beta1: f64,
    pub beta2: f64,
    pub gamma1: f64,
    pub delta: f64,
    pub solved: Solved,
}

/// The data of the bound (38) that do not depend on the point.
#[derive(Debug, Clone, Copy)]
pub struct BoundData {
    /// Theorem 2's b.
    pub b: f64,
    /// Delta_ep = max ||delta_ep||^2 and Delta_ev = max ||delta_ev||^2.
    pub delta_ep: f64,
    pub delta_ev: f64,
    pub rho: f64,
    pub xi: f64,
}

/// The bounds that follow from one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointBounds {
    /// c = (b/xi)(Delta_ep/beta1 + Delta_ev/beta2) + rho^2/(delta xi): V(inf) <= c by (35), (36).
    pub level: f64,
    /// sqrt(gamma1 c): e_p_bar of (38), or Remark 5's velocity bound when R_r is Remark 5's.
    pub gamma1_bound: f64,
    /// sqrt(lambda_max(R_pp) c): the a-posteriori position bound of the returned R.
    pub e_p_a_posteriori: f64,
    /// sqrt(lambda_max(R_vv) c): the a-posteriori velocity bound (Remark 5 with xi).
    pub e_v_a_posteriori: f64,
}

impl BoundData {
    /// c = (b/xi)(Delta_ep/beta1 + Delta_ev/beta2) + rho^2/(delta xi) of a point.
    pub fn level(&self, pt: &Point) -> f64 {
        self.b / self.xi * (self.delta_ep / pt.beta1 + self.delta_ev / pt.beta2)
            + self.rho * self.rho / (pt.delta * self.xi)
    }

    /// The weights of c in (1/beta1, 1/beta2, 1/delta).
    fn level_weights(&self) -> [f64; 3] {
        [
            self.b / self.xi * self.delta_ep,
            self.b / self.xi * self.delta_ev,
            self.rho * self.rho / self.xi,
        ]
    }

    /// The bounds of (35)-(38) for a point (R, beta1, beta2, gamma1, delta); p position states.
    pub fn bounds(&self, pt: &Point, p: usize) -> PointBounds {
        let level = self.level(pt);
        let n = pt.r.nrows();
        let r_pp = pt.r.view((0, 0), (p, p)).clone_owned();
        let r_vv = pt.r.view((p, p), (n - p, n - p)).clone_owned();
        PointBounds {
            level,
            gamma1_bound: (pt.gamma1 * level).sqrt(),
            e_p_a_posteriori: (max_eigenvalue_sym(&r_pp) * level).sqrt(),
            e_v_a_posteriori: (max_eigenvalue_sym(&r_vv) * level).sqrt(),
        }
    }
}

/// The matrix of (29): `[[lmi14, B S], [(B S)^T, -b R]]`.
fn lmi29_expr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    r: &MatExpr,
    s: &MatExpr,
    alpha: f64,
    delta: Scalar,
    b_param: f64,
) -> MatExpr {
    let bs = s.pre(b);
    let top_left = lmi14_expr(a, r, &bs, alpha, &delta.times(&(b * b.transpose())));
    MatExpr::blocks(&[&[&top_left, &bs], &[&bs.transpose(), &r.scale(-b_param)]])
}

/// `R - diag(beta1 I_p, beta2 I_m) >= level I` (28a).
fn lower_bound(
    prog: &mut Program,
    r: &MatExpr,
    beta1: Scalar,
    beta2: Scalar,
    p: usize,
    level: f64,
) {
    let n = r.shape().0;
    let r_l = beta1
        .times(&block_diag2(1.0, 0.0, p, n))
        .add(&beta2.times(&block_diag2(0.0, 1.0, p, n)));
    prog.psd(
        &r.sub(&r_l)
            .sub(&MatExpr::constant(DMatrix::identity(n, n) * level)),
    );
}

/// Where gamma1 and the cap 1/eps0 sit in R_r for `target`: (28b) `diag(gamma1 I_p, (1/eps0) I_m)`
/// for the position bound, Remark 5's `diag((1/eps0) I_p, gamma1 I_m)` for the velocity bound.
/// Returns the 0/1 diagonal patterns (gamma1's, the cap's).
pub fn r_r_pattern(target: Target, p: usize, n: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let (pos, vel) = (block_diag2(1.0, 0.0, p, n), block_diag2(0.0, 1.0, p, n));
    match target {
        Target::Position => (pos, vel),
        Target::Velocity => (vel, pos),
    }
}

/// R_r of (28b) (or Remark 5's) at a point.
pub fn r_r(target: Target, gamma1: f64, cap: f64, p: usize, n: usize) -> DMatrix<f64> {
    let (g, c) = r_r_pattern(target, p, n);
    g * gamma1 + c * cap
}

/// Theorem 2 as stated at `b_param`: minimise Omega . (beta1, beta2, gamma1, delta) subject to
/// (29) and R_l < R < R_r (28), with the spec's Omega, target and cap (`options`; its b and
/// input bound are the caller's: a b range is solved point by point, the input bound searched by
/// [`with_input_bound`]), every strict inequality with the margin `margin / eps0_cap` (the cap
/// sets the problem's scale). An optimum with a non-negative objective or beta1 at the margin is
/// degenerate (R -> 0, K meaningless; docs/paper.md: b below about 2.45) and is refused. With
/// `Target::Velocity`, R_r is Remark 5's, and sqrt(gamma1 c) bounds ||e_v|| instead of ||e_p||.
pub fn design(
    dynamics: Dynamics,
    b_param: f64,
    options: &Theorem2Options,
    settings: &SolverSettings,
    input: Option<(&BoundData, InputLevel)>,
) -> Result<Point, DesignError> {
    let Dynamics { a, b, alpha } = dynamics;
    let (omega, eps0_cap, target) = (options.omega, options.eps0_cap, options.target);
    let (n, m) = (a.nrows(), b.ncols());
    let p_pos = n - m;
    let level = settings.margin / eps0_cap;
    let mut prog = Program::new();
    let r = prog.symmetric(n);
    let s = prog.matrix(m, n);
    let [beta1, beta2, gamma1, delta] =
        [prog.scalar(), prog.scalar(), prog.scalar(), prog.scalar()];
    prog.negative_definite(&lmi29_expr(a, b, &r, &s, alpha, delta, b_param), level);
    lower_bound(&mut prog, &r, beta1, beta2, p_pos, level);
    let (gamma_on, cap_on) = r_r_pattern(target, p_pos, n);
    let r_r = gamma1
        .times(&gamma_on)
        .add(&MatExpr::constant(cap_on * (1.0 / eps0_cap)));
    prog.psd(
        &r_r.sub(&r)
            .sub(&MatExpr::constant(DMatrix::identity(n, n) * level)),
    );
    for (x, w) in [beta1, beta2, gamma1, delta].into_iter().zip(omega) {
        prog.at_least(x, level);
        prog.minimize_term(x, w);
    }
    if let Some((data, il)) = input {
        let vars = InputVars {
            r: &r,
            s: &s,
            ys: [beta1, beta2, delta],
            ts: None,
        };
        constrain_input(&mut prog, vars, data, il, settings.margin);
    }
    let what = format!("Theorem 2 at b = {b_param}");
    let solved = solve_or_explain(
        &prog,
        settings,
        &what,
        IfUnbounded::Bounded("the objective is bounded: R_r caps R and beta, gamma1, delta"),
    )?;
    let x = &solved.x;
    let pt = Point {
        r: r.value(x),
        s: s.value(x),
        beta1: beta1.value(x),
        beta2: beta2.value(x),
        gamma1: gamma1.value(x),
        delta: delta.value(x),
        solved: solved.clone(),
    };
    if solved.objective >= 0.0 || pt.beta1 <= 100.0 * level {
        return Err(DesignError::Degenerate {
            reason: format!(
                "{what}: the solver's optimum has objective {:.3e} and beta1 = {:.3e} (margin {level:.1e}): \
                 R sits at the margin and K is meaningless; no non-trivial optimum at this b (docs/paper.md: \
                 one exists from b near 2.45 up for the paper's problem)",
                solved.objective, pt.beta1
            ),
        });
    }
    Ok(pt)
}

/// What the bound-minimising programs share: (29) with S given by `s_of_r`, R_l < R, R_pp < I
/// (gamma1 = 1: the problem is homogeneous in (R, S, beta, delta) otherwise), an optional velocity
/// cap, the epigraphs t1 >= 1/beta1, t2 >= 1/beta2, t3 >= 1/delta, and the objective
/// `(b/xi)(Delta_ep t1 + Delta_ev t2) + (rho^2/xi) t3` = e_p_bar^2 of (38).
struct BoundProgram {
    prog: Program,
    r: MatExpr,
    beta1: Scalar,
    beta2: Scalar,
    delta: Scalar,
    /// The epigraphs t >= 1/beta1, 1/beta2, 1/delta of the objective (set by `constrain`).
    ts: Option<[Scalar; 3]>,
}

impl BoundProgram {
    fn new(n: usize) -> BoundProgram {
        let mut prog = Program::new();
        let r = prog.symmetric(n);
        let [beta1, beta2, delta] = [prog.scalar(), prog.scalar(), prog.scalar()];
        BoundProgram {
            prog,
            r,
            beta1,
            beta2,
            delta,
            ts: None,
        }
    }

    /// (29) on `dynamics` with S = `s`, (28a), the cap (or R_pp < I) and the objective (38).
    fn constrain(
        &mut self,
        dynamics: Dynamics,
        s: &MatExpr,
        data: &BoundData,
        velocity_cap: Option<f64>,
        margin: f64,
    ) {
        let Dynamics { a, b, alpha } = dynamics;
        let (n, m) = (a.nrows(), b.ncols());
        let p_pos = n - m;
        let prog = &mut self.prog;
        prog.negative_definite(
            &lmi29_expr(a, b, &self.r, s, alpha, self.delta, data.b),
            margin,
        );
        lower_bound(prog, &self.r, self.beta1, self.beta2, p_pos, margin);
        match velocity_cap {
            Some(cap) => {
                let r_r = MatExpr::constant(block_diag2(1.0, cap, p_pos, n));
                prog.psd(
                    &r_r.sub(&self.r)
                        .sub(&MatExpr::constant(DMatrix::identity(n, n) * margin)),
                );
            }
            None => {
                let pick = DMatrix::from_fn(p_pos, n, |i, j| if i == j { 1.0 } else { 0.0 });
                let r_pp = self.r.pre(&pick).post(&pick.transpose());
                prog.psd(
                    &MatExpr::constant(DMatrix::identity(p_pos, p_pos) * (1.0 - margin)).sub(&r_pp),
                );
            }
        }
        let weights = [
            (self.beta1, data.b / data.xi * data.delta_ep),
            (self.beta2, data.b / data.xi * data.delta_ev),
            (self.delta, data.rho * data.rho / data.xi),
        ];
        // The bound is tiny (e_p_bar^2 ~ 1e-5): Clarabel's absolute gap tolerance would stop early,
        // so the objective is scaled to order one (the largest weight becomes 1).
        let scale = weights.iter().map(|(_, c)| *c).fold(0.0, f64::max);
        let scale = if scale > 0.0 { scale } else { 1.0 };
        let ts = weights.map(|(y, c)| {
            let t = prog.scalar();
            prog.reciprocal_epigraph(t, y);
            prog.minimize_term(t, c / scale);
            t
        });
        self.ts = Some(ts);
    }

    /// The input bound at `il` on this program's R and S.
    fn input(&mut self, s: &MatExpr, data: &BoundData, il: InputLevel, margin: f64) {
        let vars = InputVars {
            r: &self.r,
            s,
            ys: [self.beta1, self.beta2, self.delta],
            ts: self.ts,
        };
        constrain_input(&mut self.prog, vars, data, il, margin);
    }

    fn point(&self, s: &MatExpr, solved: Solved) -> Point {
        let x = &solved.x;
        Point {
            r: self.r.value(x),
            s: s.value(x),
            beta1: self.beta1.value(x),
            beta2: self.beta2.value(x),
            gamma1: 1.0,
            delta: self.delta.value(x),
            solved,
        }
    }
}

/// For a fixed K: the smallest e_p_bar of (38) that (29) (with S = K R) and (28) can certify, with
/// the normalisation gamma1 = 1 and no velocity cap (the cap only keeps the design's R bounded).
pub fn certify(
    dynamics: Dynamics,
    k: &DMatrix<f64>,
    data: &BoundData,
    settings: &SolverSettings,
    input: Option<InputLevel>,
) -> Result<Point, DesignError> {
    let mut bp = BoundProgram::new(dynamics.a.nrows());
    // The certify call is the pre-flight check's: its 1 x 1 and 2 x 2 blocks (the reciprocal
    // epigraphs, R_l < R and R_pp < I per axis) as the equivalent cheaper cones (issue 10: <= 2 ms).
    bp.prog.small_cones();
    let s = bp.r.pre(k);
    bp.constrain(dynamics, &s, data, None, settings.margin);
    if let Some(il) = input {
        bp.input(&s, data, il, settings.margin);
    }
    let what = format!("Theorem 2 certification at b = {}", data.b);
    let solved = solve_or_explain(
        &bp.prog,
        settings,
        &what,
        IfUnbounded::Bounded("the objective, the bound (38), is bounded below by 0"),
    )?;
    Ok(bp.point(&s, solved))
}

/// The minimum-bound design: minimise e_p_bar of (38) itself over R, S, beta, delta with gamma1 = 1,
/// the gain budget ||S||_2 <= s_max and the velocity cap R_vv < (1/eps0_cap) I. As posed without a
/// budget it is ill-conditioned (docs/paper.md); its K is whatever meets the budget, its bound is the claim.
pub fn min_bound(
    dynamics: Dynamics,
    data: &BoundData,
    budget: Budget,
    settings: &SolverSettings,
    input: Option<InputLevel>,
) -> Result<Point, DesignError> {
    let Budget { s_max, eps0_cap } = budget;
    let (n, m) = (dynamics.a.nrows(), dynamics.b.ncols());
    let mut bp = BoundProgram::new(n);
    let s = bp.prog.matrix(m, n);
    bp.prog.spectral_norm_at_most(&s, s_max);
    bp.constrain(dynamics, &s, data, Some(1.0 / eps0_cap), settings.margin);
    if let Some(il) = input {
        bp.input(&s, data, il, settings.margin);
    }
    let what = format!("minimum-bound design at b = {}", data.b);
    let solved = solve_or_explain(
        &bp.prog,
        settings,
        &what,
        IfUnbounded::Bounded("the objective, the bound (38), is bounded below by 0"),
    )?;
    Ok(bp.point(&s, solved))
}

/// The minimum-bound design's limits: the gain budget ||S||_2 <= s_max and the velocity cap
/// R_vv < (1/eps0_cap) I.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    /// The gain budget s_max (`min_bound.s_max`).
    pub s_max: f64,
    /// eps0_cap of the velocity cap (`eps0_cap`).
    pub eps0_cap: f64,
}

/// For a fixed K: the b above which (29) with S = K R has a solution (None: for no b).
///
/// By Schur's complement on `-b R < 0`, (29) at S = K R is
/// `F R + R F^T + delta B B^T + (1/b) G R G^T < 0` with `F = A + BK + (alpha/2) I`, `G = BK`.
/// `delta B B^T >= 0` only hurts, so a solution exists iff one exists as delta -> 0+, i.e. iff
/// some R > 0 has `F R + R F^T + (1/b) G R G^T < 0`. That operator is resolvent positive, so this
/// holds iff F is Hurwitz and `b > b_K = rho(L_F^-1 Pi)` with `L_F(R) = -(F R + R F^T)`,
/// `Pi(R) = G R G^T` (the mean-square stability test of `dx = F x dt + b^-1/2 G x dw`; Damm and
/// Hinrichsen). R_l < R (28a) and R_pp < gamma1 I (28b) are met by scaling R and taking beta
/// small, so b > b_K is exactly where the certification of K can succeed.
///
/// With A = A1 (x) I_q, B = B1 (x) I_q and K = K1 (x) I_q, F and G are F1 (x) I_q, G1 (x) I_q and
/// both operators act on each q x q block of R alike (L_F^-1 Pi = (L_F1^-1 Pi_1) (x) I_(q^2) up to
/// a permutation), so the per-axis operator has the same spectrum: an (n/q)^2 operator instead of
/// n^2 (4 x 4 instead of 16 x 16 for the paper's problem; its Schur form was a tenth of the
/// certify call).
pub fn certify_threshold(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    alpha: f64,
) -> Option<f64> {
    let per_axis = crate::symmetry::reduce(a, b)
        .and_then(|red| crate::symmetry::factor(k, red.q).map(|k1| (red.a1, red.b1, k1)));
    match per_axis {
        Some((a1, b1, k1)) => threshold_of(&a1, &b1, &k1, alpha),
        None => threshold_of(a, b, k, alpha),
    }
}

/// [`certify_threshold`] on the given (A, B, K) without reduction.
fn threshold_of(a: &DMatrix<f64>, b: &DMatrix<f64>, k: &DMatrix<f64>, alpha: f64) -> Option<f64> {
    let n = a.nrows();
    let eye = DMatrix::<f64>::identity(n, n);
    let f = a + b * k + &eye * (alpha / 2.0);
    let abscissa = spectral_abscissa(&f);
    if abscissa.is_nan() || abscissa >= 0.0 {
        return None;
    }
    let g = b * k;
    // vec(F R + R F^T) = (I (x) F + F (x) I) vec R; vec(G R G^T) = (G (x) G) vec R.
    let l_f = -(eye.kronecker(&f) + f.kronecker(&eye));
    let op = l_f.lu().solve(&g.kronecker(&g))?;
    let rad = crate::linalg::spectral_radius(&op);
    rad.is_finite().then_some(rad)
}

/// The largest real part of the eigenvalues of `m` (NaN when they cannot be computed).
pub fn spectral_abscissa(m: &DMatrix<f64>) -> f64 {
    let ev = crate::linalg::eigenvalues(m);
    if ev.iter().any(|z| z[0].is_nan()) {
        return f64::NAN;
    }
    ev.iter().map(|z| z[0]).fold(f64::NEG_INFINITY, f64::max)
}

/// The input bound of Theorem 2's certified set at a level c0 (key `theorem2.u_max`).
///
/// The certified set is the ellipsoid E = {e : e^T R^-1 e <= c} (V(inf) <= c by (35), (36)), and
/// on it `max_E ||K e|| = sqrt(c lambda_max(K R K^T)) = sqrt(c lambda_max(S R^-1 S^T))` (the
/// support function of an ellipsoid; with S = K R). By Schur's complement,
/// `[[R, S^T], [S, (u_max^2 / c0) I]] >= 0` gives `S R^-1 S^T <= (u_max^2 / c0) I`, so together with
/// `c <= c0` every command u = K e on E has ||u|| <= u_max: the counterpart of Theorem 1's
/// `[[R, S^T], [S, u_max^2 I]] >= 0` (where the level is fixed by R >= I). c is convex in
/// (beta1, beta2, delta) but c * S R^-1 S^T is not jointly convex, so the level c0 is fixed per
/// solve and searched over ([`with_input_bound`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputLevel {
    pub u_max: f64,
    /// The level c0 >= c at which the input bound is imposed.
    pub c0: f64,
}

/// sup ||K e|| over the certified set {e^T R^-1 e <= level} of a point: sqrt(level lambda_max(S R^-1 S^T)).
pub fn input_peak(pt: &Point, level: f64) -> f64 {
    match pt.r.clone().cholesky() {
        Some(chol) => {
            let y = chol.l().solve_lower_triangular(&pt.s.transpose());
            match y {
                Some(y) => (level * max_eigenvalue_sym(&(y.transpose() * y))).sqrt(),
                None => f64::INFINITY,
            }
        }
        None => f64::INFINITY,
    }
}

/// The variables of a program that the input bound constrains: R and S of (29), the scalars
/// y = (beta1, beta2, delta) of the level c of (35)-(36), and their epigraphs t >= 1/y when the
/// program has them (the bound programs' objective).
struct InputVars<'a> {
    r: &'a MatExpr,
    s: &'a MatExpr,
    ys: [Scalar; 3],
    ts: Option<[Scalar; 3]>,
}

/// Adds the input bound at `il` to a program: t_i >= 1/y_i for y = (beta1, beta2, delta) (reusing
/// the epigraphs when the program has them), `sum_i w_i t_i <= c0` (so c <= c0) and
/// `[[R, S^T], [S, (1 - margin) (u_max^2 / c0) I]] >= 0` (strict by the relative margin).
fn constrain_input(
    prog: &mut Program,
    vars: InputVars,
    data: &BoundData,
    il: InputLevel,
    margin: f64,
) {
    let InputVars { r, s, ys, ts } = vars;
    let ts = ts.unwrap_or_else(|| {
        ys.map(|y| {
            let t = prog.scalar();
            prog.reciprocal_epigraph(t, y);
            t
        })
    });
    // 1 - sum_i (w_i / c0) t_i >= 0, scaled by 1 / c0 to order one.
    let one = MatExpr::constant(DMatrix::from_element(1, 1, 1.0));
    let sum = ts
        .iter()
        .zip(data.level_weights())
        .fold(MatExpr::zeros(1, 1), |acc, (t, w)| {
            acc.add(&t.times(&DMatrix::from_element(1, 1, w / il.c0)))
        });
    prog.psd(&one.sub(&sum));
    let m = s.shape().0;
    let cap = (1.0 - margin) * il.u_max * il.u_max / il.c0;
    let bound = MatExpr::constant(DMatrix::identity(m, m) * cap);
    prog.psd(&MatExpr::blocks(&[&[r, &s.transpose()], &[s, &bound]]));
}

/// Rungs of the level ladder c0 = c1 2^j above the unconstrained level c1, and the bisection
/// steps between the last infeasible and the first feasible rung (c0 within 2^(1/32) of the
/// ladder's threshold).
const LEVEL_RUNGS: i32 = 20;
const LEVEL_BISECTIONS: usize = 5;

/// A Theorem 2-family solve with the input bound of `theorem2.u_max`: `solve(None)` is the solve
/// without it; when its point already has sup ||K e|| <= u_max on its certified set it is
/// returned unchanged (one solve); otherwise the input bound is imposed at the levels
/// c0 = c1 2^j (c1 the unconstrained level: no point has c below it at this b), the first
/// feasible rung refined by bisection on log c0, and the feasible point of the smallest c0 is
/// returned. A rung counts as feasible only when its point passes `sound` (the caller's f64
/// re-check of (29)) and its own sup ||K e|| <= u_max: far up the ladder R is tiny beside the
/// margins and the solver may return a point it only nearly solved. None feasible up to 2^20 c1:
/// a refusal naming `theorem2.u_max`.
pub fn with_input_bound(
    u_max: f64,
    data: &BoundData,
    margin: f64,
    what: &str,
    solve: impl Fn(Option<InputLevel>) -> Result<Point, DesignError>,
    sound: impl Fn(&Point) -> bool,
) -> Result<Point, DesignError> {
    let free = solve(None)?;
    let c1 = data.level(&free);
    let peak = input_peak(&free, c1);
    if peak * peak <= (1.0 - margin) * u_max * u_max {
        return Ok(free);
    }
    // Every solve of the search counts in the returned point's iterations and time.
    let spent = std::cell::Cell::new((free.solved.iterations, free.solved.milliseconds));
    let attempt = |c0: f64| match solve(Some(InputLevel { u_max, c0 })).inspect(|pt| {
        let (i, ms) = spent.get();
        spent.set((i + pt.solved.iterations, ms + pt.solved.milliseconds));
    }) {
        Ok(pt) if sound(&pt) && input_peak(&pt, data.level(&pt)) <= u_max => Ok(Some(pt)),
        Ok(_) => Ok(None),
        Err(e) if e.is_input_error() => Err(e),
        Err(_) => Ok(None),
    };
    let mut below = None;
    let mut found = None;
    for j in 0..=LEVEL_RUNGS {
        let c0 = c1 * 2f64.powi(j);
        if let Some(pt) = attempt(c0)? {
            found = Some((c0, pt));
            break;
        }
        below = Some(c0);
    }
    let Some((mut hi, mut best)) = found else {
        return Err(DesignError::InputBound {
            u_max,
            free_peak: peak,
            reason: format!(
                "{what}: the input bound `theorem2.u_max` = {u_max} cannot be met: no level c0 up to \
                 2^{LEVEL_RUNGS} times the unconstrained c = {c1:.4e} admits a point with c <= c0 and \
                 sup ||K e|| <= u_max on the certified set; the design without the bound needs \
                 sup ||K e|| = {peak:.6e} m/s^2 (no gain meets u_max below rho, the leader's \
                 acceleration, which the steady state must match): raise `theorem2.u_max` to \
                 {peak:.6e} or lower rho or the noise bounds"
            ),
        });
    };
    if let Some(mut lo) = below {
        for _ in 0..LEVEL_BISECTIONS {
            let mid = (lo * hi).sqrt();
            match attempt(mid)? {
                Some(pt) => (hi, best) = (mid, pt),
                None => lo = mid,
            }
        }
    }
    (best.solved.iterations, best.solved.milliseconds) = spent.get();
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;
    use formation_spec::spec::double_integrator;

    /// The per-axis threshold equals the one of the full 16 x 16 operator (to rounding), for an
    /// overdamped and an underdamped gain.
    #[test]
    fn the_per_axis_threshold_is_the_full_one() {
        let (a, b) = double_integrator();
        for (kp, kv) in [(-8.6539, -6.1034), (-30.0, -3.0), (-19.72, -20.0)] {
            let k = DMatrix::from_row_slice(2, 4, &[kp, 0.0, kv, 0.0, 0.0, kp, 0.0, kv]);
            let full = threshold_of(&a, &b, &k, 0.8).unwrap();
            let reduced = certify_threshold(&a, &b, &k, 0.8).unwrap();
            // Two eigensolvers on matrices of different size: agreement to 1e-10 relative.
            assert!(
                (full - reduced).abs() <= 1e-10 * full,
                "{full} vs {reduced}"
            );
        }
        // A coupled K is not reduced and still gets its threshold.
        let k = DMatrix::from_row_slice(2, 4, &[-8.0, 0.5, -6.0, 0.0, 0.0, -8.0, 0.0, -6.0]);
        assert_eq!(
            certify_threshold(&a, &b, &k, 0.8),
            threshold_of(&a, &b, &k, 0.8)
        );
    }
}
