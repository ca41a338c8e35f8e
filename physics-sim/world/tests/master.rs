//! The world FMU of models/example2.toml driven through the `fmi` crate (as physics-sim's
//! `FmiController` drives the controller FMU): a master loop of the world and one
//! FormationFollower per robot reproduces `testbench run` bit for bit on both plants, steps of
//! whole multiples of h are taken and others refused, and the FMU state restores exactly.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::traits::{FmiImport, FmiStatus};
use physics_sim::controller::{Controller, FmiController, FmuLibrary};
use physics_sim::scenario::PlantKind;
use physics_sim::{ControllerKind, RunOptions, Scenario};
use std::path::{Path, PathBuf};

const IN: [&str; 6] = ["rel_x", "rel_y", "rel_vx", "rel_vy", "theta", "v"];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scenario_path() -> PathBuf {
    root().join("models/example2.toml")
}

/// The packed controller FMU (`make fmu`).
fn controller_fmu() -> PathBuf {
    let p = root().join("target/fmu/FormationFollower.fmu");
    assert!(
        p.is_file(),
        "{} is missing: run `make fmu` first",
        p.display()
    );
    p
}

/// Example 2's world FMU, exported into `dir` from this crate's cdylib (built beside the test
/// executable's folder: target/release/libformation_world.so).
fn world_fmu(dir: &Path) -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let lib = exe
        .parent()
        .unwrap()
        .parent()
        .unwrap()
        .join("libformation_world.so");
    assert!(lib.is_file(), "{} is missing", lib.display());
    let out = dir.join("Example2.world.fmu");
    physics_sim::world_fmu::export(&scenario_path(), &lib, &out).expect("exported");
    out
}

struct WorldFmu {
    import: Fmi2Import,
}

impl WorldFmu {
    fn vr(&self, name: &str) -> u32 {
        self.import
            .model_description()
            .model_variables
            .variables
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .value_reference
    }

    /// An instance initialized with `plant` (0 unicycle, 1 rapier).
    fn instance(&self, name: &str, plant: i32) -> InstanceCS {
        let mut w = self.import.instantiate_cs(name, false, true).unwrap();
        w.setup_experiment(None, 0.0, None).unwrap();
        w.set_integer(&[self.vr("plant")], &[plant]).unwrap();
        w.enter_initialization_mode().unwrap();
        w.exit_initialization_mode().unwrap();
        w
    }

    /// Every Real output of the world, in table order.
    fn outputs(&self) -> Vec<u32> {
        self.import
            .model_description()
            .model_variables
            .variables
            .iter()
            .filter(|v| format!("{:?}", v.causality) == "Output" && v.name != "collisions")
            .map(|v| v.value_reference)
            .collect()
    }
}

fn read_reals(w: &mut InstanceCS, vrs: &[u32]) -> Vec<f64> {
    let mut out = vec![0.0; vrs.len()];
    w.get_real(vrs, &mut out).unwrap();
    out
}

