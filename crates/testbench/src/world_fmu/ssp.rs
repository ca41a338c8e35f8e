//! The closed loop of a scenario as an SSP 1.0 package (issue 11, docs/ssp.md): the world FMU
//! of the scenario plus one `FormationFollower.fmu` component per robot, leaders too, every
//! connection (world `R.rel_x .. R.v` -> controller inputs, controller `a`, `omega` -> world
//! `R.a`, `R.omega`), each controller's gains, offset and limits as its SSV parameter set, and
//! the default experiment (stop = the scenario's duration, step = its control period). The
//! layout and the XML are the `ssp-pack` crate's; this module only says what the scenario puts
//! into them.

use crate::controller::parameter_values;
use formation_law::names::world;
use formation_sim::error::{SimError, output_error};
use formation_sim::scenario::Scenario;
use ssp_pack::{
    Connector, ContainerOutput, DefaultExperiment, FormationSpec, Kind, Parameter, System, VarType,
};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use world_model::contract::MODEL_IDENTIFIER;

/// Where the world FMU sits inside the package.
pub const WORLD_SOURCE: &str = "resources/FormationWorld.fmu";
/// Where the controller FMU sits inside the package.
pub const CONTROLLER_SOURCE: &str = "resources/FormationFollower.fmu";

/// The world's parameters as the package binds them: the scenario's seed and plant.
fn world_parameters(sc: &Scenario) -> Vec<Parameter> {
    vec![
        // export() refuses a seed that is not an FMI Integer before any package is written.
        Parameter::integer(world::SEED, i32::try_from(sc.seed).unwrap_or(i32::MAX)),
        Parameter::integer(world::PLANT, sc.plant.code()),
    ]
}

/// The package's description of `sc`: components `world` and `R_ctrl` per robot R
/// (`ssp_pack::controller_name`: a suffix, so no component name is a prefix of another, which
/// fmpy's parameter matching needs), every robot's true state and errors as observable world
/// outputs, and the scalars `collisions` and `min_distance`.
pub fn formation_spec(sc: &Scenario) -> FormationSpec {
    FormationSpec {
        name: sc.name.clone(),
        world_source: WORLD_SOURCE.into(),
        controller_source: CONTROLLER_SOURCE.into(),
        world_parameters: world_parameters(sc),
        robots: sc
            .robots
            .iter()
            .map(|r| {
                let params = parameter_values(&r.params)
                    .into_iter()
                    .map(|(n, v)| Parameter::real(n, v))
                    .collect();
                (r.name.clone(), params)
            })
            .collect(),
        observe_per_robot: true,
        world_extra: vec![
            Connector::new(world::COLLISIONS, Kind::Output, VarType::Integer),
            Connector::new(world::MIN_DISTANCE, Kind::Output, VarType::Real),
        ],
        experiment: DefaultExperiment {
            start: 0.0,
            stop: sc.duration,
            base_step: sc.control_period,
        },
    }
}

/// The validated system of `sc` (every connection between declared connectors of the right
/// kind and type).
pub fn system(sc: &Scenario) -> Result<System, SimError> {
    ssp_pack::formation_system(&formation_spec(sc)).map_err(|e| SimError::Invalid {
        file: sc.file.clone(),
        key: "robots".into(),
        value: sc.name.clone(),
        reason: format!("cannot describe the formation as an SSP system: {e}"),
    })
}

/// What `testbench export-ssp` writes besides the `.ssp` archive.
#[derive(Debug, Clone, Default)]
pub struct Extras {
    /// The unpacked package (libcosim's preferred input).
    pub folder: Option<PathBuf>,
    /// fmu-manipulation-toolbox's `fmucontainer` JSON of the same system (world first,
    /// sequential), with both FMUs copied beside it under the file names it uses.
    pub container: Option<PathBuf>,
}

/// The container's outputs: each robot's true position and position error (`R_x`, `R_y`,
/// `R_e_px`, `R_e_py`), and the scalars.
fn container_outputs(sc: &Scenario) -> Vec<ContainerOutput> {
    let mut out: Vec<ContainerOutput> = sc
        .robots
        .iter()
        .flat_map(|r| {
            [world::X, world::Y, world::E_P[0], world::E_P[1]]
                .map(|v| ContainerOutput::new(ssp_pack::WORLD, format!("{}.{v}", r.name)))
        })
        .collect();
    out.push(ContainerOutput::new(ssp_pack::WORLD, world::COLLISIONS));
    out.push(ContainerOutput::new(ssp_pack::WORLD, world::MIN_DISTANCE));
    out
}

