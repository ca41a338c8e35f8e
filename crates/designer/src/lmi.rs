//! LMI assembly: matrix-affine expressions in the decision variables, turned into Clarabel cones.
//!
//! A [`MatExpr`] is `C + sum_j x_j M_j` with constant matrices `C`, `M_j` and scalar decision
//! variables `x_j`. Symmetric matrix variables (R), general matrix variables (S) and scalars
//! (delta, beta, gamma) are all made of such scalars by [`Program`]. A constraint `E(x) >= 0` in the
//! PSD sense becomes one `PSDTriangleConeT(k)` block of rows `s = svec(E(x))`, written in
//! Clarabel's form `A x + s = b` as `b = svec(C)` and `A = -[svec(M_j)]`; `svec` takes the upper
//! triangle column by column with off-diagonal entries times sqrt(2) (Clarabel's `mat_to_svec`).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::DMatrix;
use serde::Serialize;
use std::time::Instant;

/// A matrix-affine expression `constant + sum_j x_j * terms[j]` (terms sorted by variable index).
#[derive(Debug, Clone, PartialEq)]
pub struct MatExpr {
    constant: DMatrix<f64>,
    terms: Vec<(usize, DMatrix<f64>)>,
}

impl MatExpr {
    /// A constant matrix.
    pub fn constant(m: DMatrix<f64>) -> MatExpr {
        MatExpr {
            constant: m,
            terms: Vec::new(),
        }
    }

    /// The zero matrix of the given shape.
    pub fn zeros(rows: usize, cols: usize) -> MatExpr {
        MatExpr::constant(DMatrix::zeros(rows, cols))
    }

    /// `x_var * m`.
    pub fn var_times(var: usize, m: DMatrix<f64>) -> MatExpr {
        let (r, c) = m.shape();
        MatExpr {
            constant: DMatrix::zeros(r, c),
            terms: vec![(var, m)],
        }
    }

    pub fn shape(&self) -> (usize, usize) {
        self.constant.shape()
    }

    fn map(&self, f: impl Fn(&DMatrix<f64>) -> DMatrix<f64>) -> MatExpr {
        MatExpr {
            constant: f(&self.constant),
            terms: self.terms.iter().map(|(j, m)| (*j, f(m))).collect(),
        }
    }

    /// `self + other` (same shape).
    pub fn add(&self, other: &MatExpr) -> MatExpr {
        assert_eq!(self.shape(), other.shape(), "MatExpr::add: shapes differ");
        let mut terms: Vec<(usize, DMatrix<f64>)> =
            Vec::with_capacity(self.terms.len() + other.terms.len());
        let (mut i, mut k) = (0, 0);
        while i < self.terms.len() || k < other.terms.len() {
            match (self.terms.get(i), other.terms.get(k)) {
                (Some((a, ma)), Some((b, mb))) if a == b => {
                    terms.push((*a, ma + mb));
                    i += 1;
                    k += 1;
                }
                (Some((a, ma)), Some((b, _))) if a < b => {
                    terms.push((*a, ma.clone()));
                    i += 1;
                }
                (Some(_), Some((b, mb))) => {
                    terms.push((*b, mb.clone()));
                    k += 1;
                }
                (Some((a, ma)), None) => {
                    terms.push((*a, ma.clone()));
                    i += 1;
                }
                (None, Some((b, mb))) => {
                    terms.push((*b, mb.clone()));
                    k += 1;
                }
                (None, None) => unreachable!(),
            }
        }
        MatExpr {
            constant: &self.constant + &other.constant,
            terms,
        }
    }

    /// `self - other`.
    pub fn sub(&self, other: &MatExpr) -> MatExpr {
        self.add(&other.scale(-1.0))
    }

    /// `c * self`.
    pub fn scale(&self, c: f64) -> MatExpr {
        self.map(|m| m * c)
    }

    /// `m * self`.
    pub fn pre(&self, m: &DMatrix<f64>) -> MatExpr {
        self.map(|t| m * t)
    }

    /// `self * m`.
    pub fn post(&self, m: &DMatrix<f64>) -> MatExpr {
        self.map(|t| t * m)
    }

    /// `self^T`.
    pub fn transpose(&self) -> MatExpr {
        self.map(|t| t.transpose())
    }

    /// `self + self^T`.
    pub fn sym(&self) -> MatExpr {
        self.add(&self.transpose())
    }

