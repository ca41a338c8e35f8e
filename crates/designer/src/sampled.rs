//! The sampled-loop certificate: a proven bound `e_p_sampled` on sup_t ||e_p(t)|| in the steady
//! state of the loop the FMU closes, while nothing saturates.
//!
//! Per axis the error obeys `x' = A1 x + B1 (u - s)` (30), x = (e_p, e_v), with the command
//! `u = K1 (x_k + delta_k)` held over [kh, kh + h) (zero-order hold), delta_k the noise sampled at
//! kh (arbitrary in its box, independently each period) and s(t) the leader's acceleration,
//! arbitrary with ||s^l(t)|| <= rho at every instant (not only piecewise constant). With
//! `M(tau) = e^(A1 tau) + Gamma(tau) K1`, `M = M(h)` and `v(sigma) = e^(A1 (h - sigma)) B1`, the
//! error at kh + tau is
//!
//!   e_p(kh + tau) = C Gamma(tau) K1 delta_k + sum_(j >= 1) C M(tau) M^(j-1) Gamma K1 delta_(k-j)
//!                 - int_0^tau C e^(A1 (tau - sigma)) B1 s dsigma
//!                 - sum_(j >= 1) int_0^h C M(tau) M^(j-1) v(sigma) s((k-j) h + sigma) dsigma,
//!
//! so at each tau the worst case over the inputs is an L1 figure of these kernels (noise: the
//! bound of each channel matching the kernel's sign, as in [`crate::worst_case`]; leader:
//! rho times the integral of |kernel|). The bound adds, each proven:
//! - the tail beyond N lags, through a discrete Lyapunov matrix P (M^T P M - P = -I):
//!   ||M^i y||_P <= q^i ||y||_P with q = ||M||_P < 1, a geometric sum;
//! - the quadrature of the integrals over sigma (midpoint rule plus |f''| ell^3 / 24 per cell
//!   where the integrand keeps its sign, |f'| ell^2 / 4 where it may not);
//! - the inter-sample peak: the figure at a grid of tau plus, per cell, the smaller of two
//!   remainders: its Lipschitz constant in tau times half the cell (each figure is a sum of
//!   Lipschitz functions of the rows C M(tau), C Gamma(tau) K1), or the curvature remainder:
//!   the figure is convex and positively homogeneous in those rows, and the rows stay within
//!   ell^2 / 8 sup|r''| of their chord on a cell of length ell, so the figure there is at most
//!   the larger end value plus that distance times the figure's gain per unit row. The second
//!   is quadratic in ell: two or three cells per period where the first needed about fifty.
//!
//! Norms of 2 x 2 matrices that only need to be upper bounds are Frobenius norms.

use crate::error::DesignError;
use crate::worst_case::per_axis;
use formation_spec::noise::NoiseBox;
use nalgebra::{DMatrix, Matrix2, RowVector2, Vector2};
use serde::Serialize;

/// Nodes of the midpoint rule over one period for the leader's integrals.
const SIGMA_NODES: usize = 4;
/// The tail beyond the horizon is at most this fraction of the partial sum.
const TAIL_FRACTION: f64 = 1e-9;
/// The tau grid is chosen so that its Lipschitz remainder is at most this fraction of the figure.
const GRID_FRACTION: f64 = 2e-3;
const MAX_TAU_POINTS: usize = 4096;
/// Work limits: lags summed, and lags times tau points. Beyond them the figure stays a bound
/// (the tail and the Lipschitz remainder are proven at any horizon and grid), only a looser one.
const MAX_HORIZON: usize = 2_000_000;
const MAX_WORK: usize = 50_000_000;

