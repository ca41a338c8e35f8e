//! Hostile input through the binary, with real files and processes (issue 18): robot names that
//! are paths, outputs that are FIFOs, devices, symbolic links or a mount point, SIGINT and
//! SIGTERM at a random moment (seeded, printed), a gains file two robots share, absurd values,
//! and a seeded property test that mutates every bundled scenario (names, values, keys). What is
//! asserted: a clean exit (0 with the outputs, 1 with a message naming the cause, 130 / 143 on a
//! signal), never a panic, never a file outside the output folder, never a partial file left.

#[path = "../common/mod.rs"]
mod common;
mod mutations;
mod signals;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn testbench() -> Command {
    Command::new(env!("CARGO_BIN_EXE_testbench"))
}

/// A fresh folder for one test.
fn fresh(name: &str) -> PathBuf {
    let d = common::scratch(name);
    std::fs::remove_dir_all(&d).unwrap();
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every path under `dir` (relative, `/`-separated, folders too), symbolic links not followed.
fn tree(dir: &Path) -> BTreeSet<String> {
    fn walk(base: &Path, dir: &Path, out: &mut BTreeSet<String>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let p = e.path();
            out.insert(p.strip_prefix(base).unwrap().display().to_string());
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                walk(base, &p, out);
            }
        }
    }
    let mut out = BTreeSet::new();
    walk(dir, dir, &mut out);
    out
}

/// The partial outputs (`.NAME.partial-...`) anywhere under `dir`.
fn partials(dir: &Path) -> Vec<String> {
    tree(dir)
        .into_iter()
        .filter(|p| p.contains(".partial-"))
        .collect()
}

/// A bundled scenario's text with a short run (`duration`, steady from half of it).
fn short(name: &str, duration: f64) -> String {
    let text = std::fs::read_to_string(common::root().join("models").join(name)).unwrap();
    let body: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with("duration") && !l.starts_with("steady_from"))
        .collect();
    format!(
        "duration = {duration}\nsteady_from = {}\n{}\n",
        duration / 2.0,
        body.join("\n")
    )
}

fn text_of(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

#[test]
fn a_hostile_name_scenario_writes_nothing_outside_out_and_the_report_links_its_figures() {
    let base = fresh("hostile-names");
    let long = "n".repeat(300);
    let text = short("example2.toml", 0.5)
        .replace("\"follower1\"", "\"../../escape\"")
        .replace("\"follower2\"", "\"bot #1 <b>&\\\"x\\\"/y\"")
        .replace("\"leader\"", &format!("\"{long}\""));
    let scenario = base.join("s.toml");
    std::fs::write(&scenario, &text).unwrap();
    let out = base.join("p/q/o");
    let before = tree(&base);
    let o = testbench()
        .arg("run")
        .arg(&scenario)
        .arg("--fmu")
        .arg(common::fmu())
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let (stdout, stderr) = text_of(&o);
    assert_eq!(o.status.code(), Some(0), "{stdout}{stderr}");
    let after = tree(&base);
    let added: Vec<&String> = after.difference(&before).collect();
    for p in &added {
        assert!(
            p.starts_with("p/q/o/") || ["p", "p/q", "p/q/o"].contains(&p.as_str()),
            "{p} was written outside --out"
        );
        assert!(!p.contains(".partial-"), "{p} left behind");
    }
    let names: BTreeSet<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    for want in [
        "_._.._escape_error_norm.png",
        "bot__1__b___x__y_relative_position.png",
        "paths.png",
        "report.html",
    ] {
        assert!(names.contains(want), "{want} in {names:?}");
    }
    // The report: every figure's src is a percent-encoded name of a file in the folder, and the
    // names appear only escaped.
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let srcs: Vec<&str> = html
        .split("src=\"")
        .skip(1)
        .map(|s| &s[..s.find('"').unwrap()])
        .collect();
    assert_eq!(srcs.len(), 7, "paths + 3 per follower");
    for src in srcs {
        assert!(
            src.bytes()
                .all(|b| b.is_ascii_alphanumeric() || b"-._~/%".contains(&b)),
            "{src}"
        );
        assert!(out.join(src).is_file(), "{src} names a file of the folder");
    }
    assert!(!html.contains("<b>&"), "a name is escaped in the report");
    assert!(html.contains("bot #1 &lt;b&gt;&amp;&quot;x&quot;/y"));
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("../../escape"), "the name itself is kept");
}