    /// The block matrix `[[blocks[0][0], blocks[0][1], ...], ...]`.
    pub fn blocks(blocks: &[&[&MatExpr]]) -> MatExpr {
        let heights: Vec<usize> = blocks.iter().map(|row| row[0].shape().0).collect();
        let widths: Vec<usize> = blocks[0].iter().map(|b| b.shape().1).collect();
        let (rows, cols) = (heights.iter().sum(), widths.iter().sum());
        let mut out = MatExpr::zeros(rows, cols);
        let mut r0 = 0;
        for (bi, row) in blocks.iter().enumerate() {
            assert_eq!(row.len(), widths.len(), "MatExpr::blocks: ragged block row");
            let mut c0 = 0;
            for (bj, block) in row.iter().enumerate() {
                assert_eq!(
                    block.shape(),
                    (heights[bi], widths[bj]),
                    "MatExpr::blocks: block shape"
                );
                let place = |m: &DMatrix<f64>| {
                    let mut big = DMatrix::zeros(rows, cols);
                    big.view_mut((r0, c0), m.shape()).copy_from(m);
                    big
                };
                out = out.add(&block.map(place));
                c0 += widths[bj];
            }
            r0 += heights[bi];
        }
        out
    }

    /// The expression's value at the point x.
    pub fn value(&self, x: &[f64]) -> DMatrix<f64> {
        let mut v = self.constant.clone();
        for (j, m) in &self.terms {
            v += m * x[*j];
        }
        v
    }
}

/// A scalar decision variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Scalar(pub usize);

impl Scalar {
    /// `x * m`.
    pub fn times(self, m: &DMatrix<f64>) -> MatExpr {
        MatExpr::var_times(self.0, m.clone())
    }

    /// The 1 x 1 expression `x`.
    pub fn expr(self) -> MatExpr {
        MatExpr::var_times(self.0, DMatrix::from_element(1, 1, 1.0))
    }

    pub fn value(self, x: &[f64]) -> f64 {
        x[self.0]
    }
}

enum Cone {
    Nonnegative(usize),
    Psd(usize),
    SecondOrder(usize),
}

/// One cone's rows: (cone, b entries, A triplets (row within the block, variable, value)).
type Block = (Cone, Vec<f64>, Vec<(usize, usize, f64)>);

/// What Clarabel reported, one variant per `clarabel::solver::SolverStatus` (and `SetupError` when
/// the solver could not be set up), serialised under Clarabel's own names ("Solved", ...).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Status {
    Unsolved,
    Solved,
    PrimalInfeasible,
    DualInfeasible,
    AlmostSolved,
    AlmostPrimalInfeasible,
    AlmostDualInfeasible,
    MaxIterations,
    MaxTime,
    NumericalError,
    InsufficientProgress,
    CallbackTerminated,
    SetupError,
}

impl From<SolverStatus> for Status {
    fn from(s: SolverStatus) -> Status {
        match s {
            SolverStatus::Unsolved => Status::Unsolved,
            SolverStatus::Solved => Status::Solved,
            SolverStatus::PrimalInfeasible => Status::PrimalInfeasible,
            SolverStatus::DualInfeasible => Status::DualInfeasible,
            SolverStatus::AlmostSolved => Status::AlmostSolved,
            SolverStatus::AlmostPrimalInfeasible => Status::AlmostPrimalInfeasible,
            SolverStatus::AlmostDualInfeasible => Status::AlmostDualInfeasible,
            SolverStatus::MaxIterations => Status::MaxIterations,
            SolverStatus::MaxTime => Status::MaxTime,
            SolverStatus::NumericalError => Status::NumericalError,
            SolverStatus::InsufficientProgress => Status::InsufficientProgress,
            SolverStatus::CallbackTerminated => Status::CallbackTerminated,
        }
    }
}