/// The sampled-loop certificate and its parts (m): e_p_sampled = noise + leader + inter_sample + tail.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampledBound {
    /// The control period h of the zero-order hold (s).
    pub control_period: f64,
    /// The noise box the figure ranges over (lo, hi per channel e_px, e_py, e_vx, e_vy).
    pub noise_lo: [f64; 4],
    pub noise_hi: [f64; 4],
    /// The leader's acceleration bound rho (m/s^2).
    pub rho: f64,
    /// A bound on sup_t ||e_p(t)|| in the steady state, between the samples included (m).
    pub e_p_sampled: f64,
    /// The largest ||e_p|| at the sample instants from the noise, lags 1..=horizon (exact).
    pub noise: f64,
    /// The largest ||e_p|| at the sample instants from the leader's acceleration, arbitrary
    /// within each period, lags 1..=horizon (with its quadrature remainder: a bound).
    pub leader: f64,
    /// What the peak between the samples adds: the worst tau of the grid over the sample
    /// instants, the leader inside the current period and the grid's Lipschitz remainder.
    pub inter_sample: f64,
    /// The proven bound on every lag beyond the horizon, at every tau.
    pub tail: f64,
    /// The tau in [0, h] of the grid where the figure is largest (s).
    pub tau_worst: f64,
    /// Number of lags summed exactly.
    pub horizon: usize,
    /// Number of tau cells of the inter-sample grid.
    pub tau_cells: usize,
    /// q = ||M||_P < 1 with M^T P M - P = -I.
    pub lyapunov_q: f64,
    /// The condition number of P (||M^k||_2 <= sqrt(cond P) q^k).
    pub lyapunov_cond: f64,
}

fn m2(d: &DMatrix<f64>) -> Matrix2<f64> {
    Matrix2::new(d[(0, 0)], d[(0, 1)], d[(1, 0)], d[(1, 1)])
}

/// `e^(A s)` of a 2 x 2 matrix.
fn expm(a: &Matrix2<f64>, s: f64) -> Matrix2<f64> {
    (a * s).exp()
}

/// `Gamma(s) = int_0^s e^(A sigma) dsigma B` (the zero-order-hold input matrix over s).
fn gamma_of(a: &Matrix2<f64>, b: &Vector2<f64>, s: f64) -> Vector2<f64> {
    let (_, g) = crate::linalg::zoh(
        &DMatrix::from_column_slice(2, 2, a.as_slice()),
        &DMatrix::from_column_slice(2, 1, b.as_slice()),
        s,
    );
    Vector2::new(g[(0, 0)], g[(1, 0)])
}

/// P with M^T P M - P = -I (vec(P) from (M^T (x) M^T - I) vec(P) = -vec(I)), symmetrised.
pub(crate) fn lyapunov(m: &Matrix2<f64>) -> Option<Matrix2<f64>> {
    let mt = m.transpose();
    let big = DMatrix::from_fn(4, 4, |r, c| {
        // vec is column-major: index 2 col + row. (M^T P M)[i,j] = sum mt[i,k] P[k,l] m[l,j].
        let (i, j) = (r % 2, r / 2);
        let (k, l) = (c % 2, c / 2);
        mt[(i, k)] * m[(l, j)] - if r == c { 1.0 } else { 0.0 }
    });
    let rhs = DMatrix::from_column_slice(4, 1, &[-1.0, 0.0, 0.0, -1.0]);
    let x = big.lu().solve(&rhs)?;
    let p = Matrix2::new(x[0], x[2], x[1], x[3]);
    Some((p + p.transpose()) * 0.5)
}

/// The per-axis figure at one tau: the two noise peaks (most positive, most negative e_p) per axis
/// and the leader's integral (without rho).
#[derive(Clone, Copy, Default)]
struct Acc {
    pos: [f64; 2],
    neg: [f64; 2],
    leader: f64,
}

impl Acc {
    fn noise(&self) -> f64 {
        let peak = |a: usize| self.pos[a].max(self.neg[a]);
        peak(0).hypot(peak(1))
    }
}

/// Adds one row `c` = (kernel to delta_p, kernel to delta_v) of lag j for every axis.
fn add_noise(acc: &mut Acc, c: RowVector2<f64>, bx: &NoiseBox) {
    if bx.lo.iter().chain(&bx.hi).all(|x| *x == 0.0) {
        return;
    }
    for axis in 0..2 {
        for (cj, ch) in [(c[0], axis), (c[1], axis + 2)] {
            let (a, b) = (cj * bx.lo[ch], cj * bx.hi[ch]);
            acc.pos[axis] += a.max(b);
            acc.neg[axis] += (-a).max(-b);
        }
    }
}

