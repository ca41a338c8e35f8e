//! `modelDescription.xml` of a co-simulation FMU, from the variable table and the metadata of
//! [`ModelInfo`]. The capabilities the layer `fmi2cs` fixes for every model (no input
//! interpolation, no output derivatives, no asynchronous steps, no memory callbacks, more than
//! one instance per process) are written as such; the rest comes from [`CoSimulation`].

use crate::text::{escape, number};
use fmi2cs::{Causality, VarType, Variable};
use std::fmt::Write;

/// The capabilities that differ between models.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoSimulation {
    pub can_handle_variable_communication_step_size: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
}

/// `DefaultExperiment`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// One `Unknown` of `ModelStructure`: a variable and the value references it depends on.
#[derive(Debug, Clone, PartialEq)]
pub struct Unknown {
    pub vr: u32,
    pub dependencies: Vec<u32>,
}

/// What the model description says besides the variables.
#[derive(Debug, Clone)]
pub struct ModelInfo<'a, N: AsRef<str> = &'static str> {
    /// `modelName` and `modelIdentifier` (the binary's name inside `binaries/`).
    pub model_identifier: &'a str,
    pub guid: String,
    pub description: &'a str,
    pub generation_tool: &'a str,
    pub co_simulation: CoSimulation,
    /// Unit names with their base-unit exponents (kg, m, s, rad).
    pub units: &'a [(&'a str, [i32; 4])],
    /// Log category names and descriptions.
    pub log_categories: &'a [(&'a str, &'a str)],
    pub default_experiment: DefaultExperiment,
    /// The variables in `ModelVariables` order.
    pub variables: &'a [Variable<N>],
    /// `ModelStructure/Outputs`.
    pub outputs: Vec<Unknown>,
    /// `ModelStructure/InitialUnknowns`.
    pub initial_unknowns: Vec<Unknown>,
}

pub(crate) fn flag(b: bool) -> &'static str {
    if b { "true" } else { "false" }
}

impl<N: AsRef<str>> ModelInfo<'_, N> {
    /// 1-based index of `vr` in `ModelVariables` (what ModelStructure refers to); 0 if absent.
    fn index(&self, vr: u32) -> usize {
        self.variables
            .iter()
            .position(|v| v.vr == vr)
            .map_or(0, |i| i + 1)
    }

    /// `ModelStructure`: the outputs and the initial unknowns with their dependencies.
    fn model_structure(&self, x: &mut String) {
        x.push_str("  <ModelStructure>\n    <Outputs>\n");
        for u in &self.outputs {
            self.unknown(x, u);
        }
        x.push_str("    </Outputs>\n    <InitialUnknowns>\n");
        for u in &self.initial_unknowns {
            self.unknown(x, u);
        }
        x.push_str("    </InitialUnknowns>\n  </ModelStructure>\n");
    }

    fn unknown(&self, out: &mut String, u: &Unknown) {
        let list: Vec<String> = u
            .dependencies
            .iter()
            .map(|d| self.index(*d).to_string())
            .collect();
        let kinds = vec!["dependent"; u.dependencies.len()].join(" ");
        let _ = writeln!(
            out,
            "      <Unknown index=\"{}\" dependencies=\"{}\" dependenciesKind=\"{}\"/>",
            self.index(u.vr),
            list.join(" "),
            kinds
        );
    }
}

/// The complete `modelDescription.xml`; `start(vr)` is the start value of a variable, if it has
/// one (Integer starts are written as integers).
pub fn model_description<N: AsRef<str>>(
    info: &ModelInfo<N>,
    start: impl Fn(u32) -> Option<f64>,
) -> String {
    let mut x = String::new();
    root_element(&mut x, info);
    co_simulation(&mut x, info.model_identifier, info.co_simulation);
    unit_definitions(&mut x, info.units);
    log_categories(&mut x, info.log_categories);
    default_experiment(&mut x, info.default_experiment);
    x.push_str("  <ModelVariables>\n");
    for (i, v) in info.variables.iter().enumerate() {
        scalar_variable(&mut x, i + 1, v, start(v.vr));
    }
    x.push_str("  </ModelVariables>\n");
    info.model_structure(&mut x);
    x.push_str("</fmiModelDescription>\n");
    x
}

