//! `modelDescription.xml`, generated from the variable table ([`crate::vars::VARIABLES`]) and the
//! start values of a [`Model`] (the law's defaults, or designed gains for an exported FMU).

use crate::model::Model;
use crate::vars::{Causality, LOG_CATEGORIES, N_VARIABLES, OUTPUTS, UNITS, VARIABLES, VarType, Vr};
use std::fmt::Write;

/// modelIdentifier and model name.
pub const MODEL_IDENTIFIER: &str = "FormationFollower";

/// The DefaultExperiment: Example 1's horizon at a 100 Hz control rate.
pub const DEFAULT_STOP_TIME: f64 = 60.0;
pub const DEFAULT_STEP_SIZE: f64 = 0.01;

/// The GUID: a hash of everything the binary relies on (names, value references, causalities,
/// units, rules), not of the start values, so an FMU re-exported with other gains keeps the
/// binary's GUID while a changed table gets a new one.
pub fn guid() -> String {
    // Two FNV-1a 64-bit hashes with different offsets give the 128 bits of the GUID.
    let mut h = [0xcbf2_9ce4_8422_2325_u64, 0x6c62_272e_07bb_0142_u64];
    let mut feed = |bytes: &[u8]| {
        for hash in h.iter_mut() {
            for &b in bytes {
                *hash ^= u64::from(b);
                *hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
            }
            *hash ^= 0xff;
        }
    };
    feed(MODEL_IDENTIFIER.as_bytes());
    for v in VARIABLES {
        feed(v.name.as_bytes());
        feed(&v.vr.raw().to_le_bytes());
        feed(format!("{:?}{:?}{:?}{}", v.causality, v.ty, v.rule, v.unit).as_bytes());
    }
    let s = format!("{:016x}{:016x}", h[0], h[1]);
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &s[0..8],
        &s[8..12],
        &s[12..16],
        &s[16..20],
        &s[20..32]
    )
}

/// Escapes the five XML special characters for use in an attribute or text.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// 1-based index of a variable in `ModelVariables` (what ModelStructure refers to).
fn index(vr: Vr) -> usize {
    vr as usize + 1
}

/// The knowns an output depends on at initialization: its input dependencies plus the parameters
/// that enter its formula (all of them `initial="exact"`), ascending by index.
pub fn initial_dependencies(vr: Vr) -> Vec<Vr> {
    let k = crate::vars::K_FLAT;
    let d = [Vr::DX0, Vr::DXF, Vr::DY0, Vr::DYF, Vr::LambdaD];
    let mut deps: Vec<Vr> = match vr {
        Vr::EPx => vec![Vr::DX0, Vr::DXF, Vr::LambdaD],
        Vr::EPy => vec![Vr::DY0, Vr::DYF, Vr::LambdaD],
        Vr::EVx | Vr::EVy => vec![],
        Vr::U1 | Vr::U2 => k.iter().chain(&d).copied().chain([Vr::UMax]).collect(),
        Vr::A => k
            .iter()
            .chain(&d)
            .copied()
            .chain([Vr::UMax, Vr::AMax])
            .collect(),
        Vr::Omega => k
            .iter()
            .chain(&d)
            .copied()
            .chain([Vr::VMin, Vr::UMax, Vr::OmegaMax])
            .collect(),
        // Every limit's threshold decides a bit.
        Vr::Limited => k
            .iter()
            .chain(&d)
            .copied()
            .chain([Vr::VMin, Vr::UMax, Vr::AMax, Vr::OmegaMax])
            .collect(),
        _ => vec![],
    };
    deps.extend_from_slice(vr.output_dependencies().unwrap_or(&[]));
    deps.sort_by_key(|v| *v as usize);
    deps
}

fn unknown(out: &mut String, vr: Vr, deps: &[Vr]) {
    let list: Vec<String> = deps.iter().map(|d| index(*d).to_string()).collect();
    let kinds = vec!["dependent"; deps.len()].join(" ");
    let _ = writeln!(
        out,
        "      <Unknown index=\"{}\" dependencies=\"{}\" dependenciesKind=\"{}\"/>",
        index(vr),
        list.join(" "),
        kinds
    );
}

/// A number as XML writes it: the shortest text that parses back to the same f64.
pub fn number(x: f64) -> String {
    format!("{x:?}")
}

