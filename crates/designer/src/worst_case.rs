//! How tight is a certified bound? The exact worst steady-state ||e_p|| of the sampled loop.
//!
//! While nothing saturates, the follower's error obeys (30) sampled with a zero-order hold at the
//! FMU's control period h: per axis `x_{k+1} = M x_k + Gamma1 K1 delta_k - Gamma1 s_k` with
//! `M = Phi1 + Gamma1 K1`, `x = (e_p, e_v)` of that axis, delta_k the measurement error and s_k the
//! leader's acceleration. The output e_p is a convolution of the inputs with the impulse responses
//! `h(t) = C M^(t-1) Gamma1 K1` (noise) and `g(t) = -C M^(t-1) Gamma1` (leader), t >= 1, so
//! over all noise in a box `lo <= delta <= hi` the largest |e_p| of one axis is attained by the noise
//! that takes, at lag t, `hi` where h(t) > 0 and `lo` where h(t) < 0 (or the reverse for the most
//! negative e_p): the peak-to-peak (L1) gain. The leader's ||s|| <= rho adds `rho sum |g(t)|` in
//! any direction. With the axes identical and decoupled, the largest ||e_p|| over both is
//! `sqrt(A_x^2 + A_y^2) + rho L` (A the per-axis noise peaks, L = sum |g|): exact, not a bound.

use crate::error::DesignError;
use crate::linalg::zoh;
use crate::symmetry;
use nalgebra::DMatrix;
use serde::Serialize;

/// The admissible measurement error (moved to [`formation_spec::noise`]; re-exported here for
/// the callers of `formation_spec::noise::NoiseBox`).
use formation_spec::noise::NoiseBox;

/// The worst case of one axis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AxisWorstCase {
    /// The largest |e_p| of this axis from noise alone (m).
    pub noise_peak: f64,
    /// +1 when the peak is the most positive e_p, -1 when it is the most negative.
    pub sign: f64,
}

/// The worst steady state over every admissible noise and leader acceleration.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorstCase {
    pub control_period: f64,
    /// Number of lags summed: the tail beyond is below 1e-13 of the first term.
    pub horizon: usize,
    pub axes: Vec<AxisWorstCase>,
    /// Largest ||e_p|| from noise alone: sqrt(A_x^2 + A_y^2) (m).
    pub noise_only: f64,
    /// rho sum |g(t)|: the largest ||e_p|| from the leader's acceleration alone (m).
    pub leader_only: f64,
    /// Both together (m): the exact peak while the loop is linear.
    pub total: f64,
    /// The per-axis impulse responses from (delta_p, delta_v) to e_p, lag 1..=horizon.
    #[serde(skip)]
    pub impulse: Vec<[f64; 2]>,
}

/// (A1, B1, K1) of one axis.
pub type PerAxis = (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>);

