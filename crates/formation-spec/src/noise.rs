//! Measurement noise: Theorem 2's bounds Delta_ep = max ||delta_ep||^2 and
//! Delta_ev = max ||delta_ev||^2 (the spec's `[noise]`), and the box of admissible measurement
//! errors per channel that the sampled-loop figures and the simulator's noise range over.

/// The admissible measurement error: a box per channel (e_px, e_py, e_vx, e_vy), the delta of
/// u = K (e + delta) (9) with measurement error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseBox {
    /// The lower end of each channel (e_px, e_py, e_vx, e_vy).
    pub lo: [f64; 4],
    /// The upper end of each channel.
    pub hi: [f64; 4],
}

impl NoiseBox {
    /// The box {0}: perfect sensing (Theorem 1).
    pub const ZERO: NoiseBox = NoiseBox {
        lo: [0.0; 4],
        hi: [0.0; 4],
    };

    /// Whether the box is {0} (every end exactly 0).
    pub fn is_zero(&self) -> bool {
        self.lo.iter().chain(&self.hi).all(|x| *x == 0.0)
    }
}

/// How the per-channel noise bounds turn into Delta_ep, Delta_ev.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Convention {
    /// The paper's definition Delta = max ||delta||_2^2: noise within (-a, a) or (0, a) in each of
    /// the two components gives Delta = 2 a^2. A certificate.
    Norm2,
    /// Delta = a^2 (reproduces the paper's 8.1e-3 reading). NOT a certificate for box noise.
    PerComponent,
    /// Delta_ep, Delta_ev given directly (taken as the paper's definition: a certificate).
    Direct,
}

/// The measurement-error bounds of Theorem 2, already as Delta_ep = max ||delta_ep||^2 and
/// Delta_ev = max ||delta_ev||^2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    /// Delta_ep = max ||delta_ep||^2 (m^2).
    pub delta_ep: f64,
    /// Delta_ev = max ||delta_ev||^2 ((m/s)^2).
    pub delta_ev: f64,
    /// How the spec gave them (`noise.convention`).
    pub convention: Convention,
}

/// Relative slack of the coverage rules below, for the rounding of Delta = 2 a^2 and of rho.
pub(crate) const COVER_SLACK: f64 = 1e-12;

impl Noise {
    /// Whether a bound computed with these Deltas certifies the noise the spec describes.
    pub fn certifies(&self) -> bool {
        match self.convention {
            Convention::Norm2 | Convention::Direct => true,
            Convention::PerComponent => false,
        }
    }

    /// The box the norm bounds enclose per component: |delta_i| <= sqrt(Delta / 2) on the two
    /// components of each channel (e_px, e_py, e_vx, e_vy), the largest box centred at 0 whose
    /// corners satisfy ||delta_ep||^2 <= Delta_ep and ||delta_ev||^2 <= Delta_ev.
    pub fn enclosed_box(&self) -> NoiseBox {
        let (p, v) = ((self.delta_ep / 2.0).sqrt(), (self.delta_ev / 2.0).sqrt());
        NoiseBox {
            lo: [-p, -p, -v, -v],
            hi: [p, p, v, v],
        }
    }

    /// Whether every delta in the box lies inside the Deltas of Theorem 2:
    /// `||delta_ep||^2 <= Delta_ep` and `||delta_ev||^2 <= Delta_ev` (Delta = max ||delta||^2).
    /// The farthest corner decides: `sum_i max(lo_i^2, hi_i^2)` over the channel's two components
    /// (a box is not symmetric in general, nor the same on both axes). Relative slack 1e-12.
    pub fn covers_box(&self, b: &NoiseBox) -> bool {
        let far = |ch: usize| b.lo[ch].abs().max(b.hi[ch].abs()).powi(2);
        let (p2, v2) = (far(0) + far(1), far(2) + far(3));
        p2 <= self.delta_ep * (1.0 + COVER_SLACK) && v2 <= self.delta_ev * (1.0 + COVER_SLACK)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noise(delta_ep: f64, delta_ev: f64) -> Noise {
        Noise {
            delta_ep,
            delta_ev,
            convention: Convention::Direct,
        }
    }

    #[test]
    fn the_enclosed_box_has_its_corners_on_the_deltas() {
        // |delta_i| <= sqrt(Delta / 2): the corner (a, a) has ||delta||^2 = 2 a^2 = Delta.
        let n = noise(2.0 * 8e-4f64.powi(2), 2.0 * 1e-3f64.powi(2));
        let b = n.enclosed_box();
        assert!((b.hi[0] - 8e-4).abs() < 1e-18 && (b.hi[3] - 1e-3).abs() < 1e-18);
        assert_eq!(b.lo, [-b.hi[0], -b.hi[1], -b.hi[2], -b.hi[3]]);
        assert!(n.covers_box(&b));
    }

    #[test]
    fn the_farthest_corner_decides_coverage() {
        let n = noise(2.0 * 1e-6, 2.0 * 1e-6);
        let boxed = |lo: [f64; 4], hi: [f64; 4]| NoiseBox { lo, hi };
        // Example 2's one-sided noise (0, a) per component: the corner (a, a) is the farthest.
        assert!(n.covers_box(&boxed([0.0; 4], [1e-3; 4])));
        // A box wider on x than on y is judged by its own corner: (1.2e-3, 0.7e-3) has
        // 1.93e-6 <= 2e-6, inside the Deltas, though 2 max|a|^2 = 2.88e-6 would refuse it.
        assert!(n.covers_box(&boxed([0.0; 4], [1.2e-3, 0.7e-3, 1e-3, 1e-3])));
        // ... and (1.2e-3, 0.9e-3) has 2.25e-6 > 2e-6: outside, though neither component
        // exceeds sqrt(Delta) alone.
        assert!(!n.covers_box(&boxed([0.0; 4], [1.2e-3, 0.9e-3, 1e-3, 1e-3])));
        // The lower side counts too: |lo| can be the far side.
        assert!(!n.covers_box(&boxed([-1.1e-3, -1.1e-3, 0.0, 0.0], [1e-4; 4])));
        // Rounding slack of 1e-12 relative, no more.
        let a = 1e-3 * (1.0 + 1e-13);
        assert!(n.covers_box(&boxed([0.0; 4], [a; 4])));
        let a = 1e-3 * (1.0 + 1e-9);
        assert!(!n.covers_box(&boxed([0.0; 4], [a; 4])));
    }
}
