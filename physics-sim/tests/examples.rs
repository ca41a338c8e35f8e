//! The paper's examples on the rapier plant, driven by the packed FMU through the `fmi` crate:
//! every follower's steady-state ||e_p|| below its certified bound, the leader's realized
//! Cartesian acceleration within rho up to a derived tolerance, no collision.

mod common;

use physics_sim::metrics::accel_tolerance;
use physics_sim::scenario::PlantKind;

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
fn example1_steady_error_is_the_circles_forced_response() {
    // docs/paper.md: with K1 the steady ||e_p|| is the forced response to the centripetal
    // acceleration r w^2 = 2 * 0.025^2 = 1.25e-3 m/s^2 over kp: 1.25e-3 / 19.7203 = 6.34e-5 m
    // (exact 6.3275e-5). On rapier the leader's own tracking and the physics step perturb it by
    // well under 1%.
    let out = common::run(&common::scenario("example1"), Some(PlantKind::Rapier), None);
    let e = out.summary.followers[0].e_p_ss.unwrap();
    assert!((e - 6.3275e-5).abs() < 0.01 * 6.3275e-5, "{e}");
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