/// The XML declaration and the opening `fmiModelDescription` tag with the model's metadata.
fn root_element<N: AsRef<str>>(x: &mut String, info: &ModelInfo<N>) {
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        concat!(
            r#"<fmiModelDescription fmiVersion="2.0" modelName="{id}" guid="{guid}""#,
            "\n  description=\"{desc}\"",
            "\n  generationTool=\"{tool}\" variableNamingConvention=\"structured\"",
            " numberOfEventIndicators=\"0\">"
        ),
        id = escape(info.model_identifier),
        guid = escape(&info.guid),
        desc = escape(info.description),
        tool = escape(info.generation_tool),
    );
}

/// `CoSimulation`: the capabilities `fmi2cs` fixes for every model, and the model's own `cs`.
fn co_simulation(x: &mut String, model_identifier: &str, cs: CoSimulation) {
    let _ = writeln!(
        x,
        concat!(
            r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false""#,
            r#" canHandleVariableCommunicationStepSize="{}" canInterpolateInputs="false""#,
            r#" maxOutputDerivativeOrder="0" canRunAsynchronuously="false""#,
            r#" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true""#,
            r#" canGetAndSetFMUstate="{}" canSerializeFMUstate="{}""#,
            r#" providesDirectionalDerivative="{}"/>"#
        ),
        escape(model_identifier),
        flag(cs.can_handle_variable_communication_step_size),
        flag(cs.can_get_and_set_fmu_state),
        flag(cs.can_serialize_fmu_state),
        flag(cs.provides_directional_derivative),
    );
}

/// `UnitDefinitions`: each unit with its nonzero base-unit exponents (kg, m, s, rad).
pub(crate) fn unit_definitions(x: &mut String, units: &[(&str, [i32; 4])]) {
    x.push_str("  <UnitDefinitions>\n");
    for (name, exps) in units {
        let mut base = String::new();
        for (label, e) in ["kg", "m", "s", "rad"].iter().zip(exps) {
            if *e != 0 {
                let _ = write!(base, " {label}=\"{e}\"");
            }
        }
        let _ = writeln!(
            x,
            "    <Unit name=\"{}\"><BaseUnit{base}/></Unit>",
            escape(name)
        );
    }
    x.push_str("  </UnitDefinitions>\n");
}

/// `LogCategories`: name and description of each.
pub(crate) fn log_categories(x: &mut String, categories: &[(&str, &str)]) {
    x.push_str("  <LogCategories>\n");
    for (name, desc) in categories {
        let _ = writeln!(
            x,
            "    <Category name=\"{}\" description=\"{}\"/>",
            escape(name),
            escape(desc)
        );
    }
    x.push_str("  </LogCategories>\n");
}

pub(crate) fn default_experiment(x: &mut String, e: DefaultExperiment) {
    let _ = writeln!(
        x,
        "  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\" stepSize=\"{}\"/>",
        number(e.start_time),
        number(e.stop_time),
        number(e.step_size)
    );
}

/// One `ScalarVariable` (preceded by its 1-based `index` as a comment, the index `ModelStructure`
/// refers to) with its type element; parameters are `initial="exact"`, outputs `"calculated"`.
fn scalar_variable<N: AsRef<str>>(
    x: &mut String,
    index: usize,
    v: &Variable<N>,
    start: Option<f64>,
) {
    let initial = match v.causality {
        Causality::Parameter => Some("exact"),
        Causality::Input => None,
        Causality::Output => Some("calculated"),
    };
    let _ = writeln!(x, "    <!-- {index} -->");
    let _ = write!(
        x,
        "    <ScalarVariable name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
        escape(v.name.as_ref()),
        v.vr,
        escape(v.description),
        v.causality.name(),
        v.variability.name()
    );
    if let Some(initial) = initial {
        let _ = write!(x, " initial=\"{initial}\"");
    }
    x.push_str(">\n");
    type_element(x, v, start);
    x.push_str("    </ScalarVariable>\n");
}

