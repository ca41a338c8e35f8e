//! The paper's examples on the rapier plant, driven by the packed FMU through the `fmi` crate:
//! every follower's steady-state ||e_p|| below its certified bound, the leader's realized
//! Cartesian acceleration within rho up to a derived tolerance, no collision.

mod common;

use formation_sim::plant::PlantKind;
use testbench::metrics::accel_tolerance;

/// Checks the bounds and the leader's acceleration of one bundled scenario.
fn check(name: &str) {
    let sc = common::scenario(name);
    let csv = common::scratch(name).join("trajectory.csv");
    let out = common::run(&sc, Some(PlantKind::Rapier), Some(&csv));
    let s = &out.summary;
    assert!(!s.followers.is_empty());
    for f in &s.followers {
        let bound = f
            .bound
            .unwrap_or_else(|| panic!("{name}/{}: no certified bound: {:?}", f.name, f.certify));
        let w = f
            .steady_window
            .unwrap_or_else(|| panic!("{name}/{}: no steady window", f.name));
        // The window is the final stretch and long enough to mean something (>= 10 s).
        assert!(w.to - w.from >= 10.0, "{name}/{}: window {w:?}", f.name);
        let e = f.e_p_ss.expect("e_p_ss");
        assert!(e < bound, "{name}/{}: e_p_ss {e} >= bound {bound}", f.name);
        assert_eq!(f.holds, Some(true));
        // The sampled-loop bound too (issue 10: the loop the FMU closes at the scenario's h).
        let sampled = f
            .sampled_bound
            .unwrap_or_else(|| panic!("{name}/{}: no sampled bound: {:?}", f.name, f.sampled));
        assert!(
            e < sampled,
            "{name}/{}: e_p_ss {e} >= sampled bound {sampled}",
            f.name
        );
        assert_eq!(f.sampled_holds, Some(true));
        assert_eq!(f.certify.certificate_ok, Some(true), "{name}/{}", f.name);
    }
    assert!(s.collisions.is_empty(), "{name}: {:?}", s.collisions);

    // The leader's realized acceleration, from the plant's velocities over each control period
    // (columns ax, ay), against rho plus the tolerance of metrics::accel_tolerance: the command
    // hold (|a| h |omega|) and the inner yaw loop (|v| |delta omega| (1 - e^-k h) / (k h)).
    let rho = s.leader.rho.expect("the leader has followers");
    let rows = &common::read_csv(&csv)[&s.leader.name];
    let leader = sc.robots.iter().find(|r| r.name == s.leader.name).unwrap();
    let h = sc.control_period;
    let mut prev_omega = 0.0;
    // The tolerance is needed only where ||s|| > rho; there it must explain the excess and stay
    // within 1% of rho.
    let (mut worst_tol, mut worst_excess) = (0.0_f64, f64::NEG_INFINITY);
    for r in rows {
        let s_norm = r["ax"].hypot(r["ay"]);
        let tol = accel_tolerance(
            h,
            r["a"],
            r["omega_cmd"],
            r["v"],
            prev_omega,
            Some(leader.body.k_omega),
        );
        prev_omega = r["omega_cmd"];
        let excess = s_norm - rho;
        worst_excess = worst_excess.max(excess);
        if excess > 0.0 {
            // Beyond rho only by what the hold and the inner loop explain, and by at most 1%.
            worst_tol = worst_tol.max(tol);
            assert!(
                excess <= tol && tol <= 0.01 * rho,
                "{name}: ||s|| = {s_norm} exceeds rho = {rho} by {excess} (tolerance {tol}, \
                 cap {}) at t = {}",
                0.01 * rho,
                r["t"]
            );
        }
    }
    eprintln!(
        "{name}: max ||s_leader|| = {:.6} (rho {rho}), tolerance used {worst_tol:.3e}, \
         largest ||s|| - rho {worst_excess:.3e}; e_p_ss {:?} vs bounds {:?}",
        s.leader.max_accel,
        s.followers.iter().map(|f| f.e_p_ss).collect::<Vec<_>>(),
        s.followers.iter().map(|f| f.bound).collect::<Vec<_>>()
    );
}

