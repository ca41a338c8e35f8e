//! Writes a small SSP of two FormationFollower controllers wired to each other (r1.a -> r2.rel_x,
//! r2.a -> r1.rel_x), each with an SSV parameter set, for the Python harness tests
//! (tests/ssp): `two_controllers FMU OUT_DIR` writes OUT_DIR/pair.ssp, the unpacked folder
//! OUT_DIR/pair/, and OUT_DIR/pair.container.json (with FormationFollower.fmu beside it).

use std::collections::BTreeMap;
use std::path::PathBuf;

use ssp_pack::{
    Component, Connection, Connector, ContainerOutput, DefaultExperiment, Endpoint, Parameter,
    ParameterSet, System, container_json, write_folder, write_ssp,
};

const SOURCE: &str = "resources/FormationFollower.fmu";

/// The system; `h` is the control period, the run is 100 steps long.
fn pair(h: f64) -> System {
    let ctrl = |name: &str, params: Vec<Parameter>| Component {
        name: name.into(),
        source: SOURCE.into(),
        connectors: vec![Connector::input("rel_x"), Connector::output("a")],
        parameters: Some(ParameterSet {
            name: name.into(),
            parameters: params,
        }),
    };
    System {
        name: "pair".into(),
        components: vec![
            // 0.1 + 0.2 has no short decimal form: it checks the round trip of the SSV text.
            ctrl(
                "r1",
                vec![
                    Parameter::real("K[1,1]", -1.0),
                    Parameter::real("a_max", 0.5),
                    Parameter::real("d_x0", 0.1 + 0.2),
                ],
            ),
            ctrl(
                "r2",
                vec![
                    Parameter::real("d_x0", 2.0),
                    Parameter::real("lambda_d", 0.7),
                ],
            ),
        ],
        connections: vec![
            Connection::new(Endpoint::new("r1", "a"), Endpoint::new("r2", "rel_x")),
            Connection::new(Endpoint::new("r2", "a"), Endpoint::new("r1", "rel_x")),
        ],
        experiment: DefaultExperiment {
            start: 0.0,
            stop: 100.0 * h,
            base_step: h,
        },
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [fmu, out] = args.as_slice() else {
        return Err("usage: two_controllers FORMATION_FOLLOWER_FMU OUT_DIR".into());
    };
    let out = PathBuf::from(out);
    let sys = pair(0.01);
    let fmus = BTreeMap::from([(SOURCE.to_string(), PathBuf::from(fmu))]);
    write_ssp(&sys, &fmus, &out.join("pair.ssp"))?;
    write_folder(&sys, &fmus, &out.join("pair"))?;
    let outputs = [
        ContainerOutput::named("r1", "a", "r1_a"),
        ContainerOutput::named("r2", "a", "r2_a"),
    ];
    std::fs::write(
        out.join("pair.container.json"),
        container_json(&sys, "pair.fmu", &outputs, true)?,
    )?;
    std::fs::copy(fmu, out.join("FormationFollower.fmu"))?;
    Ok(())
}