/// The `Integer`, `Boolean` or `Real` element of a variable: Real with its unit and `min`; the
/// start value if there is one (an Integer start as an integer, a Boolean as `true`/`false`).
fn type_element<N: AsRef<str>>(x: &mut String, v: &Variable<N>, start: Option<f64>) {
    match v.ty {
        VarType::Integer => {
            x.push_str("      <Integer");
            if let Some(s) = start {
                let _ = write!(x, " start=\"{}\"", s as i64);
            }
        }
        VarType::Boolean => {
            x.push_str("      <Boolean");
            if let Some(s) = start {
                let _ = write!(x, " start=\"{}\"", boolean(s));
            }
        }
        VarType::Real => {
            let _ = write!(x, "      <Real unit=\"{}\"", escape(v.unit));
            if let Some(min) = v.min {
                let _ = write!(x, " min=\"{}\"", number(min));
            }
            if let Some(s) = start {
                let _ = write!(x, " start=\"{}\"", number(s));
            }
        }
    }
    x.push_str("/>\n");
}

/// A Boolean start value as the model description writes it (nonzero is true).
pub(crate) fn boolean(start: f64) -> &'static str {
    if start != 0.0 { "true" } else { "false" }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2cs::Variability;

    /// A table whose value references are not the positions, to see that ModelStructure
    /// refers to positions (1-based) and ScalarVariable carries the value reference.
    fn table() -> [Variable; 3] {
        let v = |vr, name, causality, variability, ty, min| Variable {
            vr,
            name,
            causality,
            variability,
            ty,
            unit: if ty == VarType::Real { "s" } else { "" },
            min,
            description: "a <b> & c",
        };
        [
            v(
                10,
                "dt",
                Causality::Parameter,
                Variability::Fixed,
                VarType::Real,
                Some(0.0),
            ),
            v(
                20,
                "u",
                Causality::Input,
                Variability::Continuous,
                VarType::Real,
                None,
            ),
            v(
                30,
                "n",
                Causality::Output,
                Variability::Discrete,
                VarType::Integer,
                None,
            ),
        ]
    }

    #[test]
    fn a_second_models_table_gives_its_description() {
        let vars = table();
        let info = ModelInfo {
            model_identifier: "Integrator",
            guid: "{g}".into(),
            description: "y' = u",
            generation_tool: "test",
            co_simulation: CoSimulation {
                can_handle_variable_communication_step_size: false,
                can_get_and_set_fmu_state: true,
                can_serialize_fmu_state: false,
                provides_directional_derivative: false,
            },
            units: &[("s", [0, 0, 1, 0])],
            log_categories: &[("logEvents", "events")],
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time: 1.0,
                step_size: 0.1,
            },
            variables: &vars,
            outputs: vec![Unknown {
                vr: 30,
                dependencies: vec![20],
            }],
            initial_unknowns: vec![Unknown {
                vr: 30,
                dependencies: vec![10, 20],
            }],
        };
        let xml = model_description(&info, |vr| match vr {
            10 => Some(0.1),
            20 => Some(-2.5),
            30 => Some(7.0),
            _ => None,
        });
        for want in [
            r#"modelName="Integrator" guid="{g}""#,
            r#"canHandleVariableCommunicationStepSize="false""#,
            r#"canSerializeFMUstate="false" providesDirectionalDerivative="false"/>"#,
            r#"<Unit name="s"><BaseUnit s="1"/></Unit>"#,
            r#"name="dt" valueReference="10" description="a &lt;b&gt; &amp; c" causality="parameter" variability="fixed" initial="exact">"#,
            r#"<Real unit="s" min="0.0" start="0.1"/>"#,
            r#"causality="input" variability="continuous">"#,
            r#"<Real unit="s" start="-2.5"/>"#,
            r#"causality="output" variability="discrete" initial="calculated">"#,
            r#"<Integer start="7"/>"#,
            r#"<DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="0.1"/>"#,
            r#"<Outputs>
      <Unknown index="3" dependencies="2" dependenciesKind="dependent"/>"#,
            r#"<Unknown index="3" dependencies="1 2" dependenciesKind="dependent dependent"/>"#,
        ] {
            assert!(xml.contains(want), "missing {want}\n{xml}");
        }
        let html = crate::documentation_html("Integrator", "<p>intro</p>\n", "", &vars, |_| None);
        assert!(html.contains("<title>Integrator</title>") && html.contains("<p>intro</p>"));
        assert!(!html.contains("<h2>Design</h2>"));
        assert!(html.contains("<td><code>n</code></td><td>30</td><td>output</td><td>Integer</td>"));
    }
}
