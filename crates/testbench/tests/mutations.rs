//! Bad input, never a panic (issue 12, the testbench's side): the bundled scenarios
//! (models/*.toml but the design specs) mutated: a key dropped, a value of the wrong type, NaN,
//! inf, huge, negative, zero, an unknown key, the text truncated. Each is loaded and prepared
//! through the library (`Scenario::from_toml_str`, then the sweep's certificates,
//! `bound::Certificates::of`) in process: it gives a prepared scenario or an error naming the
//! file, the key and the value, never a panic. A subset goes through the binary
//! (`testbench run --no-plots`, unicycle plant, a 0.05 s run): a clean exit (0 with its folder,
//! or 1 naming the file), never a panic (101) or a signal, and a failed run leaves no folder.

mod common;

use formation_sim::Scenario;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use std::process::Command;
use testbench::bound::Certificates;

/// One step of a path into a TOML document: a key of a table or an entry of an array of tables.
#[derive(Debug, Clone, PartialEq)]
enum Seg {
    Key(String),
    Idx(usize),
}

fn shown(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) if s.is_empty() => s.push_str(k),
            Seg::Key(k) => s.push_str(&format!(".{k}")),
            Seg::Idx(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// Every path to a value in `v`: keys of tables and the entries of arrays of tables, recursed
/// into; any other array (K, a point) is one value.
fn paths(v: &toml::Value, prefix: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    match v {
        toml::Value::Table(t) => {
            for (k, sub) in t {
                prefix.push(Seg::Key(k.clone()));
                out.push(prefix.clone());
                paths(sub, prefix, out);
                prefix.pop();
            }
        }
        toml::Value::Array(a) if a.iter().all(toml::Value::is_table) => {
            for (i, sub) in a.iter().enumerate() {
                prefix.push(Seg::Idx(i));
                paths(sub, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

fn at<'a>(v: &'a mut toml::Value, path: &[Seg]) -> &'a mut toml::Value {
    path.iter().fold(v, |v, seg| match (seg, v) {
        (Seg::Key(k), toml::Value::Table(t)) => t.get_mut(k).expect("a path of the document"),
        (Seg::Idx(i), toml::Value::Array(a)) => &mut a[*i],
        _ => unreachable!("a path of the document"),
    })
}

/// A mutated scenario: its text, what was done, and the key / value an error must name.
struct Mutation {
    text: String,
    what: String,
    /// The key's last name (None: a truncation, which only the file can be asked of).
    key: Option<String>,
    /// Forms of the value an error may show (empty: not asked, e.g. a dropped key).
    value: Vec<String>,
    /// The certificates depend on this mutation (it touched a certify table or a K).
    certify: bool,
}

fn float_forms(x: f64) -> Vec<String> {
    let mut v = vec![format!("{x}"), format!("{x:?}"), format!("{x:e}")];
    if x.is_nan() {
        v.push("nan".into());
    }
    if x.is_infinite() {
        v.push("inf".into());
    }
    v
}

/// The replacement values of a key: wrong types, NaN, inf, huge, negative, zero, and for
/// arrays one entry short or a NaN entry. With the forms an error may show them in.
fn bad_values(old: &toml::Value) -> Vec<(String, toml::Value, Vec<String>)> {
    let f = |x: f64| (format!("{x:?}"), toml::Value::Float(x), float_forms(x));
    let mut v = vec![
        (
            "a string".into(),
            toml::Value::String("zz".into()),
            vec!["zz".into()],
        ),
        (
            "a bool".into(),
            toml::Value::Boolean(true),
            vec!["true".into()],
        ),
        (
            "an empty array".into(),
            toml::Value::Array(vec![]),
            vec!["[]".into(), "array".into(), "sequence".into()],
        ),
        f(f64::NAN),
        f(f64::INFINITY),
        f(-f64::INFINITY),
        f(1e308),
        f(-1e308),
        f(0.0),
        (
            "i64::MAX".into(),
            toml::Value::Integer(i64::MAX),
            // As an f64 printed in full (9223372036854775807 rounds to ...776000).
            vec![
                i64::MAX.to_string(),
                format!("{:?}", i64::MAX as f64),
                format!("{}", i64::MAX as f64),
            ],
        ),
    ];
    match old {
        toml::Value::Float(x) => v.push(f(-x)),
        toml::Value::Integer(x) => v.push((
            "negated".into(),
            toml::Value::Integer(-x),
            vec![(-x).to_string()],
        )),
        toml::Value::Array(a) if !a.is_empty() => {
            let mut short = a.clone();
            short.pop();
            v.push(("one entry short".into(), toml::Value::Array(short), vec![]));
            let mut nan = a.clone();
            nan[0] = toml::Value::Float(f64::NAN);
            v.push(("a NaN entry".into(), toml::Value::Array(nan), vec![]));
        }
        _ => {}
    }
    v
}

fn touches_certificate(path: &[Seg]) -> bool {
    path.iter()
        .any(|s| matches!(s, Seg::Key(k) if k == "certify" || k == "K"))
}

fn mutations(text: &str) -> Vec<Mutation> {
    let doc: toml::Value = toml::Value::Table(text.parse().expect("a bundled scenario parses"));
    let mut all = Vec::new();
    paths(&doc, &mut Vec::new(), &mut all);
    let mut out = Vec::new();
    let emit = |v: &toml::Value| toml::to_string(v).expect("toml writes what it read");
    for path in &all {
        let (last, parent) = path.split_last().unwrap();
        let Seg::Key(name) = last else { continue };
        let mut dropped = doc.clone();
        if let toml::Value::Table(t) = at(&mut dropped, parent) {
            t.remove(name);
        }
        out.push(Mutation {
            text: emit(&dropped),
            what: format!("dropped `{}`", shown(path)),
            key: Some(name.clone()),
            value: vec![],
            certify: touches_certificate(path),
        });
        let old = at(&mut doc.clone(), path).clone();
        if old.is_table() {
            // An unknown key inside every table.
            let mut m = doc.clone();
            if let toml::Value::Table(t) = at(&mut m, path) {
                t.insert("not_a_key".into(), toml::Value::Float(1.0));
            }
            out.push(Mutation {
                text: emit(&m),
                what: format!("unknown key in `{}`", shown(path)),
                key: Some("not_a_key".into()),
                value: vec![],
                certify: touches_certificate(path),
            });
            continue;
        }
        for (what, value, forms) in bad_values(&old) {
            let mut m = doc.clone();
            *at(&mut m, path) = value;
            out.push(Mutation {
                text: emit(&m),
                what: format!("`{}` = {what}", shown(path)),
                key: Some(name.clone()),
                value: forms,
                certify: touches_certificate(path),
            });
        }
    }
    let mut top = doc.clone();
    if let toml::Value::Table(t) = &mut top {
        t.insert("not_a_key".into(), toml::Value::Float(1.0));
    }
    out.push(Mutation {
        text: emit(&top),
        what: "unknown top-level key".into(),
        key: Some("not_a_key".into()),
        value: vec![],
        certify: false,
    });
    // Truncations at 16 spread byte offsets (on char boundaries).
    for i in 0..16 {
        let cut = i * text.len() / 16;
        if text.is_char_boundary(cut) {
            out.push(Mutation {
                text: text[..cut].to_string(),
                what: format!("truncated at byte {cut}"),
                key: None,
                value: vec![],
                certify: true,
            });
        }
    }
    out
}

fn no_panic<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|p| {
        p.downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "panic".into())
    })
}

/// Errors known to name the file but not the mutated key or value: none left (the noise kinds
/// are read externally tagged, a zero `certify.noise.*_bound` is named as the Delta's source, a
/// dropped `leader` is named in the `d0` / `certify` error it causes). Kept as the place to list
/// one, with why, should a new key need it.
fn known_gap(_m: &Mutation) -> bool {
    false
}

/// A position, length or speed (or a noise channel's bound, an error of one) set to +-1e308: the
/// scenario must refuse it at load (`MAX_POSITION`, `MAX_SPEED`), not simulate it. The
/// `[paper]` figures are only printed beside the measured ones, and the certify tables are the
/// designer's to check.
fn non_physical(m: &Mutation) -> bool {
    const PHYSICAL: &[&str] = &[
        "x", "y", "v", "radius", "a", "b", "speed", "lo", "hi", "bound", "sigma", "clip",
    ];
    !m.what.starts_with("`certify")
        && !m.what.starts_with("`paper.")
        && !m.what.contains("].certify.")
        && (m.what.ends_with("= 1e308") || m.what.ends_with("= -1e308"))
        && m.key.as_deref().is_some_and(|k| PHYSICAL.contains(&k))
}

/// What is wrong with an error's message for `m` (None: it names the file, key and value).
fn missing(msg: &str, origin: &str, m: &Mutation) -> Option<String> {
    if !msg.contains(origin) {
        return Some("the file".into());
    }
    if let Some(k) = &m.key
        && !msg.contains(k.as_str())
    {
        return Some(format!("the key `{k}`"));
    }
    if !m.value.is_empty() && !m.value.iter().any(|v| msg.contains(v.as_str())) {
        return Some(format!("the value (one of {:?})", m.value));
    }
    None
}

fn scenarios() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(common::root().join("models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let n = p.to_string_lossy();
            n.ends_with(".toml") && !n.ends_with(".design.toml")
        })
        .collect();
    v.sort();
    v
}

