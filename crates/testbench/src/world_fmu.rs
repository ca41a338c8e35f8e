//! The world FMU's export (`testbench export-world`, docs/world-fmu.md): the files a scenario
//! names embedded under `resources/`, `modelDescription.xml` from the contract's variable table
//! ([`world_model::contract`]), the default world library and the archive written by the
//! output-path rule. The runtime is the crate world-model, its binary formation-world.

use fmi2cs::Causality;
use formation_sim::error::{SimError, output_error};
use formation_sim::scenario::Scenario;
use std::path::{Path, PathBuf};
use world_model::contract::{MODEL_IDENTIFIER, SCENARIO_FILE, guid, start_value, variables};

/// The `resources/` entries of a world FMU for `sc`, read from the scenario file `path`: the TOML
/// as [`SCENARIO_FILE`] and each file it names ([`Scenario::named_files`]: gains files, design
/// specs a `certify` names) at the path it names (which must stay inside the scenario's folder:
/// no absolute path, no `..`), once per distinct file: robots that share a gains file (`f.json`,
/// `./f.json`) share one entry.
pub fn resources(sc: &Scenario, path: &Path) -> Result<Vec<(String, Vec<u8>)>, SimError> {
    let file = path.display().to_string();
    let read = |p: &Path| {
        std::fs::read(p).map_err(|e| SimError::parse(p.display().to_string(), "cannot read: ", e))
    };
    let text = read(path)?;
    let mut out = vec![(format!("resources/{SCENARIO_FILE}"), text.clone())];
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut seen = std::collections::BTreeSet::new();
    for named in &sc.named_files {
        let g = &named.given;
        let rel = output_guard::relative_inside(Path::new(g)).map_err(|_| SimError::Invalid {
            file: file.clone(),
            key: named.key.clone(),
            value: format!("\"{g}\""),
            reason: "a world FMU embeds the files a scenario names under resources/: give a \
                     path inside the scenario's folder (no absolute path, no ..)"
                .into(),
        })?;
        let entry = format!("resources/{}", rel.display());
        if seen.insert(entry.clone()) {
            out.push((entry, read(&dir.join(&rel))?));
        }
    }
    Ok(out)
}

/// `modelDescription.xml` of the world FMU of `sc`.
pub fn model_description(sc: &Scenario) -> String {
    let table = variables(sc);
    let outputs: Vec<u32> = table
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.vr)
        .collect();
    let info = fmi_pack::ModelInfo {
        model_identifier: MODEL_IDENTIFIER,
        guid: guid(sc),
        description: "The world of a formation scenario: rapier2d (or exact unicycle) plant, \
                      reference and seeded measurement noise of the testbench",
        generation_tool: concat!("testbench ", env!("CARGO_PKG_VERSION")),
        co_simulation: fmi_pack::CoSimulation {
            can_handle_variable_communication_step_size: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: false,
        },
        units: &[
            ("m", [0, 1, 0, 0]),
            ("m/s", [0, 1, -1, 0]),
            ("m/s2", [0, 1, -2, 0]),
            ("rad", [0, 0, 0, 1]),
            ("rad/s", [0, 0, -1, 1]),
        ],
        log_categories: &[
            ("logEvents", "instantiation, parameters in force"),
            (
                "logStatusError",
                "refused calls and failed steps, with the reason",
            ),
        ],
        default_experiment: fmi_pack::DefaultExperiment {
            start_time: 0.0,
            stop_time: sc.duration,
            step_size: sc.control_period,
        },
        variables: &table,
        // Outputs depend on the state only (no direct feedthrough of a / omega).
        outputs: outputs
            .iter()
            .map(|&vr| fmi_pack::Unknown {
                vr,
                dependencies: Vec::new(),
            })
            .collect(),
        initial_unknowns: outputs
            .iter()
            .map(|&vr| fmi_pack::Unknown {
                vr,
                dependencies: vec![0, 1],
            })
            .collect(),
    };
    fmi_pack::model_description(&info, |vr| start_value(sc, vr))
}

