//! The packed FMI 3.0 `modelDescription.xml` against the variable table (read with a reader of
//! exactly the XML the packer writes, independent of its code), and the re-export with designed
//! gains keeping the FMI version and every binary.

use super::*;

/// An XML element: tag, attributes in order, the `start` of its `<Dimension>` children.
type Element = (String, Vec<(String, String)>, Vec<u64>);

/// The elements `<tag .../>` or `<tag ...>...</tag>` of `xml` whose tag is one of `tags`, each
/// with its attributes (in order) and the `start` of its `<Dimension>` children: a reader of
/// exactly the XML the packer writes (one element per line, attribute values escaped), kept
/// independent of the packer's code.
fn elements(xml: &str, tags: &[&str]) -> Vec<Element> {
    let mut out: Vec<Element> = Vec::new();
    // Whether the lines are inside an element of `tags` (its Dimensions are its children).
    let mut open = false;
    for line in xml.lines().map(str::trim) {
        if let Some(rest) = line.strip_prefix("<Dimension start=\"") {
            if open {
                let d = rest.split('"').next().unwrap().parse().unwrap();
                out.last_mut().expect("an open element").2.push(d);
            }
            continue;
        }
        if line.starts_with("</") {
            open = false;
            continue;
        }
        let Some(rest) = line.strip_prefix('<') else {
            continue;
        };
        let tag = rest.split([' ', '>', '/']).next().unwrap();
        if !tags.contains(&tag) {
            continue;
        }
        let mut attrs = Vec::new();
        let mut body = &rest[tag.len()..];
        while let Some(eq) = body.find("=\"") {
            let name = body[..eq].trim().to_string();
            let value_and_rest = &body[eq + 2..];
            let end = value_and_rest.find('"').unwrap();
            attrs.push((name, value_and_rest[..end].to_string()));
            body = &value_and_rest[end + 1..];
        }
        open = !line.ends_with("/>");
        out.push((tag.to_string(), attrs, vec![]));
    }
    out
}

fn attr<'a>(attrs: &'a [(String, String)], name: &str) -> Option<&'a str> {
    attrs
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, v)| v.as_str())
}

