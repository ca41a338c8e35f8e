//! Agreement between implementations: the FMU through the `fmi` crate against the in-process
//! law, reruns byte for byte, and rapier against the exact unicycle within a derived tolerance.

mod common;

use formation_sim::plant::PlantKind;
use testbench::ControllerKind;

#[test]
fn fmi_and_in_process_law_give_the_same_bytes() {
    // The FMU wraps formation_law and keeps time as start + sum of h, as LawController does: the two
    // must produce the same numbers, so the same CSV bytes (Example 2: noise, three robots).
    let sc = common::scenario("example2");
    let dir = common::scratch("fmi-vs-law");
    let (a, b) = (dir.join("fmi.csv"), dir.join("law.csv"));
    common::run(&sc, Some(PlantKind::Rapier), Some(&a));
    common::run_with(&sc, ControllerKind::Law, Some(PlantKind::Rapier), Some(&b));
    assert!(std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap());
}

#[test]
fn same_scenario_and_seed_give_identical_trajectories() {
    let sc = common::scenario("example2");
    let dir = common::scratch("rerun");
    let (a, b) = (dir.join("a.csv"), dir.join("b.csv"));
    common::run(&sc, None, Some(&a));
    common::run(&sc, None, Some(&b));
    let (x, y) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert!(
        x.len() > 100_000 && x == y,
        "trajectory.csv differs between reruns"
    );
    // A different seed must change it (the test could not fail otherwise).
    let other = common::scenario_with("example2", &[("seed = 2", "seed = 5")]);
    let c = dir.join("c.csv");
    common::run(&other, None, Some(&c));
    assert!(std::fs::read(&c).unwrap() != x);
}

/// Example 1 without saturation: the leader starts on the circle, the follower on a constant
/// offset d = (1.4, 0.4), both along the tangent at 0.05 m/s, so no limit engages (checked) and
/// the commands grow smoothly to the circle's (omega = 0.025 rad/s); what differs is only what
/// the rigid-body plant does differently from (1).
#[test]
fn rapier_agrees_with_the_unicycle_within_the_derived_tolerance() {
    let sc = common::scenario_with(
        "example1",
        &[
            ("x = 2.3\ny = -0.2", "x = 2.0\ny = 0.0"),
            ("x = 2.9\ny = 0.3", "x = 3.4\ny = 0.4"),
            ("d0 = [0.4, 0.5]", "d0 = [1.4, 0.4]"),
            // Wheels derived from rho = 0.04 give the leader a yaw acceleration of only
            // F_max track / I = 0.54 rad/s^2, less than the first 50 ms of the circle ask for:
            // stronger wheels for this comparison (its u_max stays rho).
            (
                "# The leader tracks the circle",
                "body = { accel_limit = 1.0 }\n# The leader tracks the circle",
            ),
        ],
    );
    let dir = common::scratch("rapier-vs-unicycle");
    let (r, u) = (dir.join("rapier.csv"), dir.join("unicycle.csv"));
    let out_r = common::run(&sc, Some(PlantKind::Rapier), Some(&r));
    common::run(&sc, Some(PlantKind::Unicycle), Some(&u));
    for robot in &out_r.summary.robots {
        assert_eq!(robot.saturated_fraction, 0.0, "{} saturated", robot.name);
    }
    let (rr, uu) = (common::read_csv(&r), common::read_csv(&u));

    // Tolerance. Unsaturated, each robot's error obeys e' = (A + B K) e + B w + (velocity
    // disturbance dv in the e_p row), with kp = 19.7203, kv = 47.1743 per axis; both transfer
    // functions 1/(s^2 + kv s + kp) and (s + kv)/(s^2 + kv s + kp) have real poles (-0.42,
    // -46.75) and non-negative impulse responses, so their peak gains are their DC gains 1/kp
    // and kv/kp. What rapier does differently from (1), per robot:
    // - yaw-rate lag of the inner loop (bandwidth k_omega): the heading lags the unicycle's by
    //   (omega_cmd(t) - omega(0)) / k_omega, so the velocity direction by that: a velocity
    //   disturbance v_max * 2 omega_max / k_omega;
    // - lateral slip: rapier's velocity lags the heading by one physics step's rotation,
    //   v_max * omega_max * dt;
    // - symplectic Euler at dt instead of RK4: position error per unit time v_max omega_max dt
    //   / 2 (half a step of rotation), again a velocity disturbance;
    // - the lateral acceleration error while the yaw rate catches up, v |delta omega_cmd|
    //   over a control period, an acceleration disturbance w.
    // The follower's path error adds to the leader's (it follows the leader): factor 2.
    let kp = 19.7203;
    let kv = 47.1743;
    let k_omega = sc.robots[0].body.k_omega;
    let dt = sc.physics_step;
    let mut v_max = 0.0_f64;
    let mut omega_max = 0.0_f64;
    let mut w_max = 0.0_f64;
    for rows in uu.values() {
        let mut prev: Option<f64> = None;
        for row in rows {
            v_max = v_max.max(row["v"].abs());
            omega_max = omega_max.max(row["omega_cmd"].abs());
            if let Some(p) = prev {
                w_max = w_max.max(row["v"].abs() * (row["omega_cmd"] - p).abs());
            }
            prev = Some(row["omega_cmd"]);
        }
    }
    let dv = v_max * (2.0 * omega_max / k_omega + omega_max * dt + 0.5 * omega_max * dt);
    let tol = 2.0 * ((kv / kp) * dv + w_max / kp);
    let mut worst = 0.0_f64;
    for (robot, rows) in &rr {
        for (a, b) in rows.iter().zip(&uu[robot]) {
            let d = (a["x"] - b["x"]).hypot(a["y"] - b["y"]);
            worst = worst.max(d);
        }
    }
    eprintln!("rapier vs unicycle: largest path difference {worst:.3e} m, tolerance {tol:.3e} m");
    assert!(worst <= tol, "paths differ by {worst} m > {tol} m");
    // The tolerance must be small against the formation's scale (1.4 m offset): 1 mm.
    assert!(tol < 1e-3, "tolerance {tol} is too loose to test anything");
}