/// The per-axis loop of (30) at control period h: A1, B1, K1, C = (1, 0), the closed loop over
/// one period `M = e^(A1 h) + Gamma(h) K1` and the noise input over one period `Gamma K1`.
struct Loop {
    h: f64,
    axis: AxisLoop,
    c: RowVector2<f64>,
}

/// One axis of the sampled loop (A = A1 (x) I2, B = B1 (x) I2, K = K1 (x) I2): A1, B1, K1, the
/// noise input Gamma K1 and M = Phi + Gamma K1 over one period h (Phi = e^(A1 h), Gamma the
/// zero-order hold's input). The sampled-loop bound and the actuator check close this one loop.
#[derive(Debug, Clone, Copy)]
pub(crate) struct AxisLoop {
    pub(crate) a1: Matrix2<f64>,
    pub(crate) b1: Vector2<f64>,
    pub(crate) k1: RowVector2<f64>,
    pub(crate) m: Matrix2<f64>,
    pub(crate) gk: Matrix2<f64>,
}

impl AxisLoop {
    /// A, B, K reduced to one axis (every entry finite) and closed over the period h.
    pub(crate) fn new(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        k: &DMatrix<f64>,
        h: f64,
    ) -> Result<AxisLoop, DesignError> {
        let (a1, b1, k1) = per_axis(a, b, k)?;
        if a1
            .iter()
            .chain(b1.iter())
            .chain(k1.iter())
            .any(|x| !x.is_finite())
        {
            return Err(invalid(
                "A, B, K",
                "a non-finite entry".into(),
                "must be finite",
            ));
        }
        let a1 = m2(&a1);
        let b1 = Vector2::new(b1[(0, 0)], b1[(1, 0)]);
        let k1 = RowVector2::new(k1[(0, 0)], k1[(0, 1)]);
        let gk = gamma_of(&a1, &b1, h) * k1;
        Ok(AxisLoop {
            a1,
            b1,
            k1,
            m: expm(&a1, h) + gk,
            gk,
        })
    }
}

fn invalid(key: &str, value: String, reason: &str) -> DesignError {
    DesignError::InvalidValue {
        origin: "sampled loop".to_string(),
        key: key.to_string(),
        value,
        reason: reason.to_string(),
    }
}

fn unstable(h: f64, why: String) -> DesignError {
    DesignError::CertificateFailed {
        reason: format!("sampled loop at control_period = {h} s: {why}"),
    }
}

impl Loop {
    /// Checks the inputs (finite, h > 0, rho >= 0) and reduces A, B, K to one axis.
    fn new(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        k: &DMatrix<f64>,
        h: f64,
        noise: &NoiseBox,
        rho: f64,
    ) -> Result<Loop, DesignError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(invalid("control_period", h.to_string(), "must be > 0"));
        }
        if !(rho.is_finite() && rho >= 0.0) {
            return Err(invalid("rho", rho.to_string(), "must be finite and >= 0"));
        }
        if noise.lo.iter().chain(&noise.hi).any(|x| !x.is_finite()) {
            let value = format!("{:?}, {:?}", noise.lo, noise.hi);
            return Err(invalid("noise box", value, "must be finite"));
        }
        Ok(Loop {
            h,
            axis: AxisLoop::new(a, b, k, h)?,
            c: RowVector2::new(1.0, 0.0),
        })
    }

    /// The row `C M(tau)` that maps the state at kh to e_p(kh + tau).
    fn row(&self, tau: f64) -> RowVector2<f64> {
        self.c
            * (expm(&self.axis.a1, tau)
                + gamma_of(&self.axis.a1, &self.axis.b1, tau) * self.axis.k1)
    }

    /// The row `C Gamma(tau) K1` of lag 0 (the noise delta_k held since kh).
    fn row0(&self, tau: f64) -> RowVector2<f64> {
        self.c * gamma_of(&self.axis.a1, &self.axis.b1, tau) * self.axis.k1
    }
}