impl Status {
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Unsolved => "Unsolved",
            Status::Solved => "Solved",
            Status::PrimalInfeasible => "PrimalInfeasible",
            Status::DualInfeasible => "DualInfeasible",
            Status::AlmostSolved => "AlmostSolved",
            Status::AlmostPrimalInfeasible => "AlmostPrimalInfeasible",
            Status::AlmostDualInfeasible => "AlmostDualInfeasible",
            Status::MaxIterations => "MaxIterations",
            Status::MaxTime => "MaxTime",
            Status::NumericalError => "NumericalError",
            Status::InsufficientProgress => "InsufficientProgress",
            Status::CallbackTerminated => "CallbackTerminated",
            Status::SetupError => "SetupError",
        }
    }

    /// What the status means for the point. `AlmostSolved` (Clarabel's reduced tolerances met)
    /// is kept: every bound is computed from the returned point and holds only if that point
    /// passes the f64 certificate, which is checked for every result; the result says the
    /// optimum is inexact (see `assemble`). The almost-infeasible statuses count as infeasible.
    pub fn outcome(self) -> Result<(), SolveFailure> {
        match self {
            Status::Solved | Status::AlmostSolved => Ok(()),
            Status::PrimalInfeasible | Status::AlmostPrimalInfeasible => {
                Err(SolveFailure::Infeasible)
            }
            Status::DualInfeasible | Status::AlmostDualInfeasible => Err(SolveFailure::Unbounded),
            Status::MaxIterations => Err(SolveFailure::IterationLimit),
            Status::MaxTime => Err(SolveFailure::TimeLimit),
            Status::InsufficientProgress => Err(SolveFailure::NoProgress),
            Status::NumericalError => Err(SolveFailure::Numerical),
            Status::Unsolved | Status::CallbackTerminated | Status::SetupError => {
                Err(SolveFailure::NotRun)
            }
        }
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Why a conic solve gave no usable point.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SolveFailure {
    /// DualInfeasible (or almost): the objective is unbounded.
    Unbounded,
    /// PrimalInfeasible (or almost): the constraints have no solution.
    Infeasible,
    /// MaxIterations: neither a solution nor an infeasibility certificate within `max_iter`.
    IterationLimit,
    /// MaxTime (no time limit is set: should not occur).
    TimeLimit,
    /// InsufficientProgress: the iterates stalled (often a problem at the edge of feasibility).
    NoProgress,
    /// NumericalError: a factorisation failed.
    Numerical,
    /// The solver did not run (set-up error, or Unsolved / CallbackTerminated).
    NotRun,
}

/// A solve without a usable point: why, Clarabel's status and its iteration count.
#[derive(Debug, Clone, PartialEq)]
pub struct Unsolved {
    pub failure: SolveFailure,
    pub status: Status,
    pub iterations: u32,
    /// The set-up error's text, if the solver could not be set up.
    pub detail: Option<String>,
}

/// The solver's settings (data, read with the spec: [`formation_spec::spec::SolverSettings`]).
use formation_spec::spec::SolverSettings;

/// A solved program: the point and what the solver reported.
#[derive(Debug, Clone, PartialEq)]
pub struct Solved {
    pub x: Vec<f64>,
    pub objective: f64,
    /// Solved or AlmostSolved (every other status is an [`Unsolved`]).
    pub status: Status,
    pub iterations: u32,
    pub milliseconds: f64,
}

/// A linear conic program: minimise `q^T x` subject to PSD and nonnegativity constraints on
/// matrix-affine expressions.
#[derive(Default)]
pub struct Program {
    nvars: usize,
    q: Vec<f64>,
    blocks: Vec<Block>,
    /// PSD blocks of size 1 and 2 go to the equivalent cheaper cones (see [`Program::small_cones`]).
    small_cones: bool,
}

/// svec of the upper triangle, column by column, off-diagonals times sqrt(2).
pub fn svec(m: &DMatrix<f64>) -> Vec<f64> {
    let n = m.nrows();
    let mut out = Vec::with_capacity(n * (n + 1) / 2);
    for j in 0..n {
        for i in 0..=j {
            let v = if i == j {
                m[(i, j)]
            } else {
                std::f64::consts::SQRT_2 * m[(i, j)]
            };
            out.push(v);
        }
    }
    out
}

impl Program {
    pub fn new() -> Program {
        Program::default()
    }

    fn fresh(&mut self) -> usize {
        self.nvars += 1;
        self.q.push(0.0);
        self.nvars - 1
    }

    /// A new scalar variable.
    pub fn scalar(&mut self) -> Scalar {
        Scalar(self.fresh())
    }

    /// A new symmetric n x n matrix variable (n (n + 1) / 2 scalars).
    pub fn symmetric(&mut self, n: usize) -> MatExpr {
        let mut e = MatExpr::zeros(n, n);
        for j in 0..n {
            for i in 0..=j {
                let mut m = DMatrix::zeros(n, n);
                m[(i, j)] = 1.0;
                m[(j, i)] = 1.0;
                e.terms.push((self.fresh(), m));
            }
        }
        e
    }

    /// A new general rows x cols matrix variable.
    pub fn matrix(&mut self, rows: usize, cols: usize) -> MatExpr {
        let mut e = MatExpr::zeros(rows, cols);
        for j in 0..cols {
            for i in 0..rows {
                let mut m = DMatrix::zeros(rows, cols);
                m[(i, j)] = 1.0;
                e.terms.push((self.fresh(), m));
            }
        }
        e
    }

    /// Adds `c * x` to the objective (to be minimised).
    pub fn minimize_term(&mut self, x: Scalar, c: f64) {
        self.q[x.0] += c;
    }

    /// Constrains `e >= 0` in the PSD sense (e must be symmetric).
    pub fn psd(&mut self, e: &MatExpr) {
        let (r, c) = e.shape();
        assert_eq!(r, c, "Program::psd: expression is not square");
        debug_assert!(is_symmetric(e), "Program::psd: expression is not symmetric");
        let b = svec(&e.constant);
        let mut triplets = Vec::new();
        for (j, m) in &e.terms {
            for (row, v) in svec(m).into_iter().enumerate() {
                if v != 0.0 {
                    triplets.push((row, *j, -v));
                }
            }
        }
        match (self.small_cones, r) {
            (true, 1) => self.blocks.push((Cone::Nonnegative(1), b, triplets)),
            (true, 2) => self.blocks.push(second_order_of_2x2(&b, &triplets)),
            _ => self.blocks.push((Cone::Psd(r), b, triplets)),
        }
    }

    /// From now on, PSD blocks of size 1 go to the nonnegative cone and of size 2 to the
    /// second-order cone ([[a, b], [b, c]] >= 0 iff ||(a - c, 2b)|| <= a + c): the same feasible
    /// set, cheaper for Clarabel per iteration than its PSD cone (no eigendecomposition of the
    /// block); the iterates differ, so the returned point moves within the solver's tolerance.
    pub fn small_cones(&mut self) {
        self.small_cones = true;
    }

    /// Constrains `e <= -level * I` (the strict LMI `e < 0` with an explicit margin).
    pub fn negative_definite(&mut self, e: &MatExpr, level: f64) {
        let n = e.shape().0;
        self.psd(
            &e.scale(-1.0)
                .sub(&MatExpr::constant(DMatrix::identity(n, n) * level)),
        );
    }

    /// Constrains `x >= lo`.
    pub fn at_least(&mut self, x: Scalar, lo: f64) {
        // s = x - lo >= 0  <=>  A = -1, b = -lo.
        self.blocks
            .push((Cone::Nonnegative(1), vec![-lo], vec![(0, x.0, -1.0)]));
    }

    /// Constrains `t >= 1 / y` with `y > 0`, as the 2 x 2 LMI [[t, 1], [1, y]] >= 0.
    pub fn reciprocal_epigraph(&mut self, t: Scalar, y: Scalar) {
        let e11 = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]);
        let e22 = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 1.0]);
        let one = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 1.0, 0.0]);
        self.psd(
            &t.times(&e11)
                .add(&y.times(&e22))
                .add(&MatExpr::constant(one)),
        );
    }

    /// Constrains `||M||_2 <= s_max` as [[s_max I, M], [M^T, s_max I]] >= 0.
    pub fn spectral_norm_at_most(&mut self, m: &MatExpr, s_max: f64) {
        let (r, c) = m.shape();
        let top = MatExpr::constant(DMatrix::identity(r, r) * s_max);
        let bottom = MatExpr::constant(DMatrix::identity(c, c) * s_max);
        self.psd(&MatExpr::blocks(&[&[&top, m], &[&m.transpose(), &bottom]]));
    }

    pub fn nvars(&self) -> usize {
        self.nvars
    }

    /// Solves the program with Clarabel under `settings` (its iteration limit).
    pub fn solve(&self, settings: &SolverSettings) -> Result<Solved, Unsolved> {
        let (a, b, cones) = self.conic_form();
        let p = CscMatrix::zeros((self.nvars, self.nvars));
        let unsolved = |failure, status, iterations, detail| Unsolved {
            failure,
            status,
            iterations,
            detail,
        };
        let clarabel_settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(settings.max_iter)
            .build()
            .map_err(|e| {
                let detail = Some(format!("{e}"));
                unsolved(SolveFailure::NotRun, Status::SetupError, 0, detail)
            })?;
        let start = Instant::now();
        let mut solver = DefaultSolver::new(&p, &self.q, &a, &b, &cones, clarabel_settings)
            .map_err(|e| {
                let detail = Some(format!("{e}"));
                unsolved(SolveFailure::NotRun, Status::SetupError, 0, detail)
            })?;
        solver.solve();
        let milliseconds = start.elapsed().as_secs_f64() * 1e3;
        let sol = &solver.solution;
        let status = Status::from(sol.status);
        match status.outcome() {
            Ok(()) => Ok(Solved {
                x: sol.x.clone(),
                objective: sol.obj_val,
                status,
                iterations: sol.iterations,
                milliseconds,
            }),
            Err(failure) => Err(unsolved(failure, status, sol.iterations, None)),
        }
    }

    /// Clarabel's `A`, `b` and cones of `A x + s = b`, `s` in the cones.
    fn conic_form(&self) -> (CscMatrix<f64>, Vec<f64>, Vec<SupportedConeT<f64>>) {
        let mut cones = Vec::with_capacity(self.blocks.len());
        let mut b = Vec::new();
        let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
        for (cone, bb, triplets) in &self.blocks {
            let offset = b.len();
            for (r, j, v) in triplets {
                rows.push(offset + r);
                cols.push(*j);
                vals.push(*v);
            }
            b.extend_from_slice(bb);
            cones.push(match cone {
                Cone::Nonnegative(k) => SupportedConeT::NonnegativeConeT(*k),
                Cone::Psd(k) => SupportedConeT::PSDTriangleConeT(*k),
                Cone::SecondOrder(k) => SupportedConeT::SecondOrderConeT(*k),
            });
        }
        let a = CscMatrix::new_from_triplets(b.len(), self.nvars, rows, cols, vals);
        (a, b, cones)
    }
}

