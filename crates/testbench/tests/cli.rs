//! The `testbench` binary: what `testbench run` writes, how it reports bad input (exit code 2
//! for a usage error, 1 for a failed job), `--help` / `--version` on every subcommand, and
//! failed commands leaving no partial output.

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
    // The contract of summary.json (docs/testbench.md): these keys, with these types.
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
        common::assert_png(&out.join(png));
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
    assert_eq!(st.status.code(), Some(1), "a bad scenario is a failed job");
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
    assert_eq!(st.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&st.stderr).contains("/nonexistent/F.fmu"));
}

const SUBCOMMANDS: [&str; 7] = [
    "run",
    "bench",
    "sweep",
    "merge",
    "worst",
    "sweep-gains",
    "platoon",
];

#[test]
fn help_and_version_on_every_subcommand() {
    let version = env!("CARGO_PKG_VERSION");
    let st = testbench().arg("--version").output().unwrap();
    assert!(st.status.success());
    assert_eq!(
        String::from_utf8_lossy(&st.stdout).trim(),
        format!("testbench {version}")
    );
    let st = testbench().arg("--help").output().unwrap();
    let top = String::from_utf8_lossy(&st.stdout);
    assert!(st.status.success(), "{top}");
    for cmd in SUBCOMMANDS {
        assert!(top.contains(cmd), "testbench --help lists {cmd}: {top}");
        let st = testbench().args([cmd, "--help"]).output().unwrap();
        let help = String::from_utf8_lossy(&st.stdout);
        assert!(st.status.success(), "{cmd} --help: {help}");
        assert!(
            help.contains(&format!("Usage: testbench {cmd}")) && help.contains("--version"),
            "{cmd} --help: {help}"
        );
        let st = testbench().args([cmd, "--version"]).output().unwrap();
        assert!(st.status.success(), "{cmd} --version");
        assert!(String::from_utf8_lossy(&st.stdout).contains(version));
    }
}

#[test]
fn usage_errors_exit_2_and_a_repeated_flag_is_one() {
    let sc = common::root().join("models/example2.toml");
    for bad in [
        vec!["run"],                                                        // no SCENARIO
        vec!["run", "x.toml", "--frobnicate"],                              // unknown flag
        vec!["run", "x.toml", "--controller", "pid"],                       // not fmi or law
        vec!["run", "x.toml", "--out", "a", "--out", "b"], // a single-value flag repeated
        vec!["bench", "--sizes", "3,x"],                   // not a count
        vec!["platoon", "x.toml", "--noise-pos", "1e-3:0"], // LO > HI
        vec!["sweep-gains", "x.toml", "--grid", "b=1:2:3", "--seeds", "1"], // no --design
        vec!["nonsense"],
    ] {
        let st = testbench().args(&bad).output().unwrap();
        assert_eq!(st.status.code(), Some(2), "{bad:?}");
        assert!(!st.stderr.is_empty(), "{bad:?} says why");
    }
    let st = testbench()
        .arg("run")
        .arg(&sc)
        .args(["--plant", "unicycle", "--plant", "rapier"])
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&st.stderr).contains("--plant"));
}