/// How many lags after lag N a tail bound T(N) cannot yet fall to `reach`: every term of the
/// tails is a norm ||L^T M^N Z|| (Z fixed), so T(N + i) >= s^i T(N) with s = min ||M y||_P /
/// ||y||_P; for i below ln(T / (2 reach)) / ln(1 / s) even T(N + i) > 2 reach (the factor 2
/// covers the rounding of T and of the partial sums), so checking there cannot stop the sum.
pub(crate) fn lags_to_skip(tail: f64, reach: f64, s: f64) -> usize {
    let ratio = tail / (2.0 * reach);
    if !(ratio.is_finite() && ratio > 1.0 && s > 0.0 && s < 1.0) {
        return 0;
    }
    let lags = ratio.ln() / -s.ln();
    if lags.is_finite() {
        (lags.floor() as usize).saturating_sub(1)
    } else {
        0
    }
}

/// The Lyapunov norm of M: P with M^T P M - P = -I, its Cholesky factor L (||y||_P = ||L^T y||),
/// q = ||M||_P < 1, the smallest gain s = min ||M y||_P / ||y||_P (so ||M^i y||_P >= s^i ||y||_P:
/// how fast a tail can fall) and P's extreme eigenvalues. The one home of these figures: the
/// sampled-loop bound and the actuator check both bound their tails with them.
pub(crate) struct LyapunovNorm {
    pub(crate) l: Matrix2<f64>,
    pub(crate) q: f64,
    pub(crate) s: f64,
    pub(crate) lmin: f64,
    pub(crate) lmax: f64,
}

impl LyapunovNorm {
    /// The norm of the sampled loop's M at control period `h` (named in the error).
    fn of(m: &Matrix2<f64>, h: f64) -> Result<LyapunovNorm, DesignError> {
        LyapunovNorm::of_matrix(m).map_err(|why| unstable(h, why))
    }

    /// The norm of M, or why M has none (it is not a contraction in any Lyapunov norm).
    pub(crate) fn of_matrix(m: &Matrix2<f64>) -> Result<LyapunovNorm, String> {
        let p = lyapunov(m).ok_or("no Lyapunov matrix (M^T P M - P = -I)")?;
        if p.iter().any(|x| !x.is_finite()) || m.iter().any(|x| !x.is_finite()) {
            return Err("the sampled loop's matrices are not finite".into());
        }
        let eig = p.symmetric_eigenvalues();
        let (lmin, lmax) = (eig.min(), eig.max());
        if !(lmin > 0.0 && lmax.is_finite()) {
            return Err(format!(
                "the Lyapunov matrix is not positive definite (eigenvalues {lmin:.3e}, \
                 {lmax:.3e}): the sampled closed loop is not stable"
            ));
        }
        let l = p
            .cholesky()
            .ok_or("the Lyapunov matrix has no Cholesky factor")?
            .l();
        let l_inv = l.try_inverse().ok_or("singular Cholesky factor")?;
        // q^2 = lambda_max(L^-1 M^T P M L^-T): ||M y||_P <= q ||y||_P.
        let gains = (l_inv * m.transpose() * p * m * l_inv.transpose()).symmetric_eigenvalues();
        let q = gains.max().sqrt();
        if q.is_nan() || q >= 1.0 {
            return Err(format!("||M||_P = {q:.9} is not below 1"));
        }
        // s rounded down (its eigenvalue's rounding): a larger s would skip lags that stop the sum.
        let s = (gains.min() - 8.0 * f64::EPSILON * gains.max())
            .max(0.0)
            .sqrt();
        Ok(LyapunovNorm {
            l,
            q,
            s,
            lmin,
            lmax,
        })
    }
}