/// The complete `modelDescription.xml` with the start values of `start` (parameters and inputs).
pub fn model_description(start: &Model) -> String {
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        concat!(
            r#"<fmiModelDescription fmiVersion="2.0" modelName="{id}" guid="{guid}""#,
            "\n  description=\"{desc}\"",
            "\n  generationTool=\"fmu crate {ver}\" variableNamingConvention=\"structured\"",
            " numberOfEventIndicators=\"0\">"
        ),
        id = MODEL_IDENTIFIER,
        guid = guid(),
        desc = escape(
            "Leader-follower formation controller: u = K e (9) bounded by u_max, inverted \
             through (6) with the v_min guard of Remark 2, then saturated by a_max / omega_max"
        ),
        ver = env!("CARGO_PKG_VERSION"),
    );
    let _ = writeln!(
        x,
        concat!(
            r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false""#,
            r#" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false""#,
            r#" maxOutputDerivativeOrder="0" canRunAsynchronuously="false""#,
            r#" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true""#,
            r#" canGetAndSetFMUstate="true" canSerializeFMUstate="true""#,
            r#" providesDirectionalDerivative="true"/>"#
        ),
        MODEL_IDENTIFIER
    );
    x.push_str("  <UnitDefinitions>\n");
    for (name, exps) in UNITS {
        let mut base = String::new();
        for (label, e) in ["kg", "m", "s", "rad"].iter().zip(exps) {
            if e != 0 {
                let _ = write!(base, " {label}=\"{e}\"");
            }
        }
        let _ = writeln!(
            x,
            "    <Unit name=\"{}\"><BaseUnit{base}/></Unit>",
            escape(name)
        );
    }
    x.push_str("  </UnitDefinitions>\n  <LogCategories>\n");
    for (name, desc) in LOG_CATEGORIES {
        let _ = writeln!(
            x,
            "    <Category name=\"{name}\" description=\"{}\"/>",
            escape(desc)
        );
    }
    let _ = writeln!(
        x,
        "  </LogCategories>\n  <DefaultExperiment startTime=\"0.0\" stopTime=\"{}\" stepSize=\"{}\"/>",
        number(DEFAULT_STOP_TIME),
        number(DEFAULT_STEP_SIZE)
    );
    x.push_str("  <ModelVariables>\n");
    for v in VARIABLES {
        let (causality, variability, initial) = match (v.causality, v.ty) {
            (Causality::Parameter, _) => ("parameter", "fixed", Some("exact")),
            (Causality::Input, _) => ("input", "continuous", None),
            (Causality::Output, VarType::Real) => ("output", "continuous", Some("calculated")),
            (Causality::Output, VarType::Integer) => ("output", "discrete", Some("calculated")),
        };
        let _ = writeln!(x, "    <!-- {} -->", index(v.vr));
        let _ = write!(
            x,
            "    <ScalarVariable name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{causality}\" variability=\"{variability}\"",
            escape(v.name),
            v.vr.raw(),
            escape(v.description)
        );
        if let Some(initial) = initial {
            let _ = write!(x, " initial=\"{initial}\"");
        }
        if v.ty == VarType::Integer {
            // An Integer output: no unit, no start (initial="calculated").
            x.push_str(">\n      <Integer/>\n    </ScalarVariable>\n");
            continue;
        }
        let _ = write!(x, ">\n      <Real unit=\"{}\"", escape(v.unit));
        if v.causality == Causality::Parameter
            && let Some(min) = v.rule.xml_min()
        {
            let _ = write!(x, " min=\"{}\"", number(min));
        }
        if let Some(s) = start.get(v.vr) {
            let _ = write!(x, " start=\"{}\"", number(s));
        }
        x.push_str("/>\n    </ScalarVariable>\n");
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    for vr in OUTPUTS {
        unknown(&mut x, vr, vr.output_dependencies().unwrap_or(&[]));
    }
    x.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    for vr in OUTPUTS {
        unknown(&mut x, vr, &initial_dependencies(vr));
    }
    x.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    debug_assert_eq!(VARIABLES.len(), N_VARIABLES);
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guid_is_stable_and_braced() {
        let g = guid();
        assert_eq!(g, guid());
        assert_eq!(g.len(), 38);
        assert!(g.starts_with('{') && g.ends_with('}'));
    }

    #[test]
    fn start_values_follow_the_model() {
        let mut m = Model::default();
        m.set(Vr::K11, -3.25).unwrap();
        let xml = model_description(&m);
        assert!(xml.contains("name=\"K[1,1]\""));
        assert!(xml.contains("start=\"-3.25\""));
        assert!(!model_description(&Model::default()).contains("start=\"-3.25\""));
    }

    #[test]
    fn limited_is_a_discrete_integer_output_depending_on_every_input() {
        let xml = model_description(&Model::default());
        let at = xml.find("name=\"limited\"").expect("limited declared");
        let decl = &xml[at..at + xml[at..].find("</ScalarVariable>").unwrap()];
        assert!(decl.contains(&format!("valueReference=\"{}\"", Vr::Limited.raw())));
        assert!(
            decl.contains("causality=\"output\" variability=\"discrete\" initial=\"calculated\"")
        );
        assert!(
            decl.contains("<Integer/>") && !decl.contains("<Real"),
            "{decl}"
        );
        let idx = Vr::Limited.raw() + 1;
        let inputs: Vec<String> = crate::vars::INPUTS
            .iter()
            .map(|v| (v.raw() + 1).to_string())
            .collect();
        let want = format!(
            "<Unknown index=\"{idx}\" dependencies=\"{}\"",
            inputs.join(" ")
        );
        assert!(xml.contains(&want), "{want}");
    }

    #[test]
    fn escape_handles_markup() {
        assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }
}
