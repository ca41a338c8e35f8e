//! The scenario loader's tests: every key checked, every error naming file, key and value.

use super::*;

const MINIMAL: &str = r#"
seed = 1
duration = 2.0
[reference]
kind = "ramp"
start = [0.0, 0.0]
velocity = [0.04, 0.04]
[certify]
method = "theorem1"
alpha = 0.8
rho = 0.04
lambda = 1.0
eps0 = 1e-3
[[robots]]
name = "leader"
x = 0.0
y = 0.0
theta = 0.785
v = 0.05
K = [[-1.0, 0.0, -2.0, 0.0], [0.0, -1.0, 0.0, -2.0]]
[[robots]]
name = "f"
leader = "leader"
x = -0.4
y = 0.0
theta = 0.785
v = 0.05
K = [[-1.0, 0.0, -2.0, 0.0], [0.0, -1.0, 0.0, -2.0]]
d0 = [-0.4, 0.0]
body = { accel_limit = 0.5 }
"#;

fn load(text: &str) -> Result<Scenario, SimError> {
    Scenario::from_toml_str(text, "test.toml", Path::new("."))
}

#[test]
fn minimal_scenario_loads_with_derived_limits() {
    let s = load(MINIMAL).unwrap();
    assert_eq!(s.steps(), 200);
    assert_eq!(s.substeps(), 10);
    let leader = &s.robots[0];
    // The leader's u_max is its follower's rho, and its torque gives exactly rho.
    assert_eq!(leader.params.u_max, 0.04);
    assert_eq!(leader.torque.accel_limit, 0.04);
    let (b, t) = (leader.body, leader.torque);
    assert_eq!(b.tau_max, Some(t.tau_max));
    assert!((2.0 * t.tau_max / (b.mass * b.wheel_radius) - 0.04).abs() < 1e-15);
    assert_eq!(s.robots[1].leader, Some(0));
    assert_eq!(s.robots[1].params.df, [-0.4, 0.0]);
    assert_eq!(
        s.robots[1].certify.as_ref().unwrap().control_period,
        Some(0.01)
    );
}

fn expect_err(text: &str, needles: &[&str]) {
    let e = load(text).expect_err("must fail").to_string();
    assert!(e.starts_with("test.toml"), "{e}");
    for n in needles {
        assert!(e.contains(n), "`{n}` not in: {e}");
    }
}

#[test]
fn bad_values_name_file_key_and_value() {
    expect_err(
        &MINIMAL.replace("duration = 2.0", "duration = -2.0"),
        &["`duration`", "-2"],
    );
    expect_err(
        &MINIMAL.replace("kind = \"ramp\"", "kind = \"spiral\""),
        &[
            "kind = \"spiral\"",
            "unknown variant",
            "circle",
            "waypoints",
        ],
    );
    // A key the kind does not use, a missing key, a channel's unknown kind and key.
    expect_err(
        &MINIMAL.replace("kind = \"ramp\"", "kind = \"ramp\"\nradius = 2.0"),
        &["[reference]", "unknown field `radius`", "start", "velocity"],
    );
    expect_err(
        &MINIMAL.replace("velocity = [0.04, 0.04]\n", ""),
        &["[reference]", "missing field `velocity`"],
    );
    let noisy = |n: &str| {
        MINIMAL.replace(
            "body = { accel_limit = 0.5 }",
            &format!("body = {{ accel_limit = 0.5 }}\nnoise = {{ pos = {n} }}"),
        )
    };
    expect_err(
        &noisy("{ kind = \"laplace\", bound = 1e-3 }"),
        &["noise", "laplace", "uniform", "gaussian"],
    );
    expect_err(
        &noisy("{ kind = \"symmetric\", bound = 1e-3, lo = 0.0 }"),
        &["noise", "unknown field `lo`", "bound"],
    );
    expect_err(
        &noisy("{ kind = \"uniform\", lo = 1e-3, hi = 0.0 }"),
        &["`robots[1].noise.pos.hi`", "0", "lo = 0.001"],
    );
    expect_err(
        &MINIMAL.replace("leader = \"leader\"", "leader = \"nobody\""),
        &["`robots[1].leader`", "\"nobody\""],
    );
    expect_err(
        &MINIMAL.replace("[0.0, -1.0, 0.0, -2.0]]\nd0", "[0.0, -1.0, 0.0]]\nd0"),
        &["`robots[1].K`"],
    );
    expect_err(
        &MINIMAL.replace("accel_limit = 0.5", "accel_limit = 0.5, tau_max = 1.0"),
        &["`robots[1].body.tau_max`"],
    );
    expect_err(
        &MINIMAL.replace("name = \"leader\"\n", "name = \"leader\"\nu_max = 0.1\n"),
        &["`robots[0].u_max`", "0.1", "rho = 0.04"],
    );
    expect_err(
        &MINIMAL.replace("rho = 0.04", "rho = -0.04"),
        &["`certify`", "rho", "-0.04"],
    );
    expect_err(
        &MINIMAL
            .replace("control_period", "x")
            .replace("duration = 2.0", "duration = 2.0\ncontrol_period = 0.0105"),
        &["`control_period`", "0.0105", "whole multiple"],
    );
}

