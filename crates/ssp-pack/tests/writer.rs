//! The SSD/SSV text of a small system exactly, each refusal of the validation, the number round
//! trip, and the package's files.

use std::collections::BTreeMap;
use std::io::Read;
use std::path::PathBuf;

use ssp_pack::{
    Component, Connection, Connector, ContainerOutput, DefaultExperiment, Endpoint, Kind,
    Parameter, ParameterSet, SspError, System, VarType, container_json, fmt_f64, ssd_text,
    ssv_text, write_folder, write_ssp,
};

/// A world with one Real output and one Integer parameter feeding a controller whose gain name
/// needs no escaping but whose system name does.
fn small() -> System {
    System {
        name: "a&b".into(),
        components: vec![
            Component {
                name: "world".into(),
                source: "resources/w.fmu".into(),
                connectors: vec![Connector::output("r1.rel_x"), Connector::input("r1.a")],
                parameters: Some(ParameterSet {
                    name: "world".into(),
                    parameters: vec![Parameter::integer("seed", 7)],
                }),
            },
            Component {
                name: "ctrl_r1".into(),
                source: "resources/c.fmu".into(),
                connectors: vec![Connector::input("rel_x"), Connector::output("a")],
                parameters: Some(ParameterSet {
                    name: "ctrl_r1".into(),
                    parameters: vec![Parameter::real("K[1,1]", -19.7203)],
                }),
            },
        ],
        connections: vec![
            Connection::new(
                Endpoint::new("world", "r1.rel_x"),
                Endpoint::new("ctrl_r1", "rel_x"),
            ),
            Connection::new(
                Endpoint::new("ctrl_r1", "a"),
                Endpoint::new("world", "r1.a"),
            ),
        ],
        experiment: DefaultExperiment {
            start: 0.0,
            stop: 60.0,
            base_step: 0.01,
        },
    }
}

#[test]
fn ssd_and_ssv_text_exactly() {
    let want = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="a&amp;b"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations">
  <ssd:System name="a&amp;b">
    <ssd:Elements>
      <ssd:Component name="world" source="resources/w.fmu" type="application/x-fmu-sharedlibrary">
        <ssd:Connectors>
          <ssd:Connector name="r1.rel_x" kind="output"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="r1.a" kind="input"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding source="resources/world.ssv"/>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="ctrl_r1" source="resources/c.fmu" type="application/x-fmu-sharedlibrary">
        <ssd:Connectors>
          <ssd:Connector name="rel_x" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="a" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding source="resources/ctrl_r1.ssv"/>
        </ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="world" startConnector="r1.rel_x" endElement="ctrl_r1" endConnector="rel_x"/>
      <ssd:Connection startElement="ctrl_r1" startConnector="a" endElement="world" endConnector="r1.a"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0.0" stopTime="60.0">
    <ssd:Annotations>
      <ssc:Annotation type="com.opensimulationplatform">
        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="0.01"/></osp:Algorithm>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>
"#;
    assert_eq!(ssd_text(&small()).unwrap(), want);
    let sys = small();
    let world = ssv_text(sys.components[0].parameters.as_ref().unwrap());
    assert_eq!(
        world,
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet version="1.0" name="world" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
  <ssv:Parameters>
    <ssv:Parameter name="seed"><ssv:Integer value="7"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>
"#
    );
}

