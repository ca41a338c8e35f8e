//! Where the designer writes (issue 18): every `-o` goes through output-guard. An existing
//! folder, FIFO, character device or symbolic link as `-o` is refused before any work, naming
//! the path and what it is, and is left as it was; files are written atomically (a partial file
//! beside the output, renamed) with the mode the umask gives; a signal leaves no partial file.
//! Real files and processes: mkfifo, mknod (as root), symlinks, umask in a shell, SIGINT/SIGTERM.

use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_designer")
}

fn model(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../models")
        .join(name)
        .display()
        .to_string()
}

fn designer(args: &[&str]) -> Output {
    Command::new(bin()).args(args).output().unwrap()
}

/// The designer's subcommands that write, each with `-o` set to `out` (export-fmu's gains are
/// `gains`, its base FMU a file that need not be an FMU: the check comes first).
fn writers<'a>(out: &'a str, gains: &'a str, spec: &'a str) -> Vec<Vec<&'a str>> {
    vec![
        vec!["design", spec, "-o", out],
        vec!["certify", spec, "--gains", gains, "-o", out],
        vec!["sweep-b", spec, "--points", "3", "-o", out],
        vec!["worst-case", spec, "--gains", gains, "-o", out],
        vec![
            "export-fmu",
            gains,
            "--spec",
            spec,
            "-o",
            out,
            "--base",
            spec,
        ],
    ]
}

/// Example 2's designed gains, written once into `dir`.
fn gains_in(dir: &Path) -> String {
    let g = dir.join("example2.gains.json");
    let spec = model("example2.design.toml");
    let out = designer(&["design", &spec, "-o", g.to_str().unwrap()]);
    assert!(out.status.success(), "{out:?}");
    g.display().to_string()
}

fn is_root() -> bool {
    let out = Command::new("id").arg("-u").output().unwrap();
    String::from_utf8_lossy(&out.stdout).trim() == "0"
}

/// Every writer refuses `target` (exit 1, naming it and `what`), before reading its inputs
/// (a missing spec would be reported otherwise), and `unchanged` holds afterwards.
fn refused_by_every_writer(target: &Path, what: &str, unchanged: impl Fn() -> bool) {
    let dir = target.parent().unwrap();
    let gains = gains_in(dir);
    let spec = model("example2.design.toml");
    let t = target.to_str().unwrap();
    for args in writers(t, &gains, &spec).into_iter().chain([
        // The output is checked before the inputs are read: this spec does not exist.
        vec!["design", "no/such/spec.toml", "-o", t],
    ]) {
        let out = designer(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "designer {args:?}: {err}");
        assert!(
            err.contains(t) && err.contains(&format!("is {what}")),
            "designer {args:?}: {err}"
        );
        assert!(unchanged(), "designer {args:?} changed {t}");
    }
    // No partial file is left beside it.
    let left: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".partial"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn a_fifo_as_output_is_refused_and_stays_a_fifo() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("out.fifo");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    refused_by_every_writer(&fifo, "a FIFO", || {
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    });
}

#[test]
fn a_character_device_as_output_is_refused_and_stays_a_device() {
    if !is_root() {
        // mknod needs root; the FIFO test covers the same rule for other users.
        println!("not root: the mknod case is not run");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let dev = dir.path().join("mydev");
    // The numbers of /dev/null (1, 3): a real character device node.
    let made = Command::new("mknod")
        .arg(&dev)
        .args(["c", "1", "3"])
        .status()
        .unwrap();
    assert!(made.success(), "mknod as root");
    refused_by_every_writer(&dev, "a character device", || {
        std::fs::symlink_metadata(&dev)
            .unwrap()
            .file_type()
            .is_char_device()
    });
}

#[test]
fn a_symbolic_link_as_output_is_refused_and_its_target_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("kept.json");
    std::fs::write(&target, "kept\n").unwrap();
    let link = dir.path().join("link.json");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    refused_by_every_writer(&link, "a symbolic link", || {
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
            && std::fs::read_to_string(&target).unwrap() == "kept\n"
    });
}