#[test]
fn names_that_no_file_or_xml_can_hold_are_refused_at_load_with_key_and_value() {
    let base = fresh("hostile-unwritable");
    for (name, shown) in [
        ("", "\"\""),
        ("a\\u0000b", "\\0"),
        ("bell\\u0007", "\\u{7}"),
    ] {
        let text = short("example2.toml", 0.5)
            .replacen("\"follower1\"\n", &format!("\"{name}\"\n"), 1)
            .replace("leader = \"follower1\"", &format!("leader = \"{name}\""));
        let scenario = base.join("s.toml");
        std::fs::write(&scenario, &text).unwrap();
        let o = testbench()
            .arg("run")
            .arg(&scenario)
            .arg("--out")
            .arg(base.join("o"))
            .output()
            .unwrap();
        let (stdout, stderr) = text_of(&o);
        assert_eq!(o.status.code(), Some(1), "{name:?}: {stdout}{stderr}");
        assert!(stderr.contains("`robots[1].name`"), "{stderr}");
        assert!(stderr.contains(shown), "{shown} in {stderr}");
        assert!(!stdout.contains("pre-flight"), "refused at load");
        assert!(!base.join("o").exists());
    }
}

/// The special files an output path may be: (what the message calls it, path); the character
/// device only as root (mknod).
fn special_files(dir: &Path) -> Vec<(&'static str, PathBuf)> {
    let mut v = Vec::new();
    let fifo = dir.join("fifo");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    v.push(("a FIFO", fifo));
    let dev = dir.join("mydev");
    if is_root()
        && Command::new("mknod")
            .arg(&dev)
            .args(["c", "1", "3"])
            .status()
            .is_ok_and(|s| s.success())
    {
        v.push(("a character device", dev));
    } else {
        println!("the character device case skipped: mknod needs root");
    }
    std::fs::write(dir.join("target.txt"), "keep").unwrap();
    std::os::unix::fs::symlink("target.txt", dir.join("link")).unwrap();
    v.push(("a symbolic link", dir.join("link")));
    std::os::unix::fs::symlink("nowhere", dir.join("dangling")).unwrap();
    v.push(("a symbolic link", dir.join("dangling")));
    v
}

#[test]
fn fifos_devices_and_symbolic_links_are_refused_as_outputs_before_any_work() {
    let base = fresh("hostile-special");
    let scenario = base.join("s.toml");
    std::fs::write(&scenario, short("example2.toml", 0.5)).unwrap();
    let fmu = common::fmu();
    for (what, path) in special_files(&base) {
        let before = tree(&base);
        let cmds: Vec<Vec<&std::ffi::OsStr>> = vec![
            vec![
                "run".as_ref(),
                scenario.as_ref(),
                "--out".as_ref(),
                path.as_ref(),
            ],
            vec![
                "sweep".as_ref(),
                scenario.as_ref(),
                "--seeds".as_ref(),
                "2".as_ref(),
                "--out".as_ref(),
                path.as_ref(),
            ],
            vec![
                "export-world".as_ref(),
                scenario.as_ref(),
                "-o".as_ref(),
                path.as_ref(),
            ],
            vec![
                "export-ssp".as_ref(),
                scenario.as_ref(),
                "-o".as_ref(),
                path.as_ref(),
            ],
        ];
        for args in cmds {
            let started = Instant::now();
            let mut cmd = testbench();
            cmd.args(&args);
            if args[0] != "export-world" {
                cmd.arg("--fmu").arg(fmu);
            }
            let o = cmd.output().unwrap();
            let (stdout, stderr) = text_of(&o);
            let shown = format!("{args:?} on {what}");
            assert_eq!(o.status.code(), Some(1), "{shown}: {stdout}{stderr}");
            assert!(
                stderr.contains(&path.display().to_string()) && stderr.contains(what),
                "{shown}: the message names the path and what it is: {stderr}"
            );
            assert!(!stdout.contains("pre-flight"), "{shown}: refused first");
            assert!(
                started.elapsed() < Duration::from_secs(5),
                "{shown}: before work"
            );
            assert_eq!(tree(&base), before, "{shown}: nothing changed");
        }
    }
    use std::os::unix::fs::FileTypeExt;
    assert!(
        std::fs::symlink_metadata(base.join("fifo"))
            .unwrap()
            .file_type()
            .is_fifo()
    );
    assert_eq!(
        std::fs::read_to_string(base.join("target.txt")).unwrap(),
        "keep"
    );
}

#[test]
fn an_out_that_is_an_existing_file_and_a_missing_fmu_are_refused_before_the_preflight() {
    let base = fresh("hostile-early");
    let scenario = base.join("s.toml");
    std::fs::write(&scenario, short("example2.toml", 0.5)).unwrap();
    std::fs::write(base.join("afile"), "x").unwrap();
    let o = testbench()
        .arg("run")
        .arg(&scenario)
        .arg("--out")
        .arg(base.join("afile"))
        .output()
        .unwrap();
    let (stdout, stderr) = text_of(&o);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr.contains("afile: is a regular file"), "{stderr}");
    assert!(!stdout.contains("pre-flight"), "{stdout}");
    let o = testbench()
        .arg("run")
        .arg(&scenario)
        .args(["--fmu", "no/such.fmu", "--out"])
        .arg(base.join("o"))
        .output()
        .unwrap();
    let (stdout, stderr) = text_of(&o);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr.contains("no/such.fmu: no such file"), "{stderr}");
    assert!(!stdout.contains("pre-flight"), "{stdout}");
    assert!(!base.join("o").exists());
}