/// The names in `dir` (empty if it does not exist).
fn listing(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
fn failed_commands_leave_no_partial_output() {
    let dir = common::scratch("cli-failed");
    let sc = common::root().join("models/example2.toml");
    let platoon = common::root().join("models/platoon.toml");
    let missing = dir.join("missing.fmu");
    let gains = dir.join("gains.json");
    std::fs::write(
        &gains,
        r#"{"K": [[-8.6539, 0.0, -6.1034, 0.0], [0.0, -8.6539, 0.0, -6.1034]]}"#,
    )
    .unwrap();
    let out = dir.join("D");
    let cases: Vec<Vec<std::ffi::OsString>> = vec![
        vec!["run".into(), sc.clone().into()],
        // worst writes its noise file first, then the run through the missing FMU fails.
        vec!["worst".into(), sc.clone().into()],
        vec![
            "sweep".into(),
            sc.clone().into(),
            "--seeds".into(),
            "2".into(),
        ],
        vec![
            "sweep-gains".into(),
            sc.clone().into(),
            "--gains".into(),
            gains.clone().into(),
            "--seeds".into(),
            "1".into(),
        ],
        vec![
            "platoon".into(),
            platoon.into(),
            "--seeds".into(),
            "1".into(),
        ],
    ];
    for mut c in cases {
        c.extend([
            "--fmu".into(),
            missing.clone().into(),
            "--out".into(),
            out.clone().into(),
        ]);
        let st = testbench().args(&c).output().unwrap();
        assert_eq!(st.status.code(), Some(1), "{c:?}");
        assert!(
            String::from_utf8_lossy(&st.stderr).contains("missing.fmu"),
            "{c:?}: {}",
            String::from_utf8_lossy(&st.stderr)
        );
        assert!(!out.exists(), "{c:?} created {}", out.display());
        assert_eq!(
            listing(&dir),
            ["gains.json"],
            "{c:?} left a temporary folder"
        );
    }
    let st = testbench()
        .arg("merge")
        .arg(dir.join("no-shard"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(1));
    assert!(!out.exists());
    assert_eq!(listing(&dir), ["gains.json"]);
}

#[test]
fn a_no_plots_rerun_leaves_no_stale_png_or_report() {
    let out = common::scratch("cli-rerun").join("run");
    let sc = common::root().join("models/example2.toml");
    let run = |extra: &[&str]| {
        let st = testbench()
            .arg("run")
            .arg(&sc)
            .args(["--controller", "law", "--plant", "unicycle", "--out"])
            .arg(&out)
            .args(extra)
            .output()
            .unwrap();
        assert!(
            st.status.success(),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
    };
    run(&[]);
    assert!(listing(&out).iter().any(|f| f.ends_with(".png")));
    assert!(out.join("report.html").is_file());
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    run(&["--no-plots"]);
    assert_eq!(
        listing(&out),
        ["notes.txt", "summary.json", "trajectory.csv"],
        "the re-run's files, and what the testbench does not own"
    );
    assert_eq!(
        listing(out.parent().unwrap()),
        ["run"],
        "no temporary folder left"
    );
}

#[test]
fn every_reference_tracking_robot_is_in_the_summary_and_the_report() {
    // Example 2 with a second robot tracking the reference (1 m to the side), which follower2
    // now follows: two leaders, each with a follower certified for rho = 0.04.
    let dir = common::scratch("cli-two-leaders");
    let text = std::fs::read_to_string(common::root().join("models/example2.toml"))
        .unwrap()
        .replacen("leader = \"leader\"", "leader = \"LEADER\"", 2)
        .replacen("leader = \"LEADER\"", "leader = \"leader\"", 1)
        .replace("leader = \"LEADER\"", "leader = \"second\"")
        + r#"
[[robots]]
name = "second"
x = 1.0
y = 0.0
theta = 0.7853981633974483
v = 0.05656854249492381
K = [[-8.6539, 0.0, -6.1034, 0.0], [0.0, -8.6539, 0.0, -6.1034]]
"#;
    let path = dir.join("two_leaders.toml");
    std::fs::write(&path, text).unwrap();
    let out = dir.join("out");
    let st = testbench()
        .arg("run")
        .arg(&path)
        .args(["--controller", "law", "--plant", "unicycle", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let leaders = summary["leaders"].as_array().expect("leaders[]");
    let names: Vec<&str> = leaders
        .iter()
        .map(|l| l["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["leader", "second"]);
    assert_eq!(summary["leader"], leaders[0], "`leader` stays the first");
    for l in leaders {
        assert_eq!(l["rho"], 0.04, "{l}");
        assert!(
            l["max_accel"].is_number() && l["within"].is_boolean(),
            "{l}"
        );
    }
    let followers: Vec<(&str, &str)> = summary["followers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| (f["name"].as_str().unwrap(), f["leader"].as_str().unwrap()))
        .collect();
    assert_eq!(
        followers,
        [("follower1", "leader"), ("follower2", "second")]
    );
    let report = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        report.contains("Leader <b>leader</b>") && report.contains("Leader <b>second</b>"),
        "report.html shows both leaders"
    );
    let stdout = String::from_utf8_lossy(&st.stdout);
    assert!(stdout.contains("leader second"), "{stdout}");
}