// Over 80 lines: one loop over the mutations whose checks read best together.
#[test]
fn mutated_scenarios_load_and_prepare_or_name_file_key_and_value() {
    let models = common::root().join("models");
    let files = scenarios();
    assert!(
        files.len() >= 6,
        "the bundled scenarios are found: {files:?}"
    );
    let started = std::time::Instant::now();
    let (mut tried, mut loaded, mut certified, mut gaps) = (0usize, 0usize, 0usize, 0usize);
    let mut failures = Vec::new();
    for path in &files {
        let text = std::fs::read_to_string(path).unwrap();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        for (n, m) in mutations(&text).into_iter().enumerate() {
            tried += 1;
            let origin = format!("{name}#{n}");
            let fail = |why: String| format!("{origin} ({}): {why}", m.what);
            match no_panic(|| Scenario::from_toml_str(&m.text, &origin, &models)) {
                Err(p) => failures.push(fail(format!("load panicked: {p}"))),
                Ok(Err(e)) => {
                    let msg = e.to_string();
                    if !msg.contains(&origin) {
                        failures.push(fail(format!("error without the file: {msg}")));
                    } else if let Some(what) = missing(&msg, &origin, &m) {
                        if known_gap(&m) {
                            gaps += 1;
                        } else {
                            failures.push(fail(format!("error without {what}: {msg}")));
                        }
                    }
                }
                Ok(Ok(sc)) => {
                    loaded += 1;
                    if non_physical(&m) {
                        failures.push(fail("a non-physical magnitude was accepted".into()));
                    }
                    // Prepare as a sweep does: the certificates (an LMI solve per follower)
                    // depend only on the certify tables and the gains, so they are made for
                    // the mutations of those (the others certify what the bundled file does).
                    if m.certify {
                        certified += 1;
                        match no_panic(|| Certificates::of(&sc)) {
                            Err(p) => failures.push(fail(format!("certify panicked: {p}"))),
                            Ok(c) => {
                                let followers = sc
                                    .robots
                                    .iter()
                                    .enumerate()
                                    .filter(|(_, r)| r.leader.is_some() && r.certify.is_some());
                                for (i, r) in followers {
                                    let spec = r.certify.as_ref().unwrap();
                                    if c.get(i, spec, &r.params.k).is_none() {
                                        failures.push(fail(format!("{} not certified", r.name)));
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    let secs = started.elapsed().as_secs_f64();
    println!(
        "{tried} mutated scenarios from {} files: {loaded} loaded, {certified} of them \
         certified, {gaps} errors of the known gaps without key or value, {} failures, \
         {secs:.1} s",
        files.len(),
        failures.len()
    );
    assert!(tried >= 2000, "a few thousand mutations: {tried}");
    assert!(
        loaded > 0 && loaded < tried,
        "both outcomes occur: {loaded} of {tried}"
    );
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// The keys whose mutations would make the binary's run long (1e308 s of simulated time, a
/// 1e-308 s step): the library test covers them; the binary gets the others.
const SLOW_KEYS: &[&str] = &["duration", "physics_step", "control_period"];

#[test]
fn the_binary_on_mutated_scenarios_exits_cleanly_and_leaves_no_folder_on_failure() {
    let dir = common::scratch("mutations-bin");
    let fmu = common::fmu();
    let (mut tried, mut ok) = (0usize, 0usize);
    let mut failures = Vec::new();
    for path in scenarios() {
        // A 0.05 s run: the mutations of the rest of the file, not of its length.
        let text = std::fs::read_to_string(&path)
            .unwrap()
            .lines()
            .filter(|l| !l.starts_with("duration") && !l.starts_with("steady_from"))
            .collect::<Vec<_>>()
            .join("\n");
        let text = format!("duration = 0.05\nsteady_from = 0.02\n{text}\n");
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let all = mutations(&text);
        // Every 17th mutation (a prime: it walks across keys and kinds), not of a slow key.
        let picked = all.iter().enumerate().filter(|(n, m)| {
            n % 17 == 0
                && !SLOW_KEYS
                    .iter()
                    .any(|k| m.key.as_deref() == Some(k) || m.what.contains(&format!("`{k}`")))
        });
        for (n, m) in picked {
            tried += 1;
            let file = dir.join(format!("{}-{n}.toml", name.trim_end_matches(".toml")));
            std::fs::write(&file, &m.text).unwrap();
            let out = dir.join(format!("out-{tried}"));
            let o = Command::new(env!("CARGO_BIN_EXE_testbench"))
                .arg("run")
                .arg(&file)
                .args(["--no-plots", "--plant", "unicycle", "--fmu"])
                .arg(fmu)
                .arg("--out")
                .arg(&out)
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            let what = format!("{} ({})", file.display(), m.what);
            match o.status.code() {
                Some(0) => {
                    ok += 1;
                    if !out.join("summary.json").is_file() {
                        failures.push(format!("{what}: exit 0 without summary.json"));
                    }
                }
                Some(1) => {
                    if out.exists() {
                        failures.push(format!("{what}: a failed run left {}", out.display()));
                    }
                    if !err.contains(&file.display().to_string()) {
                        failures.push(format!("{what}: the error does not name the file: {err}"));
                    }
                }
                c => failures.push(format!("{what}: exit {c:?}: {err}")),
            }
            let partial = std::fs::read_dir(&dir)
                .unwrap()
                .filter_map(|e| e.ok())
                .any(|e| e.file_name().to_string_lossy().contains(".partial-"));
            if partial {
                failures.push(format!("{what}: a staging folder was left behind"));
            }
        }
    }
    println!(
        "{tried} mutated scenarios through the binary: {ok} ran, {} failures",
        failures.len()
    );
    assert!(tried >= 60, "a subset of some size: {tried}");
    assert!(ok > 0 && ok < tried, "both outcomes occur: {ok} of {tried}");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    std::fs::remove_dir_all(&dir).ok();
}