#[test]
fn example1_bounds_hold_on_rapier() {
    check("example1");
}

#[test]
fn example2_bounds_hold_on_rapier() {
    check("example2");
}

#[test]
fn example1_designed_bounds_hold_on_rapier() {
    check("example1_designed");
}

#[test]
fn example2_theorem2_bounds_hold_on_rapier() {
    check("example2_theorem2");
}

/// The sampled-data forced response of Example 1 at the control instants: the amplitude of
/// ||e_p|| of the follower in the sinusoidal steady state, per axis (both axes are the same
/// phasor a quarter period apart, so ||e_p|| is constant and equals it).
///
/// Per axis the error x = (e_p, e_v) is a double integrator whose input the FMU holds over each
/// period h (ZOH): x_{k+1} = Ad x_k + Bd u_k, Ad = [[1, h], [0, 1]], Bd = (h^2/2, h), u = K x.
/// The leader tracks the circle, whose acceleration r w^2 e^{i w t} acts continuously:
/// x_l(k+1) = (Ad + Bd K) x_l(k) - Bw r w^2 z^k, Bw = int_0^h (h - s, 1) e^{i w s} ds,
/// z = e^{i w h}. The follower's leader accelerates by its held u_l = K x_l:
/// x_f(k+1) = (Ad + Bd K) x_f(k) - Bd K x_l(k). Phasors: X_l = -M^-1 Bw r w^2,
/// X_f = -M^-1 Bd K X_l with M = z I - Ad - Bd K.
fn example1_forced_response(kp: f64, kv: f64, h: f64, radius: f64, rate: f64) -> (f64, f64) {
    use nalgebra::{Complex, Matrix2, Vector2};
    let c = |re: f64| Complex::new(re, 0.0);
    let (w, i) = (rate, Complex::new(0.0, 1.0));
    let z = (i * w * h).exp();
    let ad = Matrix2::new(c(1.0), c(h), c(0.0), c(1.0));
    let bd = Vector2::new(c(h * h / 2.0), c(h));
    let k = nalgebra::RowVector2::new(c(kp), c(kv));
    // Bw in closed form: int_0^h e^{iws} ds = (z - 1)/(iw), int_0^h s e^{iws} ds =
    // h z/(iw) + (z - 1)/w^2.
    let i0 = (z - c(1.0)) / (i * w);
    let i1 = c(h) * z / (i * w) + (z - c(1.0)) / c(w * w);
    let bw = Vector2::new(c(h) * i0 - i1, i0);
    let m = Matrix2::identity() * z - ad - bd * k;
    let minv = m
        .try_inverse()
        .expect("z is no eigenvalue of the closed loop");
    let x_l = -(minv * bw) * c(radius * w * w);
    let x_f = -(minv * bd) * (k * x_l)[0];
    // The continuous-time value for comparison: |G(iw)| |(kp + i kv w) G(iw)| r w^2 with
    // G(s) = 1 / (s^2 - kv s - kp) (kp, kv < 0).
    let g = c(1.0) / ((i * w) * (i * w) - c(kv) * i * w - c(kp));
    let continuous = (g * (c(-kp) - c(kv) * i * w) * g).norm() * radius * w * w;
    (x_f[0].norm(), continuous)
}

