//! The `designer` command line and its file contract (other tools rely on the JSON keys); the
//! FMU export and the worst-case report are in cli_export.rs.

mod cli_support;

use cli_support::{designer, json, model, scratch};
use serde_json::Value;
use std::path::Path;
use std::process::Command;

#[test]
fn design_writes_the_contract_keys() {
    let v = json(&designer(&["design", &model("example2.design.toml")]));
    for key in [
        "K",
        "R",
        "S",
        "delta",
        "xi",
        "bounds",
        "certificate",
        "closed_loop_eigenvalues",
        "solver",
    ] {
        assert!(v.get(key).is_some(), "result has no `{key}`");
    }
    assert_eq!(v["K"].as_array().unwrap().len(), 2);
    assert_eq!(v["K"][0].as_array().unwrap().len(), 4);
    assert!(v["bounds"]["e_p_bar"].as_f64().unwrap() > 0.0);
    assert!(v["bounds"]["e_v_bar"].as_f64().unwrap() > 0.0);
    assert_eq!(v["bounds"]["b"].as_f64().unwrap(), 20.0);
    assert_eq!(v["certificate"]["ok"], Value::Bool(true));
    assert_eq!(v["certified"], Value::Bool(true));
    for key in ["status", "iterations", "milliseconds"] {
        assert!(v["solver"].get(key).is_some(), "solver has no `{key}`");
    }
    let v1 = json(&designer(&["design", &model("example1.design.toml")]));
    assert!(v1["bounds"]["r"].as_f64().unwrap() > 0.0);
}

#[test]
fn design_to_a_file_then_certify_its_gains() {
    let gains = scratch("gains.json");
    let out = designer(&[
        "design",
        &model("example2.design.toml"),
        "-o",
        gains.to_str().unwrap(),
    ]);
    assert!(out.status.success() && out.stdout.is_empty());
    let designed: Value = serde_json::from_str(&std::fs::read_to_string(&gains).unwrap()).unwrap();
    let cert = json(&designer(&[
        "certify",
        &model("example2.design.toml"),
        "--gains",
        gains.to_str().unwrap(),
    ]));
    assert_eq!(cert["method"], "certify-theorem2");
    assert_eq!(cert["K"], designed["K"]);
    // Certifying re-optimises R for the same K (gamma1 = 1): never worse than the design's bound.
    let (c, d) = (
        cert["bounds"]["e_p_bar"].as_f64().unwrap(),
        designed["bounds"]["e_p_bar"].as_f64().unwrap(),
    );
    assert!(c <= d * (1.0 + 1e-4), "certified {c} > designed {d}");
}

#[test]
fn sweep_b_reports_every_point_and_the_minimum() {
    let v = json(&designer(&[
        "sweep-b",
        &model("example2.design.toml"),
        "--from",
        "1",
        "--to",
        "30",
        "--points",
        "30",
    ]));
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 30);
    assert!(points[0]["e_p_bar"].is_null() && points[0]["note"].is_string());
    let min = points
        .iter()
        .filter_map(|p| p["e_p_bar"].as_f64())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(v["e_p_bar_min"].as_f64().unwrap(), min);
}