#[test]
fn a_tmpfs_mount_point_works_as_out_and_as_the_folder_of_an_archive() {
    let base = fresh("hostile-mount");
    let vol = base.join("vol");
    std::fs::create_dir(&vol).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "tmpfs"])
        .arg(&vol)
        .output()
        .unwrap();
    if !mounted.status.success() {
        println!(
            "skipped: cannot mount a tmpfs here ({})",
            String::from_utf8_lossy(&mounted.stderr).trim()
        );
        return;
    }
    let scenario = base.join("s.toml");
    std::fs::write(&scenario, short("example2.toml", 0.5)).unwrap();
    let run = |args: &[&std::ffi::OsStr]| {
        testbench()
            .args(args)
            .arg("--fmu")
            .arg(common::fmu())
            .output()
            .unwrap()
    };
    let results = [
        run(&[
            "run".as_ref(),
            scenario.as_ref(),
            "--out".as_ref(),
            vol.as_ref(),
        ]),
        run(&[
            "export-ssp".as_ref(),
            scenario.as_ref(),
            "-o".as_ref(),
            vol.join("x.ssp").as_ref(),
        ]),
    ];
    let listing = tree(&vol);
    let umounted = Command::new("umount").arg(&vol).status().unwrap();
    assert!(umounted.success());
    for o in &results {
        let (stdout, stderr) = text_of(o);
        assert_eq!(o.status.code(), Some(0), "{stdout}{stderr}");
    }
    for want in ["summary.json", "report.html", "trajectory.csv", "x.ssp"] {
        assert!(listing.contains(want), "{want} in {listing:?}");
    }
    assert!(
        listing.iter().all(|p| !p.contains(".partial-")),
        "{listing:?}"
    );
}

#[test]
fn robots_sharing_one_gains_file_export_as_a_world_fmu_and_an_ssp() {
    let base = fresh("hostile-shared-gains");
    let gains = r#"{"K": [[-8.6539, 0.0, -6.1034, 0.0], [0.0, -8.6539, 0.0, -6.1034]]}"#;
    std::fs::write(base.join("f2.gains.json"), gains).unwrap();
    let k = "K = [[-8.6539, 0.0, -6.1034, 0.0], [0.0, -8.6539, 0.0, -6.1034]]";
    let text = short("example2.toml", 0.5);
    let mut parts: Vec<String> = text.split("[[robots]]").map(str::to_string).collect();
    assert_eq!(parts.len(), 4);
    parts[2] = parts[2].replacen(k, "gains = \"f2.gains.json\"", 1);
    parts[3] = parts[3].replacen(k, "gains = \"./f2.gains.json\"", 1);
    let scenario = base.join("s.toml");
    std::fs::write(&scenario, parts.join("[[robots]]")).unwrap();
    let fmu = common::fmu().display().to_string();
    for args in [
        vec!["export-world", "-o", "w.fmu"],
        vec!["export-ssp", "-o", "x.ssp", "--fmu", &fmu],
    ] {
        let o = testbench()
            .current_dir(&base)
            .arg(args[0])
            .arg("s.toml")
            .args(&args[1..])
            .output()
            .unwrap();
        let (stdout, stderr) = text_of(&o);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {stdout}{stderr}");
    }
    let zip = zip::ZipArchive::new(std::fs::File::open(base.join("w.fmu")).unwrap()).unwrap();
    let resources: Vec<&str> = zip
        .file_names()
        .filter(|n| n.starts_with("resources/"))
        .collect();
    let mut resources = resources;
    resources.sort();
    assert_eq!(
        resources,
        ["resources/f2.gains.json", "resources/scenario.toml"],
        "one entry per distinct file"
    );
    assert_eq!(partials(&base), Vec::<String>::new());
}