/// Per step, per robot: x, y, theta, v of `testbench run` (in process) from its trajectory.csv
/// (shortest round-trip decimals: parsing gives the run's doubles exactly).
fn testbench_run(sc: &Scenario, plant: PlantKind, dir: &Path) -> Vec<Vec<[f64; 4]>> {
    let mut opt = RunOptions::new(ControllerKind::Fmi(controller_fmu()));
    opt.plant = Some(plant);
    let csv = dir.join(format!("{}.csv", plant.as_str()));
    opt.trajectory = Some(csv.clone());
    physics_sim::run(sc, &opt).expect("testbench run");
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

/// The master loop of docs/world-fmu.md: outputs at t_k into the controllers, their
/// feedthrough a / omega into the world, then doStep(t_k, h) everywhere.
fn master_loop(world: &WorldFmu, sc: &Scenario, plant: i32) -> Vec<Vec<[f64; 4]>> {
    let mut w = world.instance("world", plant);
    let lib = FmuLibrary::load(&controller_fmu()).unwrap();
    let mut ctrls: Vec<FmiController> = sc
        .robots
        .iter()
        .map(|r| FmiController::new(lib.clone(), &format!("ctrl_{}", r.name), r.params, 0.0))
        .collect::<Result<_, _>>()
        .unwrap();
    let names: Vec<&str> = sc.robots.iter().map(|r| r.name.as_str()).collect();
    let vrs = |suffixes: &[&str]| -> Vec<u32> {
        names
            .iter()
            .flat_map(|r| suffixes.iter().map(move |s| world.vr(&format!("{r}.{s}"))))
            .collect()
    };
    let (meas, state, cmd) = (
        vrs(&IN),
        vrs(&["x", "y", "theta", "v"]),
        vrs(&["a", "omega"]),
    );
    let h = sc.control_period;
    let mut got = Vec::with_capacity(sc.steps());
    for k in 0..sc.steps() {
        let t = k as f64 * h;
        let y = read_reals(&mut w, &meas);
        let s = read_reals(&mut w, &state);
        got.push(s.chunks(4).map(|c| [c[0], c[1], c[2], c[3]]).collect());
        let mut cmds = Vec::with_capacity(2 * names.len());
        for (i, c) in ctrls.iter_mut().enumerate() {
            let m = &y[6 * i..6 * i + 6];
            let out = c
                .evaluate(&formation_law::Inputs {
                    rel_x: m[0],
                    rel_y: m[1],
                    rel_vx: m[2],
                    rel_vy: m[3],
                    theta: m[4],
                    v: m[5],
                })
                .unwrap();
            cmds.extend([out.a, out.omega]);
        }
        w.set_real(&cmd, &cmds).unwrap();
        w.do_step(t, h, true).unwrap();
        for c in ctrls.iter_mut() {
            c.do_step(t, h).unwrap();
        }
    }
    got
}

#[test]
fn a_master_loop_of_world_and_controllers_is_testbench_run_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let world = WorldFmu {
        import: fmi::import::from_path(world_fmu(dir.path())).unwrap(),
    };
    let sc = Scenario::from_file(&scenario_path()).unwrap();
    for (plant, code) in [(PlantKind::Rapier, 1), (PlantKind::Unicycle, 0)] {
        let want = testbench_run(&sc, plant, dir.path());
        let got = master_loop(&world, &sc, code);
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
    let world = WorldFmu {
        import: fmi::import::from_path(world_fmu(dir.path())).unwrap(),
    };
    let h = 0.01;
    let outs = world.outputs();
    let cmd: Vec<u32> = ["leader", "follower1", "follower2"]
        .iter()
        .flat_map(|r| [world.vr(&format!("{r}.a")), world.vr(&format!("{r}.omega"))])
        .collect();
    // One step of 2h equals two steps of h with the same held inputs: the world takes H = m h as
    // m periods (the noise drawn once per period), exactly.
    let mut a = world.instance("a", 1);
    let mut b = world.instance("b", 1);
    step_with(&mut a, &cmd, 0.1, 0.0, 2.0 * h, 1);
    step_with(&mut b, &cmd, 0.1, 0.0, h, 2);
    assert_eq!(read_reals(&mut a, &outs), read_reals(&mut b, &outs));

    // 1.5 h is refused with fmi2Error; the instance stays in step mode and steps on.
    let before = read_reals(&mut a, &outs);
    assert!(a.do_step(2.0 * h, 1.5 * h, true).is_err(), "1.5 h accepted");
    assert_eq!(
        read_reals(&mut a, &outs),
        before,
        "a refused step changed the world"
    );
    a.do_step(2.0 * h, h, true)
        .expect("the instance survives a refused step");

    // Save, step, restore, step again: the same values.
    let saved = a.get_fmu_state().unwrap();
    step_with(&mut a, &cmd, -0.2, 3.0 * h, h, 5);
    let first = read_reals(&mut a, &outs);
    a.set_fmu_state(&saved).ok().unwrap();
    step_with(&mut a, &cmd, -0.2, 3.0 * h, h, 5);
    assert_eq!(read_reals(&mut a, &outs), first, "restore then step");

    // Serialize, deserialize into another instance at another point: the same again.
    let bytes = a.serialize_fmu_state(&saved).unwrap();
    let restored = b.deserialize_fmu_state(&bytes).unwrap();
    b.set_fmu_state(&restored).ok().unwrap();
    step_with(&mut b, &cmd, -0.2, 3.0 * h, h, 5);
    assert_eq!(read_reals(&mut b, &outs), first, "deserialized then step");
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
    let err = <formation_world::WorldModel as fmi2cs::Model>::instantiate(&res, &log)
        .err()
        .expect("a negative control period accepted");
    assert!(err.contains("control_period"), "{err}");
    assert!(err.contains("scenario.toml"), "{err}");
}
