//! SIGINT and SIGTERM sent to a real process with a live staging folder and a partial file:
//! both are removed, the process exits 130 / 143 with one line on stderr. The child is this
//! test binary run again with `OG_CHILD` set (it then makes the outputs and waits).

use output_guard::{PartialFile, Staging};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// In the child: stage `OG_CHILD/out`, open `OG_CHILD/x.ssp`, say "ready", wait to be killed.
#[test]
fn child() {
    let Some(dir) = std::env::var_os("OG_CHILD") else {
        return;
    };
    let dir = PathBuf::from(dir);
    let stage = Staging::new(dir.join("out"), &[]).unwrap();
    std::fs::write(stage.dir().join("trajectory.csv"), "t,x\n".repeat(1000)).unwrap();
    let mut p = PartialFile::create(dir.join("x.ssp")).unwrap();
    p.file().write_all(b"PK").unwrap();
    println!("ready");
    std::io::stdout().flush().unwrap();
    std::thread::sleep(std::time::Duration::from_secs(60));
    panic!("not killed");
}

fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn interrupt(sig: i32, name: &str, code: i32) {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("og-sig{sig}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("keep.txt"), "mine").unwrap();
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "child", "--nocapture", "--test-threads=1"])
        .env("OG_CHILD", &d)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let ready = lines.find(|l| l.as_ref().is_ok_and(|l| l.trim_end().ends_with("ready")));
    assert!(ready.is_some(), "the child got ready");
    assert_eq!(
        listing(&d).len(),
        3,
        "staging + partial + keep.txt: {:?}",
        listing(&d)
    );
    // SAFETY: kill sends a signal to the child we spawned.
    assert_eq!(unsafe { libc::kill(child.id() as i32, sig) }, 0);
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{stderr}");
    let line = stderr
        .lines()
        .find(|l| l.contains("interrupted"))
        .unwrap_or_else(|| panic!("no message: {stderr}"));
    assert!(
        line.contains(&format!(
            "interrupted by {name}; removed the partial output"
        )),
        "{line}"
    );
    assert_eq!(listing(&d), ["keep.txt"], "nothing partial left");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn sigint_removes_the_partial_outputs_and_exits_130() {
    interrupt(libc::SIGINT, "SIGINT", 130);
}

#[test]
fn sigterm_removes_the_partial_outputs_and_exits_143() {
    interrupt(libc::SIGTERM, "SIGTERM", 143);
}