/// Sup-norm bounds over [0, h] of the kernels and their derivatives, each from
/// ||X e^(A s) Y|| <= ||X Y|| + h ||X A|| e^(||A|| h) ||Y||.
struct Sups {
    /// |d/dtau C M(tau)| and |d/dtau C Gamma(tau) K1| (the Lipschitz remainder).
    lip_r: f64,
    lip_r0: f64,
    /// |C M(tau)|.
    r_sup: f64,
    /// |v(sigma)| = |e^(A (h - sigma)) B|, and its first and second derivatives in sigma.
    v_sup: f64,
    d_v: f64,
    d2_v: f64,
    /// |d/dsigma C e^(A sigma) B| (the leader inside the current period).
    d_in: f64,
    /// |r''| = |C e^(A tau) A A_cl| and |r0''| = |C e^(A tau) A B K1| (the curvature remainder).
    curv_r: f64,
    curv_r0: f64,
}

impl Sups {
    fn of(lp: &Loop) -> Sups {
        let (a1, b1, k1, c, h) = (lp.axis.a1, lp.axis.b1, lp.axis.k1, lp.c, lp.h);
        let ea = (a1.norm() * h).exp();
        let sup = |xy: f64, xa: f64, y: f64| xy + h * xa * ea * y;
        let acl = a1 + b1 * k1;
        let (ca, ab) = (c * a1, a1 * b1);
        let lip_r = sup((c * acl).norm(), ca.norm(), acl.norm());
        let aab = a1 * ab;
        let (a_acl, abk) = (a1 * acl, ab * k1);
        Sups {
            lip_r,
            lip_r0: sup((c * b1 * k1).norm(), ca.norm(), (b1 * k1).norm()),
            r_sup: c.norm() + h * lip_r,
            v_sup: sup(b1.norm(), a1.norm(), b1.norm()),
            d_v: sup(ab.norm(), a1.norm(), ab.norm()),
            d2_v: sup(aab.norm(), a1.norm(), aab.norm()),
            d_in: sup((c * ab)[0].abs(), ca.norm(), ab.norm()),
            curv_r: sup((c * a_acl).norm(), ca.norm(), a_acl.norm()),
            curv_r0: sup((c * abk).norm(), ca.norm(), abk.norm()),
        }
    }
}

/// The midpoint rule over one period for the leader's integrals, with its proven remainder.
struct Quadrature {
    ell: f64,
    /// v(sigma) = e^(A1 (h - sigma)) B1 at the midpoints.
    v: [Vector2<f64>; SIGMA_NODES],
    d_v: f64,
    d2_v: f64,
}

impl Quadrature {
    fn new(lp: &Loop, sups: &Sups) -> Quadrature {
        let ell = lp.h / SIGMA_NODES as f64;
        let v =
            std::array::from_fn(|i| expm(&lp.axis.a1, lp.h - (i as f64 + 0.5) * ell) * lp.axis.b1);
        Quadrature {
            ell,
            v,
            d_v: sups.d_v,
            d2_v: sups.d2_v,
        }
    }

    /// One lag of the leader: int_0^h |f|, f(sigma) = w v(sigma) with w = r M^(j-1): on a cell
    /// where f keeps its sign (|f(mid)| > ell/2 sup|f'|) the midpoint rule errs by at most
    /// ell^3 / 24 sup|f''|; elsewhere by ell^2 / 4 sup|f'| (|f'| <= |w| d_v, |f''| <= |w| d2_v).
    fn lag_integral(&self, w: RowVector2<f64>) -> f64 {
        let ell = self.ell;
        let wn = w.norm();
        let (d1, d2) = (wn * self.d_v, wn * self.d2_v);
        self.v
            .iter()
            .map(|vi| {
                let f = (w * vi)[0].abs();
                ell * f
                    + if f > ell / 2.0 * d1 {
                        ell.powi(3) / 24.0 * d2
                    } else {
                        ell * ell / 4.0 * d1
                    }
            })
            .sum()
    }

