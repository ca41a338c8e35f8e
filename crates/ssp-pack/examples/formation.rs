//! Writes a formation's package in the standard layout (docs/ssp.md) for the Python harness
//! tests (tests/ssp): `formation WORLD_FMU CONTROLLER_FMU OUT_DIR H STEPS SEED ROBOT...` writes
//! OUT_DIR/formation.ssp, the unpacked folder OUT_DIR/formation/, and
//! OUT_DIR/formation.container.json (world first, sequential; both FMUs copied beside it). The
//! controllers keep their FMU's default parameters; the scenario's come with the testbench's
//! export.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use ssp_pack::{
    ContainerOutput, DefaultExperiment, FormationSpec, Parameter, container_json, formation_system,
    write_folder, write_ssp,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [world, ctrl, out, h, steps, seed, robots @ ..] = args.as_slice() else {
        return Err(
            "usage: formation WORLD_FMU CONTROLLER_FMU OUT_DIR H STEPS SEED ROBOT...".into(),
        );
    };
    let (h, steps, seed): (f64, u32, i32) = (h.parse()?, steps.parse()?, seed.parse()?);
    let file = |p: &str| -> Result<String, Box<dyn std::error::Error>> {
        Ok(Path::new(p)
            .file_name()
            .ok_or_else(|| format!("{p}: not a file"))?
            .to_string_lossy()
            .into_owned())
    };
    let (world_file, ctrl_file) = (file(world)?, file(ctrl)?);
    let spec = FormationSpec {
        name: "formation".into(),
        world_source: format!("resources/{world_file}"),
        controller_source: format!("resources/{ctrl_file}"),
        world_parameters: vec![Parameter::integer("seed", seed)],
        robots: robots.iter().map(|r| (r.clone(), vec![])).collect(),
        observe_per_robot: true,
        world_extra: vec![],
        experiment: DefaultExperiment {
            start: 0.0,
            stop: f64::from(steps) * h,
            base_step: h,
        },
    };
    let sys = formation_system(&spec)?;
    let out = PathBuf::from(out);
    let fmus = BTreeMap::from([
        (spec.world_source.clone(), PathBuf::from(world)),
        (spec.controller_source.clone(), PathBuf::from(ctrl)),
    ]);
    write_ssp(&sys, &fmus, &out.join("formation.ssp"))?;
    write_folder(&sys, &fmus, &out.join("formation"))?;
    let outputs: Vec<ContainerOutput> = robots
        .iter()
        .flat_map(|r| ["x", "y"].map(|v| ContainerOutput::new(ssp_pack::WORLD, format!("{r}.{v}"))))
        .collect();
    std::fs::write(
        out.join("formation.container.json"),
        container_json(&sys, "formation.fmu", &outputs, true)?,
    )?;
    std::fs::copy(world, out.join(&world_file))?;
    std::fs::copy(ctrl, out.join(&ctrl_file))?;
    Ok(())
}
