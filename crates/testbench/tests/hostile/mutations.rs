//! A seeded property test that mutates every bundled scenario (names, values, keys): a clear
//! error or a run, never a panic, never a file outside the output folder.

use super::{common, fresh, short, testbench, text_of, tree};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;

/// Hostile names a mutation gives a robot.
const NAMES: &[&str] = &[
    "../../escape",
    "/etc/passwd",
    "a/b",
    ".",
    "..",
    ".hidden",
    "bot #1",
    "50% <b>&amp;</b>",
    "x\ny",
    "é漢字",
    "C:\\\\win",
    "-rf",
];

/// The numbers a mutation puts into a numeric key.
const VALUES: &[f64] = &[0.0, -1.0, 1e300, -1e300, 1e-300, 1e12, 0.5, 3.0, 1e6];

/// Every numeric key of `doc` as a path of table keys and array indices.
fn numeric_paths(v: &toml::Value, at: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    match v {
        toml::Value::Table(t) => {
            for (k, sub) in t {
                at.push(k.clone());
                numeric_paths(sub, at, out);
                at.pop();
            }
        }
        toml::Value::Array(a) => {
            for (i, sub) in a.iter().enumerate() {
                at.push(i.to_string());
                numeric_paths(sub, at, out);
                at.pop();
            }
        }
        toml::Value::Float(_) | toml::Value::Integer(_) => out.push(at.clone()),
        _ => {}
    }
}

fn at_mut<'a>(v: &'a mut toml::Value, path: &[String]) -> Option<&'a mut toml::Value> {
    path.iter().try_fold(v, |v, k| match v {
        toml::Value::Table(t) => t.get_mut(k),
        toml::Value::Array(a) => a.get_mut(k.parse::<usize>().ok()?),
        _ => None,
    })
}

/// One random mutation of the scenario `doc`, described.
fn mutate(doc: &mut toml::Value, rng: &mut ChaCha8Rng) -> String {
    match rng.random_range(0..3) {
        0 => {
            // A robot's name, and every leader that names it.
            let robots = doc["robots"].as_array().map_or(0, Vec::len);
            let i = rng.random_range(0..robots);
            let new = NAMES[rng.random_range(0..NAMES.len())].to_string();
            let old = doc["robots"][i]["name"].as_str().unwrap_or("").to_string();
            for r in doc["robots"].as_array_mut().into_iter().flatten() {
                if r.get("leader").and_then(|l| l.as_str()) == Some(old.as_str()) {
                    r["leader"] = toml::Value::String(new.clone());
                }
            }
            doc["robots"][i]["name"] = toml::Value::String(new.clone());
            format!("robots[{i}].name = {new:?}")
        }
        1 => {
            let mut paths = Vec::new();
            numeric_paths(doc, &mut Vec::new(), &mut paths);
            let p = &paths[rng.random_range(0..paths.len())];
            let v = VALUES[rng.random_range(0..VALUES.len())];
            if let Some(slot) = at_mut(doc, p) {
                *slot = match slot {
                    toml::Value::Integer(_) => toml::Value::Integer(v as i64),
                    _ => toml::Value::Float(v),
                };
            }
            format!("{} = {v:e}", p.join("."))
        }
        _ => {
            let mut paths = Vec::new();
            numeric_paths(doc, &mut Vec::new(), &mut paths);
            let p = paths[rng.random_range(0..paths.len())].clone();
            let (last, parent) = p.split_last().unwrap();
            if let Some(toml::Value::Table(t)) = at_mut(doc, parent) {
                t.remove(last);
            }
            format!("dropped {}", p.join("."))
        }
    }
}

#[test]
fn mutated_bundled_scenarios_give_a_clear_error_or_a_run_never_a_panic_or_a_file_outside_out() {
    let cases: usize = std::env::var("HOSTILE_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(32);
    let seed: u64 = std::env::var("HOSTILE_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(18);
    println!("{cases} mutated scenarios from seed {seed} (HOSTILE_CASES, HOSTILE_SEED)");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut files: Vec<PathBuf> = std::fs::read_dir(common::root().join("models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let n = p.to_string_lossy();
            n.ends_with(".toml") && !n.ends_with(".design.toml")
        })
        .collect();
    files.sort();
    let base = fresh("hostile-property");
    let (mut ran, mut refused) = (0, 0);
    for case in 0..cases {
        let file = &files[case % files.len()];
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        let mut doc: toml::Value = toml::from_str(&short(&name, 0.2)).unwrap();
        let what: Vec<String> = (0..rng.random_range(1..4))
            .map(|_| mutate(&mut doc, &mut rng))
            .collect();
        let dir = base.join(format!("case{case}"));
        std::fs::create_dir_all(&dir).unwrap();
        let scenario = dir.join("s.toml");
        std::fs::write(&scenario, toml::to_string(&doc).unwrap()).unwrap();
        let before = tree(&base);
        let out = dir.join("o");
        let o = testbench()
            .arg("run")
            .arg(&scenario)
            .args(["--plant", "unicycle", "--fmu"])
            .arg(common::fmu())
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let (stdout, stderr) = text_of(&o);
        let shown = format!("case {case} ({name}: {})", what.join(", "));
        println!("{shown}: exit {:?}", o.status.code());
        match o.status.code() {
            Some(0) => {
                ran += 1;
                assert!(out.join("summary.json").is_file(), "{shown}");
            }
            Some(1) => {
                refused += 1;
                assert!(
                    stderr.contains(&scenario.display().to_string()),
                    "{shown}: the error names the file: {stderr}"
                );
                assert!(!stderr.contains("should not occur"), "{shown}: {stderr}");
                assert!(!out.exists(), "{shown}: a refused run left its folder");
            }
            c => panic!("{shown}: exit {c:?}: {stdout}{stderr}"),
        }
        for p in tree(&base).difference(&before) {
            assert!(
                p.starts_with(&format!("case{case}/o")),
                "{shown}: {p} written outside --out"
            );
            assert!(!p.contains(".partial-"), "{shown}: {p} left behind");
        }
    }
    println!("{ran} ran, {refused} refused");
    assert!(ran + refused == cases);
}
