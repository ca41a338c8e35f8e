//! The `designer` command line's FMU export (`export-fmu`) and worst-case report (`worst-case`).

mod cli_support;

use cli_support::{designer, json, model, scratch};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The packed FMU the export copies (formation-testkit's one lookup; `make fmu` builds it).
fn base_fmu() -> PathBuf {
    formation_testkit::follower_fmu().to_path_buf()
}

/// The start value of variable `name` in a modelDescription.xml.
fn xml_start(xml: &str, name: &str) -> f64 {
    let at = xml
        .find(&format!("name=\"{name}\""))
        .unwrap_or_else(|| panic!("no {name}"));
    let rest = &xml[at..];
    let s = rest.find("start=\"").unwrap() + 7;
    rest[s..s + rest[s..].find('"').unwrap()].parse().unwrap()
}

/// The value of `name` in the start-value resource's `name = value` lines.
fn resource_start(text: &str, name: &str) -> f64 {
    text.lines()
        .find_map(|l| l.strip_prefix(&format!("{name} = ")))
        .unwrap_or_else(|| panic!("no {name} in the start values"))
        .parse()
        .unwrap()
}

fn entry(fmu: &Path, name: &str) -> String {
    String::from_utf8(follower_model::pack::read_entry(fmu, name).unwrap()).unwrap()
}

#[test]
fn export_fmu_writes_the_whole_certified_design_as_start_values() {
    let spec = model("example2_body.design.toml");
    let gains = scratch("export-gains.json");
    let out = designer(&["design", &spec, "-o", gains.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let fmu_path = scratch("exported.fmu");
    let base = base_fmu();
    let out = designer(&[
        "export-fmu",
        gains.to_str().unwrap(),
        "--spec",
        &spec,
        "-o",
        fmu_path.to_str().unwrap(),
        "--base",
        base.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let designed: Value = serde_json::from_str(&std::fs::read_to_string(&gains).unwrap()).unwrap();
    let xml = entry(&fmu_path, "modelDescription.xml");
    let res = entry(&fmu_path, "resources/start-values.txt");
    let sampled = designed["sampled"]["e_p_sampled"].as_f64().unwrap();
    // The spec's body: tau_max 0.6 N m, mass 1 kg, wheel radius 0.03 m (the default body):
    // a_max = 2 * 0.6 / (1 * 0.03) = 40 m/s2; omega_max and v_min are the default body's.
    let want = [
        ("K[1,1]", designed["K"][0][0].as_f64().unwrap()),
        ("K[2,4]", designed["K"][1][3].as_f64().unwrap()),
        ("a_max", 40.0),
        ("h", 0.01),
        ("speed_min", 0.6),
        ("speed_max", 1.0),
        ("e_p_bound", sampled),
        // The corner of the box |n_p,i| <= 8e-4 m: 8e-4 sqrt(2).
        ("noise_p", 8e-4 * 2f64.sqrt()),
    ];
    for (name, value) in want {
        assert!(
            (xml_start(&xml, name) - value).abs() <= 1e-12 * value.abs(),
            "{name} in the XML"
        );
        assert!(
            (resource_start(&res, name) - value).abs() <= 1e-12 * value.abs(),
            "{name} in the start values"
        );
    }
    assert!(
        xml.contains(r#"<DefaultExperiment startTime="0.0" stopTime="60.0" stepSize="0.01"/>"#)
    );
    assert!(!xml.contains("NOT CERTIFIED"));
    let doc = entry(&fmu_path, "documentation/index.html");
    assert!(doc.contains("<b>certified</b>"), "{doc}");
    assert!(doc.contains(&format!("{sampled:.6e}")) && doc.contains("every limit holds"));
    assert!(doc.contains("example2_body.design.toml"));
    let hash = doc
        .split("sha256 of the certificate's JSON): <code>")
        .nth(1)
        .unwrap();
    assert!(hash[..64].chars().all(|c| c.is_ascii_hexdigit()), "{hash}");
}

#[test]
fn export_fmu_refuses_a_k_that_does_not_certify_unless_uncertified() {
    let spec = model("example2_body.design.toml");
    let base = base_fmu();
    let unstable = scratch("unstable.json");
    // u = +e: the closed loop is unstable.
    std::fs::write(&unstable, r#"{"K": [[1, 0, 1, 0], [0, 1, 0, 1]]}"#).unwrap();
    let fmu_path = scratch("refused.fmu");
    let args = |extra: &[&'static str]| {
        let mut a: Vec<String> = [
            "export-fmu",
            unstable.to_str().unwrap(),
            "--spec",
            &spec,
            "-o",
            fmu_path.to_str().unwrap(),
            "--base",
            base.to_str().unwrap(),
        ]
        .map(String::from)
        .to_vec();
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let run = |a: Vec<String>| designer(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let out = run(args(&[]));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("refusing to export") && err.contains("not Hurwitz"),
        "{err}"
    );
    assert!(!fmu_path.exists(), "nothing written");
    let out = run(args(&["--uncertified"]));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let xml = entry(&fmu_path, "modelDescription.xml");
    assert!(
        xml.contains("NOT CERTIFIED: K was exported with --uncertified"),
        "{xml}"
    );
    assert_eq!(xml_start(&xml, "K[1,1]"), 1.0);
    // No envelope for a K without a certificate; the spec's limits still apply.
    assert_eq!(xml_start(&xml, "e_p_bound"), 0.0);
    assert_eq!(xml_start(&xml, "a_max"), 40.0);
    let doc = entry(&fmu_path, "documentation/index.html");
    assert!(doc.contains("<b>NOT certified</b> (exported with --uncertified)"));
    // K = 1e308 is refused by the gain's range before any certification.
    let huge = scratch("huge.json");
    std::fs::write(&huge, r#"{"K": [[1e308, 0, 1, 0], [0, 1, 0, 1]]}"#).unwrap();
    let out = designer(&[
        "export-fmu",
        huge.to_str().unwrap(),
        "--spec",
        &spec,
        "-o",
        "never.fmu",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("1e308"), "{err}");
    // Without a spec there is no certificate to check.
    let out = designer(&["export-fmu", unstable.to_str().unwrap(), "-o", "never.fmu"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("--spec SPEC") && err.contains("--uncertified"),
        "{err}"
    );
}

#[test]
fn worst_case_reports_the_peak_beside_the_certified_bound() {
    let gains = scratch("k2.json");
    std::fs::write(
        &gains,
        r#"{"K": [[-8.6539, 0, -6.1034, 0], [0, -8.6539, 0, -6.1034]]}"#,
    )
    .unwrap();
    let args = [
        "worst-case",
        &model("example2.design.toml"),
        "--gains",
        gains.to_str().unwrap(),
        "--box",
        "0,8e-4,0,1e-3",
    ];
    let v = json(&designer(&args));
    // docs/paper.md: constant extreme noise attains 2.13e-3 m for K2 (noise alone).
    let noise_only = v["worst_case"]["noise_only"].as_f64().unwrap();
    assert!((noise_only - 2.13e-3).abs() < 1e-5, "{noise_only}");
    let ratio = v["tightness_ratio"].as_f64().unwrap();
    let total = v["worst_case"]["total"].as_f64().unwrap();
    assert!((ratio - total / v["certified_bound"].as_f64().unwrap()).abs() < 1e-12);
    assert!(
        ratio < 1.0,
        "a ratio above 1 would contradict the certificate: {ratio}"
    );
    let out = designer(&[
        "worst-case",
        &model("example2.design.toml"),
        "--gains",
        gains.to_str().unwrap(),
        "--box",
        "1,0,0,1",
    ]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn worst_case_without_a_certificate_still_reports_the_worst_case() {
    // Example 1's gains under Example 2's spec: they do not certify at b = 20 (b_K is about 24.5),
    // so the report has the worst case and says why the bound is missing, and exits 0.
    let gains = scratch("k1-for-worst.json");
    let out = designer(&[
        "design",
        &model("example1.design.toml"),
        "-o",
        gains.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let v = json(&designer(&[
        "worst-case",
        &model("example2.design.toml"),
        "--gains",
        gains.to_str().unwrap(),
        "--box",
        "0,8e-4,0,1e-3",
    ]));
    assert!(v["worst_case"]["total"].as_f64().unwrap() > 0.0);
    assert!(v["certified_bound"].is_null() && v["tightness_ratio"].is_null());
    let why = v["certificate_missing"].as_str().unwrap();
    assert!(
        why.contains("does not certify at b = 20") && why.contains("b_K"),
        "{why}"
    );
    // certify itself fails with the same reason, exit 1, never an iteration count.
    let out = designer(&[
        "certify",
        &model("example2.design.toml"),
        "--gains",
        gains.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("LMI (29) infeasible") && !err.contains("iteration"),
        "{err}"
    );
}