#[test]
fn names_are_escaped() {
    let ps = ParameterSet {
        name: "<\"'>".into(),
        parameters: vec![Parameter::real("K[1,1]&", 1.0)],
    };
    let t = ssv_text(&ps);
    assert!(t.contains(r#"name="&lt;&quot;&apos;&gt;""#), "{t}");
    assert!(t.contains(r#"name="K[1,1]&amp;""#), "{t}");
}

#[test]
fn numbers_read_back_as_the_same_f64() {
    // Values with no short decimal form, extremes, subnormals and signed zero: the text must
    // parse back to the identical bits.
    let xs = [
        0.1 + 0.2,
        -19.7203,
        1e6,
        1.0 / 3.0,
        f64::MAX,
        f64::MIN_POSITIVE,
        5e-324,
        -0.0,
        123_456_789.123_456_79,
        std::f64::consts::PI * 1e-7,
    ];
    for x in xs {
        let s = fmt_f64(x);
        let back: f64 = s.parse().unwrap();
        assert_eq!(back.to_bits(), x.to_bits(), "{x} -> {s}");
        // xs:double lexical space: digits, optional sign, '.', exponent 'e'.
        assert!(
            s.chars().all(|c| c.is_ascii_digit() || "+-.e".contains(c)),
            "{s}"
        );
    }
}

fn err(sys: &System) -> String {
    sys.validate().unwrap_err().to_string()
}

#[test]
fn refuses_a_connection_to_an_undeclared_connector_naming_it() {
    let mut s = small();
    s.connections[0].end.connector = "theta".into();
    let e = err(&s);
    assert!(e.contains("`ctrl_r1` declares no connector `theta`"), "{e}");
    let mut s = small();
    s.connections[0].start.element = "wrld".into();
    assert!(err(&s).contains("no component named `wrld`"), "{}", err(&s));
}

#[test]
fn refuses_endpoints_of_the_wrong_kind() {
    let mut s = small();
    // Reversed: from an input to an output.
    s.connections[0] = Connection::new(
        Endpoint::new("ctrl_r1", "rel_x"),
        Endpoint::new("world", "r1.rel_x"),
    );
    let e = err(&s);
    assert!(
        e.contains("`ctrl_r1.rel_x` is a connector of kind input")
            && e.contains("start must be an output"),
        "{e}"
    );
    let mut s = small();
    s.components[1].connectors[0].kind = Kind::Parameter;
    let e = err(&s);
    assert!(
        e.contains("kind parameter") && e.contains("end must be an input"),
        "{e}"
    );
    let mut s = small();
    s.components[1].connectors[0].ty = VarType::Integer;
    let e = err(&s);
    assert!(e.contains("connects a Real to a Integer"), "{e}");
}

#[test]
fn refuses_duplicate_and_prefix_component_names() {
    let mut s = small();
    s.components[1].name = "world".into();
    assert!(err(&s).contains("component `world` is declared twice"));
    let mut s = small();
    let mut c = s.components[1].clone();
    c.name = "ctrl_r10".into();
    c.connectors.clear();
    s.components.push(c);
    let e = err(&s);
    assert!(
        e.contains("`ctrl_r1` is a prefix of component `ctrl_r10`") && e.contains("startswith"),
        "{e}"
    );
    let mut s = small();
    s.components[1].name = "ctrl.r1".into();
    assert!(err(&s).contains("must not contain"), "{}", err(&s));
}

#[test]
fn refuses_an_unconnected_or_doubly_connected_input() {
    let mut s = small();
    s.components[1].connectors.push(Connector::input("theta"));
    let e = err(&s);
    assert!(
        e.contains("input connector `ctrl_r1.theta` is not connected"),
        "{e}"
    );
    let mut s = small();
    s.components[0]
        .connectors
        .push(Connector::output("r1.rel_y"));
    s.connections.push(Connection::new(
        Endpoint::new("world", "r1.rel_y"),
        Endpoint::new("ctrl_r1", "rel_x"),
    ));
    assert!(err(&s).contains("`ctrl_r1.rel_x` is the end of 2 connections"));
    // An unconnected *output* is fine: it is observable.
    let mut s = small();
    s.components[0].connectors.push(Connector::output("r1.x"));
    s.validate().unwrap();
}

#[test]
fn refuses_non_finite_values_and_bad_experiments() {
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut s = small();
        s.components[1].parameters.as_mut().unwrap().parameters[0] = Parameter::real("a_max", v);
        let e = err(&s);
        assert!(
            e.contains("component `ctrl_r1`: parameter `a_max`") && e.contains("finite"),
            "{e}"
        );
    }
    for (start, stop, step) in [
        (0.0, 0.0, 0.01),
        (0.0, 1.0, 0.0),
        (0.0, f64::NAN, 0.01),
        (0.0, 1.0, 2.0),
    ] {
        let mut s = small();
        s.experiment = DefaultExperiment {
            start,
            stop,
            base_step: step,
        };
        assert!(err(&s).contains("default experiment"), "{}", err(&s));
    }
    let mut s = small();
    s.components[1]
        .parameters
        .as_mut()
        .unwrap()
        .parameters
        .push(Parameter::real("K[1,1]", 1.0));
    assert!(err(&s).contains("parameter `K[1,1]` is set twice"));
    let mut s = small();
    s.components[1].source = "../c.fmu".into();
    assert!(err(&s).contains("relative path inside the package"));
}

fn fmus(dir: &std::path::Path) -> BTreeMap<String, PathBuf> {
    let w = dir.join("w.fmu");
    let c = dir.join("c.fmu");
    std::fs::write(&w, b"world bytes").unwrap();
    std::fs::write(&c, b"ctrl bytes").unwrap();
    BTreeMap::from([
        ("resources/w.fmu".to_string(), w),
        ("resources/c.fmu".to_string(), c),
    ])
}

#[test]
fn archive_and_folder_hold_the_same_files() {
    let dir = tempfile::tempdir().unwrap();
    let map = fmus(dir.path());
    let ssp = dir.path().join("out/x.ssp");
    write_ssp(&small(), &map, &ssp).unwrap();
    write_folder(&small(), &map, &dir.path().join("x")).unwrap();
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&ssp).unwrap()).unwrap();
    let names: Vec<String> = zip.file_names().map(String::from).collect();
    assert_eq!(
        names,
        [
            "SystemStructure.ssd",
            "resources/world.ssv",
            "resources/ctrl_r1.ssv",
            "resources/w.fmu",
            "resources/c.fmu"
        ]
    );
    for name in names {
        let mut bytes = Vec::new();
        zip.by_name(&name).unwrap().read_to_end(&mut bytes).unwrap();
        assert_eq!(
            bytes,
            std::fs::read(dir.path().join("x").join(&name)).unwrap(),
            "{name}"
        );
    }
    assert!(!ssp.with_extension("ssp.partial").exists());
    // A component whose FMU was not given is named.
    let mut map = map;
    map.remove("resources/c.fmu");
    let e = write_ssp(&small(), &map, &ssp).unwrap_err();
    assert!(matches!(e, SspError::MissingFmu { .. }));
    assert!(
        e.to_string()
            .contains("`ctrl_r1`: no FMU file given for its source `resources/c.fmu`")
    );
}

#[test]
fn container_json_links_starts_and_dotless_outputs() {
    let outs = [ContainerOutput::new("world", "r1.rel_x")];
    let text = container_json(&small(), "loop.fmu", &outs, true).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["fmu"], serde_json::json!(["world.fmu", "ctrl_r1.fmu"]));
    assert_eq!(v["path"]["world.fmu"], "w.fmu");
    assert_eq!(
        v["link"][1],
        serde_json::json!(["ctrl_r1.fmu", "a", "world.fmu", "r1.a"])
    );
    assert_eq!(
        v["output"][0],
        serde_json::json!(["world.fmu", "r1.rel_x", "r1_rel_x"])
    );
    assert_eq!(v["start"][0], serde_json::json!(["world.fmu", "seed", "7"]));
    assert_eq!(
        v["start"][1],
        serde_json::json!(["ctrl_r1.fmu", "K[1,1]", "-19.7203"])
    );
    assert_eq!(v["step_size"], 0.01);
    assert_eq!(v["sequential"], true);
    // A dotted output name, an undeclared output and a reused name are refused.
    let bad = container_json(
        &small(),
        "loop.fmu",
        &[ContainerOutput::named("world", "r1.rel_x", "r1.x")],
        true,
    );
    assert!(bad.unwrap_err().to_string().contains("contain no `.`"));
    let bad = container_json(
        &small(),
        "loop.fmu",
        &[ContainerOutput::new("world", "r1.x")],
        true,
    );
    assert!(
        bad.unwrap_err()
            .to_string()
            .contains("not a declared output connector")
    );
    let twice = [
        ContainerOutput::new("world", "r1.rel_x"),
        ContainerOutput::named("ctrl_r1", "a", "r1_rel_x"),
    ];
    let bad = container_json(&small(), "loop.fmu", &twice, true);
    assert!(bad.unwrap_err().to_string().contains("used twice"));
}

