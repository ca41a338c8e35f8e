//! fmu-manipulation-toolbox's `fmucontainer` JSON description of a [`System`]: the single-FMU
//! form of the closed loop (docs/cosim-research.md, section 5). fmucontainer ignores an SSP's
//! ParameterBindings and exposes nothing from it, so the description is written from the same
//! data instead: every component is an instance `NAME.fmu` whose file is its source's file name,
//! the connections are links, the parameter sets are start values, and the chosen outputs are
//! exposed under names without a dot (a container output `r1.a` would clash with the local the
//! container makes for every link, and fmpy refuses the duplicate).

use serde_json::{Value as Json, json};

use crate::model::{Kind, System, Value};
use crate::validate::SspError;
use crate::xml::fmt_f64;

/// A container output: a component's output connector, exposed as `name`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ContainerOutput {
    pub element: String,
    pub connector: String,
    pub name: String,
}

impl ContainerOutput {
    /// Exposed as the connector's name with `.` replaced by `_` (`r1.x` -> `r1_x`).
    pub fn new(element: impl Into<String>, connector: impl Into<String>) -> Self {
        let connector = connector.into();
        Self {
            element: element.into(),
            name: connector.replace('.', "_"),
            connector,
        }
    }
    /// Exposed under an explicit name (e.g. `ctrl_01_a` when several components have `a`).
    pub fn named(
        element: impl Into<String>,
        connector: impl Into<String>,
        name: impl Into<String>,
    ) -> Self {
        Self {
            element: element.into(),
            connector: connector.into(),
            name: name.into(),
        }
    }
}

fn instance(component: &str) -> String {
    format!("{component}.fmu")
}

/// The JSON text for `fmucontainer -container FILE.json -fmu-directory DIR`, where DIR holds the
/// FMU files under their sources' file names. `sequential` steps the instances in component order,
/// each seeing the outputs the ones before it just computed; otherwise every instance steps on the
/// previous step's values (Jacobi). The container's step is the experiment's `base_step`.
pub fn container_json(
    sys: &System,
    name: &str,
    outputs: &[ContainerOutput],
    sequential: bool,
) -> Result<String, SspError> {
    sys.validate()?;
    if name.is_empty() || !name.ends_with(".fmu") {
        return Err(SspError::Container(format!(
            "the container's name `{name}` must end with .fmu"
        )));
    }
    let output = exposed(sys, outputs)?;
    let doc = json!({
        "name": name,
        "step_size": sys.experiment.base_step,
        "sequential": sequential,
        "auto_link": false,
        "auto_input": false,
        "auto_output": false,
        "fmu": instances(sys),
        "path": paths(sys),
        "link": links(sys),
        "output": output,
        "start": start_values(sys),
    });
    Ok(serde_json::to_string_pretty(&doc).expect("a JSON value always serializes") + "\n")
}

/// `fmu`: one instance per component, in component order.
fn instances(sys: &System) -> Vec<Json> {
    sys.components
        .iter()
        .map(|c| json!(instance(&c.name)))
        .collect()
}

/// `path`: each instance's FMU file, the file name of its component's source.
fn paths(sys: &System) -> serde_json::Map<String, Json> {
    let mut path = serde_json::Map::new();
    for c in &sys.components {
        let file = c.source.rsplit('/').next().unwrap_or(&c.source);
        path.insert(instance(&c.name), json!(file));
    }
    path
}

/// `link`: each connection as `[from instance, connector, to instance, connector]`.
fn links(sys: &System) -> Vec<Json> {
    sys.connections
        .iter()
        .map(|c| {
            json!([
                instance(&c.start.element),
                c.start.connector,
                instance(&c.end.element),
                c.end.connector
            ])
        })
        .collect()
}

/// `output`: each chosen output as `[instance, connector, exposed name]`, after checking that it
/// is a declared output connector and that its name is usable and unique.
fn exposed(sys: &System, outputs: &[ContainerOutput]) -> Result<Vec<Json>, SspError> {
    let mut seen = std::collections::BTreeSet::new();
    let mut outs = Vec::new();
    for o in outputs {
        check_output(sys, o)?;
        if !seen.insert(o.name.as_str()) {
            return Err(SspError::Container(format!(
                "output name `{}` is used twice",
                o.name
            )));
        }
        outs.push(json!([instance(&o.element), o.connector, o.name]));
    }
    Ok(outs)
}

/// One container output: a declared output connector of its component, exposed under a name that
/// is non-empty and has no `.` (it would clash with the container's local `FMU.PORT` of a link).
fn check_output(sys: &System, o: &ContainerOutput) -> Result<(), SspError> {
    let declared = sys.component(&o.element).and_then(|c| {
        c.connectors
            .iter()
            .find(|k| k.name == o.connector && k.kind == Kind::Output)
    });
    if declared.is_none() {
        return Err(SspError::Container(format!(
            "output `{}`: `{}` is not a declared output connector of component `{}`",
            o.name, o.connector, o.element
        )));
    }
    if o.name.is_empty() || o.name.contains('.') {
        return Err(SspError::Container(format!(
            "output `{}` of {}.{}: a container output name must be non-empty and contain no `.` (it would clash with the container's local `FMU.PORT` of a link)",
            o.name, o.element, o.connector
        )));
    }
    Ok(())
}

/// `start`: every parameter of every component's parameter sets as `[instance, name, value]`,
/// the value as text (Reals in the SSV's shortest round-trip form).
fn start_values(sys: &System) -> Vec<Json> {
    let mut start = Vec::new();
    for c in &sys.components {
        for p in c.parameters.iter().flat_map(|ps| &ps.parameters) {
            let v = match p.value {
                Value::Real(x) => fmt_f64(x),
                Value::Integer(i) => i.to_string(),
            };
            start.push(json!([instance(&c.name), p.name, v]));
        }
    }
    start
}