#[test]
fn non_physical_magnitudes_are_refused_naming_the_limit() {
    expect_err(
        &MINIMAL.replace("x = -0.4", "x = 1e308"),
        &["`robots[1].x`", "1e308", "1e6 m"],
    );
    expect_err(
        &MINIMAL.replace("velocity = [0.04, 0.04]", "velocity = [0.04, -2e3]"),
        &["`reference.velocity[1]`", "-2000", "1e3 m/s"],
    );
    expect_err(
        &MINIMAL.replace("d0 = [-0.4, 0.0]", "d0 = [-0.4, 2e6]"),
        &["`robots[1].d0[1]`", "2000000"],
    );
    expect_err(
        &MINIMAL.replace("duration = 2.0", "duration = 1e7"),
        &["`duration`", "1e8 control periods"],
    );
    // At the limits, a scenario loads.
    assert!(load(&MINIMAL.replace("x = -0.4", "x = -1e6")).is_ok());
}

#[test]
fn unknown_keys_and_uncertified_noise_are_refused() {
    expect_err(&MINIMAL.replace("seed = 1", "seed = 1\nsed = 2"), &["sed"]);
    expect_err(
        &MINIMAL.replace(
            "body = { accel_limit = 0.5 }",
            "body = { accel_limit = 0.5 }\nnoise = { pos = { kind = \"symmetric\", bound = 1e-3 } }",
        ),
        &["`robots[1].noise`", "theorem2"],
    );
    let noisy = MINIMAL
        .replace("method = \"theorem1\"", "method = \"theorem2\"\ntheorem2 = { b = 20.0 }\nnoise = { pos_bound = 8e-4, vel_bound = 1e-3, convention = \"norm2\" }")
        .replace(
            "body = { accel_limit = 0.5 }",
            "body = { accel_limit = 0.5 }\nnoise = { pos = { kind = \"uniform\", lo = 0.0, hi = 9e-4 } }",
        );
    expect_err(&noisy, &["`robots[1].noise.pos`", "9"]);
    assert!(load(&noisy.replace("hi = 9e-4", "hi = 8e-4")).is_ok());
    // The corner rule (the designer's): a constant error (1.1e-3, 0) has ||delta_p||^2 =
    // 1.21e-6 within Delta_ep = 2 (8e-4)^2 = 1.28e-6, so it is certified. The rule this
    // replaced, 2 max|component|^2 <= Delta, refused it (2.42e-6): it took the larger
    // component for both, which only a box symmetric in x and y justifies.
    let constant = |v: &str| {
        noisy.replace(
            "noise = { pos = { kind = \"uniform\", lo = 0.0, hi = 9e-4 } }",
            &format!("noise = {{ pos = {{ kind = \"constant\", value = {v} }} }}"),
        )
    };
    assert!(load(&constant("[1.1e-3, 0.0]")).is_ok());
    expect_err(
        &constant("[1.1e-3, 5e-4]"),
        &["`robots[1].noise.pos`", "0.0011"],
    );
}

