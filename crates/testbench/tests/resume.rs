//! Sweeps that lose nothing (issue 12): the testbench binary SIGKILLed at seeded random moments,
//! several times, and resumed with `--resume` each time, ends with `sweep.csv` / `sweep.json`
//! byte for byte those of an uninterrupted sweep; so does a shard (merged with its sibling);
//! a hand-torn journal line is redone, a corrupt complete line refused. Example 2 on the
//! unicycle plant with the packed FMU: about 20 runs/s on two threads, so 40 seeds take ~2 s.

mod common;

use rand::{Rng, SeedableRng};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::time::{Duration, Instant};
use testbench::sweep::{journal, merge_main, output};

const SEEDS: &str = "40";

fn testbench(extra: &[&str], out: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_testbench"));
    // A killed sweep cannot remove the FMU copies the `fmi` crate unpacked into the temp folder:
    // they go into this binary's scratch folder, not the system's.
    c.env("TMPDIR", common::scratch("child-tmp"))
        .arg("sweep")
        .arg(common::root().join("models/example2.toml"))
        .args(["--seeds", SEEDS, "--plant", "unicycle", "--jobs", "2"])
        .arg("--fmu")
        .arg(common::fmu())
        .arg("--out")
        .arg(out)
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    c
}

fn sweep_ok(extra: &[&str], out: &Path) {
    let o = testbench(extra, out).output().expect("start testbench");
    assert!(
        o.status.success(),
        "testbench sweep {extra:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Runs the sweep into `out` with `--resume`, SIGKILLs it `kills` times at seeded random
/// moments (each before it could finish: the delays are drawn below an uninterrupted sweep's
/// wall time), then lets a last `--resume` finish. Returns how many runs the journal held
/// before each kill's successor started (so the test can see that kills landed mid-sweep).
fn kill_and_resume(
    extra: &[&str],
    out: &Path,
    kills: usize,
    full: Duration,
    seed: u64,
) -> Vec<usize> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let journal = journal::path_for(out);
    let mut recorded = Vec::new();
    for _ in 0..kills {
        let mut args = extra.to_vec();
        args.push("--resume");
        let mut child = testbench(&args, out).spawn().expect("start testbench");
        let at = full.mul_f64(rng.random_range(0.05..0.9));
        let started = Instant::now();
        while started.elapsed() < at {
            if child.try_wait().expect("poll").is_some() {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        // Child::kill is SIGKILL on Unix: no destructor, no flush, no cleanup runs.
        let _ = child.kill();
        let status = child.wait().expect("wait");
        assert!(
            !status.success() || !journal.exists(),
            "a sweep that finished removes its journal"
        );
        let lines = std::fs::read(&journal).map_or(0, |b| b.split(|&c| c == b'\n').count());
        recorded.push(lines.saturating_sub(2));
    }
    sweep_ok(
        &["--resume"]
            .iter()
            .chain(extra)
            .copied()
            .collect::<Vec<_>>(),
        out,
    );
    assert!(
        !journal.exists(),
        "{}: left after the sweep",
        journal.display()
    );
    recorded
}

fn same_files(a: &Path, b: &Path) {
    for file in [output::CSV, output::JSON] {
        let (x, y) = (
            std::fs::read(a.join(file)).unwrap(),
            std::fs::read(b.join(file)).unwrap(),
        );
        assert!(
            x == y,
            "{file}: {} differs from {}",
            b.display(),
            a.display()
        );
    }
}

#[test]
fn killed_and_resumed_sweeps_equal_an_uninterrupted_one_byte_for_byte() {
    let dir = common::scratch("resume");
    // Into folders that do not exist yet, as the docs' Slurm script's `--out sweep/NAME/shard-K`
    // does: the journal beside the output folder needs its parents too.
    let whole = dir.join("not/yet/whole");
    let started = Instant::now();
    sweep_ok(&[], &whole);
    let full = started.elapsed();

    let killed = dir.join("killed");
    let recorded = kill_and_resume(&[], &killed, 4, full, 12);
    eprintln!("whole sweep of {SEEDS} in {full:?}; runs recorded at the kills: {recorded:?}");
    same_files(&whole, &killed);
    // The kills must have landed mid-sweep at least once, or the test shows nothing: with
    // delays of 5 % to 90 % of a full sweep's time some kill finds a partial journal.
    assert!(
        recorded.iter().any(|&n| n > 0 && n < 40),
        "no kill interrupted the runs: {recorded:?}"
    );

    // A shard resumes too (its own journal beside its folder): killed shard 2 of 2 merged
    // with an uninterrupted shard 1 is the whole sweep.
    let (s1, s2) = (dir.join("s1"), dir.join("s2"));
    sweep_ok(&["--shard", "1/2"], &s1);
    let rec2 = kill_and_resume(&["--shard", "2/2"], &s2, 2, full / 2, 7);
    eprintln!("shard 2/2: runs recorded at the kills: {rec2:?}");
    let merged = dir.join("merged");
    let fmu = common::fmu().display().to_string();
    let m: Vec<String> = [
        s2.display().to_string(),
        s1.display().to_string(),
        "--out".into(),
        merged.display().to_string(),
        "--fmu".into(),
        fmu,
    ]
    .into();
    assert_eq!(merge_main(&m), ExitCode::SUCCESS);
    same_files(&whole, &merged);
    std::fs::remove_dir_all(&dir).ok();
}

/// The journal lines of `whole`'s sweep as a killed sweep would have left them: the header and
/// the runs `keep`, from a journal written by the library for the same meta.
fn journal_of(whole: &Path, keep: std::ops::Range<usize>, at: &Path) -> PathBuf {
    let (meta, records) = output::read(whole).unwrap();
    let path = journal::path_for(at);
    let j = journal::Journal::create(&path, &meta).unwrap();
    for r in &records[keep] {
        j.append(r).unwrap();
    }
    path
}

#[test]
fn a_torn_journal_line_is_redone_and_a_corrupt_one_refused() {
    let dir = common::scratch("torn");
    let whole = dir.join("whole");
    sweep_ok(&[], &whole);

    // 10 runs recorded, then the 11th's line cut mid-record (no newline): a kill mid-write.
    let torn = dir.join("torn");
    let path = journal_of(&whole, 0..11, &torn);
    let text = std::fs::read_to_string(&path).unwrap();
    let last_start = text.trim_end().rfind('\n').unwrap() + 1;
    let cut = last_start + (text.len() - last_start) / 2;
    std::fs::write(&path, &text[..cut]).unwrap();
    let o = testbench(&["--resume"], &torn).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("torn last record") && err.contains("10 of 40 runs recorded"),
        "the torn line is named and not counted: {err}"
    );
    same_files(&whole, &torn);

    // A complete line ending in its newline but lost its newline only (cut just before it):
    // still torn, redone, never taken half-trusted.
    let nl = dir.join("nl");
    let path = journal_of(&whole, 0..5, &nl);
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, text.trim_end()).unwrap();
    let o = testbench(&["--resume"], &nl).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("4 of 40 runs recorded"), "{err}");
    same_files(&whole, &nl);

    // A corrupt complete line is not a kill's doing: refused with the journal and the line,
    // and no output folder is made.
    let bad = dir.join("bad");
    let path = journal_of(&whole, 0..5, &bad);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    lines[3] = "{\"index\": 2, \"seed\": \"oops\"}";
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    let o = testbench(&["--resume"], &bad).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains(".bad.journal") && err.contains("line 4") && err.contains("corrupt"),
        "{err}"
    );
    assert!(!bad.exists(), "a refused resume writes no folder");

    // A journal of another sweep (here: another number of seeds) is refused, naming the key.
    let other = dir.join("other");
    journal_of(&whole, 0..5, &other);
    let mut c = Command::new(env!("CARGO_BIN_EXE_testbench"));
    c.arg("sweep")
        .arg(common::root().join("models/example2.toml"))
        .args(["--seeds", "41", "--plant", "unicycle", "--resume", "--out"])
        .arg(&other)
        .arg("--fmu")
        .arg(common::fmu());
    let o = c.output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("`plan`") && err.contains("another sweep"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