#[test]
fn absurd_values_are_refused_at_load_naming_the_key() {
    let base = fresh("hostile-absurd");
    for (from, to, key, value) in [
        ("\nrho = 0.04", "\nrho = 1e300", "rho", "1e300"),
        (
            "physics_step = 0.001",
            "physics_step = 1e-9",
            "physics_step",
            "1e-9",
        ),
        (
            "lambda_d = 1.0",
            "lambda_d = 1e9",
            "robots[1].lambda_d",
            "1000000000",
        ),
        (
            "theta = 0.7853981633974483",
            "theta = 1e300",
            "robots[0].theta",
            "1e300",
        ),
        ("hi = 8e-4", "hi = 1e5", "robots[1].noise.pos.hi", "100000"),
    ] {
        let text = short("example2.toml", 0.5);
        assert!(text.contains(from), "{from}");
        let scenario = base.join("s.toml");
        std::fs::write(&scenario, text.replacen(from, to, 1)).unwrap();
        let o = testbench()
            .arg("run")
            .arg(&scenario)
            .arg("--out")
            .arg(base.join("o"))
            .output()
            .unwrap();
        let (stdout, stderr) = text_of(&o);
        assert_eq!(o.status.code(), Some(1), "{to}: {stdout}{stderr}");
        assert!(
            stderr.contains(key) && stderr.contains(value),
            "{to}: {stderr}"
        );
        assert!(!stderr.contains("should not occur"), "{stderr}");
        assert!(!stdout.contains("pre-flight"), "{to}: refused at load");
    }
}

#[test]
fn a_missing_required_key_is_named_not_shown_at_line_1() {
    let base = fresh("hostile-missing");
    let text = short("example2.toml", 0.5);
    let scenario = base.join("s.toml");
    let no_seed: Vec<&str> = text.lines().filter(|l| !l.starts_with("seed")).collect();
    std::fs::write(&scenario, no_seed.join("\n")).unwrap();
    let o = testbench().arg("run").arg(&scenario).output().unwrap();
    let (_, stderr) = text_of(&o);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr.contains("`seed` = (absent)"), "{stderr}");
    assert!(!stderr.contains("line 1,"), "{stderr}");
}

#[test]
fn merge_with_a_missing_shard_is_refused_with_exit_1() {
    let base = fresh("hostile-merge");
    let scenario = base.join("s.toml");
    std::fs::write(&scenario, short("example2.toml", 0.3)).unwrap();
    let o = testbench()
        .arg("sweep")
        .arg(&scenario)
        .args([
            "--seeds", "3", "--shard", "1/3", "--plant", "unicycle", "--fmu",
        ])
        .arg(common::fmu())
        .arg("--out")
        .arg(base.join("s1"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{:?}", text_of(&o));
    let o = testbench()
        .arg("merge")
        .arg(base.join("s1"))
        .arg("--out")
        .arg(base.join("all"))
        .output()
        .unwrap();
    let (_, stderr) = text_of(&o);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("missing indices"), "{stderr}");
    assert!(!base.join("all").exists());
}

/// The packed FMU with its modelDescription.xml's GUID changed (the binary's GUID is its own).
fn with_other_guid(fmu: &Path, to: &Path) {
    use std::io::{Read, Write};
    let mut zin = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    let mut zout = zip::ZipWriter::new(std::fs::File::create(to).unwrap());
    let opt = zip::write::SimpleFileOptions::default();
    let mut changed = false;
    for i in 0..zin.len() {
        let mut f = zin.by_index(i).unwrap();
        let name = f.name().to_string();
        if f.is_dir() {
            zout.add_directory(name, opt).unwrap();
            continue;
        }
        let mut bytes = Vec::new();
        f.read_to_end(&mut bytes).unwrap();
        if name == "modelDescription.xml" {
            let text = String::from_utf8(bytes).unwrap();
            let at = text.find("guid=\"{").expect("a guid attribute") + 7;
            let mut t = text.clone();
            // The GUID's first hex digit changed: still a well-formed GUID, not this binary's.
            let first = &text[at..at + 1];
            t.replace_range(at..at + 1, if first == "0" { "1" } else { "0" });
            bytes = t.into_bytes();
            changed = true;
        }
        zout.start_file(name, opt).unwrap();
        zout.write_all(&bytes).unwrap();
    }
    zout.finish().unwrap();
    assert!(changed);
}

#[test]
fn an_fmu_refusing_to_instantiate_is_reported_with_its_own_log_message() {
    let base = fresh("hostile-guid");
    let fmu = base.join("other-guid.fmu");
    with_other_guid(common::fmu(), &fmu);
    let scenario = base.join("s.toml");
    std::fs::write(&scenario, short("example2.toml", 0.5)).unwrap();
    let o = testbench()
        .arg("run")
        .arg(&scenario)
        .arg("--fmu")
        .arg(&fmu)
        .arg("--out")
        .arg(base.join("o"))
        .output()
        .unwrap();
    let (_, stderr) = text_of(&o);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("fmi2Instantiate"), "{stderr}");
    assert!(
        stderr.contains("the FMU logged:") && stderr.contains("does not match this binary's GUID"),
        "the FMU's own reason: {stderr}"
    );
    assert!(!base.join("o").exists());
}