/// The per-axis blocks (A1, B1, K1) of A = A1 (x) I2, B = B1 (x) I2, K = K1 (x) I2 with A1 2 x 2
/// and B1 2 x 1 (positions then velocities), or an error naming the shapes.
pub fn per_axis(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Result<PerAxis, DesignError> {
    let not_per_axis = || DesignError::InvalidValue {
        origin: "worst case".to_string(),
        key: "A, B, K".to_string(),
        value: format!(
            "{} x {}, {} x {}, {} x {}",
            a.nrows(),
            a.ncols(),
            b.nrows(),
            b.ncols(),
            k.nrows(),
            k.ncols()
        ),
        reason:
            "the exact worst case is computed for two identical decoupled axes (A = A1 (x) I2, \
                 B = B1 (x) I2, K = K1 (x) I2 with A1 2 x 2)"
                .to_string(),
    };
    let red = symmetry::reduce(a, b)
        .filter(|r| r.q == 2 && r.a1.nrows() == 2 && r.b1.ncols() == 1)
        .ok_or_else(not_per_axis)?;
    let k1 = symmetry::factor(k, 2).ok_or_else(not_per_axis)?;
    Ok((red.a1, red.b1, k1))
}

/// The per-axis impulse responses of the sampled loop.
fn impulse_responses(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    h: f64,
) -> Result<(Vec<[f64; 2]>, Vec<f64>), DesignError> {
    let (a1, b1, k1) = per_axis(a, b, k)?;
    let (phi, gamma) = zoh(&a1, &b1, h);
    let m = &phi + &gamma * &k1;
    let gk = &gamma * &k1; // 2 x 2: noise (delta_p, delta_v) -> state
    let mut noise = Vec::new();
    let mut leader = Vec::new();
    let mut power = DMatrix::<f64>::identity(2, 2); // M^(t-1)
    let first = (&power * &gk)
        .row(0)
        .amax()
        .max((&power * &gamma)[(0, 0)].abs());
    loop {
        let hn = (&power * &gk).row(0).clone_owned();
        let g = -(&power * &gamma)[(0, 0)];
        noise.push([hn[0], hn[1]]);
        leader.push(g);
        power = &m * &power;
        if power.norm() < 1e-13 * first.max(1e-300) || noise.len() >= 10_000_000 {
            break;
        }
    }
    Ok((noise, leader))
}

/// The exact worst steady-state ||e_p|| of the sampled, unsaturated loop at control period `h`,
/// for measurement noise in `noise` and ||s^l|| <= rho.
pub fn worst_case(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
    h: f64,
    noise: &NoiseBox,
    rho: f64,
) -> Result<WorstCase, DesignError> {
    let (impulse, leader) = impulse_responses(a, b, k, h)?;
    let mut axes = Vec::with_capacity(2);
    for axis in 0..2 {
        let (p, v) = (axis, axis + 2);
        let (mut most, mut least) = (0.0, 0.0);
        for hn in &impulse {
            for (hj, ch) in [(hn[0], p), (hn[1], v)] {
                most += (hj * noise.lo[ch]).max(hj * noise.hi[ch]);
                least += (hj * noise.lo[ch]).min(hj * noise.hi[ch]);
            }
        }
        let (noise_peak, sign) = if most >= -least {
            (most, 1.0)
        } else {
            (-least, -1.0)
        };
        axes.push(AxisWorstCase { noise_peak, sign });
    }
    let noise_only = axes[0].noise_peak.hypot(axes[1].noise_peak);
    let leader_only = rho * leader.iter().map(|g| g.abs()).sum::<f64>();
    Ok(WorstCase {
        control_period: h,
        horizon: impulse.len(),
        axes,
        noise_only,
        leader_only,
        total: noise_only + leader_only,
        impulse,
    })
}

impl WorstCase {
    /// The noise sequence that attains the noise peak at step `at` (samples 0..=at): at lag
    /// t = at - k it takes the bound of each channel that has the sign of the axis' peak times h(t);
    /// before the horizon it holds the extreme of lag `horizon`. Every sample lies in the box.
    pub fn worst_noise(&self, noise: &NoiseBox, at: usize) -> Vec<[f64; 4]> {
        (0..=at)
            .map(|step| {
                // The sample at `step` reaches e_p at `at` through h(at - step), stored at index
                // at - step - 1; the sample at `at` itself does not reach it (any value will do).
                let lag = (at - step).saturating_sub(1);
                let hn = self.impulse[lag.min(self.horizon - 1)];
                let mut d = [0.0; 4];
                for (axis, ax) in self.axes.iter().enumerate() {
                    for (hj, ch) in [(hn[0], axis), (hn[1], axis + 2)] {
                        d[ch] = if hj * ax.sign >= 0.0 {
                            noise.hi[ch]
                        } else {
                            noise.lo[ch]
                        };
                    }
                }
                d
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formation_spec::spec::double_integrator;

    fn k(kp: f64, kv: f64) -> DMatrix<f64> {
        DMatrix::from_row_slice(2, 4, &[kp, 0.0, kv, 0.0, 0.0, kp, 0.0, kv])
    }

    #[test]
    fn overdamped_loops_are_worst_under_constant_extreme_noise() {
        // docs/paper.md: for K2 the constant extreme noise attains the worst case, 2.13e-3 m: at DC,
        // e_p = -(delta_p + (kv/kp) delta_v), so the peak per axis is 8e-4 + (kv/kp) 1e-3.
        let (a, b) = double_integrator();
        let bx = NoiseBox {
            lo: [0.0; 4],
            hi: [8e-4, 8e-4, 1e-3, 1e-3],
        };
        let wc = worst_case(&a, &b, &k(-8.6539, -6.1034), 0.01, &bx, 0.0).unwrap();
        let dc = 8e-4 + 6.1034 / 8.6539 * 1e-3;
        assert!(
            (wc.axes[0].noise_peak - dc).abs() < 1e-9 * dc,
            "{} vs {dc}",
            wc.axes[0].noise_peak
        );
        assert!((wc.noise_only - 2.13e-3).abs() < 1e-5);
        assert_eq!(wc.leader_only, 0.0);
    }

    #[test]
    fn leader_peak_is_rho_over_kp_for_an_overdamped_loop() {
        // A constant leader acceleration s gives the steady e_p = s / kp (from kp e_p = s at DC).
        let (a, b) = double_integrator();
        let bx = NoiseBox {
            lo: [0.0; 4],
            hi: [0.0; 4],
        };
        let wc = worst_case(&a, &b, &k(-19.7207, -20.0), 0.01, &bx, 0.04).unwrap();
        assert!(
            (wc.leader_only - 0.04 / 19.7207).abs() < 1e-9,
            "{}",
            wc.leader_only
        );
    }

    #[test]
    fn worst_noise_stays_in_the_box_and_attains_the_peak() {
        let (a, b) = double_integrator();
        // An underdamped loop: h(t) changes sign, so the worst noise is not constant.
        let kk = k(-4.0, -0.8);
        let bx = NoiseBox {
            lo: [-1e-3, -2e-3, -1e-3, 0.0],
            hi: [2e-3, 1e-3, 1e-3, 5e-4],
        };
        let wc = worst_case(&a, &b, &kk, 0.01, &bx, 0.0).unwrap();
        let at = wc.horizon + 10;
        let seq = wc.worst_noise(&bx, at);
        let mut flips = 0;
        for (i, d) in seq.iter().enumerate() {
            for ((lo, hi), x) in bx.lo.iter().zip(&bx.hi).zip(d) {
                assert!(lo <= x && x <= hi, "{x} outside [{lo}, {hi}]");
            }
            flips += (i > 0 && seq[i - 1][0] != d[0]) as usize;
        }
        assert!(flips > 0, "an underdamped loop's worst noise switches");
        // Convolve by hand: e_p,x at `at` = sum over lags.
        let y: f64 = (0..wc.horizon)
            .map(|lag| {
                wc.impulse[lag][0] * seq[at - lag - 1][0]
                    + wc.impulse[lag][1] * seq[at - lag - 1][2]
            })
            .sum();
        assert!(
            (y.abs() - wc.axes[0].noise_peak).abs() < 1e-12,
            "{y} vs {}",
            wc.axes[0].noise_peak
        );
    }
}
