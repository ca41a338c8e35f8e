//! `merge` refuses shards by content, not only by name (issue 12): each shard's `sweep.json`
//! carries the SHA-256 of the scenario (its text and the gains files it names) and of the
//! `.fmu` file; shards of a scenario with one byte changed, or run with another FMU (the same
//! law re-packed), are refused naming both shards and the key; equal shards merge (the
//! byte-identical merge is `tests/sweep.rs`'s).

mod common;

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use testbench::sweep::{merge, output, sweep_main};

/// Shard `k` of 2 of a 6-seed sweep of `scenario` with `fmu`, into `out`.
fn shard(scenario: &Path, fmu: &Path, k: usize, out: &Path) {
    let a: Vec<String> = [
        scenario.display().to_string(),
        "--seeds".into(),
        "6".into(),
        "--plant".into(),
        "unicycle".into(),
        "--jobs".into(),
        "2".into(),
        "--shard".into(),
        format!("{k}/2"),
        "--fmu".into(),
        fmu.display().to_string(),
        "--out".into(),
        out.display().to_string(),
    ]
    .into();
    assert_eq!(sweep_main(&a), ExitCode::SUCCESS, "{a:?}");
}

/// The packed FMU re-zipped without compression: the same files (the same binary and
/// modelDescription.xml), other archive bytes.
fn repacked(fmu: &Path, to: &Path) -> PathBuf {
    let mut zin = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    let mut zout = zip::ZipWriter::new(std::fs::File::create(to).unwrap());
    let opt =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    for i in 0..zin.len() {
        let mut f = zin.by_index(i).unwrap();
        let name = f.name().to_string();
        if f.is_dir() {
            zout.add_directory(name, opt).unwrap();
            continue;
        }
        let mut bytes = Vec::new();
        f.read_to_end(&mut bytes).unwrap();
        zout.start_file(name, opt).unwrap();
        zout.write_all(&bytes).unwrap();
    }
    zout.finish().unwrap();
    to.to_path_buf()
}

fn refusal(dirs: &[&Path]) -> String {
    let d: Vec<PathBuf> = dirs.iter().map(|p| p.to_path_buf()).collect();
    merge::merge(&d).unwrap_err().to_string()
}

#[test]
fn shards_of_other_scenario_bytes_or_another_fmu_are_refused() {
    let dir = common::scratch("merge-refusal");
    let fmu = common::fmu();
    let text = std::fs::read_to_string(common::root().join("models/example2.toml")).unwrap();
    let a = dir.join("a.toml");
    std::fs::write(&a, &text).unwrap();
    // One byte more in a comment: the same name, the same runs, another input.
    let b = dir.join("b.toml");
    std::fs::write(&b, text.replacen("# Example 2", "# Example 2.", 1)).unwrap();
    assert_ne!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());

    let (a1, a2, b2, f2) = (
        dir.join("a1"),
        dir.join("a2"),
        dir.join("b2"),
        dir.join("f2"),
    );
    shard(&a, fmu, 1, &a1);
    shard(&a, fmu, 2, &a2);
    shard(&b, fmu, 2, &b2);
    let other_fmu = repacked(fmu, &dir.join("Other.fmu"));
    shard(&a, &other_fmu, 2, &f2);

    // Equal shards merge.
    let (meta, records) = merge::merge(&[a1.clone(), a2.clone()]).unwrap();
    assert_eq!(records.len(), 6);
    assert_eq!(meta.scenario_sha256.len(), 64);
    assert!(meta.fmu_sha256.as_ref().is_some_and(|h| h.len() == 64));

    // The changed byte: the name is the same, the content hash is not.
    let (mb, _) = output::read(&b2).unwrap();
    assert_eq!(mb.run.scenario, meta.run.scenario, "same name");
    let e = refusal(&[&a1, &b2]);
    assert!(
        e.contains("scenario_sha256")
            && e.contains(&mb.scenario_sha256)
            && e.contains(&meta.scenario_sha256)
            && e.contains("b2")
            && e.contains("a1"),
        "{e}"
    );
    // Another FMU file (the same law, other bytes): refused on fmu_sha256.
    let e = refusal(&[&a1, &f2]);
    assert!(
        e.contains("fmu_sha256") && e.contains("f2") && e.contains("a1"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