    /// The leader inside the current period: int_0^tau |C e^(A s) B| ds <= the same over [0, h].
    fn in_period(&self, lp: &Loop, d_in: f64) -> f64 {
        let ell = self.ell;
        let f = |i: usize| (lp.c * expm(&lp.axis.a1, (i as f64 + 0.5) * ell) * lp.axis.b1)[0].abs();
        ell * (0..SIGMA_NODES).map(f).sum::<f64>() + lp.h * ell / 4.0 * d_in
    }
}

/// The figure at the sample instants (tau = 0) over lags 1..=horizon, the horizon where the
/// proven tail falls below TAIL_FRACTION of it, and the sums the remainders in tau need.
struct AtSamples {
    acc: Acc,
    /// sum_j |M^(j-1) Gamma K1 e_ch| per channel (delta_p, delta_v), and sum_j |M^(j-1)|.
    sum_y: [f64; 2],
    sum_m: f64,
    horizon: usize,
    tail: f64,
}

/// The per-channel magnitude max(|lo|, |hi|) of the noise box, [axis][p or v].
fn magnitudes(noise: &NoiseBox) -> [[f64; 2]; 2] {
    std::array::from_fn(|axis| {
        [axis, axis + 2].map(|ch| noise.lo[ch].abs().max(noise.hi[ch].abs()))
    })
}

impl AtSamples {
    fn sum(
        lp: &Loop,
        lyap: &LyapunovNorm,
        sups: &Sups,
        quad: &Quadrature,
        noise: &NoiseBox,
        rho: f64,
    ) -> Result<AtSamples, DesignError> {
        let mag = magnitudes(noise);
        let tail_gain = sups.r_sup / lyap.lmin.sqrt() / (1.0 - lyap.q);
        // Every lag beyond N at every tau: ||C M(tau) M^i y|| <= r_sup ||M^N y||_P q^i / sqrt(lmin).
        let tail_at = |pw: &Matrix2<f64>| {
            let x = lyap.l.transpose() * pw; // ||M^N y||_P = ||L^T M^N y||
            let xg = x * lp.axis.gk;
            let axis_tail = |a: usize| {
                tail_gain * (mag[a][0] * xg.column(0).norm() + mag[a][1] * xg.column(1).norm())
            };
            axis_tail(0).hypot(axis_tail(1)) + rho * tail_gain * lp.h * x.norm() * sups.v_sup
        };
        let mut s = AtSamples {
            acc: Acc::default(),
            sum_y: [0.0; 2],
            sum_m: 0.0,
            horizon: 0,
            tail: 0.0,
        };
        let mut pw = Matrix2::identity();
        let mut next_check = 1; // the lag at which the tail is next evaluated
        loop {
            let y = pw * lp.axis.gk;
            add_noise(&mut s.acc, lp.c * y, noise);
            s.acc.leader += quad.lag_integral(lp.c * pw);
            s.sum_y[0] += y.column(0).norm();
            s.sum_y[1] += y.column(1).norm();
            s.sum_m += pw.norm();
            pw = lp.axis.m * pw;
            s.horizon += 1;
            if s.horizon < next_check {
                continue;
            }
            s.tail = tail_at(&pw);
            let partial = s.acc.noise() + rho * s.acc.leader;
            if s.tail <= TAIL_FRACTION * partial || s.tail == 0.0 || s.horizon >= MAX_HORIZON {
                return Ok(s);
            }
            if !s.tail.is_finite() {
                return Err(unstable(lp.h, "the impulse response does not decay".into()));
            }
            // The partial sum grows by at most the tail (it bounds every lag beyond, tau = 0 too).
            let skip = lags_to_skip(s.tail, TAIL_FRACTION * (partial + s.tail), lyap.s);
            next_check = (s.horizon + 1 + skip).min(MAX_HORIZON);
        }
    }
}

