//! Where `pack-fmu -o` writes: the output-path rule of every command (output-guard, as
//! `designer -o`). An existing folder, FIFO, character device or symbolic link is refused with
//! exit 1 and a message naming the path and what it is, before any `--lib` is read, and left as
//! it was; a good `-o` is written through a partial file beside it, with the mode the umask
//! gives; SIGTERM while packing removes the partial file. The binary is run as a child process
//! (`CARGO_BIN_EXE_pack-fmu`), as `make fmu` runs it.

use std::os::unix::fs::{FileTypeExt, MetadataExt, PermissionsExt};
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_pack-fmu");
const FILE_RULE: &str = "an output file must be a regular file or not exist yet";
const LINK_RULE: &str = "an output file must not be a symbolic link (give the path it points to)";

/// A stand-in for the follower's cdylib (pack-fmu copies the bytes, it does not load them).
fn fake_lib(dir: &Path) -> String {
    let lib = dir.join("libformation_follower.so");
    std::fs::write(&lib, b"\x7fELF not really").unwrap();
    lib.display().to_string()
}

/// `pack-fmu ARGS` with umask `umask` (through `sh`, so the test does not depend on the umask
/// it was started with).
fn command(umask: &str, args: &[&str]) -> Command {
    let mut cmd = Command::new("sh");
    cmd.arg("-c")
        .arg(format!("umask {umask} && exec \"$0\" \"$@\""))
        .arg(BIN)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    cmd
}

/// Runs `cmd` to its end, killing it after a minute (a FIFO opened for writing blocks until a
/// reader comes: a regression must fail, not hang the test run).
fn finish(mut cmd: Command) -> Output {
    let mut child = cmd.spawn().expect("spawn pack-fmu");
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("pack-fmu did not finish within 60 s");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    child.wait_with_output().unwrap()
}

fn run(args: &[&str]) -> Output {
    finish(command("022", args))
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `out` was refused with exit 1 and exactly `pack-fmu: error: PATH: is WHAT; RULE`.
fn assert_refused(out: &Output, path: &Path, what: &str, rule: &str) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(1), "stderr: {err}");
    assert_eq!(
        err,
        format!("pack-fmu: error: {}: is {what}; {rule}\n", path.display())
    );
    assert!(
        out.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
}

/// The names in `dir` (to see that no partial file was left).
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_folder_is_refused_and_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    let lib = fake_lib(dir.path());
    let out = dir.path().join("out.fmu");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("keep.txt"), b"mine").unwrap();
    let o = run(&["--lib", &lib, "-o", out.to_str().unwrap()]);
    assert_refused(&o, &out, "a folder", FILE_RULE);
    assert!(out.is_dir());
    assert_eq!(names(&out), ["keep.txt"]);
    assert_eq!(names(dir.path()), ["libformation_follower.so", "out.fmu"]);
}

#[test]
fn a_fifo_is_refused_without_being_opened() {
    let dir = tempfile::tempdir().unwrap();
    let lib = fake_lib(dir.path());
    let fifo = dir.path().join("pipe.fmu");
    let made = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo");
    assert!(made.success(), "mkfifo {}", fifo.display());
    let o = run(&["--fmi", "3", "--lib", &lib, "-o", fifo.to_str().unwrap()]);
    assert_refused(&o, &fifo, "a FIFO (named pipe)", FILE_RULE);
    let m = std::fs::symlink_metadata(&fifo).unwrap();
    assert!(m.file_type().is_fifo(), "{:?}", m.file_type());
    assert_eq!(names(dir.path()), ["libformation_follower.so", "pipe.fmu"]);
}

#[test]
fn a_symbolic_link_is_refused_and_neither_it_nor_its_target_is_touched() {
    let dir = tempfile::tempdir().unwrap();
    let lib = fake_lib(dir.path());
    let target = dir.path().join("real.fmu");
    std::fs::write(&target, b"an older FMU").unwrap();
    let link = dir.path().join("link.fmu");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let o = run(&["--lib", &lib, "-o", link.to_str().unwrap()]);
    assert_refused(&o, &link, "a symbolic link", LINK_RULE);
    assert!(std::fs::symlink_metadata(&link).unwrap().is_symlink());
    assert_eq!(std::fs::read_link(&link).unwrap(), target);
    assert_eq!(std::fs::read(&target).unwrap(), b"an older FMU");
    // A link to nothing is refused too (writing through it would create its target).
    let dangling = dir.path().join("dangling.fmu");
    std::os::unix::fs::symlink(dir.path().join("nowhere.fmu"), &dangling).unwrap();
    let o = run(&["--lib", &lib, "-o", dangling.to_str().unwrap()]);
    assert_refused(&o, &dangling, "a symbolic link", LINK_RULE);
    assert_eq!(
        names(dir.path()),
        [
            "dangling.fmu",
            "libformation_follower.so",
            "link.fmu",
            "real.fmu"
        ]
    );
}