#[test]
fn formation_layout_wires_each_robot_both_ways() {
    use ssp_pack::{FormationSpec, formation_system};
    let spec = FormationSpec {
        name: "example2".into(),
        world_source: "resources/example2.world.fmu".into(),
        controller_source: "resources/FormationFollower.fmu".into(),
        world_parameters: vec![
            Parameter::integer("seed", 3),
            Parameter::integer("plant", 0),
        ],
        // r1 and r10: the `_ctrl` suffix keeps the controller names from being prefixes.
        robots: vec![
            ("r1".into(), vec![Parameter::real("a_max", 0.5)]),
            ("r10".into(), vec![]),
        ],
        observe_per_robot: true,
        world_extra: vec![Connector::new("collisions", Kind::Output, VarType::Integer)],
        experiment: DefaultExperiment {
            start: 0.0,
            stop: 60.0,
            base_step: 0.05,
        },
    };
    let sys = formation_system(&spec).unwrap();
    let names: Vec<&str> = sys.components.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["world", "r1_ctrl", "r10_ctrl"]);
    assert_eq!(sys.connections.len(), 2 * 8);
    let world = &sys.components[0];
    // 6 measurements + 2 commands + 8 observed per robot, and the extra scalar.
    assert_eq!(world.connectors.len(), 2 * 16 + 1);
    assert!(sys.connections.contains(&Connection::new(
        Endpoint::new("world", "r10.theta"),
        Endpoint::new("r10_ctrl", "theta")
    )));
    assert!(sys.connections.contains(&Connection::new(
        Endpoint::new("r1_ctrl", "omega"),
        Endpoint::new("world", "r1.omega")
    )));
    assert!(sys.components[2].parameters.is_none());
    assert!(
        ssd_text(&sys)
            .unwrap()
            .contains(r#"<ssd:ParameterBinding source="resources/r1_ctrl.ssv"/>"#)
    );
    // A robot listed twice is refused (its world connectors come first).
    let mut bad = spec.clone();
    bad.robots.push(("r1".into(), vec![]));
    let e = formation_system(&bad).unwrap_err().to_string();
    assert!(e.contains("connector `r1.rel_x` is declared twice"), "{e}");
}
