//! The `testbench` binary: what `testbench run` writes, and how it reports bad input.

mod common;

use std::process::Command;

fn testbench() -> Command {
    Command::new(env!("CARGO_BIN_EXE_testbench"))
}

#[test]
fn run_writes_trajectory_summary_plots_and_report() {
    let out = common::scratch("cli-run").join("example2");
    let st = testbench()
        .arg("run")
        .arg(common::root().join("models/example2.toml"))
        .arg("--fmu")
        .arg(common::fmu())
        .arg("--out")
        .arg(&out)
        .output()
        .expect("run testbench");
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let stdout = String::from_utf8_lossy(&st.stdout);
    assert!(
        stdout.contains("follower1") && stdout.contains("holds"),
        "{stdout}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    // The contract of summary.json (issue 4): these keys, with these types.
    for f in summary["followers"].as_array().unwrap() {
        for key in ["e_p_ss", "e_v_ss", "bound", "saturated_fraction"] {
            assert!(f[key].is_number(), "followers[].{key}: {}", f[key]);
        }
        assert!(f["name"].is_string() && f["holds"].is_boolean());
    }
    assert!(summary["leader"]["max_accel"].is_number());
    assert_eq!(summary["leader"]["rho"], 0.04);
    assert!(summary["collisions"].is_array());
    assert!(summary["min_distance"].is_number());
    assert!(summary["real_time_factor"].as_f64().unwrap() > 1.0);
    let report = std::fs::read_to_string(out.join("report.html")).unwrap();
    for png in [
        "paths.png",
        "follower1_relative_position.png",
        "follower1_velocity_error.png",
        "follower2_error_norm.png",
    ] {
        let bytes = std::fs::read(out.join(png)).unwrap_or_else(|e| panic!("{png}: {e}"));
        assert_eq!(&bytes[1..4], b"PNG", "{png}");
        assert!(bytes.len() > 10_000, "{png} is nearly empty");
        assert!(report.contains(png), "report.html does not show {png}");
    }
    assert!(
        report.contains("9.11") && report.contains("8.1000e-3"),
        "bound and paper's bound"
    );
    // One row per control step and robot, plus the header.
    let lines = std::fs::read_to_string(out.join("trajectory.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(lines, 1 + 6000 * 3);
}

#[test]
fn bad_scenario_is_reported_with_file_key_and_value() {
    let dir = common::scratch("cli-bad");
    let path = dir.join("bad.toml");
    let text = std::fs::read_to_string(common::root().join("models/example1.toml"))
        .unwrap()
        .replace("mass = 1.0", "mass = -1.0");
    std::fs::write(&path, text).unwrap();
    let st = testbench().arg("run").arg(&path).output().unwrap();
    assert_eq!(st.status.code(), Some(2));
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(
        err.contains("bad.toml") && err.contains("body.mass") && err.contains("-1"),
        "{err}"
    );
    let st = testbench()
        .args(["run", "models/none.toml"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&st.stderr).contains("models/none.toml"));
    let st = testbench()
        .arg("run")
        .arg(common::root().join("models/example1.toml"))
        .args(["--fmu", "/nonexistent/F.fmu", "--no-plots", "--out"])
        .arg(dir.join("x"))
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&st.stderr).contains("/nonexistent/F.fmu"));
}
