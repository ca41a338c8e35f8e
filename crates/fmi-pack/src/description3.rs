//! The FMI 3.0 `modelDescription.xml` of a co-simulation FMU, from the same [`ModelInfo`] as the
//! FMI 2.0 one (the variable table, units, log categories, default experiment, model structure)
//! and the model's arrays, through `fmi3cs`'s table ([`fmi3cs::table`]): the independent variable
//! `time`, typed variable elements (`Float64`, `Int32`), each array declared once with its
//! `<Dimension>`s and its start values row-major, and `ModelStructure` by value reference (an
//! array's elements' dependencies become one dependency on the array). The capabilities the
//! layer `fmi3cs` fixes for every model (no event mode, no intermediate update, no early return,
//! no output derivatives, no per-element dependencies, more than one instance per process) are
//! written as such.

use crate::description::{
    ModelInfo, Unknown, default_experiment, flag, log_categories, unit_definitions,
};
use crate::text::{escape, number};
use fmi2cs::{Array, VarType};
use fmi3cs::table::{Causality3, Variable3, holder, type_name, variables3};
use std::fmt::Write;

/// What FMI 3.0 adds to the FMI 2.0 [`ModelInfo`].
#[derive(Debug, Clone, Copy)]
pub struct Fmi3Info<'a> {
    /// `instantiationToken` (checked by `fmi3InstantiateCoSimulation`).
    pub instantiation_token: &'a str,
    /// The arrays of [`fmi2cs::Model::arrays`].
    pub arrays: &'a [Array],
    /// `providesAdjointDerivatives` (the layer computes them from the directional derivatives,
    /// so it is the FMI 2.0 `provides_directional_derivative`).
    pub provides_adjoint_derivatives: bool,
}

/// The complete FMI 3.0 `modelDescription.xml`; `start(vr)` is the start value of a scalar
/// variable of the table, if it has one. An `Err` names an array that cannot be declared.
pub fn model_description3<N: AsRef<str>>(
    info: &ModelInfo<N>,
    fmi3: &Fmi3Info,
    start: impl Fn(u32) -> Option<f64>,
) -> Result<String, String> {
    let table = variables3(info.variables, fmi3.arrays)?;
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        concat!(
            r#"<fmiModelDescription fmiVersion="3.0" modelName="{id}" instantiationToken="{token}""#,
            "\n  description=\"{desc}\"",
            "\n  generationTool=\"{tool}\" variableNamingConvention=\"structured\">"
        ),
        id = escape(info.model_identifier),
        token = escape(fmi3.instantiation_token),
        desc = escape(info.description),
        tool = escape(info.generation_tool),
    );
    let cs = info.co_simulation;
    let _ = writeln!(
        x,
        concat!(
            r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false""#,
            r#" canBeInstantiatedOnlyOncePerProcess="false""#,
            r#" canGetAndSetFMUState="{}" canSerializeFMUState="{}""#,
            r#" providesDirectionalDerivatives="{}" providesAdjointDerivatives="{}""#,
            r#" providesPerElementDependencies="false""#,
            r#" canHandleVariableCommunicationStepSize="{}" maxOutputDerivativeOrder="0""#,
            r#" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false""#,
            r#" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false""#,
            r#" providesEvaluateDiscreteStates="false"/>"#
        ),
        escape(info.model_identifier),
        flag(cs.can_get_and_set_fmu_state),
        flag(cs.can_serialize_fmu_state),
        flag(cs.provides_directional_derivative),
        flag(fmi3.provides_adjoint_derivatives),
        flag(cs.can_handle_variable_communication_step_size),
    );
    // `time` is in seconds: declared beside the model's units if they lack it.
    let mut units = info.units.to_vec();
    if !units.iter().any(|(n, _)| *n == "s") {
        units.push(("s", [0, 0, 1, 0]));
    }
    unit_definitions(&mut x, &units);
    log_categories(&mut x, info.log_categories);
    default_experiment(&mut x, info.default_experiment);
    x.push_str("  <ModelVariables>\n");
    for v in &table {
        variable(&mut x, v, &start);
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    for u in &info.outputs {
        unknown(&mut x, "Output", &table, u);
    }
    for u in &info.initial_unknowns {
        unknown(&mut x, "InitialUnknown", &table, u);
    }
    x.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    Ok(x)
}