#[test]
fn the_fmi3_model_description_agrees_with_the_table() {
    use follower_model::vars::{Causality, OUTPUTS, Rule, VARIABLES, VarType};
    let xml =
        follower_model::description::model_description3(&follower_model::model::Model::default())
            .unwrap();
    let root = &elements(&xml, &["fmiModelDescription"])[0].1;
    assert_eq!(attr(root, "fmiVersion"), Some("3.0"));
    assert_eq!(
        attr(root, "instantiationToken"),
        Some(follower_model::description::instantiation_token().as_str())
    );
    let cs = &elements(&xml, &["CoSimulation"])[0].1;
    for (name, want) in [
        ("modelIdentifier", "FormationFollower"),
        ("canGetAndSetFMUState", "true"),
        ("canSerializeFMUState", "true"),
        ("providesDirectionalDerivatives", "true"),
        ("providesAdjointDerivatives", "true"),
        ("hasEventMode", "false"),
        ("canHandleVariableCommunicationStepSize", "true"),
    ] {
        assert_eq!(attr(cs, name), Some(want), "{name}");
    }
    let start = follower_model::model::Model::default();
    // The expected variables, from the table alone: time, then the table in value-reference
    // order with K's eight scalars as one 2 x 4 array at K[1,1]'s value reference.
    type Want = (String, Vec<(&'static str, String)>, Vec<u64>);
    let mut want: Vec<Want> = vec![(
        "Float64".into(),
        vec![
            ("name", "time".into()),
            ("valueReference", VARIABLES.len().to_string()),
            ("causality", "independent".into()),
            ("variability", "continuous".into()),
            ("unit", "s".into()),
        ],
        vec![],
    )];
    for v in VARIABLES {
        let k_at = K_FLAT.iter().position(|k| *k == v.vr);
        if k_at.is_some_and(|i| i > 0) {
            continue;
        }
        let (tag, variability) = match (v.causality, v.ty) {
            (Causality::Parameter, _) => ("Float64", "fixed"),
            (_, VarType::Real) => ("Float64", "continuous"),
            (_, VarType::Integer) => ("Int32", "discrete"),
            (_, VarType::Boolean) => ("Boolean", "discrete"),
        };
        let mut a = vec![
            ("valueReference", v.vr.raw().to_string()),
            ("causality", v.causality.name().to_string()),
            ("variability", variability.to_string()),
        ];
        match v.causality {
            Causality::Parameter => a.push(("initial", "exact".into())),
            Causality::Output => a.push(("initial", "calculated".into())),
            Causality::Input => {}
        }
        if k_at.is_some() {
            let k: Vec<String> = K_FLAT
                .iter()
                .map(|k| format!("{:?}", start.get(*k).unwrap()))
                .collect();
            a.push(("name", "K".into()));
            a.push(("start", k.join(" ")));
            want.push((tag.into(), a, vec![2, 4]));
            continue;
        }
        a.push(("name", v.name.into()));
        if v.ty == VarType::Real {
            a.push(("unit", v.unit.into()));
        }
        if v.causality == Causality::Parameter && v.rule != Rule::Finite {
            a.push(("min", "0.0".into()));
        }
        if let Some(s) = start.get(v.vr) {
            a.push(("start", format!("{s:?}")));
        }
        want.push((tag.into(), a, vec![]));
    }
    let got = elements(&xml, &["Float64", "Int32", "Boolean"]);
    assert_eq!(got.len(), want.len());
    for ((tag, attrs, dims), (wtag, wattrs, wdims)) in got.iter().zip(&want) {
        assert_eq!((tag, dims), (wtag, wdims), "{attrs:?}");
        for (name, value) in wattrs {
            assert_eq!(
                attr(attrs, name),
                Some(value.as_str()),
                "{name} of {attrs:?}"
            );
        }
        // Nothing else but the description (and no unit on K, whose columns differ).
        let extra: Vec<&String> = attrs
            .iter()
            .map(|(n, _)| n)
            .filter(|n| *n != "description" && !wattrs.iter().any(|(w, _)| w == n))
            .collect();
        assert!(extra.is_empty(), "{extra:?} in {attrs:?}");
    }
    // ModelStructure by value reference; a dependency on any element of K is one on K.
    let k_of = |d: Vr| if K_FLAT.contains(&d) { K3 } else { d.raw() };
    let list = |deps: &[Vr]| {
        let mut out: Vec<u32> = Vec::new();
        for &d in deps {
            if !out.contains(&k_of(d)) {
                out.push(k_of(d));
            }
        }
        out.iter().map(u32::to_string).collect::<Vec<_>>().join(" ")
    };
    let outputs = elements(&xml, &["Output"]);
    let initial = elements(&xml, &["InitialUnknown"]);
    assert_eq!(
        (outputs.len(), initial.len()),
        (OUTPUTS.len(), OUTPUTS.len())
    );
    for ((o, i), vr) in outputs.iter().zip(&initial).zip(OUTPUTS) {
        assert_eq!(
            attr(&o.1, "valueReference"),
            Some(vr.raw().to_string().as_str())
        );
        assert_eq!(
            attr(&i.1, "valueReference"),
            Some(vr.raw().to_string().as_str())
        );
        let deps = list(vr.output_dependencies().unwrap());
        assert_eq!(attr(&o.1, "dependencies"), Some(deps.as_str()), "{vr:?}");
        let init = list(&follower_model::description::initial_dependencies(vr));
        assert_eq!(attr(&i.1, "dependencies"), Some(init.as_str()), "{vr:?}");
    }
    // `time` is in seconds, declared among the units.
    assert!(xml.contains(r#"<Unit name="s"><BaseUnit s="1"/></Unit>"#));
}

#[test]
fn export_with_gains_keeps_the_version_and_every_binary() {
    use follower_model::pack::{FmiVersion, Lib, Platform};
    let dir = tempfile::tempdir().unwrap();
    let lib = common::cdylib();
    // An FMI 3.0 base with two platforms (the same bytes stand in for the second binary).
    let base = dir.path().join("base3.fmu");
    let libs = [
        Lib {
            platform: Platform::X86_64Linux,
            path: lib.clone(),
        },
        Lib {
            platform: Platform::Aarch64Linux,
            path: lib.clone(),
        },
    ];
    follower_model::pack::pack_fmu(FmiVersion::V3, &libs, &base).unwrap();
    let k = [[-3.0, 0.25, -7.5, 0.0], [0.5, -3.0, 0.0, -7.5]];
    let out = dir.path().join("designed3.fmu");
    follower_model::pack::export_with_gains(&base, k, "<p>bounds</p>", &out).unwrap();
    assert_eq!(
        follower_model::pack::fmi_version(&out).unwrap(),
        FmiVersion::V3
    );
    let bins = fmi_pack::read_entries(&out, "binaries/").unwrap();
    let names: Vec<&str> = bins.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "binaries/x86_64-linux/FormationFollower.so",
            "binaries/aarch64-linux/FormationFollower.so"
        ]
    );
    assert_eq!(bins[0].1, std::fs::read(&lib).unwrap());
    let xml =
        String::from_utf8(follower_model::pack::read_entry(&out, "modelDescription.xml").unwrap())
            .unwrap();
    assert!(
        xml.contains(r#"start="-3.0 0.25 -7.5 0.0 0.5 -3.0 0.0 -7.5">"#),
        "{xml}"
    );
    assert!(xml.contains(&follower_model::description::instantiation_token()));
    let text = follower_model::pack::read_entry(&out, "resources/start-values.txt").unwrap();
    let start =
        follower_model::startfile::parse(&String::from_utf8(text).unwrap(), "start-values.txt")
            .unwrap();
    assert_eq!(start.params.k, k);
    let html = follower_model::pack::read_entry(&out, "documentation/index.html").unwrap();
    let html = String::from_utf8(html).unwrap();
    assert!(html.contains("FMI 3.0 co-simulation") && html.contains("<p>bounds</p>"));
    // The FMI 2.0 base still re-exports as FMI 2.0 with its one linux64 binary.
    let base2 = dir.path().join("base2.fmu");
    follower_model::pack::pack(&lib, &base2).unwrap();
    let out2 = dir.path().join("designed2.fmu");
    follower_model::pack::export_with_gains(&base2, k, "", &out2).unwrap();
    assert_eq!(
        follower_model::pack::fmi_version(&out2).unwrap(),
        FmiVersion::V2
    );
    let names2: Vec<String> = fmi_pack::read_entries(&out2, "binaries/")
        .unwrap()
        .into_iter()
        .map(|(n, _)| n)
        .collect();
    assert_eq!(names2, [follower_model::pack::binary_entry()]);
}
