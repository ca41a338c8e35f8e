//! The world FMU of models/example2.toml driven through the `fmi` crate (as the testbench's
//! `FmiController` drives the controller FMU): a master loop of the world and one
//! FormationFollower per robot reproduces `testbench run` bit for bit on both plants, steps of
//! whole multiples of h are taken and others refused, and the FMU state restores exactly.

use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::traits::FmiStatus;
use formation_sim::Scenario;
use formation_sim::plant::PlantKind;
use std::path::{Path, PathBuf};
use testbench::master::{self, WorldFmu};
use testbench::{ControllerKind, RunOptions};

fn scenario_path() -> PathBuf {
    formation_testkit::model("example2.toml")
}

/// The packed controller FMU (`make fmu`).
fn controller_fmu() -> PathBuf {
    formation_testkit::follower_fmu().to_path_buf()
}

/// Example 2's world FMU, exported into `dir` from this build's cdylib (`make world`).
fn world_fmu(dir: &Path) -> PathBuf {
    let out = dir.join("Example2.world.fmu");
    testbench::world_fmu::export(&scenario_path(), &formation_testkit::world_library(), &out)
        .expect("exported");
    out
}

/// Per step, per robot: x, y, theta, v of `testbench run` (in process) from its trajectory.csv
/// (shortest round-trip decimals: parsing gives the run's doubles exactly).
fn testbench_run(sc: &Scenario, plant: PlantKind, dir: &Path) -> Vec<Vec<[f64; 4]>> {
    let mut opt = RunOptions::new(ControllerKind::Fmi(controller_fmu()));
    opt.plant = Some(plant);
    let csv = dir.join(format!("{}.csv", plant.as_str()));
    opt.trajectory = Some(csv.clone());
    testbench::run(sc, &opt).expect("testbench run");
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let cols = [col("x"), col("y"), col("theta"), col("v")];
    let n = sc.robots.len();
    let rows: Vec<[f64; 4]> = lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            cols.map(|c| f[c].parse::<f64>().unwrap())
        })
        .collect();
    rows.chunks(n).map(|c| c.to_vec()).collect()
}

#[test]
fn a_master_loop_of_world_and_controllers_is_testbench_run_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let world = WorldFmu::load(&world_fmu(dir.path())).unwrap();
    let sc = Scenario::from_file(&scenario_path()).unwrap();
    for (plant, code) in [(PlantKind::Rapier, 1), (PlantKind::Unicycle, 0)] {
        let want = testbench_run(&sc, plant, dir.path());
        let got = master::run(&world, &controller_fmu(), &sc, code)
            .unwrap()
            .states;
        assert_eq!(want.len(), sc.steps());
        for (k, (w, g)) in want.iter().zip(&got).enumerate() {
            // Bit for bit: the same operations in the same order (==, no tolerance).
            assert_eq!(
                w,
                g,
                "{} step {k}: testbench vs master loop",
                plant.as_str()
            );
        }
    }
}

fn read(w: &mut InstanceCS, vrs: &[u32]) -> Vec<f64> {
    master::read_reals(w, vrs).unwrap()
}

/// Holds `cmd` for every robot, steps the instance by `steps` of `h` each; all Real outputs.
fn step_with(w: &mut InstanceCS, cmd_vr: &[u32], cmd: f64, t0: f64, h: f64, steps: usize) {
    w.set_real(cmd_vr, &vec![cmd; cmd_vr.len()]).unwrap();
    for j in 0..steps {
        w.do_step(t0 + j as f64 * h, h, true).unwrap();
    }
}

#[test]
fn steps_of_whole_multiples_of_h_are_taken_others_refused_and_states_restore() {
    let dir = tempfile::tempdir().unwrap();
    let world = WorldFmu::load(&world_fmu(dir.path())).unwrap();
    let h = 0.01;
    let outs = world.real_outputs();
    let cmd = world
        .vrs(&["leader", "follower1", "follower2"], &["a", "omega"])
        .unwrap();
    // One step of 2h equals two steps of h with the same held inputs: the world takes H = m h as
    // m periods (the noise drawn once per period), exactly.
    let mut a = world.instance("a", 1).unwrap();
    let mut b = world.instance("b", 1).unwrap();
    step_with(&mut a, &cmd, 0.1, 0.0, 2.0 * h, 1);
    step_with(&mut b, &cmd, 0.1, 0.0, h, 2);
    assert_eq!(read(&mut a, &outs), read(&mut b, &outs));

    // 1.5 h is refused with fmi2Error; the instance stays in step mode and steps on.
    let before = read(&mut a, &outs);
    assert!(a.do_step(2.0 * h, 1.5 * h, true).is_err(), "1.5 h accepted");
    assert_eq!(
        read(&mut a, &outs),
        before,
        "a refused step changed the world"
    );
    a.do_step(2.0 * h, h, true)
        .expect("the instance survives a refused step");

    // Save, step, restore, step again: the same values.
    let saved = a.get_fmu_state().unwrap();
    step_with(&mut a, &cmd, -0.2, 3.0 * h, h, 5);
    let first = read(&mut a, &outs);
    a.set_fmu_state(&saved).ok().unwrap();
    step_with(&mut a, &cmd, -0.2, 3.0 * h, h, 5);
    assert_eq!(read(&mut a, &outs), first, "restore then step");

    // Serialize, deserialize into another instance at another point: the same again.
    let bytes = a.serialize_fmu_state(&saved).unwrap();
    let restored = b.deserialize_fmu_state(&bytes).unwrap();
    b.set_fmu_state(&restored).ok().unwrap();
    step_with(&mut b, &cmd, -0.2, 3.0 * h, h, 5);
    assert_eq!(read(&mut b, &outs), first, "deserialized then step");
    // Truncated bytes are refused.
    assert!(b.deserialize_fmu_state(&bytes[..bytes.len() - 1]).is_err());
}

#[test]
fn a_corrupt_embedded_scenario_fails_at_instantiate_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let res = dir.path().join("resources");
    std::fs::create_dir_all(&res).unwrap();
    let text = std::fs::read_to_string(scenario_path())
        .unwrap()
        .replace("control_period = 0.01", "control_period = -0.01");
    std::fs::write(res.join("scenario.toml"), text).unwrap();
    let log = fmi2cs::Log::new(c"w".into(), None, std::ptr::null_mut(), false);
    let err = <world_model::WorldModel as fmi2cs::Model>::instantiate(&res, &log)
        .err()
        .expect("a negative control period accepted");
    assert!(err.contains("control_period"), "{err}");
    assert!(err.contains("scenario.toml"), "{err}");
}