#[test]
fn gains_come_from_a_designer_result_relative_to_the_scenario() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().to_path_buf();
    std::fs::write(
        dir.join("g.json"),
        r#"{"method": "theorem1", "K": [[-3.0, 0.0, -4.0, 0.0], [0.0, -3.0, 0.0, -4.0]]}"#,
    )
    .unwrap();
    let text = MINIMAL.replacen(
        "K = [[-1.0, 0.0, -2.0, 0.0], [0.0, -1.0, 0.0, -2.0]]\nd0",
        "gains = \"g.json\"\nd0",
        1,
    );
    let s = Scenario::from_toml_str(&text, "test.toml", &dir).unwrap();
    assert_eq!(s.robots[1].params.k[1][3], -4.0);
    assert_eq!(
        s.named_files,
        [NamedFile {
            key: "robots[1].gains".into(),
            given: "g.json".into(),
            kind: FileKind::Gains
        }]
    );
    // The content hash covers the gains file: the same gains written with one more space
    // is another input (a sweep's shards must have read the same bytes), the same bytes
    // read again the same one.
    let again = Scenario::from_toml_str(&text, "test.toml", &dir).unwrap();
    assert_eq!(again.content_sha256, s.content_sha256);
    assert_eq!(s.content_sha256.len(), 64, "{}", s.content_sha256);
    std::fs::write(
        dir.join("g.json"),
        r#"{"method": "theorem1", "K": [[-3.0, 0.0, -4.0, 0.0], [0.0, -3.0, 0.0, -4.0]] }"#,
    )
    .unwrap();
    let spaced = Scenario::from_toml_str(&text, "test.toml", &dir).unwrap();
    assert_eq!(spaced.robots[1].params.k, s.robots[1].params.k);
    assert_ne!(spaced.content_sha256, s.content_sha256);
    std::fs::write(dir.join("g.json"), r#"{"K": [[1.0]]}"#).unwrap();
    let e = Scenario::from_toml_str(&text, "test.toml", &dir)
        .unwrap_err()
        .to_string();
    assert!(e.contains("`robots[1].gains (g.json).K`"), "{e}");
    let e = Scenario::from_toml_str(&text, "test.toml", Path::new("/nonexistent"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`robots[1].gains`") && e.contains("cannot read"),
        "{e}"
    );
}

#[test]
fn certify_may_name_a_design_spec_relative_to_the_scenario() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().to_path_buf();
    let keys = "method = \"theorem1\"\nalpha = 0.8\nrho = 0.04\nlambda = 1.0\neps0 = 1e-3\n";
    let spec = |period: &str| format!("description = \"f\"\n{keys}control_period = {period}\n");
    std::fs::write(dir.join("f.design.toml"), spec("0.01")).unwrap();
    let inline = load(MINIMAL).unwrap();
    let without = MINIMAL.replace(&format!("[certify]\n{keys}"), "");
    assert_ne!(without, MINIMAL);
    let load_in = |text: &str| Scenario::from_toml_str(text, "test.toml", &dir);
    // The scenario's certify as a path: the same spec as the inline keys.
    let top = without.replacen(
        "duration = 2.0\n",
        "duration = 2.0\ncertify = \"f.design.toml\"\n",
        1,
    );
    let by_path = load_in(&top).unwrap();
    let (a, b) = (
        inline.robots[1].certify.as_ref().unwrap(),
        by_path.robots[1].certify.as_ref().unwrap(),
    );
    assert_eq!(
        (a.method(), a.alpha, a.rho, a.eps0),
        (b.method(), b.alpha, b.rho, b.eps0)
    );
    assert_eq!(
        (a.control_period, b.control_period),
        (Some(0.01), Some(0.01))
    );
    assert!(b.origin.contains("f.design.toml"), "{}", b.origin);
    // A robot's own spec file, with no [certify] in the scenario.
    let own = without.replacen(
        "d0 = [-0.4, 0.0]",
        "d0 = [-0.4, 0.0]\ncertify = \"f.design.toml\"",
        1,
    );
    let s = load_in(&own).unwrap();
    assert_eq!(s.robots[1].certify.as_ref().unwrap().rho, 0.04);
    // Both are named files (as written, with their keys); inline keys are none.
    let spec_named = |key: &str| NamedFile {
        key: key.into(),
        given: "f.design.toml".into(),
        kind: FileKind::DesignSpec,
    };
    assert_eq!(by_path.named_files, [spec_named("certify")]);
    assert_eq!(s.named_files, [spec_named("robots[1].certify")]);
    assert!(inline.named_files.is_empty());
    // The content hash covers the spec file.
    std::fs::write(dir.join("f.design.toml"), spec("0.01") + "# edited\n").unwrap();
    assert_ne!(
        load_in(&top).unwrap().content_sha256,
        by_path.content_sha256
    );
    // Another period than the scenario's is refused, naming both.
    std::fs::write(dir.join("f.design.toml"), spec("0.02")).unwrap();
    let e = load_in(&top).unwrap_err().to_string();
    assert!(
        e.starts_with("test.toml: `certify` = \"f.design.toml\": the spec's control_period = 0.02 s differs from the scenario's control_period = 0.01 s"),
        "{e}"
    );
    let e = load_in(&own).unwrap_err().to_string();
    assert!(e.contains("`robots[1].certify` = \"f.design.toml\""), "{e}");
    // A missing file, a folder and a number are named.
    let e = load_in(&top.replace("f.design.toml", "nope.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`certify` = \"nope.toml\"") && e.contains("nope.toml"),
        "{e}"
    );
    let e = load_in(&top.replace("f.design.toml", "."))
        .unwrap_err()
        .to_string();
    assert!(e.contains("regular file"), "{e}");
    let e = load_in(&top.replace("\"f.design.toml\"", "3"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`certify` = 3: must be a table of designer keys or the path"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn leader_without_followers_needs_a_limit() {
    let text = MINIMAL.replace("body = { accel_limit = 0.5 }", "");
    expect_err(&text, &["`robots[1].body.accel_limit`", "(absent)"]);
}