#[test]
fn an_existing_folder_as_output_is_refused_and_kept() {
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("results");
    std::fs::create_dir(&folder).unwrap();
    std::fs::write(folder.join("inside.txt"), "x").unwrap();
    refused_by_every_writer(&folder, "a folder", || {
        folder.is_dir() && folder.join("inside.txt").is_file()
    });
}

/// Runs `designer args` under `umask` in a shell and returns the output file's mode.
fn mode_under(umask: &str, args: &[&str], out: &Path) -> u32 {
    let quoted: Vec<String> = std::iter::once(bin())
        .chain(args.iter().copied())
        .map(|a| format!("'{a}'"))
        .collect();
    let status = Command::new("sh")
        .arg("-c")
        .arg(format!("umask {umask} && exec {}", quoted.join(" ")))
        .status()
        .unwrap();
    assert!(status.success(), "umask {umask}: designer {args:?}");
    std::fs::metadata(out).unwrap().permissions().mode() & 0o777
}

#[test]
fn output_files_follow_the_umask() {
    let dir = tempfile::tempdir().unwrap();
    let gains = gains_in(dir.path());
    let spec = model("example2.design.toml");
    let fmu_base = formation_testkit::follower_fmu();
    for (umask, mode) in [("022", 0o644), ("077", 0o600), ("027", 0o640)] {
        let out: PathBuf = dir.path().join(format!("out-{umask}.json"));
        let o = out.to_str().unwrap();
        // A new file, and an existing one replaced (it gets the umask's mode, not its old one).
        for _ in 0..2 {
            assert_eq!(
                mode_under(umask, &["design", &spec, "-o", o], &out),
                mode,
                "umask {umask}"
            );
        }
        if fmu_base.is_file() {
            let fmu = dir.path().join(format!("out-{umask}.fmu"));
            let f = fmu.to_str().unwrap();
            let args = [
                "export-fmu",
                &gains,
                "--spec",
                &spec,
                "-o",
                f,
                "--base",
                fmu_base.to_str().unwrap(),
            ];
            assert_eq!(
                mode_under(umask, &args, &fmu),
                mode,
                "export-fmu, umask {umask}"
            );
        }
    }
}

#[test]
fn a_stale_partial_of_a_dead_process_is_removed_by_the_next_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("gains.json");
    // A partial file of process 999999999 (above any pid_max, so never alive).
    let stale = dir.path().join(".gains.json.partial-999999999-0");
    std::fs::write(&stale, "half").unwrap();
    let spec = model("example2.design.toml");
    let res = designer(&["design", &spec, "-o", out.to_str().unwrap()]);
    assert!(res.status.success(), "{res:?}");
    assert!(!stale.exists(), "the stale partial is removed");
    assert!(out.is_file());
}

#[test]
fn sigint_and_sigterm_during_a_sweep_leave_no_partial_file() {
    let dir = tempfile::tempdir().unwrap();
    let spec = model("example2.design.toml");
    // A sweep of many points takes seconds: a signal at a spread of moments within it.
    for (i, (signal, code)) in [("-INT", 130), ("-TERM", 143), ("-INT", 130), ("-TERM", 143)]
        .into_iter()
        .enumerate()
    {
        let out = dir.path().join(format!("sweep-{i}.json"));
        let child = Command::new(bin())
            .args([
                "sweep-b",
                &spec,
                "--points",
                "4000",
                "-o",
                out.to_str().unwrap(),
            ])
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(100 + 150 * i as u64));
        let killed = Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let res = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&res.stderr);
        assert_eq!(res.status.code(), Some(code), "{signal}: {err}");
        assert!(err.contains("interrupted by SIG"), "{err}");
        let left: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(left.is_empty(), "{signal}: left {left:?}");
    }
}