/// The figure at a set of tau in (0, h] over lags 0..=horizon: one sweep over the lags for all,
/// plus the leader inside the current period.
fn figure_at(
    lp: &Loop,
    quad: &Quadrature,
    taus: &[f64],
    horizon: usize,
    noise: &NoiseBox,
    rho: f64,
    in_period: f64,
) -> Vec<f64> {
    let rows: Vec<RowVector2<f64>> = taus.iter().map(|&t| lp.row(t)).collect();
    let mut accs: Vec<Acc> = taus
        .iter()
        .map(|&t| {
            let mut acc = Acc::default();
            add_noise(&mut acc, lp.row0(t), noise); // lag 0: delta_k
            acc
        })
        .collect();
    let mut pw = Matrix2::identity();
    for _ in 0..horizon {
        let y = pw * lp.axis.gk;
        for (acc, r) in accs.iter_mut().zip(&rows) {
            add_noise(acc, r * y, noise);
            acc.leader += quad.lag_integral(r * pw);
        }
        pw = lp.axis.m * pw;
    }
    accs.iter()
        .map(|acc| acc.noise() + rho * (acc.leader + in_period))
        .collect()
}

/// The remainders of a tau cell of length ell: the Lipschitz one, lip ell / 2, and the curvature
/// one, curv ell^2 / 8 (the figure is convex and positively homogeneous in the rows
/// (C M(tau), C Gamma(tau) K1), and on a cell the rows stay within ell^2 / 8 sup|r''| of their
/// chord); a cell's peak is at most its larger end value plus the smaller of the two.
#[derive(Clone, Copy)]
struct CellRemainder {
    lip: f64,
    curv: f64,
}

impl CellRemainder {
    fn new(at0: &AtSamples, sups: &Sups, noise: &NoiseBox, rho: f64, h: f64) -> CellRemainder {
        let (mag, sum_y) = (magnitudes(noise), at0.sum_y);
        // The figure's gain per unit row r (lags >= 1) and per unit row r0 (lag 0).
        let gain_axis = |a: usize| mag[a][0] * sum_y[0] + mag[a][1] * sum_y[1];
        let k_noise = gain_axis(0).hypot(gain_axis(1));
        let k_leader = rho * h * sups.v_sup * at0.sum_m;
        let k_r0 = mag[0][0].hypot(mag[0][1]).hypot(mag[1][0].hypot(mag[1][1]));
        // The Lipschitz constant in tau: |r'| times the gains.
        let lip_axis =
            |a: usize| sups.lip_r * gain_axis(a) + sups.lip_r0 * mag[a][0].hypot(mag[a][1]);
        CellRemainder {
            lip: lip_axis(0).hypot(lip_axis(1)) + sups.lip_r * k_leader,
            curv: sups.curv_r * (k_noise + k_leader) + sups.curv_r0 * k_r0,
        }
    }

    fn of(&self, ell: f64) -> f64 {
        (self.lip * ell / 2.0).min(self.curv * ell * ell / 8.0)
    }

    /// A uniform number of cells whose remainder is within tol, within the work limits.
    fn cells(&self, h: f64, tol: f64, horizon: usize) -> usize {
        if tol <= 0.0 {
            return 1;
        }
        let wanted = (self.lip * h / (2.0 * tol))
            .min(h * (self.curv / (8.0 * tol)).sqrt())
            .ceil();
        let affordable = (MAX_WORK / horizon).clamp(1, MAX_TAU_POINTS);
        if wanted.is_finite() {
            (wanted as usize).clamp(1, affordable)
        } else {
            affordable
        }
    }
}

/// The largest figure over the grid points (tau, F(tau)) with its tau, and the bound on the
/// sup over [0, h]: the largest cell bound.
fn sup_over_cells(points: &[(f64, f64)], rem: &CellRemainder) -> (f64, f64) {
    let (tau_worst, best) =
        points.iter().copied().fold(
            (0.0, f64::NEG_INFINITY),
            |acc, p| if p.1 > acc.1 { p } else { acc },
        );
    let sup = points
        .windows(2)
        .map(|w| w[0].1.max(w[1].1) + rem.of(w[1].0 - w[0].0))
        .fold(best, f64::max);
    (tau_worst, sup)
}

