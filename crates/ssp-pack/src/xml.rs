//! The SSD and SSV texts. Element order is the SSP 1.0 XSD's (root: System, DefaultExperiment;
//! Component: Connectors, ParameterBindings; System: Elements, Connections); the prefixes are the
//! literal `ssd:`, `ssc:`, `ssv:`, `osp:` that libcosim matches.

use std::fmt::Write;

use crate::model::{Component, ParameterSet, System, Value};
use crate::validate::SspError;

const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
const NS_OSP: &str = "http://opensimulationplatform.com/SSP/OSPAnnotations";

/// Escapes text for an XML attribute value (the packer's one escaper).
pub(crate) use fmi_pack::escape as esc;

/// An f64 as the shortest text that reads back as the same f64 (the packer's one number format,
/// Rust's `{:?}`: `0.1`, `-19.7203`, `1000000.0`, `1e-7`, `1e20`), which is also a valid
/// xs:double. Callers refuse non-finite values first (xs:double would take `INF`, but no FMU
/// parameter should).
pub use fmi_pack::number as fmt_f64;

/// The path inside the package of a component's SSV file: `resources/NAME.ssv`.
pub fn ssv_path(component: &str) -> String {
    format!("resources/{component}.ssv")
}

/// The SSV file of one parameter set (root `ssv:ParameterSet`, `version` and `name` required).
pub fn ssv_text(set: &ParameterSet) -> String {
    let mut o = String::new();
    o.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        o,
        "<ssv:ParameterSet version=\"1.0\" name=\"{}\" xmlns:ssv=\"{NS_SSV}\">",
        esc(&set.name)
    );
    o.push_str("  <ssv:Parameters>\n");
    for p in &set.parameters {
        let (tag, value) = match p.value {
            Value::Real(v) => ("Real", fmt_f64(v)),
            Value::Integer(v) => ("Integer", v.to_string()),
        };
        let _ = writeln!(
            o,
            "    <ssv:Parameter name=\"{}\"><ssv:{tag} value=\"{value}\"/></ssv:Parameter>",
            esc(&p.name)
        );
    }
    o.push_str("  </ssv:Parameters>\n</ssv:ParameterSet>\n");
    o
}

fn component_text(o: &mut String, c: &Component) {
    let _ = writeln!(
        o,
        "      <ssd:Component name=\"{}\" source=\"{}\" type=\"application/x-fmu-sharedlibrary\">",
        esc(&c.name),
        esc(&c.source)
    );
    if !c.connectors.is_empty() {
        o.push_str("        <ssd:Connectors>\n");
        for k in &c.connectors {
            let _ = writeln!(
                o,
                "          <ssd:Connector name=\"{}\" kind=\"{}\"><ssc:{}/></ssd:Connector>",
                esc(&k.name),
                k.kind.as_str(),
                k.ty.tag()
            );
        }
        o.push_str("        </ssd:Connectors>\n");
    }
    if c.parameters.is_some() {
        let _ = writeln!(
            o,
            "        <ssd:ParameterBindings>\n          <ssd:ParameterBinding source=\"{}\"/>\n        </ssd:ParameterBindings>",
            esc(&ssv_path(&c.name))
        );
    }
    o.push_str("      </ssd:Component>\n");
}

/// `SystemStructure.ssd` of a validated system; each component's parameters are bound by
/// `source="resources/NAME.ssv"` (write those with [`ssv_text`]).
pub fn ssd_text(sys: &System) -> Result<String, SspError> {
    sys.validate()?;
    let mut o = String::new();
    o.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        o,
        "<ssd:SystemStructureDescription version=\"1.0\" name=\"{}\"\n    xmlns:ssd=\"{NS_SSD}\"\n    xmlns:ssc=\"{NS_SSC}\"\n    xmlns:ssv=\"{NS_SSV}\"\n    xmlns:osp=\"{NS_OSP}\">",
        esc(&sys.name)
    );
    let _ = writeln!(o, "  <ssd:System name=\"{}\">", esc(&sys.name));
    if !sys.components.is_empty() {
        o.push_str("    <ssd:Elements>\n");
        for c in &sys.components {
            component_text(&mut o, c);
        }
        o.push_str("    </ssd:Elements>\n");
    }
    if !sys.connections.is_empty() {
        o.push_str("    <ssd:Connections>\n");
        for c in &sys.connections {
            let _ = writeln!(
                o,
                "      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"/>",
                esc(&c.start.element),
                esc(&c.start.connector),
                esc(&c.end.element),
                esc(&c.end.connector)
            );
        }
        o.push_str("    </ssd:Connections>\n");
    }
    o.push_str("  </ssd:System>\n");
    let e = sys.experiment;
    let _ = writeln!(
        o,
        "  <ssd:DefaultExperiment startTime=\"{}\" stopTime=\"{}\">\n    <ssd:Annotations>\n      <ssc:Annotation type=\"com.opensimulationplatform\">\n        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize=\"{}\"/></osp:Algorithm>\n      </ssc:Annotation>\n    </ssd:Annotations>\n  </ssd:DefaultExperiment>",
        fmt_f64(e.start),
        fmt_f64(e.stop),
        fmt_f64(e.base_step)
    );
    o.push_str("</ssd:SystemStructureDescription>\n");
    Ok(o)
}