/// The default world library: the stripped `target/fmu/libformation_world.so` that `make world`
/// writes (4.4 MB), found as the FMU is ([`follower_model::locate::artifact`]); else the cargo
/// build's `libformation_world.so` beside the executable (with its debug info, about 44 MB).
pub fn default_library() -> PathBuf {
    const LIB: &str = "libformation_world.so";
    follower_model::locate::artifact(LIB).unwrap_or_else(|| {
        std::env::current_exe()
            .ok()
            .and_then(|exe| exe.parent().map(|d| d.join(LIB)))
            .unwrap_or_else(|| PathBuf::from(LIB))
    })
}

/// Writes the world FMU of the scenario file `scenario` to `out` with the cdylib `lib`: `out`
/// is checked by the output-path rule before anything is read, and written atomically
/// (output-guard's partial file beside it, renamed into place).
pub fn export(scenario: &Path, lib: &Path, out: &Path) -> Result<(), SimError> {
    output_guard::check_file(out)?;
    let entries = entries(scenario, lib)?;
    let mut partial = output_guard::PartialFile::create(out)?;
    partial.close();
    fmi_pack::write_archive(partial.path(), &entries).map_err(|e| output_error(out, e))?;
    partial.commit()?;
    Ok(())
}

/// The entries of the world FMU of `scenario` with the cdylib `lib` (path inside, bytes).
fn entries(scenario: &Path, lib: &Path) -> Result<Vec<(String, Vec<u8>)>, SimError> {
    let sc = Scenario::from_file(scenario)?;
    if i32::try_from(sc.seed).is_err() {
        return Err(SimError::Invalid {
            file: sc.file.clone(),
            key: "seed".into(),
            value: sc.seed.to_string(),
            reason: "the world FMU's seed is an FMI Integer: at most 2147483647".into(),
        });
    }
    let binary = std::fs::read(lib).map_err(|e| {
        SimError::parse(
            lib.display().to_string(),
            "cannot read the world library (build it with `cargo build --release -p \
         formation-world`, or give --lib): ",
            e,
        )
    })?;
    let mut entries = vec![
        (
            "modelDescription.xml".to_string(),
            model_description(&sc).into_bytes(),
        ),
        (format!("binaries/linux64/{MODEL_IDENTIFIER}.so"), binary),
    ];
    entries.extend(resources(&sc, scenario)?);
    Ok(entries)
}

pub mod ssp;

#[cfg(test)]
mod tests {
    use super::*;

    /// A world FMU embeds every file its scenario names: Example 2 with its design spec named by
    /// path (`certify = "example2.design.toml"` for its inline `[certify]`) embeds the spec beside
    /// the scenario, byte for byte; a named file outside the scenario's folder is refused with
    /// the key that names it.
    #[test]
    fn resources_embed_the_files_the_scenario_names() {
        let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("scenario");
        std::fs::create_dir(&dir).unwrap();
        let spec = std::fs::read(models.join("example2.design.toml")).unwrap();
        std::fs::write(dir.join("example2.design.toml"), &spec).unwrap();
        let text = std::fs::read_to_string(models.join("example2.toml")).unwrap();
        let (a, b) = (
            text.find("[certify]").unwrap(),
            text.find("[body]").unwrap(),
        );
        let text = format!("{}{}", &text[..a], &text[b..]).replacen(
            "seed = 2\n",
            "seed = 2\ncertify = \"example2.design.toml\"\n",
            1,
        );
        std::fs::write(dir.join("s.toml"), &text).unwrap();
        let load = || Scenario::from_file(&dir.join("s.toml")).unwrap();
        let entries = resources(&load(), &dir.join("s.toml")).unwrap();
        let names: Vec<&str> = entries.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            ["resources/scenario.toml", "resources/example2.design.toml"]
        );
        assert_eq!(entries[1].1, spec);
        let bad = text.replacen(
            "name = \"follower2\"",
            "name = \"follower2\"\ncertify = \"../elsewhere.design.toml\"",
            1,
        );
        std::fs::write(dir.join("s.toml"), bad).unwrap();
        // The file is there, so the scenario loads; the world FMU cannot embed it.
        std::fs::write(tmp.path().join("elsewhere.design.toml"), &spec).unwrap();
        let e = resources(&load(), &dir.join("s.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`robots[2].certify` = \"../elsewhere.design.toml\"")
                && e.contains("inside the scenario's folder"),
            "{e}"
        );
    }
}