/// One typed variable element: `Float64` / `Int32` with name, value reference, description,
/// causality, variability, initial (parameters `exact`, outputs `calculated`), unit, min and
/// the start value (an array's row-major, space-separated), then its `<Dimension>`s.
fn variable(x: &mut String, v: &Variable3, start: &impl Fn(u32) -> Option<f64>) {
    use fmi2cs::Causality;
    let initial = match v.causality {
        Causality3::Model(Causality::Parameter) => Some("exact"),
        Causality3::Model(Causality::Output) => Some("calculated"),
        Causality3::Model(Causality::Input) | Causality3::Independent => None,
    };
    let _ = write!(
        x,
        "    <{} name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
        type_name(v.ty),
        escape(&v.name),
        v.vr,
        escape(&v.description),
        v.causality.name(),
        v.variability.name()
    );
    if let Some(initial) = initial {
        let _ = write!(x, " initial=\"{initial}\"");
    }
    if !v.unit.is_empty() {
        let _ = write!(x, " unit=\"{}\"", escape(v.unit));
    }
    if let Some(min) = v.min {
        let _ = write!(x, " min=\"{}\"", number(min));
    }
    let starts: Option<Vec<String>> = if v.causality == Causality3::Independent {
        None
    } else {
        v.elements
            .iter()
            .map(|&e| {
                start(e).map(|s| match v.ty {
                    VarType::Integer => (s as i64).to_string(),
                    VarType::Boolean => crate::description::boolean(s).to_string(),
                    VarType::Real => number(s),
                })
            })
            .collect()
    };
    if let Some(s) = starts {
        let _ = write!(x, " start=\"{}\"", s.join(" "));
    }
    if v.dimensions.is_empty() {
        x.push_str("/>\n");
    } else {
        x.push_str(">\n");
        for d in &v.dimensions {
            let _ = writeln!(x, "      <Dimension start=\"{d}\"/>");
        }
        let _ = writeln!(x, "    </{}>", type_name(v.ty));
    }
}

/// One `Output` or `InitialUnknown` by value reference: the scalar `u` and its dependencies
/// mapped to the FMI 3.0 variables that hold them, each listed once, in first-seen order.
fn unknown(x: &mut String, element: &str, table: &[Variable3], u: &Unknown) {
    let mut deps: Vec<u32> = Vec::new();
    for &d in &u.dependencies {
        if let Some(h) = holder(table, d)
            && !deps.contains(&h)
        {
            deps.push(h);
        }
    }
    let list: Vec<String> = deps.iter().map(u32::to_string).collect();
    let kinds = vec!["dependent"; deps.len()].join(" ");
    let vr = holder(table, u.vr).unwrap_or(u.vr);
    let _ = writeln!(
        x,
        "    <{element} valueReference=\"{vr}\" dependencies=\"{}\" dependenciesKind=\"{kinds}\"/>",
        list.join(" ")
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::{CoSimulation, DefaultExperiment};
    use fmi2cs::{Causality, Variability, Variable};

    #[test]
    fn a_second_models_table_gives_its_fmi3_description() {
        let v = |vr, name, causality, variability, unit| Variable {
            vr,
            name,
            causality,
            variability,
            ty: VarType::Real,
            unit,
            min: None,
            description: "d",
        };
        let vars = [
            v(0, "g[1]", Causality::Parameter, Variability::Fixed, "1/s"),
            v(1, "g[2]", Causality::Parameter, Variability::Fixed, "m"),
            v(2, "u", Causality::Input, Variability::Continuous, "m"),
            v(3, "y", Causality::Output, Variability::Continuous, "m"),
        ];
        let info = ModelInfo {
            model_identifier: "Gain",
            guid: "{g}".into(),
            description: "y = g u",
            generation_tool: "test",
            co_simulation: CoSimulation {
                can_handle_variable_communication_step_size: true,
                can_get_and_set_fmu_state: true,
                can_serialize_fmu_state: true,
                provides_directional_derivative: true,
            },
            units: &[("m", [0, 1, 0, 0]), ("1/s", [0, 0, -1, 0])],
            log_categories: &[("logEvents", "events")],
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time: 1.0,
                step_size: 0.1,
            },
            variables: &vars,
            outputs: vec![Unknown {
                vr: 3,
                dependencies: vec![2],
            }],
            initial_unknowns: vec![Unknown {
                vr: 3,
                dependencies: vec![0, 1, 2],
            }],
        };
        let g = Array {
            name: "g",
            dimensions: &[2],
            elements: &[0, 1],
            description: "gain",
        };
        let fmi3 = Fmi3Info {
            instantiation_token: "{t}",
            arrays: &[g],
            provides_adjoint_derivatives: true,
        };
        let xml = model_description3(&info, &fmi3, |vr| {
            [Some(0.5), Some(2.0), Some(0.0), None][vr as usize]
        })
        .unwrap();
        for want in [
            r#"fmiVersion="3.0" modelName="Gain" instantiationToken="{t}""#,
            r#"providesAdjointDerivatives="true""#,
            r#"<Unit name="s"><BaseUnit s="1"/></Unit>"#,
            r#"<Float64 name="time" valueReference="4" description="Simulation time"#,
            r#"causality="independent" variability="continuous" unit="s"/>"#,
            // Elements of different units: the array has none.
            "<Float64 name=\"g\" valueReference=\"0\" description=\"gain\" causality=\"parameter\" variability=\"fixed\" initial=\"exact\" start=\"0.5 2.0\">\n      <Dimension start=\"2\"/>\n    </Float64>",
            r#"<Float64 name="u" valueReference="2" description="d" causality="input" variability="continuous" unit="m" start="0.0"/>"#,
            r#"<Float64 name="y" valueReference="3" description="d" causality="output" variability="continuous" initial="calculated" unit="m"/>"#,
            r#"<Output valueReference="3" dependencies="2" dependenciesKind="dependent"/>"#,
            r#"<InitialUnknown valueReference="3" dependencies="0 2" dependenciesKind="dependent dependent"/>"#,
        ] {
            assert!(xml.contains(want), "missing {want}\n{xml}");
        }
        assert!(!xml.contains("g[2]"), "{xml}");
    }
}
