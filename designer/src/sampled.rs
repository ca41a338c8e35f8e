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
use crate::worst_case::{NoiseBox, per_axis};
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
    let invalid = |key: &str, value: String, reason: &str| DesignError::InvalidValue {
        origin: "sampled loop".to_string(),
        key: key.to_string(),
        value,
        reason: reason.to_string(),
    };
    if !(h.is_finite() && h > 0.0) {
        return Err(invalid("control_period", h.to_string(), "must be > 0"));
    }
    if !(rho.is_finite() && rho >= 0.0) {
        return Err(invalid("rho", rho.to_string(), "must be finite and >= 0"));
    }
    if noise.lo.iter().chain(&noise.hi).any(|x| !x.is_finite()) {
        return Err(invalid(
            "noise box",
            format!("{:?}, {:?}", noise.lo, noise.hi),
            "must be finite",
        ));
    }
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
    let c = RowVector2::new(1.0, 0.0);

    let phi = expm(&a1, h);
    let gam = gamma_of(&a1, &b1, h);
    let m = phi + gam * k1;
    let gk = gam * k1; // noise (delta_p, delta_v) -> state over one period
    let unstable = |why: String| DesignError::CertificateFailed {
        reason: format!("sampled loop at control_period = {h} s: {why}"),
    };
    let p = lyapunov(&m).ok_or_else(|| unstable("no Lyapunov matrix (M^T P M - P = -I)".into()))?;
    if p.iter().any(|x| !x.is_finite()) || m.iter().any(|x| !x.is_finite()) {
        return Err(unstable(
            "the sampled loop's matrices are not finite".into(),
        ));
    }
    let eig = p.symmetric_eigenvalues();
    let (lmin, lmax) = (eig.min(), eig.max());
    if !(lmin > 0.0 && lmax.is_finite()) {
        return Err(unstable(format!(
            "the Lyapunov matrix is not positive definite (eigenvalues {lmin:.3e}, {lmax:.3e}): \
             the sampled closed loop is not stable"
        )));
    }
    let l = p
        .cholesky()
        .ok_or_else(|| unstable("the Lyapunov matrix has no Cholesky factor".into()))?
        .l();
    let l_inv = l
        .try_inverse()
        .ok_or_else(|| unstable("singular Cholesky factor".into()))?;
    // q^2 = lambda_max(L^-1 M^T P M L^-T): ||M y||_P <= q ||y||_P with ||y||_P = ||L^T y||.
    let q2 = (l_inv * m.transpose() * p * m * l_inv.transpose())
        .symmetric_eigenvalues()
        .max();
    let q = q2.sqrt();
    if q.is_nan() || q >= 1.0 {
        return Err(unstable(format!("||M||_P = {q:.9} is not below 1")));
    }

    // Sup-norm bounds over [0, h]: ||X e^(A s) Y|| <= ||X Y|| + h ||X A|| e^(||A|| h) ||Y||.
    let ea = (a1.norm() * h).exp();
    let sup = |xy: f64, xa: f64, y: f64| xy + h * xa * ea * y;
    let acl = a1 + b1 * k1;
    let (ca, ab) = (c * a1, a1 * b1);
    let lip_r = sup((c * acl).norm(), ca.norm(), acl.norm()); // |d/dtau C M(tau)|
    let lip_r0 = sup((c * b1 * k1).norm(), ca.norm(), (b1 * k1).norm()); // |d/dtau C Gamma(tau) K1|
    let r_sup = c.norm() + h * lip_r; // |C M(tau)|
    let v_sup = sup(b1.norm(), a1.norm(), b1.norm()); // |e^(A s) B|
    let d_v = sup(ab.norm(), a1.norm(), ab.norm()); // |d/dsigma v(sigma)|
    let aab = a1 * ab;
    let d2_v = sup(aab.norm(), a1.norm(), aab.norm()); // |d^2/dsigma^2 v(sigma)|
    let d_in = sup((c * ab)[0].abs(), ca.norm(), ab.norm()); // |d/dsigma C e^(A sigma) B|

    let ell = h / SIGMA_NODES as f64;
    let mids: Vec<f64> = (0..SIGMA_NODES).map(|i| (i as f64 + 0.5) * ell).collect();
    let v: Vec<Vector2<f64>> = mids.iter().map(|&s| expm(&a1, h - s) * b1).collect();
    // One lag of the leader: int_0^h |f|, f(sigma) = w M^(j-1) v(sigma), from f at the midpoints
    // (`fm`) and |w M^(j-1)| (`wn`): on a cell where f keeps its sign (|f(m)| > ell/2 sup|f'|),
    // the midpoint rule errs by at most ell^3 / 24 sup|f''|; elsewhere ell^2 / 4 sup|f'|.
    let lag_integral = |fm: &mut dyn Iterator<Item = f64>, wn: f64| -> f64 {
        let (d1, d2) = (wn * d_v, wn * d2_v);
        fm.map(|f| {
            let f = f.abs();
            ell * f
                + if f > ell / 2.0 * d1 {
                    ell.powi(3) / 24.0 * d2
                } else {
                    ell * ell / 4.0 * d1
                }
        })
        .sum()
    };
    // The leader inside the current period: int_0^tau |C e^(A s) B| ds <= the same over [0, h].
    let in_period = ell
        * mids
            .iter()
            .map(|&s| (c * expm(&a1, s) * b1)[0].abs())
            .sum::<f64>()
        + h * ell / 4.0 * d_in;
    let mag: [[f64; 2]; 2] = std::array::from_fn(|axis| {
        [axis, axis + 2].map(|ch| noise.lo[ch].abs().max(noise.hi[ch].abs()))
    });
    let tail_gain = r_sup / lmin.sqrt() / (1.0 - q);
    let tail_at = |pw: &Matrix2<f64>| {
        let x = l.transpose() * pw; // ||M^N y||_P = ||L^T M^N y||
        let xg = x * gk;
        let per_axis_tail = |axis: usize| {
            tail_gain * (mag[axis][0] * xg.column(0).norm() + mag[axis][1] * xg.column(1).norm())
        };
        per_axis_tail(0).hypot(per_axis_tail(1)) + rho * tail_gain * h * x.norm() * v_sup
    };

    // Pass 1, tau = 0 (r = C): the sample instants, the horizon and the Lipschitz sums.
    let mut at0 = Acc::default();
    let mut sum_y = [0.0; 2]; // sum_j |M^(j-1) Gamma K1 e_ch|
    let mut sum_m = 0.0; // sum_j |M^(j-1)|
    let mut pw = Matrix2::identity();
    let mut tail;
    let mut horizon = 0;
    loop {
        let y = pw * gk;
        add_noise(&mut at0, c * y, noise);
        let w = c * pw;
        at0.leader += lag_integral(&mut v.iter().map(|vi| (w * vi)[0]), w.norm());
        sum_y[0] += y.column(0).norm();
        sum_y[1] += y.column(1).norm();
        sum_m += pw.norm();
        pw = m * pw;
        horizon += 1;
        tail = tail_at(&pw);
        let partial = at0.noise() + rho * at0.leader;
        if tail <= TAIL_FRACTION * partial || tail == 0.0 || horizon >= MAX_HORIZON {
            break;
        }
        if !tail.is_finite() {
            return Err(unstable("the impulse response does not decay".into()));
        }
    }
    let noise0 = at0.noise();
    let leader0 = rho * at0.leader;

    // The Lipschitz constant in tau of the figure over lags 1..=horizon and lag 0.
    let lip_axis = |axis: usize| {
        lip_r * (mag[axis][0] * sum_y[0] + mag[axis][1] * sum_y[1])
            + lip_r0 * mag[axis][0].hypot(mag[axis][1])
    };
    let lip = lip_axis(0).hypot(lip_axis(1)) + rho * lip_r * h * v_sup * sum_m;
    // The curvature bound: the figure is a convex, positively homogeneous function of the rows
    // (r, r0) = (C M(tau), C Gamma(tau) K1) (sums of |linear| and of max(linear)); on a cell the
    // arc of rows lies within ell^2 / 8 sup|r''| of its chord, so the figure there is at most
    // the larger end value plus ell^2 / 8 (sup|r''| k_r + sup|r0''| k_r0), k_* its gain per unit
    // row. r'' = C e^(A tau) A A_cl, r0'' = C e^(A tau) A B K1.
    let gain_axis = |axis: usize| mag[axis][0] * sum_y[0] + mag[axis][1] * sum_y[1];
    let k_r = gain_axis(0).hypot(gain_axis(1)) + rho * h * v_sup * sum_m;
    let k_r0 = mag[0][0].hypot(mag[0][1]).hypot(mag[1][0].hypot(mag[1][1]));
    let (a_acl, abk) = (a1 * acl, ab * k1);
    let curv_r = sup((c * a_acl).norm(), ca.norm(), a_acl.norm());
    let curv_r0 = sup((c * abk).norm(), ca.norm(), abk.norm());
    let curv = curv_r * k_r + curv_r0 * k_r0;
    let figure0 = noise0 + leader0;
    let tol = GRID_FRACTION * figure0;

    // The figure at a set of tau in (0, h] (tau = 0 is at0): one sweep over the lags for all.
    let eval = |taus: &[f64]| -> Vec<f64> {
        let rows: Vec<RowVector2<f64>> = taus
            .iter()
            .map(|&t| c * (expm(&a1, t) + gamma_of(&a1, &b1, t) * k1))
            .collect();
        let mut accs: Vec<Acc> = taus
            .iter()
            .map(|&t| {
                let mut acc = Acc::default();
                add_noise(&mut acc, c * gamma_of(&a1, &b1, t) * k1, noise); // lag 0: delta_k
                acc
            })
            .collect();
        let mut pw = Matrix2::identity();
        let mut u = [Vector2::zeros(); SIGMA_NODES];
        for _ in 0..horizon {
            let y = pw * gk;
            for (ui, vi) in u.iter_mut().zip(&v) {
                *ui = pw * vi;
            }
            for (acc, r) in accs.iter_mut().zip(&rows) {
                add_noise(acc, r * y, noise);
                acc.leader += lag_integral(&mut u.iter().map(|ui| (r * ui)[0]), (r * pw).norm());
            }
            pw = m * pw;
        }
        accs.iter()
            .map(|acc| acc.noise() + rho * (acc.leader + in_period))
            .collect()
    };
    // A uniform tau grid fine enough that the Lipschitz remainder of a cell, lip ell_tau / 2, is
    // within tol; on a cell [t0, t1], F <= max(F(t0), F(t1)) + lip (t1 - t0) / 2.
    let cells = if tol > 0.0 {
        // The cells the Lipschitz remainder lip ell / 2 needs, or the curvature remainder
        // curv ell^2 / 8, whichever is fewer.
        let wanted = (lip * h / (2.0 * tol))
            .min(h * (curv / (8.0 * tol)).sqrt())
            .ceil();
        let affordable = (MAX_WORK / horizon).clamp(1, MAX_TAU_POINTS);
        if wanted.is_finite() {
            (wanted as usize).clamp(1, affordable)
        } else {
            affordable
        }
    } else {
        1
    };
    let taus: Vec<f64> = (1..=cells).map(|g| g as f64 * h / cells as f64).collect();
    let mut points: Vec<(f64, f64)> = vec![(0.0, figure0 + rho * in_period)];
    points.extend(taus.iter().copied().zip(eval(&taus)));
    let cell_bound = |a: (f64, f64), b: (f64, f64)| {
        let ell = b.0 - a.0;
        a.1.max(b.1) + (lip * ell / 2.0).min(curv * ell * ell / 8.0)
    };
    let (tau_worst, best) =
        points.iter().copied().fold(
            (0.0, f64::NEG_INFINITY),
            |acc, p| if p.1 > acc.1 { p } else { acc },
        );
    let sup = points
        .windows(2)
        .map(|w| cell_bound(w[0], w[1]))
        .fold(best, f64::max);
    let e_p_sampled = sup + tail;
    Ok(SampledBound {
        control_period: h,
        noise_lo: noise.lo,
        noise_hi: noise.hi,
        rho,
        e_p_sampled,
        noise: noise0,
        leader: leader0,
        inter_sample: e_p_sampled - tail - noise0 - leader0,
        tail,
        tau_worst,
        horizon,
        tau_cells: cells,
        lyapunov_q: q,
        lyapunov_cond: lmax / lmin,
    })
}