/// The effective user id, from `/proc/self/status` (`Uid: real effective saved fs`).
fn euid() -> u32 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status.lines().find(|l| l.starts_with("Uid:")).unwrap();
    line.split_whitespace().nth(2).unwrap().parse().unwrap()
}

#[test]
fn dev_null_is_refused_and_left_a_character_device() {
    let null = Path::new("/dev/null");
    let before = std::fs::symlink_metadata(null).unwrap();
    assert!(before.file_type().is_char_device());
    let dir = tempfile::tempdir().unwrap();
    let lib = fake_lib(dir.path());
    let mut cmd = command("022", &["--lib", &lib, "-o", "/dev/null"]);
    if euid() == 0 {
        // As root a pack-fmu that broke the rule could replace /dev/null; as `nobody` it cannot
        // (it may not write into /dev), so the machine's /dev/null is safe whatever the binary
        // does. The rule is checked before the --lib (unreadable to nobody here) is read.
        use std::os::unix::process::CommandExt;
        cmd.uid(65534).gid(65534);
    }
    let o = finish(cmd);
    assert_refused(&o, null, "a character device", FILE_RULE);
    let after = std::fs::symlink_metadata(null).unwrap();
    assert!(after.file_type().is_char_device());
    assert_eq!((after.ino(), after.rdev()), (before.ino(), before.rdev()));
}

#[test]
fn a_good_output_is_written_with_the_umask_mode_and_no_partial_file_is_left() {
    let dir = tempfile::tempdir().unwrap();
    let lib = fake_lib(dir.path());
    let out = dir.path().join("sub/FormationFollower.fmu");
    for (umask, mode) in [("022", 0o644), ("027", 0o640)] {
        let o = finish(command(
            umask,
            &["--lib", &lib, "-o", out.to_str().unwrap()],
        ));
        assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(&o));
        assert_eq!(
            String::from_utf8_lossy(&o.stdout),
            format!("pack-fmu: wrote {}\n", out.display())
        );
        let m = std::fs::symlink_metadata(&out).unwrap();
        assert!(m.file_type().is_file());
        assert_eq!(
            m.permissions().mode() & 0o7777,
            mode,
            "umask {umask}: mode {:o}",
            m.permissions().mode()
        );
        // The second round replaces the first round's file (a regular file is replaced).
        assert_eq!(names(out.parent().unwrap()), ["FormationFollower.fmu"]);
    }
    let xml = follower_model::pack::read_entry(&out, "modelDescription.xml").unwrap();
    assert!(
        xml.starts_with(b"<?xml"),
        "{}",
        String::from_utf8_lossy(&xml)
    );
    assert_eq!(
        follower_model::pack::read_entry(&out, &follower_model::pack::binary_entry()).unwrap(),
        b"\x7fELF not really"
    );
}

#[test]
fn sigterm_while_packing_removes_the_partial_file() {
    let dir = tempfile::tempdir().unwrap();
    // A large binary of incompressible bytes, so that deflating it takes a while.
    let lib = dir.path().join("libformation_follower.so");
    let mut x = 0x9e37_79b9_7f4a_7c15_u64;
    let bytes: Vec<u8> = (0..96 << 20)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 24) as u8
        })
        .collect();
    std::fs::write(&lib, bytes).unwrap();
    let out = dir.path().join("big.fmu");
    std::fs::write(&out, b"an older FMU").unwrap();
    let mut child = command(
        "022",
        &["--lib", lib.to_str().unwrap(), "-o", out.to_str().unwrap()],
    )
    .spawn()
    .unwrap();
    // Wait for the partial file `.big.fmu.partial-PID-N` beside the output.
    let start = Instant::now();
    let partial = loop {
        let found = names(dir.path())
            .into_iter()
            .find(|n| n.starts_with(".big.fmu.partial-"));
        if let Some(n) = found {
            break n;
        }
        if child.try_wait().unwrap().is_some() || start.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("pack-fmu finished (or hung) before its partial file was seen");
        }
        std::thread::sleep(Duration::from_millis(1));
    };
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(143), "stderr: {err}");
    assert!(
        err.starts_with("pack-fmu: interrupted by SIGTERM; removed the partial output ")
            && err.contains(&partial),
        "{err}"
    );
    assert_eq!(names(dir.path()), ["big.fmu", "libformation_follower.so"]);
    assert_eq!(std::fs::read(&out).unwrap(), b"an older FMU");
}

#[test]
fn usage_errors_exit_2() {
    let o = run(&["--lib", "x.so"]);
    assert_eq!(o.status.code(), Some(2), "stderr: {}", stderr(&o));
    assert!(stderr(&o).contains("--output"), "{}", stderr(&o));
}