/// The 2 x 2 block with svec rows (a, sqrt2 b, c) as the second-order cone of
/// (a + c, a - c, 2 b): row 0 = svec 0 + svec 2, row 1 = svec 0 - svec 2, row 2 = sqrt2 svec 1.
fn second_order_of_2x2(b: &[f64], triplets: &[(usize, usize, f64)]) -> Block {
    let map = |row: usize, v: f64| -> [(usize, f64); 2] {
        match row {
            0 => [(0, v), (1, v)],
            1 => [(2, std::f64::consts::SQRT_2 * v), (2, 0.0)],
            _ => [(0, v), (1, -v)],
        }
    };
    let mut soc_b = vec![0.0; 3];
    for (row, v) in b.iter().enumerate() {
        for (r, w) in map(row, *v) {
            soc_b[r] += w;
        }
    }
    // A variable in both a and c gives two entries at (0, j) and (1, j): summed, one each.
    let mut sums = std::collections::BTreeMap::new();
    for &(row, j, v) in triplets {
        for (r, w) in map(row, v) {
            *sums.entry((r, j)).or_insert(0.0) += w;
        }
    }
    let soc_triplets = sums
        .into_iter()
        .filter(|(_, w)| *w != 0.0)
        .map(|((r, j), w)| (r, j, w))
        .collect();
    (Cone::SecondOrder(3), soc_b, soc_triplets)
}

