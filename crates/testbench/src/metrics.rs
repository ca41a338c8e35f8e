//! What the summary measures, computed online while the run streams: the realized Cartesian
//! acceleration against rho (Assumption 2) and the steady-state window of each follower.

/// How much the realized Cartesian acceleration, averaged over one control period of length h,
/// may exceed ||u|| of the command that was held over it, for reasons the theory does not see.
///
/// - Command hold (both plants): with (a, omega) held, ||s(t)||^2 = a^2 + v(t)^2 omega^2 and
///   |v(t) - v_k| <= |a| h, so ||s(t)|| <= ||u_k|| + |a| h |omega|.
/// - Inner yaw loop (rapier only, bandwidth k_omega): the yaw rate moves from omega_{k-1} to
///   omega_k as a first-order lag, so over the period its mean differs from omega_k by at most
///   |omega_k - omega_{k-1}| (1 - e^{-k_omega h}) / (k_omega h) <= |delta omega| / (k_omega h),
///   which changes the lateral part v omega by |v| times that.
pub fn accel_tolerance(
    h: f64,
    a: f64,
    omega: f64,
    v: f64,
    omega_prev: f64,
    k_omega: Option<f64>,
) -> f64 {
    let hold = a.abs() * h * omega.abs();
    let inner = match k_omega {
        Some(k) => v.abs() * (omega - omega_prev).abs() * (1.0 - (-k * h).exp()) / (k * h),
        None => 0.0,
    };
    hold + inner
}

/// The final stretch in which a follower is settled (t >= steady_from), unsaturated, unguarded
/// and its leader within rho; the maxima of ||e_p|| and ||e_v|| over it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyWindow {
    steady_from: f64,
    start: Option<f64>,
    end: f64,
    e_p_max: f64,
    e_v_max: f64,
    samples: usize,
}

impl SteadyWindow {
    pub fn new(steady_from: f64) -> Self {
        SteadyWindow {
            steady_from,
            start: None,
            end: 0.0,
            e_p_max: 0.0,
            e_v_max: 0.0,
            samples: 0,
        }
    }

    /// Adds the sample at time t; `ok` says whether every window condition holds at t.
    pub fn update(&mut self, t: f64, ok: bool, e_p: f64, e_v: f64) {
        self.end = t;
        if t < self.steady_from || !ok {
            self.start = None;
            return;
        }
        if self.start.is_none() {
            self.start = Some(t);
            self.e_p_max = 0.0;
            self.e_v_max = 0.0;
            self.samples = 0;
        }
        self.e_p_max = self.e_p_max.max(e_p);
        self.e_v_max = self.e_v_max.max(e_v);
        self.samples += 1;
    }

    /// (from, to, max ||e_p||, max ||e_v||), None if the run ended outside such a stretch.
    pub fn result(&self) -> Option<(f64, f64, f64, f64)> {
        self.start
            .map(|s| (s, self.end, self.e_p_max, self.e_v_max))
    }

    pub fn samples(&self) -> usize {
        if self.start.is_some() {
            self.samples
        } else {
            0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_restarts_after_a_violation_and_ignores_the_transient() {
        let mut w = SteadyWindow::new(1.0);
        w.update(0.5, true, 9.0, 9.0); // before steady_from: ignored
        w.update(1.0, true, 1.0, 0.1);
        w.update(1.5, false, 5.0, 0.5); // violation: restart
        w.update(2.0, true, 2.0, 0.2);
        w.update(2.5, true, 3.0, 0.1);
        assert_eq!(w.result(), Some((2.0, 2.5, 3.0, 0.2)));
        assert_eq!(w.samples(), 2);
        w.update(3.0, false, 0.0, 0.0);
        assert_eq!(w.result(), None);
    }

    #[test]
    fn hold_tolerance_bounds_the_exact_held_acceleration() {
        // Unicycle under held (a, omega) from speed v_k: the largest ||s|| over the hold is at
        // the end, sqrt(a^2 + (v_k + a h)^2 omega^2); it must not exceed ||u|| + tolerance.
        let (h, a, w, v): (f64, f64, f64, f64) = (0.01, 0.03, 0.8, 0.05);
        let u = (a * a + v * v * w * w).sqrt();
        let s_end = (a * a + (v + a * h).powi(2) * w * w).sqrt();
        let tol = accel_tolerance(h, a, w, v, w, None);
        assert!(s_end <= u + tol && s_end > u);
    }
}