#[test]
fn example1_steady_error_is_the_circles_forced_response() {
    // docs/paper.md: with K1 the steady ||e_p|| is the forced response of the closed loop to
    // the circle's centripetal acceleration r w^2, computed here from A + B K sampled at h.
    let sc = common::scenario("example1");
    let (kp, kv) = (sc.robots[1].params.k[0][0], sc.robots[1].params.k[0][2]);
    let formation_sim::reference::Reference::Circle { radius, rate, .. } = sc.reference else {
        panic!("example1 tracks a circle");
    };
    let h = sc.control_period;
    let (expected, continuous) = example1_forced_response(kp, kv, h, radius, rate);
    eprintln!(
        "example1 forced response: {expected:.6e} m sampled at h, {continuous:.6e} m continuous"
    );

    // On the exact unicycle the only departures from the linear model are (a) the held (a,
    // omega) realize u only at the period's start: the Cartesian acceleration a t + v omega n
    // turns at most by s (2 |a| |omega| + |v| omega^2) after s, so by w_hold = h/2 (2 |a|
    // |omega| + |v| omega^2) on average, for the leader and the follower; the errors' transfer
    // functions have non-negative impulse responses (real poles), so their peak gains are the DC
    // gains 1/|kp| (own error) and 1 (the leader's error passed on): 2 w_hold / |kp|; (b) the
    // transient left at steady_from, which decays at the slowest pole lambda = (kv + sqrt(kv^2 +
    // 4 kp))/2 from at most the start's offset from d(0) (0.26 m here) plus the velocity error
    // over |lambda|: bounded by 1 m e^{lambda t}.
    let csv = common::scratch("example1-forced").join("trajectory.csv");
    let out = common::run(&sc, Some(PlantKind::Unicycle), Some(&csv));
    let e = out.summary.followers[0].e_p_ss.unwrap();
    let rows = common::read_csv(&csv);
    let mut w_hold = 0.0_f64;
    for rs in rows.values() {
        for r in rs.iter().filter(|r| r["t"] >= sc.steady_from) {
            let (a, om, v) = (r["a"].abs(), r["omega_cmd"].abs(), r["v"].abs());
            w_hold = w_hold.max(h / 2.0 * (2.0 * a * om + v * om * om));
        }
    }
    let lambda = (kv + (kv * kv + 4.0 * kp).sqrt()) / 2.0;
    let tol = 2.0 * w_hold / kp.abs() + (lambda * sc.steady_from).exp();
    eprintln!(
        "unicycle: e_p_ss {e:.6e}, |diff| {:.3e}, tolerance {tol:.3e}",
        (e - expected).abs()
    );
    assert!(
        (e - expected).abs() <= tol,
        "unicycle e_p_ss {e} vs {expected} (tol {tol})"
    );
    // The tolerance must be small against the figure it checks.
    assert!(tol < 0.01 * expected, "tolerance {tol} too loose");

    // On rapier the inner yaw loop, slip and the integrator perturb it further; what they do in
    // the steady state is not derived here: 1 % of the forced response (the margin the paper's
    // figure was held to before), checked against the derived value, not a pinned one.
    let out = common::run(&sc, Some(PlantKind::Rapier), None);
    let e = out.summary.followers[0].e_p_ss.unwrap();
    eprintln!("rapier: e_p_ss {e:.6e}");
    assert!(
        (e - expected).abs() < 0.01 * expected,
        "rapier e_p_ss {e} vs {expected}"
    );
}

#[test]
fn crossing_reports_collisions_and_goes_on() {
    let sc = common::scenario("crossing");
    let out = common::run(&sc, Some(PlantKind::Rapier), None);
    let s = &out.summary;
    assert!(!s.collisions.is_empty(), "no collision reported");
    for c in &s.collisions {
        assert!(c.time > 0.0 && c.time <= sc.duration, "{c:?}");
        assert_eq!(c.pair, ["leader".to_string(), "crosser".to_string()]);
        assert!(c.impulse > 0.0, "{c:?}");
    }
    // d(t) crosses zero at t = ln(2) / lambda_d = 1.39 s; the first contact cannot come before
    // the follower has covered the gap between the footprints (0.6 m between centres, less
    // 0.15 m of widths, at most 1 m/s^2 from rest: t > 0.5 s). A contact is distance zero.
    assert!(s.collisions[0].time > 0.5, "{:?}", s.collisions[0]);
    assert!(s.min_distance.unwrap() < 1e-3, "{:?}", s.min_distance);
    assert_eq!(s.steps, sc.steps(), "the run went to its end");
    // The contacts break Assumption 2 (the struck leader's ||s|| far exceeds rho); once the
    // leader is back within rho the error converges again (15), so the settled follower holds r.
    let rho = s
        .leader
        .rho
        .expect("the leader's followers are certified for a rho");
    assert!(
        s.leader.max_accel > rho,
        "the collision shows in the leader's acceleration"
    );
    let f = &s.followers[0];
    assert_eq!(
        f.holds,
        Some(true),
        "crosser after settling: {:?} vs {:?}",
        f.e_p_ss,
        f.bound
    );
}
