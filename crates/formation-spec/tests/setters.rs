//! The typed setters against parsing: `spec.with_x(v)` equals `Spec::from_table` of the table
//! edited as the testbench's sweeps edit it (`DesignSpec::at` of crates/testbench/src/sweep/
//! gains.rs: the key set at its table path, Theorem 2's b range dropped, the control period
//! inserted when absent), and a bad value is refused naming the same key.

use formation_spec::{Spec, SpecError};

const THEOREM1: &str = r#"
method = "theorem1"
alpha = 0.8
rho = 0.04
lambda = 1.0
eps0 = 1e-6
[theorem1]
s_max = 63.0
"#;

const THEOREM2: &str = r#"
method = "theorem2"
alpha = 0.1
rho = 0.04
eps0 = 1e-3
control_period = 0.02
[theorem2]
b_from = 5.0
b_to = 20.0
b_points = 4
[noise]
pos_bound = 8e-4
vel_bound = 1e-3
convention = "norm2"
"#;

const MIN_BOUND: &str = r#"
method = "min-bound"
alpha = 0.1
rho = 0.04
eps0 = 1e-3
eps0_cap = 0.01
[theorem2]
b = 15.0
[min_bound]
s_max = 40.0
[noise]
delta_ep = 1e-6
delta_ev = 2e-6
"#;

const ORIGIN: &str = "grid.design.toml";

fn table(text: &str) -> toml::Table {
    toml::from_str(text).expect("test bug: the text must be TOML")
}

fn parsed(text: &str) -> Spec {
    Spec::from_toml_str(text, ORIGIN).unwrap_or_else(|e| panic!("{e}"))
}

/// `section.key = value` with `drop` removed from the section (the testbench's edit).
fn set(t: &mut toml::Table, section: Option<&str>, key: &str, value: f64, drop: &[&str]) {
    let target = match section {
        None => t,
        Some(s) => match t
            .entry(s.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
        {
            toml::Value::Table(s) => s,
            _ => panic!("test bug: [{s}] is not a table"),
        },
    };
    for d in drop {
        target.remove(*d);
    }
    target.insert(key.to_string(), toml::Value::Float(value));
}

/// The key of an invalid-value error.
fn key(e: &SpecError) -> &str {
    match e {
        SpecError::Invalid(i) => &i.key,
        other => panic!("not an invalid value: {other}"),
    }
}

/// The setter's result against parsing the edited table, for a good and a bad value.
fn agree(
    text: &str,
    edit: impl Fn(&mut toml::Table, f64),
    setter: impl Fn(&Spec, f64) -> Result<Spec, SpecError>,
    values: &[f64],
) {
    let spec = parsed(text);
    for &v in values {
        let mut t = table(text);
        edit(&mut t, v);
        match (setter(&spec, v), Spec::from_table(&t, ORIGIN)) {
            (Ok(a), Ok(b)) => assert_eq!(a, b, "value {v}"),
            (Err(a), Err(b)) => {
                assert_eq!(key(&a), key(&b), "value {v}");
                assert_eq!(a.to_string(), b.to_string(), "value {v}");
            }
            (a, b) => panic!("value {v}: the setter gives {a:?}, parsing {b:?}"),
        }
    }
}

#[test]
fn with_alpha_is_parsing_with_alpha_set() {
    // 1e-7 is below alpha's range; 5e-7 is inside it but below eps0 = 1e-6 (and 1e-3): eps0's key.
    for text in [THEOREM1, THEOREM2, MIN_BOUND] {
        agree(
            text,
            |t, v| set(t, None, "alpha", v, &[]),
            Spec::with_alpha,
            &[0.5, 2.0, 1e-7, 5e-7, f64::NAN, 1e3],
        );
    }
    let e = parsed(THEOREM2).with_alpha(5e-4).unwrap_err();
    assert_eq!(key(&e), "eps0");
}

#[test]
fn with_b_is_parsing_with_theorem2_b_set() {
    for text in [THEOREM2, MIN_BOUND] {
        agree(
            text,
            |t, v| set(t, Some("theorem2"), "b", v, &["b_from", "b_to", "b_points"]),
            Spec::with_b,
            &[3.0, 15.0, 0.0, -1.0, 1e12],
        );
    }
    let e = parsed(THEOREM1).with_b(15.0).unwrap_err();
    assert_eq!(
        e.to_string(),
        "grid.design.toml: `method` = \"theorem1\": a b grid needs Theorem 2's b: method \
         theorem2 or min-bound"
    );
}

#[test]
fn with_s_max_is_parsing_with_the_budget_set() {
    agree(
        THEOREM1,
        |t, v| set(t, Some("theorem1"), "s_max", v, &[]),
        Spec::with_s_max,
        &[10.0, 100.0, 0.0, 1e9],
    );
    agree(
        MIN_BOUND,
        |t, v| set(t, Some("min_bound"), "s_max", v, &[]),
        Spec::with_s_max,
        &[10.0, 100.0, -3.0],
    );
    // A min-bound spec without [min_bound] gets its budget from the setter as from the table.
    let no_budget = MIN_BOUND.replace("[min_bound]\ns_max = 40.0\n", "");
    agree(
        &no_budget,
        |t, v| set(t, Some("min_bound"), "s_max", v, &[]),
        Spec::with_s_max,
        &[25.0],
    );
    let e = parsed(THEOREM2).with_s_max(10.0).unwrap_err();
    assert_eq!(
        e.to_string(),
        "grid.design.toml: `method` = \"theorem2\": an s_max grid needs a gain budget: method \
         theorem1 or min-bound"
    );
}

#[test]
fn with_control_period_default_sets_it_only_when_absent() {
    for text in [THEOREM1, THEOREM2, MIN_BOUND] {
        agree(
            text,
            |t, v| {
                if !t.contains_key("control_period") {
                    set(t, None, "control_period", v, &[]);
                }
            },
            Spec::with_control_period_default,
            &[0.01, 0.05, 0.0, 2.0],
        );
    }
    assert_eq!(
        parsed(THEOREM2)
            .with_control_period_default(0.01)
            .unwrap()
            .control_period,
        Some(0.02)
    );
}

#[test]
fn setters_compose_as_the_edits_do() {
    let spec = parsed(THEOREM2)
        .with_b(12.0)
        .and_then(|s| s.with_alpha(0.2))
        .and_then(|s| s.with_control_period_default(0.01))
        .unwrap();
    let mut t = table(THEOREM2);
    set(
        &mut t,
        Some("theorem2"),
        "b",
        12.0,
        &["b_from", "b_to", "b_points"],
    );
    set(&mut t, None, "alpha", 0.2, &[]);
    assert_eq!(spec, Spec::from_table(&t, ORIGIN).unwrap());
}