fn is_symmetric(e: &MatExpr) -> bool {
    let sym = |m: &DMatrix<f64>| (m - m.transpose()).amax() <= 1e-12 * (1.0 + m.amax());
    sym(&e.constant) && e.terms.iter().all(|(_, m)| sym(m))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn svec_matches_clarabel_convention() {
        let m = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 4.0, 2.0, 3.0, 5.0, 4.0, 5.0, 6.0]);
        let s2 = std::f64::consts::SQRT_2;
        assert_eq!(svec(&m), vec![1.0, 2.0 * s2, 3.0, 4.0 * s2, 5.0 * s2, 6.0]);
    }

    #[test]
    fn expression_algebra_evaluates_like_matrices() {
        let mut p = Program::new();
        let r = p.symmetric(2);
        let d = p.scalar();
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -2.0, -3.0]);
        let e = r
            .post(&a.transpose())
            .add(&r.pre(&a))
            .add(&d.times(&DMatrix::identity(2, 2)));
        let x = [1.0, 0.5, 2.0, 7.0]; // r11, r12, r22, d
        let rv = DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.5, 2.0]);
        let want = &rv * a.transpose() + &a * &rv + DMatrix::identity(2, 2) * 7.0;
        assert!((e.value(&x) - want).amax() < 1e-14);
        let blk = MatExpr::blocks(&[&[&e, &r], &[&r, &e]]);
        assert_eq!(blk.value(&x).view((2, 0), (2, 2)).clone_owned(), rv);
    }

    #[test]
    fn solves_a_small_sdp() {
        // min t s.t. [[t, 1], [1, y]] >= 0, y <= 4  ->  t = 1/4.
        let mut p = Program::new();
        let t = p.scalar();
        let y = p.scalar();
        p.reciprocal_epigraph(t, y);
        p.psd(&MatExpr::constant(DMatrix::from_element(1, 1, 4.0)).sub(&y.expr()));
        p.minimize_term(t, 1.0);
        let s = p.solve(&SolverSettings::default()).unwrap();
        assert!((s.x[t.0] - 0.25).abs() < 1e-7, "t = {}", s.x[t.0]);
        assert_eq!(s.status, Status::Solved);
    }

    #[test]
    fn small_cones_give_the_same_optimum() {
        // min t s.t. [[t, 1], [1, y]] >= 0 (a 2 x 2 block), 4 - y >= 0 (a 1 x 1 block), and
        // [[y, 1], [1, 1]] >= 0 (y >= 1, inactive): t = 1/4 with either cones, to the solver's
        // tolerance (1e-8 relative gap: 1e-7 is a margin that cannot be rounding).
        for small in [false, true] {
            let mut p = Program::new();
            if small {
                p.small_cones();
            }
            let t = p.scalar();
            let y = p.scalar();
            p.reciprocal_epigraph(t, y);
            p.psd(&MatExpr::constant(DMatrix::from_element(1, 1, 4.0)).sub(&y.expr()));
            let one = MatExpr::constant(DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 1.0, 1.0]));
            p.psd(
                &y.times(&DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]))
                    .add(&one),
            );
            p.minimize_term(t, 1.0);
            let s = p.solve(&SolverSettings::default()).unwrap();
            assert!(
                (s.x[t.0] - 0.25).abs() < 1e-7,
                "small {small}: t = {}",
                s.x[t.0]
            );
            assert!(
                (s.x[y.0] - 4.0).abs() < 1e-6,
                "small {small}: y = {}",
                s.x[y.0]
            );
        }
        let (mut with, mut without) = (Program::new(), Program::new());
        with.small_cones();
        for p in [&mut with, &mut without] {
            let t = p.scalar();
            let y = p.scalar();
            p.reciprocal_epigraph(t, y);
        }
        assert!(matches!(with.blocks[0].0, Cone::SecondOrder(3)));
        assert!(matches!(without.blocks[0].0, Cone::Psd(2)));
    }

    #[test]
    fn reports_unbounded() {
        // max x s.t. x >= 0: dual infeasible.
        let mut p = Program::new();
        let x = p.scalar();
        p.at_least(x, 0.0);
        p.minimize_term(x, -1.0);
        let e = p.solve(&SolverSettings::default()).unwrap_err();
        assert_eq!(e.failure, SolveFailure::Unbounded);
        assert_eq!(e.status, Status::DualInfeasible);
    }

    #[test]
    fn the_iteration_limit_is_a_setting() {
        // The small SDP above takes more than two iterations: with max_iter = 2 the solver stops.
        let mut p = Program::new();
        let t = p.scalar();
        let y = p.scalar();
        p.reciprocal_epigraph(t, y);
        p.psd(&MatExpr::constant(DMatrix::from_element(1, 1, 4.0)).sub(&y.expr()));
        p.minimize_term(t, 1.0);
        let settings = SolverSettings {
            max_iter: 2,
            ..SolverSettings::default()
        };
        let e = p.solve(&settings).unwrap_err();
        assert_eq!(
            (e.failure, e.status),
            (SolveFailure::IterationLimit, Status::MaxIterations)
        );
        assert!(e.iterations <= 2, "{} iterations", e.iterations);
    }

    #[test]
    fn statuses_serialise_under_clarabel_names() {
        for (s, name) in [
            (SolverStatus::Solved, "Solved"),
            (SolverStatus::AlmostSolved, "AlmostSolved"),
            (SolverStatus::MaxIterations, "MaxIterations"),
            (
                SolverStatus::AlmostPrimalInfeasible,
                "AlmostPrimalInfeasible",
            ),
        ] {
            let ours = Status::from(s);
            assert_eq!(ours.as_str(), format!("{s:?}"));
            assert_eq!(serde_json::to_string(&ours).unwrap(), format!("\"{name}\""));
        }
    }
}