/// The sampled-loop certificate of K at control period `h` for noise in `noise` and
/// ||s^l|| <= rho (A = A1 (x) I2, B = B1 (x) I2, K = K1 (x) I2 with A1 2 x 2).
pub fn sampled_bound(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    h: f64,
    noise: &NoiseBox,
    rho: f64,
) -> Result<SampledBound, DesignError> {
    let lp = Loop::new(a, b, k, h, noise, rho)?;
    let lyap = LyapunovNorm::of(&lp.axis.m, h)?;
    let sups = Sups::of(&lp);
    let quad = Quadrature::new(&lp, &sups);
    let in_period = quad.in_period(&lp, sups.d_in);
    let at0 = AtSamples::sum(&lp, &lyap, &sups, &quad, noise, rho)?;
    let (noise0, leader0) = (at0.acc.noise(), rho * at0.acc.leader);
    let rem = CellRemainder::new(&at0, &sups, noise, rho, h);
    let cells = rem.cells(h, GRID_FRACTION * (noise0 + leader0), at0.horizon);
    let taus: Vec<f64> = (1..=cells).map(|g| g as f64 * h / cells as f64).collect();
    let mut points = vec![(0.0, noise0 + leader0 + rho * in_period)];
    let figures = figure_at(&lp, &quad, &taus, at0.horizon, noise, rho, in_period);
    points.extend(taus.iter().copied().zip(figures));
    let (tau_worst, sup) = sup_over_cells(&points, &rem);
    let e_p_sampled = sup + at0.tail;
    Ok(SampledBound {
        control_period: h,
        noise_lo: noise.lo,
        noise_hi: noise.hi,
        rho,
        e_p_sampled,
        noise: noise0,
        leader: leader0,
        inter_sample: e_p_sampled - at0.tail - noise0 - leader0,
        tail: at0.tail,
        tau_worst,
        horizon: at0.horizon,
        tau_cells: cells,
        lyapunov_q: lyap.q,
        lyapunov_cond: lyap.lmax / lyap.lmin,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use formation_spec::spec::double_integrator;

    /// The curvature remainder lets a grid of a few cells stand for the sup over [0, h]: the
    /// figure on a dense tau grid (the same lags and quadrature) never exceeds the bound, and
    /// the bound is within GRID_FRACTION (its tolerance) of the dense grid's largest value.
    #[test]
    fn a_coarse_grid_bounds_the_figure_on_a_dense_one() {
        let (a, b) = double_integrator();
        let bx = NoiseBox {
            lo: [0.0; 4],
            hi: [8e-4, 8e-4, 1e-3, 1e-3],
        };
        // Example 2's Theorem 2 gains, K2, and an underdamped gain (poles -1.5 +- 5.3 i).
        for (kp, kv, h) in [
            (-19.72, -20.0, 0.01),
            (-8.6539, -6.1034, 0.01),
            (-30.0, -3.0, 0.02),
        ] {
            let k = DMatrix::from_row_slice(2, 4, &[kp, 0.0, kv, 0.0, 0.0, kp, 0.0, kv]);
            let s = sampled_bound(&a, &b, &k, h, &bx, 0.04).unwrap();
            assert!(s.tau_cells <= 8, "K = ({kp}, {kv}): {} cells", s.tau_cells);
            let lp = Loop::new(&a, &b, &k, h, &bx, 0.04).unwrap();
            let sups = Sups::of(&lp);
            let quad = Quadrature::new(&lp, &sups);
            let in_period = quad.in_period(&lp, sups.d_in);
            let taus: Vec<f64> = (1..=1000).map(|g| g as f64 * h / 1000.0).collect();
            let dense = figure_at(&lp, &quad, &taus, s.horizon, &bx, 0.04, in_period);
            let peak = dense.iter().copied().fold(0.0, f64::max);
            let sup = s.e_p_sampled - s.tail;
            assert!(
                peak <= sup,
                "K = ({kp}, {kv}): dense {peak:e} > bound {sup:e}"
            );
            assert!(
                sup <= peak * (1.0 + GRID_FRACTION),
                "K = ({kp}, {kv}): {sup:e} vs {peak:e}"
            );
        }
    }
}
