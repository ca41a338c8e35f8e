//! SIGINT and SIGTERM at a seeded random moment (`HOSTILE_SEED`, printed) of a run, a sweep and
//! the two exports: exit 130 / 143 with its message, no partial output left.

use super::{common, fresh, partials, short, testbench};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::Duration;

/// One command to interrupt: its arguments (after `testbench`), the output it writes, and the
/// longest it may take before the signal is sent (the random moment is drawn below it).
struct Target {
    args: Vec<String>,
    out: PathBuf,
    within: Duration,
}

#[test]
fn sigint_and_sigterm_at_a_random_moment_leave_no_partial_output_and_exit_130_or_143() {
    let seed: u64 = std::env::var("HOSTILE_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(18);
    println!("signal moments from seed {seed} (HOSTILE_SEED)");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let base = fresh("hostile-signals");
    let child_tmp = base.join("tmp");
    std::fs::create_dir(&child_tmp).unwrap();
    let long = base.join("long.toml");
    std::fs::write(&long, short("example2.toml", 3000.0)).unwrap();
    let mid = base.join("mid.toml");
    std::fs::write(&mid, short("example2.toml", 60.0)).unwrap();
    let fmu = common::fmu().display().to_string();
    let s = |p: &Path| p.display().to_string();
    // The cargo build's world library followed by 48 MiB of seeded random bytes (an export packs
    // the library's bytes as they are, and random bytes do not deflate): an export then takes a
    // second or more, so that the moments below fall inside its work (the library alone, 4 MB
    // stripped, is packed in a fraction of a second).
    let mut padded = std::fs::read(formation_testkit::world_library()).unwrap();
    let mut noise = vec![0u8; 48 << 20];
    rng.fill(&mut noise[..]);
    padded.extend_from_slice(&noise);
    let lib = base.join("libformation_world_padded.so");
    std::fs::write(&lib, padded).unwrap();
    let lib = s(&lib);
    let targets = [
        Target {
            args: vec![
                "run".into(),
                s(&long),
                "--fmu".into(),
                fmu.clone(),
                "--out".into(),
            ],
            out: base.join("run-out"),
            within: Duration::from_millis(2000),
        },
        Target {
            args: vec![
                "sweep".into(),
                s(&mid),
                "--seeds".into(),
                "200".into(),
                "--fmu".into(),
                fmu.clone(),
                "--out".into(),
            ],
            out: base.join("sweep-out"),
            within: Duration::from_millis(2000),
        },
        Target {
            args: vec![
                "export-ssp".into(),
                s(&mid),
                "--fmu".into(),
                fmu.clone(),
                "--lib".into(),
                lib.clone(),
                "-o".into(),
            ],
            out: base.join("x.ssp"),
            within: Duration::from_millis(1000),
        },
        Target {
            args: vec![
                "export-world".into(),
                s(&mid),
                "--lib".into(),
                lib.clone(),
                "-o".into(),
            ],
            out: base.join("w.fmu"),
            within: Duration::from_millis(1000),
        },
    ];
    let mut interrupted = 0;
    for t in &targets {
        for (sig, signal, code) in [("INT", libc::SIGINT, 130), ("TERM", libc::SIGTERM, 143)] {
            // After the binary's start-up (its handler is installed first thing in main).
            let ms = rng.random_range(30..t.within.as_millis() as u64);
            // A killed run cannot remove the FMU copy the `fmi` crate unpacked into the temp
            // folder: it goes into this test's scratch folder, not the system's.
            let child = testbench()
                .env("TMPDIR", &child_tmp)
                .args(&t.args)
                .arg(&t.out)
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap();
            std::thread::sleep(Duration::from_millis(ms));
            // SAFETY: kill(2) sends a signal to the child this test spawned.
            assert_eq!(unsafe { libc::kill(child.id() as i32, signal) }, 0);
            let o = child.wait_with_output().unwrap();
            let stderr = String::from_utf8_lossy(&o.stderr);
            let what = format!("{} with SIG{sig} after {ms} ms", t.args[0]);
            println!("{what}: exit {:?}", o.status.code());
            match o.status.code() {
                Some(c) if c == code => {
                    interrupted += 1;
                    let line = stderr
                        .lines()
                        .find(|l| l.contains("interrupted by"))
                        .unwrap_or_else(|| panic!("{what}: no message: {stderr}"));
                    assert!(line.starts_with("testbench: interrupted by SIG"), "{line}");
                    assert!(!t.out.exists(), "{what}: {} half-written", t.out.display());
                }
                Some(0) => assert!(t.out.exists(), "{what}: done before the signal"),
                c => panic!("{what}: exit {c:?}: {stderr}"),
            }
            assert_eq!(partials(&base), Vec::<String>::new(), "{what}");
            let _ = std::fs::remove_dir_all(&t.out);
            let _ = std::fs::remove_file(&t.out);
        }
    }
    // Each command takes longer than its moments: every signal hits it mid-work.
    assert_eq!(interrupted, 8, "{interrupted} of 8 interrupted");
}
