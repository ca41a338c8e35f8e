//! The limit flags come from the FMU's Integer output `limited` (bits of `formation_law::Active`),
//! not guessed from the outputs: an FMI controller's flags equal the in-process law's, step for
//! step, on the inputs of a run that engages u_max and of one that engages the v guard; and the
//! trajectory's `limited` / `v_guard` columns are those flags.

mod common;

use formation_law::{Active, Inputs};
use formation_sim::Scenario;
use formation_sim::plant::PlantKind;
use testbench::ControllerKind;
use testbench::controller::{Controller, FmiController, FmuLibrary, LawController, Limits};

/// How often each flag engaged over a scenario, summed over robots.
#[derive(Default, Debug)]
struct Counts {
    u_bounded: usize,
    a_saturated: usize,
    omega_saturated: usize,
    v_guard: usize,
}

/// Runs `sc` with the law writing trajectory.csv, then replays every robot's measured inputs
/// (rel = measured e + d(t), theta, v from the CSV) through a fresh FMU instance and a fresh
/// law controller, asserting equal flags at every step and that the CSV's columns are them.
fn flags_agree(sc: &Scenario, tag: &str) -> Counts {
    let csv = common::scratch(tag).join("trajectory.csv");
    common::run_with(sc, ControllerKind::Law, Some(PlantKind::Rapier), Some(&csv));
    let rows = common::read_csv(&csv);
    let lib = FmuLibrary::load(common::fmu()).unwrap_or_else(|e| panic!("{e}"));
    let h = sc.control_period;
    let mut n = Counts::default();
    for r in &sc.robots {
        let mut fmi = FmiController::new(lib.clone(), &r.name, r.params, None, 0.0)
            .unwrap_or_else(|e| panic!("{e}"));
        let mut law = LawController::new(r.params, 0.0);
        let d_applies = r.leader.is_some();
        for (k, row) in rows[&r.name].iter().enumerate() {
            let t = row["t"];
            let d = if d_applies {
                formation_law::offset(&r.params, t)
            } else {
                [0.0, 0.0]
            };
            let x = Inputs {
                rel_x: row["m_e_px"] + d[0],
                rel_y: row["m_e_py"] + d[1],
                rel_vx: row["m_e_vx"],
                rel_vy: row["m_e_vy"],
                theta: row["theta"],
                v: row["v"],
            };
            let (yf, yl) = (fmi.evaluate(&x).unwrap(), law.evaluate(&x).unwrap());
            assert_eq!(
                yf.active, yl.active,
                "{tag}: robot {} step {k} (t = {t}): FMU flags {:?} != law {:?}",
                r.name, yf.active, yl.active
            );
            assert_eq!(Active::from_bits(yl.active.bits()), yl.active);
            // The CSV's columns keep their meaning: `limited` = a controller limit engaged,
            // `v_guard` = Remark 2's guard, as the run's own controller reported them.
            assert_eq!(
                row["limited"] == 1.0,
                yl.active.any_limit(),
                "{tag}: robot {} step {k}: `limited` column",
                r.name
            );
            assert_eq!(
                row["v_guard"] == 1.0,
                yl.active.v_guard,
                "{tag}: robot {} step {k}: `v_guard` column",
                r.name
            );
            n.u_bounded += yl.active.u_bounded as usize;
            n.a_saturated += yl.active.a_saturated as usize;
            n.omega_saturated += yl.active.omega_saturated as usize;
            n.v_guard += yl.active.v_guard as usize;
            fmi.do_step(k as f64 * h, h).unwrap();
            law.do_step(k as f64 * h, h).unwrap();
        }
    }
    n
}

#[test]
fn fmu_limit_flags_equal_the_laws_where_u_max_engages() {
    // The platoon's robots that lead others run with u_max = rho = 0.04; r1 starts 0.1 m off
    // its offset, so ||K e|| = 19.7 * 0.1 m/s^2 is far over u_max and the bound engages.
    let sc = common::scenario_with(
        "platoon",
        &[
            ("duration = 60.0", "duration = 8.0"),
            ("steady_from = 40.0", "steady_from = 4.0"),
            ("x = -0.5\ny = 0.0", "x = -0.6\ny = 0.0"),
        ],
    );
    let n = flags_agree(&sc, "limits-platoon");
    eprintln!("platoon: {n:?}");
    assert!(
        n.u_bounded > 0,
        "u_max never engaged: the test checks nothing"
    );
}

#[test]
fn fmu_limit_flags_equal_the_laws_where_the_v_guard_engages() {
    // Example 1 with the robots starting at rest: |v| = 0 < v_min at t = 0 (Remark 2's guard).
    let sc = common::scenario_with(
        "example1",
        &[
            ("v = 0.05", "v = 0.0"),
            ("v = 0.05", "v = 0.0"),
            ("duration = 60.0", "duration = 5.0"),
            ("steady_from = 40.0", "steady_from = 2.0"),
        ],
    );
    let n = flags_agree(&sc, "limits-guard");
    eprintln!("example1 from rest: {n:?}");
    assert!(
        n.v_guard > 0,
        "the v guard never engaged: the test checks nothing"
    );
}
