//! A master of the world FMU and one FormationFollower FMU per robot through the `fmi` crate,
//! with the testbench's exchange (docs/ssp.md, Gauss-Seidel): at t_k the world's outputs go into
//! each controller, its direct-feedthrough `a` / `omega` into the world, then `doStep(t_k, h)`
//! everywhere. It reproduces `testbench run` bit for bit (tests/world_master.rs) and times the cost of
//! the FMI exchange (benches/world_fmu.rs).

use crate::controller::{Controller, FmiController, FmuLibrary, value_reference};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::traits::FmiImport;
use formation_law::names;
use formation_sim::Scenario;
use std::path::Path;
use std::time::Instant;

/// An imported world FMU.
pub struct WorldFmu {
    pub import: Fmi2Import,
}

impl WorldFmu {
    /// Imports (unpacks) the world FMU at `path`.
    pub fn load(path: &Path) -> Result<Self, String> {
        let import = fmi::import::from_path(path)
            .map_err(|e| format!("{}: cannot import the world FMU: {e}", path.display()))?;
        Ok(WorldFmu { import })
    }

    /// The value reference of variable `name`.
    pub fn vr(&self, name: &str) -> Result<u32, String> {
        value_reference(&self.import, name)
            .ok_or_else(|| format!("the world FMU has no variable {name}"))
    }

    /// The value references of `R.s` for every robot R and suffix s, robot-major.
    pub fn vrs(&self, robots: &[&str], suffixes: &[&str]) -> Result<Vec<u32>, String> {
        let mut out = Vec::with_capacity(robots.len() * suffixes.len());
        for r in robots {
            for s in suffixes {
                out.push(self.vr(&format!("{r}.{s}"))?);
            }
        }
        Ok(out)
    }

    /// Every Real output of the world, in table order.
    pub fn real_outputs(&self) -> Vec<u32> {
        use fmi::fmi2::schema::{Causality, ScalarVariableElement};
        self.import
            .model_description()
            .model_variables
            .variables
            .iter()
            .filter(|v| {
                v.causality == Causality::Output && matches!(v.elem, ScalarVariableElement::Real(_))
            })
            .map(|v| v.value_reference)
            .collect()
    }

    /// An instance initialized with `plant` (0 unicycle, 1 rapier) at t = 0.
    pub fn instance(&self, name: &str, plant: i32) -> Result<InstanceCS, String> {
        // The world FMU's own log messages (a bad scenario, a GUID of another one) go with the
        // error of the call they explain.
        crate::fmu_log::install();
        crate::fmu_log::clear();
        let fail = |what: &str, e: &dyn std::fmt::Display| {
            format!(
                "world {what}: {}",
                crate::fmu_log::Logged::new(e.to_string())
            )
        };
        let mut w = self
            .import
            .instantiate_cs(name, false, true)
            .map_err(|e| fail("fmi2Instantiate", &e))?;
        w.setup_experiment(None, 0.0, None)
            .map_err(|e| fail("fmi2SetupExperiment", &e))?;
        w.set_integer(&[self.vr(names::world::PLANT)?], &[plant])
            .map_err(|e| fail("fmi2SetInteger(plant)", &e))?;
        w.enter_initialization_mode()
            .map_err(|e| fail("fmi2EnterInitializationMode", &e))?;
        w.exit_initialization_mode()
            .map_err(|e| fail("fmi2ExitInitializationMode", &e))?;
        Ok(w)
    }
}

/// `fmi2GetReal` of `vrs` into a new vector.
pub fn read_reals(w: &mut InstanceCS, vrs: &[u32]) -> Result<Vec<f64>, String> {
    let mut out = vec![0.0; vrs.len()];
    w.get_real(vrs, &mut out)
        .map_err(|e| format!("world fmi2GetReal: {e}"))?;
    Ok(out)
}

/// What a master run gives.
pub struct MasterRun {
    /// Per step k (at t_k, before the step), per robot: x, y, theta, v.
    pub states: Vec<Vec<[f64; 4]>>,
    /// Wall time of the stepping loop (s): every FMI call of every step, no set-up.
    pub wall: f64,
}

/// Runs `sc` for its whole duration: the world FMU `world` (plant code `plant`) and one
/// instance per robot of the controller FMU `controller_fmu` with the robot's parameters.
pub fn run(
    world: &WorldFmu,
    controller_fmu: &Path,
    sc: &Scenario,
    plant: i32,
) -> Result<MasterRun, String> {
    let mut w = world.instance("world", plant)?;
    let lib = FmuLibrary::load(controller_fmu).map_err(|e| e.to_string())?;
    let mut ctrls: Vec<FmiController> = sc
        .robots
        .iter()
        .map(|r| {
            FmiController::new(
                lib.clone(),
                &format!("ctrl_{}", r.name),
                r.params,
                None,
                0.0,
            )
        })
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;
    let robots: Vec<&str> = sc.robots.iter().map(|r| r.name.as_str()).collect();
    let meas = world.vrs(&robots, &names::INPUTS)?;
    let state = world.vrs(
        &robots,
        &[names::world::X, names::world::Y, names::THETA, names::V],
    )?;
    let cmd = world.vrs(&robots, &names::COMMANDS)?;
    let h = sc.control_period;
    let mut states = Vec::with_capacity(sc.steps());
    let mut cmds = Vec::with_capacity(2 * robots.len());
    let started = Instant::now();
    for k in 0..sc.steps() {
        let t = k as f64 * h;
        let y = read_reals(&mut w, &meas)?;
        let s = read_reals(&mut w, &state)?;
        states.push(s.chunks(4).map(|c| [c[0], c[1], c[2], c[3]]).collect());
        cmds.clear();
        for (c, m) in ctrls.iter_mut().zip(y.chunks(6)) {
            let out = c
                .evaluate(&formation_law::Inputs {
                    rel_x: m[0],
                    rel_y: m[1],
                    rel_vx: m[2],
                    rel_vy: m[3],
                    theta: m[4],
                    v: m[5],
                })
                .map_err(|e| e.to_string())?;
            cmds.extend([out.a, out.omega]);
        }
        w.set_real(&cmd, &cmds)
            .map_err(|e| format!("world fmi2SetReal(commands) at t = {t}: {e}"))?;
        w.do_step(t, h, true)
            .map_err(|e| format!("world fmi2DoStep({t}, {h}): {e}"))?;
        for c in ctrls.iter_mut() {
            c.do_step(t, h).map_err(|e| e.to_string())?;
        }
    }
    Ok(MasterRun {
        states,
        wall: started.elapsed().as_secs_f64(),
    })
}