#[test]
fn bad_gains_files_are_named() {
    let bad = scratch("bad.json");
    std::fs::write(&bad, r#"{"gains": [[1, 2]]}"#).unwrap();
    let out = designer(&[
        "certify",
        &model("example2.design.toml"),
        "--gains",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.json") && err.contains("no key `K`"),
        "{err}"
    );
    std::fs::write(&bad, r#"{"K": [[1, 2], [3]]}"#).unwrap();
    let out = designer(&[
        "certify",
        &model("example2.design.toml"),
        "--gains",
        bad.to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("same non-zero length"));
}

#[test]
fn usage_errors_exit_2_and_missing_files_are_named() {
    let out = designer(&["desing", "x.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unrecognized subcommand 'desing'"));
    let out = designer(&["certify", &model("example2.design.toml")]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--gains"));
    let out = designer(&["design", "no/such/spec.toml"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no/such/spec.toml") && err.contains("cannot read"),
        "{err}"
    );
}

/// Every subcommand and the options its `--help` must name.
const SUBCOMMANDS: [(&str, &[&str]); 6] = [
    ("design", &["<SPEC>", "--output"]),
    ("design-chain", &["<SPEC>", "--robots", "--output"]),
    ("certify", &["<SPEC>", "--gains", "--output"]),
    (
        "sweep-b",
        &["<SPEC>", "--from", "--to", "--points", "--output"],
    ),
    ("worst-case", &["<SPEC>", "--gains", "--box", "--output"]),
    (
        "export-fmu",
        &["<GAINS>", "--spec", "--uncertified", "--output", "--base"],
    ),
];

#[test]
fn help_and_version_on_the_binary_and_every_subcommand() {
    let version = format!("designer {}", env!("CARGO_PKG_VERSION"));
    for args in [vec!["--help"], vec!["help"], vec!["--version"], vec!["-V"]] {
        let out = designer(&args);
        assert_eq!(out.status.code(), Some(0), "designer {args:?}");
        let text = String::from_utf8_lossy(&out.stdout);
        if args[0].contains('V') || args[0] == "--version" {
            assert_eq!(text.trim(), version);
        } else {
            for (name, _) in SUBCOMMANDS {
                assert!(
                    text.contains(name),
                    "designer {args:?} lists `{name}`: {text}"
                );
            }
        }
    }
    for (name, options) in SUBCOMMANDS {
        // `--help` after a positional too: it used to be read as the value of an option.
        for args in [
            vec![name, "--help"],
            vec![name, "x.toml", "--help"],
            vec!["help", name],
        ] {
            let out = designer(&args);
            assert_eq!(out.status.code(), Some(0), "designer {args:?}: {out:?}");
            let text = String::from_utf8_lossy(&out.stdout);
            assert!(text.contains(&format!("Usage: designer {name}")), "{text}");
            for o in options {
                assert!(text.contains(o), "designer {args:?} names `{o}`: {text}");
            }
        }
        let out = designer(&[name, "--version"]);
        assert_eq!(out.status.code(), Some(0), "designer {name} --version");
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains(env!("CARGO_PKG_VERSION")), "{text}");
    }
}

#[test]
fn a_repeated_flag_is_a_usage_error() {
    let spec = model("example2.design.toml");
    for args in [
        vec!["certify", &spec, "--gains", "a.json", "--gains", "b.json"],
        vec!["design", &spec, "-o", "a.json", "--output", "b.json"],
        vec!["sweep-b", &spec, "--points", "3", "--points", "4"],
    ] {
        let out = designer(&args);
        assert_eq!(out.status.code(), Some(2), "designer {args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("cannot be used multiple times"), "{err}");
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn a_failed_job_exits_1_with_the_message_on_stderr() {
    let bad = scratch("alpha0.toml");
    std::fs::write(
        &bad,
        std::fs::read_to_string(model("example2.design.toml"))
            .unwrap()
            .replace("alpha = 0.8", "alpha = 0.0"),
    )
    .unwrap();
    let out = designer(&["design", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.starts_with("designer: error: ")
            && err.contains("alpha0.toml")
            && err.contains("`alpha` = 0"),
        "{err}"
    );
}

/// `--max-iter` overrides the spec's `[solver] max_iter`: 3 iterations are too few (exit 1, the
/// solver's status named), 0 is no iteration limit the designer takes (exit 2, usage).
#[test]
fn max_iter_flag_overrides_the_spec() {
    let out = designer(&["design", &model("example2.design.toml"), "--max-iter", "3"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("MaxIterations") && err.contains("max_iter = 3"),
        "{err}"
    );
    let out = designer(&["design", &model("example2.design.toml"), "--max-iter", "0"]);
    assert_eq!(out.status.code(), Some(2));
}

/// The ```sh block under `## The designer` in the top README.md, one command per line.
fn readme_designer_block() -> Vec<String> {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md"))
        .expect("read the top README.md");
    let section = readme
        .split("\n## The designer\n")
        .nth(1)
        .expect("README.md has a `## The designer` section");
    let block = section
        .split("```sh\n")
        .nth(1)
        .and_then(|b| b.split("\n```").next())
        .expect("`## The designer` has a ```sh block");
    block
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(str::to_string)
        .collect()
}

#[test]
fn the_readme_designer_block_runs_as_written() {
    let root = formation_testkit::root();
    // The README's export-fmu line needs the packed FMU (formation-testkit says what builds it).
    formation_testkit::follower_fmu();
    // The lines run in a temporary folder that reaches the repository's models/ and packed FMU
    // through symlinks, so their outputs (gains.json, MyFollower.fmu) land in the temporary folder.
    let dir = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink(root.join("models"), dir.path().join("models")).unwrap();
    std::fs::create_dir_all(dir.path().join("target")).unwrap();
    std::os::unix::fs::symlink(root.join("target/fmu"), dir.path().join("target/fmu")).unwrap();
    let lines = readme_designer_block();
    assert!(
        lines.len() >= 5,
        "the block has the designer's commands: {lines:?}"
    );
    for line in &lines {
        assert!(
            line.starts_with("target/release/designer "),
            "a README line that is not a designer command: {line}"
        );
        let command = line.replacen("target/release/designer", env!("CARGO_BIN_EXE_designer"), 1);
        let out = Command::new("sh")
            .arg("-c")
            .arg(&command)
            .current_dir(dir.path())
            .output()
            .expect("run sh");
        assert_eq!(
            out.status.code(),
            Some(0),
            "README line `{line}` failed:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    assert!(dir.path().join("gains.json").exists());
    assert!(dir.path().join("MyFollower.fmu").exists());
}

#[test]
fn design_chain_writes_one_link_per_follower_and_refuses_a_short_chain() {
    let spec = model("platoon_designed.design.toml");
    let out = designer(&["design-chain", &spec, "--robots", "3"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json(&out);
    let links = v["links"].as_array().unwrap();
    assert_eq!(links.len(), 2);
    // Link 2 assumes what link 1 must respect; the tail leads nobody.
    assert_eq!(links[1]["rho"], links[0]["u_max"]);
    assert!(links[1]["u_max"].is_null());
    assert_eq!(links[0]["result"]["actuators"]["holds"], true);
    // A chain of one is a flag value outside its range: a usage error naming the flag.
    let out = designer(&["design-chain", &spec, "--robots", "1"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("'--robots <N>'") && err.contains("[2, 1000]"),
        "{err}"
    );
}

/// A spec file: Example 2's with `from` replaced by `to`.
fn example2_with(name: &str, from: &str, to: &str) -> String {
    let path = scratch(name);
    let text = std::fs::read_to_string(model("example2.design.toml")).unwrap();
    assert!(text.contains(from), "test bug: `{from}`");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path.display().to_string()
}

#[test]
fn exit_codes_follow_one_table_and_flag_errors_name_the_flag() {
    let good = model("example2.design.toml");
    let gains = scratch("exit-codes.gains.json");
    let out = designer(&["design", &good, "-o", gains.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0));
    let gains = gains.display().to_string();
    // 1: refused, naming the file, the key and the value, before any solve.
    let huge_rho = example2_with("rho1e300.toml", "rho = 0.04", "rho = 1e300");
    let huge_b = example2_with("b1e12.toml", "b = 20.0", "b = 1e12");
    let no_alpha = example2_with("no-alpha.toml", "alpha = 0.8\n", "");
    let big_k = scratch("big-k.gains.json");
    std::fs::write(&big_k, r#"{"K": [[1e300, 0, -20, 0], [0, -19.7, 0, -20]]}"#).unwrap();
    let big_k = big_k.display().to_string();
    for (args, parts) in [
        (
            vec!["design", huge_rho.as_str()],
            vec!["rho1e300.toml", "`rho` = 1e300", "[0, 100] m/s^2"],
        ),
        (
            vec!["design", huge_b.as_str()],
            vec!["b1e12.toml", "`theorem2.b` = 1e12", "(0, 10000]"],
        ),
        (
            vec!["sweep-b", huge_b.as_str()],
            vec!["b1e12.toml", "`theorem2.b` = 1e12"],
        ),
        (
            vec!["design", no_alpha.as_str()],
            vec!["no-alpha.toml", "`alpha` = (absent)", "top level"],
        ),
        (
            vec!["certify", good.as_str(), "--gains", big_k.as_str()],
            vec!["big-k.gains.json", "`K[0][0]` = 1e300", "[-1e6, 1e6]"],
        ),
    ] {
        let out = designer(&args);
        assert_eq!(out.status.code(), Some(1), "designer {args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("designer: error: "), "{err}");
        assert!(!err.contains("line 1,"), "designer {args:?}: {err}");
        for p in parts {
            assert!(err.contains(p), "designer {args:?}: `{p}` not in {err}");
        }
    }
    // 2: usage, naming the flag (never the spec file, which is fine).
    for (args, parts) in [
        (
            vec!["sweep-b", good.as_str(), "--points", "0"],
            vec!["'--points <N>'", "[2, 100000]"],
        ),
        (
            vec!["sweep-b", good.as_str(), "--points", "-3"],
            vec!["'--points <N>'"],
        ),
        (
            vec!["sweep-b", good.as_str(), "--from", "0"],
            vec!["'--from <X>'", "(0, 10000]"],
        ),
        (
            vec!["sweep-b", good.as_str(), "--to", "nan"],
            vec!["'--to <Y>'"],
        ),
        (
            vec!["sweep-b", good.as_str(), "--from", "5", "--to", "3"],
            vec!["--to 3 must be above --from 5"],
        ),
        (
            vec!["sweep-b", good.as_str(), "--from", "50"],
            vec!["--from 50", "last b, 40", "give --to"],
        ),
        (
            vec![
                "worst-case",
                good.as_str(),
                "--gains",
                gains.as_str(),
                "--box",
                "0,2,0,1e-3",
            ],
            vec!["'--box <LO_P,HI_P,LO_V,HI_V>'", "HI_P = 2", "[0, 1] m"],
        ),
        (
            vec!["design", good.as_str(), "--max-iter", "0"],
            vec!["'--max-iter <N>'"],
        ),
        (vec![], vec!["Usage: designer <COMMAND>"]),
    ] {
        let out = designer(&args);
        assert_eq!(out.status.code(), Some(2), "designer {args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !err.contains("example2.design.toml"),
            "designer {args:?}: {err}"
        );
        for p in parts {
            assert!(err.contains(p), "designer {args:?}: `{p}` not in {err}");
        }
    }
}

#[test]
fn a_closed_stderr_does_not_turn_a_refusal_into_a_panic() {
    // `designer ... 2>&1 | head -c 1`: the message cannot be written; the exit stays 1.
    let bad = example2_with("closed-stderr.toml", "rho = 0.04", "rho = -1.0");
    let mut child = Command::new(env!("CARGO_BIN_EXE_designer"))
        .args(["design", &bad])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stderr.take());
    assert_eq!(child.wait().unwrap().code(), Some(1));
}

#[test]
fn inputs_that_are_not_regular_files_are_refused_without_hanging() {
    // A FIFO with no writer would block `open`, /dev/zero would fill the memory: both are
    // refused before they are opened, naming the file and what it is.
    let dir = cli_support::scratch("inputs");
    std::fs::create_dir_all(&dir).unwrap();
    let fifo = dir.join("spec.fifo");
    let _ = std::fs::remove_file(&fifo);
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let good = model("example2.design.toml");
    let f = fifo.to_str().unwrap();
    let d = dir.to_str().unwrap();
    for (args, what) in [
        (vec!["design", f], "a FIFO"),
        (vec!["certify", &good, "--gains", f], "a FIFO"),
        (
            vec!["certify", &good, "--gains", "/dev/zero"],
            "a character device",
        ),
        (
            vec!["export-fmu", "/dev/zero", "-o", "never.fmu"],
            "a character device",
        ),
        (vec!["design", d], "a folder"),
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_designer"))
            .args(&args)
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let start = std::time::Instant::now();
        while child.try_wait().unwrap().is_none() {
            if start.elapsed().as_secs() > 20 {
                let _ = child.kill();
                panic!("designer {args:?} hangs on its input");
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "designer {args:?}: {err}");
        assert!(
            err.contains(&format!("it is {what}"))
                && err.contains("an input must be a regular file"),
            "designer {args:?}: {err}"
        );
    }
    assert!(!Path::new("never.fmu").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn certify_says_which_b_it_used() {
    let gains = scratch("b-used-gains.json");
    let spec = model("example2.design.toml");
    assert!(
        designer(&["design", &spec, "-o", gains.to_str().unwrap()])
            .status
            .success()
    );
    let said = |spec: &str| -> Vec<String> {
        let v = json(&designer(&[
            "certify",
            spec,
            "--gains",
            gains.to_str().unwrap(),
        ]));
        v["assumptions"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|a| a.as_str())
            .filter(|a| a.starts_with("b used: "))
            .map(String::from)
            .collect()
    };
    assert_eq!(said(&spec), ["b used: 20, the spec's fixed b (theorem2.b)"]);
    // The same gains over a b range: the best b of the range, said so.
    let ranged = scratch("b-range.design.toml");
    let text = std::fs::read_to_string(&spec)
        .unwrap()
        .replace("b = 20.0", "b_from = 10.0\nb_to = 30.0\nb_points = 3");
    std::fs::write(&ranged, text).unwrap();
    let got = said(ranged.to_str().unwrap());
    assert_eq!(got.len(), 1, "{got:?}");
    assert!(
        got[0].ends_with(
            "the best of the spec's b range [10, 30] (3 points; theorem2.b_from, b_to, b_points)"
        ),
        "{got:?}"
    );
}