/// Writes the SSP package of the scenario file `scenario` to `out`: the world FMU (exported
/// here from the cdylib `world_lib`), the controller FMU `controller_fmu`, the SSD and one SSV
/// per component; and the extras asked for. Every output is checked by the output-path rule
/// before any work, and written atomically (output-guard: the archive and the container files
/// as partial files renamed into place, the folder staged); the world FMU is built in a scratch
/// folder beside `out`, removed at the end (or by SIGINT / SIGTERM).
pub fn export(
    scenario: &Path,
    world_lib: &Path,
    controller_fmu: &Path,
    out: &Path,
    extras: &Extras,
) -> Result<(), SimError> {
    output_guard::check_file(out)?;
    if let Some(dir) = &extras.folder {
        output_guard::check_folder(dir)?;
    }
    let sc = Scenario::from_file(scenario)?;
    let sys = system(&sc)?;
    if let Some(json) = &extras.container {
        for file in container_files(json) {
            output_guard::check_file(&file)?;
        }
    }
    if !controller_fmu.is_file() {
        return Err(crate::controller::missing_fmu(controller_fmu));
    }
    let scratch = output_guard::Scratch::beside(out)?;
    let world_fmu = scratch.dir().join(format!("{MODEL_IDENTIFIER}.fmu"));
    super::export(scenario, world_lib, &world_fmu)?;
    let fmus = BTreeMap::from([
        (WORLD_SOURCE.to_string(), world_fmu.clone()),
        (CONTROLLER_SOURCE.to_string(), controller_fmu.to_path_buf()),
    ]);
    let mut partial = output_guard::PartialFile::create(out)?;
    partial.close();
    ssp_pack::write_ssp(&sys, &fmus, partial.path()).map_err(|e| output_error(out, e))?;
    let folder = match &extras.folder {
        Some(dir) => {
            let stage = output_guard::Staging::new(dir, FOLDER_FILES)?;
            ssp_pack::write_folder(&sys, &fmus, stage.dir()).map_err(|e| output_error(dir, e))?;
            Some(stage)
        }
        None => None,
    };
    if let Some(json) = &extras.container {
        write_container(&sc, &sys, &fmus, json)?;
    }
    partial.commit()?;
    if let Some(stage) = folder {
        stage.commit()?;
    }
    Ok(())
}

/// What an unpacked package folder holds (a re-export replaces these).
const FOLDER_FILES: &[&str] = &["SystemStructure.ssd", "resources"];

/// The files `--container-json JSON` writes: JSON and, beside it, each FMU of the package under
/// its file name.
fn container_files(json: &Path) -> Vec<PathBuf> {
    let mut files = vec![json.to_path_buf()];
    files.extend([WORLD_SOURCE, CONTROLLER_SOURCE].map(|s| beside_json(json, s)));
    files
}

/// Where the FMU of package source `source` goes beside the container JSON `json`.
fn beside_json(json: &Path, source: &str) -> PathBuf {
    let dir = json.parent().unwrap_or(Path::new(""));
    dir.join(Path::new(source).file_name().unwrap_or_default())
}

/// The container JSON and, beside it, the FMU files it names (their package file names), each
/// written atomically.
fn write_container(
    sc: &Scenario,
    sys: &System,
    fmus: &BTreeMap<String, PathBuf>,
    json: &Path,
) -> Result<(), SimError> {
    let name = format!("{}.fmu", sc.file_stem);
    let text = ssp_pack::container_json(sys, &name, &container_outputs(sc), true)
        .map_err(|e| output_error(json, e))?;
    for (source, file) in fmus {
        let bytes = std::fs::read(file).map_err(|e| output_error(file, e))?;
        output_guard::write_file(beside_json(json, source), &bytes)?;
    }
    output_guard::write_file(json, text.as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example2() -> Scenario {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/example2.toml");
        Scenario::from_file(&path).unwrap()
    }

    #[test]
    fn every_world_connector_is_a_variable_of_the_world_fmu() {
        let sc = example2();
        let sys = system(&sc).unwrap();
        let table = super::super::variables(&sc);
        let world = &sys.components[0];
        assert_eq!(world.name, ssp_pack::WORLD);
        for c in &world.connectors {
            let v = table.iter().find(|v| v.name == c.name);
            let v = v.unwrap_or_else(|| panic!("world connector {} is not in the table", c.name));
            let ty = match v.ty {
                fmi2cs::VarType::Real => VarType::Real,
                fmi2cs::VarType::Integer => VarType::Integer,
                fmi2cs::VarType::Boolean => panic!("{}: the world FMU has no Boolean", c.name),
            };
            assert_eq!(ty, c.ty, "{}", c.name);
        }
        // 8 connections per robot: 6 measurements in, a and omega out.
        assert_eq!(sys.connections.len(), 8 * sc.robots.len());
    }

    #[test]
    fn each_controller_binds_the_parameters_the_testbench_sets() {
        let sc = example2();
        let sys = system(&sc).unwrap();
        for (r, c) in sc.robots.iter().zip(&sys.components[1..]) {
            assert_eq!(c.name, ssp_pack::controller_name(&r.name));
            let set = c.parameters.as_ref().expect("a parameter set");
            let want: Vec<Parameter> = parameter_values(&r.params)
                .into_iter()
                .map(|(n, v)| Parameter::real(n, v))
                .collect();
            assert_eq!(set.parameters, want, "{}", r.name);
        }
    }
}
