//! `Spec::from_table` (a parsed TOML table, as the testbench holds a scenario's `[certify]`) and
//! `Spec::from_toml_str` (the text) run one validation: equal specs and equal errors.

use designer::DesignError;
use formation_spec::Spec;

mod common;

/// The shared Theorem 2 spec with a control period and a `[body]` (the keys the testbench's
/// `[certify]` tables carry).
fn good() -> String {
    format!(
        "control_period = 0.01\n{}[body]\nmass = 1.0\n",
        common::THEOREM2
    )
}

/// Both paths on one text; the table is parsed from the same text.
fn both(text: &str) -> (Result<Spec, DesignError>, Result<Spec, DesignError>) {
    let table: toml::Table = toml::from_str(text).expect("test bug: the text must be TOML");
    (
        Spec::from_toml_str(text, "s.toml").map_err(DesignError::from),
        Spec::from_table(&table, "s.toml").map_err(DesignError::from),
    )
}

fn variant(from: &str, to: &str) -> String {
    common::variant(&good(), from, to)
}

#[test]
fn both_paths_give_the_same_spec() {
    let body_free = variant("[body]\nmass = 1.0\n", "");
    let texts = [
        body_free.clone(),
        "method = \"theorem1\"\nalpha = 0.8\nrho = 0.04\neps0 = 1e-3\n[theorem1]\ns_max = 2.0\n"
            .to_string(),
        body_free.replace("b = 15.0", "b_from = 1.0\nb_to = 20.0\nb_points = 7"),
        body_free.replace(
            "pos_bound = 8e-4\nvel_bound = 1e-3\nconvention = \"norm2\"",
            "delta_ep = 1e-6\ndelta_ev = 2e-6",
        ),
    ];
    for t in &texts {
        let (text, table) = both(t);
        let (text, table) = (text.unwrap(), table.unwrap());
        assert_eq!(text, table, "the two paths differ on\n{t}");
    }
    // Not vacuous: the variants are different specs.
    let specs: Vec<Spec> = texts.iter().map(|t| both(t).0.unwrap()).collect();
    assert_ne!(specs[0], specs[2]);
    assert_ne!(specs[0], specs[3]);
}

#[test]
fn both_paths_give_the_same_validation_errors() {
    let cases = [
        ("alpha = 0.8", "alpha = -2.5", "`alpha` = -2.5"),
        ("eps0 = 1e-2", "eps0 = 0.9", "`eps0` = 0.9"),
        ("b = 15.0", "b = 0.0", "`theorem2.b` = 0"),
        (
            "convention = \"norm2\"",
            "convention = \"l1\"",
            "`noise.convention`",
        ),
        ("method = \"theorem2\"", "method = \"lqr\"", "`method`"),
        (
            "control_period = 0.01",
            "control_period = -1.0",
            "`control_period` = -1",
        ),
        ("mass = 1.0", "mass = -1.0", "body.mass"),
    ];
    for (from, to, names) in cases {
        let (text, table) = both(&variant(from, to));
        let (text, table) = (
            text.expect_err("text path must refuse").to_string(),
            table.expect_err("table path must refuse").to_string(),
        );
        assert_eq!(text, table, "{from} -> {to}");
        assert!(
            text.starts_with("s.toml: ") && text.contains(names),
            "{text}"
        );
    }
}

#[test]
fn unknown_keys_and_wrong_types_are_refused_by_both_with_the_key_named() {
    // serde's message is the same; the text path adds the line and column, a table has none.
    for (from, to, names) in [
        ("rho = 0.04", "rhoo = 0.04", "unknown field `rhoo`"),
        (
            "rho = 0.04",
            "rho = \"fast\"",
            "invalid type: string \"fast\", expected f64",
        ),
    ] {
        let (text, table) = both(&variant(from, to));
        for msg in [text, table].map(|r| r.expect_err("must refuse").to_string()) {
            assert!(msg.starts_with("s.toml: ") && msg.contains(names), "{msg}");
        }
    }
}
