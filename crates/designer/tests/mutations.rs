//! Bad input, never a panic (issue 12): the bundled design specs (models/*.design.toml,
//! tests/designer/specs/*.toml) and gains files, mutated (a key dropped, a value of the wrong type,
//! NaN, inf, huge, negative, zero, an unknown key, the text truncated), give a result or an error
//! that names the file (and, for a mutated value, the key), never a panic. The library runs
//! in-process on every mutation; the binary on a subset, where a failed job must leave its `-o`
//! file untouched (written to a temporary file and renamed only on success).

use designer::gains::gains_from_json;
use designer::{DesignError, certify, design};
use formation_spec::Spec;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn files(dir: &str, suffix: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(suffix))
        .collect();
    v.sort();
    v
}

/// One mutated input: its text, what was done, and the key it touched (None: the whole text).
struct Mutation {
    text: String,
    what: String,
    key: Option<String>,
}

/// Every (table path, key) of a TOML document.
fn toml_keys(t: &toml::Table, prefix: &[String], out: &mut Vec<Vec<String>>) {
    for (k, v) in t {
        let mut path = prefix.to_vec();
        path.push(k.clone());
        out.push(path.clone());
        if let toml::Value::Table(sub) = v {
            toml_keys(sub, &path, out);
        }
    }
}

fn toml_at<'a>(t: &'a mut toml::Table, path: &[String]) -> &'a mut toml::Table {
    path.iter().fold(t, |t, k| match t.get_mut(k) {
        Some(toml::Value::Table(sub)) => sub,
        _ => unreachable!("a table path"),
    })
}

/// The values a key is replaced by: wrong types, NaN, inf, huge, negative, zero.
fn bad_values(old: &toml::Value) -> Vec<(String, toml::Value)> {
    let mut v = vec![
        ("a string".to_string(), toml::Value::String("x".into())),
        ("a bool".to_string(), toml::Value::Boolean(true)),
        ("an empty array".to_string(), toml::Value::Array(vec![])),
        ("NaN".to_string(), toml::Value::Float(f64::NAN)),
        ("inf".to_string(), toml::Value::Float(f64::INFINITY)),
        ("1e308".to_string(), toml::Value::Float(1e308)),
        ("-1e308".to_string(), toml::Value::Float(-1e308)),
        ("0".to_string(), toml::Value::Float(0.0)),
        ("an integer".to_string(), toml::Value::Integer(i64::MAX)),
    ];
    match old {
        toml::Value::Float(x) => {
            v.push(("negated".to_string(), toml::Value::Float(-x)));
            v.push(("1e-300 times".to_string(), toml::Value::Float(x * 1e-300)));
        }
        toml::Value::Integer(x) => v.push(("negated".to_string(), toml::Value::Integer(-x))),
        toml::Value::Array(a) if !a.is_empty() => {
            let mut a2 = a.clone();
            a2.pop();
            v.push(("one entry short".to_string(), toml::Value::Array(a2)));
            let mut a3 = a.clone();
            a3[0] = toml::Value::Float(f64::NAN);
            v.push(("NaN first entry".to_string(), toml::Value::Array(a3)));
        }
        _ => {}
    }
    v
}

/// Truncations of a text at a spread of byte offsets (on char boundaries).
fn truncations(text: &str, count: usize) -> Vec<Mutation> {
    (0..count)
        .map(|i| i * text.len() / count)
        .filter(|&at| text.is_char_boundary(at))
        .map(|at| Mutation {
            text: text[..at].to_string(),
            what: format!("truncated at byte {at}"),
            key: None,
        })
        .collect()
}

fn spec_mutations(text: &str) -> Vec<Mutation> {
    let doc: toml::Table = text.parse().expect("a bundled spec parses");
    let mut keys = Vec::new();
    toml_keys(&doc, &[], &mut keys);
    let mut out = Vec::new();
    for path in &keys {
        let (last, parent) = path.split_last().unwrap();
        let mut dropped = doc.clone();
        toml_at(&mut dropped, parent).remove(last);
        out.push(Mutation {
            text: toml::to_string(&dropped).unwrap(),
            what: format!("dropped `{}`", path.join(".")),
            key: None,
        });
        let old = toml_at(&mut doc.clone(), parent)[last].clone();
        if old.is_table() {
            continue;
        }
        for (what, value) in bad_values(&old) {
            let mut m = doc.clone();
            toml_at(&mut m, parent).insert(last.clone(), value);
            // toml cannot serialise NaN / inf in every version: write them by hand.
            let text = toml::to_string(&m).unwrap();
            out.push(Mutation {
                text,
                what: format!("`{}` = {what}", path.join(".")),
                key: Some(last.clone()),
            });
        }
    }
    for parent in
        std::iter::once(vec![]).chain(keys.iter().filter(|p| doc_is_table(&doc, p)).cloned())
    {
        let mut m = doc.clone();
        toml_at(&mut m, &parent).insert("not_a_key".into(), toml::Value::Float(1.0));
        out.push(Mutation {
            text: toml::to_string(&m).unwrap(),
            what: format!("unknown key in [{}]", parent.join(".")),
            key: Some("not_a_key".into()),
        });
    }
    out.extend(truncations(text, 12));
    out
}

fn doc_is_table(doc: &toml::Table, path: &[String]) -> bool {
    let mut t = doc.clone();
    let (last, parent) = path.split_last().unwrap();
    toml_at(&mut t, parent)[last].is_table()
}

fn gains_mutations(text: &str) -> Vec<Mutation> {
    let v: serde_json::Value = serde_json::from_str(text).unwrap();
    let k = v["K"].clone();
    let with_k = |kv: serde_json::Value| {
        let mut m = v.clone();
        m["K"] = kv;
        m.to_string()
    };
    let mut out = Vec::new();
    let mut push = |text: String, what: &str, key: Option<&str>| {
        out.push(Mutation {
            text,
            what: what.to_string(),
            key: key.map(str::to_string),
        })
    };
    let mut dropped = v.clone();
    dropped.as_object_mut().unwrap().remove("K");
    push(dropped.to_string(), "dropped K", Some("K"));
    for (what, kv) in [
        ("K a string", serde_json::json!("x")),
        ("K null", serde_json::Value::Null),
        ("K empty", serde_json::json!([])),
        ("K a number", serde_json::json!(1.0)),
        ("K one row empty", serde_json::json!([[]])),
    ] {
        push(with_k(kv), what, Some("K"));
    }
    let rows = k.as_array().unwrap();
    for i in 0..rows.len() {
        for j in 0..rows[i].as_array().unwrap().len() {
            for (what, x) in [
                ("a string", serde_json::json!("NaN")),
                ("null", serde_json::Value::Null),
                ("huge", serde_json::json!(1e308)),
                ("huge negative", serde_json::json!(-1e308)),
                ("negated", serde_json::json!(-rows[i][j].as_f64().unwrap())),
                ("zero", serde_json::json!(0.0)),
                ("positive", serde_json::json!(50.0)),
            ] {
                let mut kk = k.clone();
                kk[i][j] = x;
                push(with_k(kk), &format!("K[{i}][{j}] {what}"), Some("K"));
            }
        }
        let mut short = k.clone();
        short[i].as_array_mut().unwrap().pop();
        push(with_k(short), &format!("K row {i} short"), Some("K"));
    }
    let mut extra = v.clone();
    extra["not_a_key"] = serde_json::json!(1);
    push(extra.to_string(), "unknown key", None);
    // JSON has no NaN: a literal one is a syntax error that must name the file.
    push(text.replacen("-", "NaN", 1), "literal NaN", None);
    push(text.replacen("-", "1e999", 1), "number out of range", None);
    for t in truncations(text, 10) {
        push(t.text, &t.what, None);
    }
    out
}

/// Runs `f`, turning a panic into a message.
fn no_panic<T>(what: &str, f: impl FnOnce() -> T) -> Result<T, String> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|p| {
        let msg = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        eprintln!("PANIC {what}: {msg}");
        format!("{what}: panicked: {msg}")
    })
}

/// Checks that an input error names the file and, for a mutated value, the key.
fn check_error(e: &DesignError, origin: &str, m: &Mutation) -> Result<(), String> {
    let msg = e.to_string();
    if e.is_input_error() {
        if !msg.contains(origin) {
            return Err(format!(
                "{origin} ({}): error without the file: {msg}",
                m.what
            ));
        }
        if let Some(key) = &m.key
            && !msg.contains(key.as_str())
        {
            return Err(format!(
                "{origin} ({}): error without the key `{key}`: {msg}",
                m.what
            ));
        }
    }
    Ok(())
}

#[test]
fn mutated_specs_and_gains_never_panic_and_name_file_and_key() {
    let specs: Vec<PathBuf> = files("models", ".design.toml")
        .into_iter()
        .chain(files("tests/designer/specs", ".toml"))
        .collect();
    let gains = files("tests/designer/specs", ".gains.json");
    assert!(
        specs.len() >= 20 && gains.len() >= 8,
        "the bundled inputs are found"
    );
    let mut failures = Vec::new();
    let (mut tried, mut solved) = (0, 0);
    // Every mutation that parses is designed (or certified with the spec's own gains).
    let mut parsed = 0usize;
    for path in &specs {
        let text = std::fs::read_to_string(path).unwrap();
        let origin = path.file_name().unwrap().to_string_lossy().to_string();
        let gains_text = std::fs::read_to_string(path.with_extension("gains.json")).ok();
        for m in spec_mutations(&text) {
            tried += 1;
            match no_panic(&m.what, || {
                Spec::from_toml_str(&m.text, &origin).map_err(DesignError::from)
            }) {
                Err(p) => failures.push(format!("{origin}: {p}")),
                Ok(Err(e)) => failures.extend(check_error(&e, &origin, &m).err()),
                Ok(Ok(spec)) => {
                    parsed += 1;
                    solved += 1;
                    let k = gains_text
                        .as_deref()
                        .map(|g| gains_from_json(g, "gains.json").unwrap());
                    let start = std::time::Instant::now();
                    let run = no_panic(&m.what, || match &k {
                        Some(k) => certify(&spec, k).map(|_| ()),
                        None => design(&spec).map(|_| ()),
                    });
                    if start.elapsed().as_secs_f64() > 1.0 {
                        println!(
                            "slow: {origin} ({}): {:.1} s",
                            m.what,
                            start.elapsed().as_secs_f64()
                        );
                    }
                    if let Err(p) = run {
                        failures.push(format!("{origin}: {p}"));
                    }
                }
            }
        }
    }
    // The gains files against their own spec.
    for path in &gains {
        let text = std::fs::read_to_string(path).unwrap();
        let origin = path.file_name().unwrap().to_string_lossy().to_string();
        let spec_path = PathBuf::from(path.to_string_lossy().replace(".gains.json", ".toml"));
        let spec = Spec::from_file(&spec_path).unwrap();
        for m in gains_mutations(&text) {
            tried += 1;
            match no_panic(&m.what, || gains_from_json(&m.text, &origin)) {
                Err(p) => failures.push(format!("{origin}: {p}")),
                Ok(Err(e)) => failures.extend(check_error(&e, &origin, &m).err()),
                Ok(Ok(k)) => {
                    solved += 1;
                    if let Err(p) = no_panic(&m.what, || certify(&spec, &k)) {
                        failures.push(format!("{origin}: {p}"));
                    }
                }
            }
        }
    }
    println!(
        "{tried} mutated inputs, {parsed} specs parsed, {solved} solved: {} failures",
        failures.len()
    );
    assert!(tried >= 2000, "a few thousand mutations: {tried}");
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn the_binary_on_mutated_inputs_exits_cleanly_and_never_leaves_a_partial_output() {
    let bin = env!("CARGO_BIN_EXE_designer");
    let dir = tempfile::tempdir().unwrap();
    let spec_text = std::fs::read_to_string(root().join("models/example2.design.toml")).unwrap();
    let out = dir.path().join("result.json");
    let mut runs = 0;
    for (i, m) in spec_mutations(&spec_text).into_iter().enumerate() {
        if !i.is_multiple_of(4) {
            continue;
        }
        runs += 1;
        let spec = dir.path().join("mutated.design.toml");
        std::fs::write(&spec, &m.text).unwrap();
        // An output from before must survive a failed job byte for byte.
        std::fs::write(&out, "previous\n").unwrap();
        let res = Command::new(bin)
            .args([
                "design",
                spec.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&res.stderr);
        let code = res.status.code();
        assert!(
            matches!(code, Some(0) | Some(1)),
            "{}: exit {code:?} (a panic is 101): {stderr}",
            m.what
        );
        let written = std::fs::read_to_string(&out).unwrap();
        if code == Some(1) {
            assert!(
                stderr.contains("mutated.design.toml"),
                "{}: {stderr}",
                m.what
            );
            assert_eq!(written, "previous\n", "{}: a failed job touched -o", m.what);
        } else {
            let v: serde_json::Value = serde_json::from_str(&written)
                .unwrap_or_else(|e| panic!("{}: -o is not whole JSON: {e}", m.what));
            assert!(v.get("K").is_some(), "{}", m.what);
        }
        // No temporary file is left beside the output.
        let left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .filter(|n| n != "result.json" && n != "mutated.design.toml")
            .collect();
        assert!(left.is_empty(), "{}: left behind {left:?}", m.what);
    }
    println!("{runs} binary runs on mutated specs");
    assert!(runs >= 20);
}

// --- the seeded property test (issue 18) -----------------------------------------------------
//
// Random compositions of one to three mutations of every bundled spec: a value replaced (0,
// negative, NaN-like strings and literals, huge, tiny, a random magnitude), a key removed,
// renamed or retyped. Cases are drawn from a seed; DESIGNER_MUTATION_CASES (default 400) and
// DESIGNER_MUTATION_SEED (default below) give more or other cases: `DESIGNER_MUTATION_CASES=20000
// cargo test --release -p designer --test mutations -- --nocapture`. Every case runs in-process
// (parse, then design or certify) and every 8th through the binary with random flags as well.

mod rng;
use rng::Rng;

/// The property test's seed and count (environment overrides).
fn seed_and_cases() -> (u64, usize) {
    let seed = std::env::var("DESIGNER_MUTATION_SEED")
        .ok()
        .map(|s| {
            let s = s.trim();
            match s.strip_prefix("0x") {
                Some(hex) => u64::from_str_radix(hex, 16),
                None => s.parse(),
            }
            .expect("DESIGNER_MUTATION_SEED is a number")
        })
        .unwrap_or(0x18_d0c5_a11e);
    let cases = std::env::var("DESIGNER_MUTATION_CASES")
        .ok()
        .map(|s| {
            s.trim()
                .parse()
                .expect("DESIGNER_MUTATION_CASES is a count")
        })
        .unwrap_or(400);
    (seed, cases)
}

/// One random replacement for a value: the hostile ones, and a random magnitude of either sign.
fn random_value(rng: &mut Rng, old: &toml::Value) -> (String, toml::Value) {
    use toml::Value as V;
    let x = old.as_float().or(old.as_integer().map(|i| i as f64));
    let magnitude = 10f64.powf(rng.range(-15.0, 15.0));
    let choices: Vec<(String, V)> = vec![
        ("0".into(), V::Float(0.0)),
        ("-0".into(), V::Float(-0.0)),
        ("integer 0".into(), V::Integer(0)),
        (
            "negative".into(),
            V::Float(-x.unwrap_or(1.0).abs().max(1e-3)),
        ),
        ("NaN literal".into(), V::Float(f64::NAN)),
        ("-inf literal".into(), V::Float(f64::NEG_INFINITY)),
        ("inf literal".into(), V::Float(f64::INFINITY)),
        ("\"NaN\"".into(), V::String("NaN".into())),
        ("\"nan\"".into(), V::String("nan".into())),
        ("\"inf\"".into(), V::String("inf".into())),
        ("\"1e999\"".into(), V::String("1e999".into())),
        ("\"\"".into(), V::String(String::new())),
        ("1e300".into(), V::Float(1e300)),
        ("-1e300".into(), V::Float(-1e300)),
        ("1e-300".into(), V::Float(1e-300)),
        ("i64::MAX".into(), V::Integer(i64::MAX)),
        ("i64::MIN".into(), V::Integer(i64::MIN)),
        (format!("{magnitude:e}"), V::Float(magnitude)),
        (format!("-{magnitude:e}"), V::Float(-magnitude)),
        // Near the old value (a tenth to ten times): mostly valid specs, so the solvers and the
        // certificate see random data too, not only the refusals.
        (
            "perturbed".into(),
            V::Float(x.unwrap_or(1.0) * 10f64.powf(rng.range(-1.0, 1.0))),
        ),
        (
            "perturbed".into(),
            V::Float(x.unwrap_or(1.0) * 10f64.powf(rng.range(-1.0, 1.0))),
        ),
        (
            "perturbed".into(),
            V::Float(x.unwrap_or(1.0) * 10f64.powf(rng.range(-1.0, 1.0))),
        ),
        ("times 1e6".into(), V::Float(x.unwrap_or(1.0) * 1e6)),
        ("times 1e-6".into(), V::Float(x.unwrap_or(1.0) * 1e-6)),
    ];
    rng.pick(&choices).clone()
}

/// The same value as another TOML type (a number as a string, a float as an integer, an array
/// as its first entry, a scalar as an array, a table as a number).
fn retyped(rng: &mut Rng, old: &toml::Value) -> (String, toml::Value) {
    use toml::Value as V;
    let v = match old {
        V::Float(x) if rng.below(2) == 0 => V::String(x.to_string()),
        V::Float(x) => V::Integer(*x as i64),
        V::Integer(i) if rng.below(2) == 0 => V::String(i.to_string()),
        V::Integer(i) => V::Float(*i as f64 + 0.5),
        V::String(s) => V::Array(vec![V::String(s.clone())]),
        V::Array(a) if !a.is_empty() => a[0].clone(),
        V::Table(_) => V::Float(1.0),
        other => V::Array(vec![other.clone()]),
    };
    (format!("retyped to {}", v.type_str()), v)
}

/// One to three random mutations of a spec: the text, what was done, the keys it touched.
fn random_mutation(rng: &mut Rng, doc: &toml::Table) -> (String, String, Vec<String>) {
    let mut m = doc.clone();
    let mut what = Vec::new();
    let mut touched = Vec::new();
    for _ in 0..1 + rng.below(3) {
        let mut keys = Vec::new();
        toml_keys(&m, &[], &mut keys);
        if keys.is_empty() {
            break;
        }
        let path = rng.pick(&keys).clone();
        let (last, parent) = path.split_last().unwrap();
        let table = toml_at(&mut m, parent);
        let old = table[last].clone();
        let name = path.join(".");
        touched.push(last.clone());
        match rng.below(10) {
            0 => {
                table.remove(last);
                what.push(format!("removed `{name}`"));
            }
            1 => {
                let renamed = match rng.below(3) {
                    0 => format!("{last}s"),
                    1 => last.to_uppercase(),
                    _ => last.replace('_', "-"),
                };
                let v = table.remove(last).unwrap();
                table.insert(renamed.clone(), v);
                what.push(format!("renamed `{name}` to `{renamed}`"));
                touched.push(renamed);
            }
            2 | 3 => {
                let (w, v) = retyped(rng, &old);
                table.insert(last.clone(), v);
                what.push(format!("`{name}` {w}"));
            }
            _ => {
                // A value of an array entry or a scalar.
                let (w, v) = random_value(rng, &old);
                match (old, rng.below(2)) {
                    (toml::Value::Array(mut a), 0) if !a.is_empty() => {
                        let i = rng.below(a.len());
                        a[i] = v;
                        table.insert(last.clone(), toml::Value::Array(a));
                        what.push(format!("`{name}[{i}]` = {w}"));
                    }
                    _ => {
                        table.insert(last.clone(), v);
                        what.push(format!("`{name}` = {w}"));
                    }
                }
            }
        }
    }
    // A table emptied by removals stays (an empty [noise] is its own case).
    (toml::to_string(&m).unwrap(), what.join(", "), touched)
}

/// A clear error: it names the file and, for an input error, a touched key (the new or old
/// name, or a key the touched one decides, which the message then names too).
fn clear_error(msg: &str, input_error: bool, origin: &str, touched: &[String]) -> bool {
    msg.contains(origin) && (!input_error || touched.iter().any(|k| msg.contains(k.as_str())))
}

/// Random flags of the binary's subcommands: in range, out of range, not numbers.
fn random_flags(rng: &mut Rng) -> Vec<String> {
    let number = |rng: &mut Rng| -> String {
        rng.pick(&[
            "0", "-1", "1", "2", "20", "nan", "inf", "-inf", "1e12", "x", "", "3.5", "1e-300",
            "100001",
        ])
        .to_string()
    };
    let mut flags = Vec::new();
    for flag in ["--from", "--to", "--points", "--max-iter"] {
        if rng.below(3) == 0 {
            flags.push(flag.to_string());
            flags.push(number(rng));
        }
    }
    flags
}

#[test]
fn seeded_random_mutations_of_every_bundled_spec_give_a_clear_error_or_a_result() {
    let (seed, cases) = seed_and_cases();
    let mut rng = Rng(seed);
    let specs: Vec<(PathBuf, String, Option<String>)> = files("models", ".design.toml")
        .into_iter()
        .chain(files("tests/designer/specs", ".toml"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            let gains = p.with_extension("gains.json");
            let gains = gains.exists().then(|| gains.display().to_string());
            (p, text, gains)
        })
        .collect();
    let bin = env!("CARGO_BIN_EXE_designer");
    let dir = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    let (mut refused, mut solved, mut failed_solves, mut binary_runs) = (0, 0, 0, 0);
    let mut exit_codes = std::collections::BTreeMap::new();
    for case in 0..cases {
        let (path, text, gains) = rng.pick(&specs).clone();
        let doc: toml::Table = text.parse().unwrap();
        let (mutated, what, touched) = random_mutation(&mut rng, &doc);
        let origin = format!("case{case}.toml");
        let label = format!("case {case} ({}: {what})", path.display());
        match no_panic(&label, || {
            Spec::from_toml_str(&mutated, &origin).map_err(DesignError::from)
        }) {
            Err(p) => failures.push(p),
            Ok(Err(e)) => {
                refused += 1;
                let msg = e.to_string();
                if !clear_error(&msg, e.is_input_error(), &origin, &touched) {
                    failures.push(format!("{label}: unclear error: {msg}"));
                }
            }
            Ok(Ok(spec)) => {
                let k = gains
                    .as_deref()
                    .map(|g| designer::read_gains(Path::new(g)).unwrap());
                match no_panic(&label, || match &k {
                    Some(k) => certify(&spec, k).map(|_| ()),
                    None => design(&spec).map(|_| ()),
                }) {
                    Err(p) => failures.push(p),
                    Ok(Ok(())) => solved += 1,
                    Ok(Err(e)) => {
                        failed_solves += 1;
                        if !e.to_string().contains(&origin) {
                            failures.push(format!("{label}: error without the file: {e}"));
                        }
                    }
                }
            }
        }
        if case % 8 != 0 {
            continue;
        }
        // The binary: the same mutated spec, a random subcommand and random flags.
        binary_runs += 1;
        let spec_file = dir.path().join(&origin);
        std::fs::write(&spec_file, &mutated).unwrap();
        let spec_arg = spec_file.display().to_string();
        let mut args: Vec<String> = match (rng.below(3), &gains) {
            (0, Some(g)) => vec!["certify".into(), spec_arg, "--gains".into(), g.clone()],
            (1, _) => vec!["sweep-b".into(), spec_arg],
            _ => vec!["design".into(), spec_arg],
        };
        let flags = random_flags(&mut rng);
        let sweep = args[0] == "sweep-b";
        args.extend(
            flags
                .chunks(2)
                .filter(|f| sweep || f[0] == "--max-iter")
                .flat_map(|f| f.iter().cloned()),
        );
        let out = Command::new(bin).args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        let code = out.status.code();
        *exit_codes.entry(code).or_insert(0) += 1;
        let ok = match code {
            Some(0) => true,
            Some(1) => stderr.starts_with("designer: error: ") && stderr.contains(&origin),
            // A usage error (clap's), naming the flag it is about.
            Some(2) => stderr.starts_with("error: ") && stderr.contains("--"),
            _ => false,
        };
        if !ok {
            failures.push(format!(
                "{label}: `designer {}` exit {code:?}: {stderr}",
                args.join(" ")
            ));
        }
    }
    println!(
        "seed {seed:#x}: {cases} cases: {refused} refused at load, {solved} solved, \
         {failed_solves} failed solves (a clear error); {binary_runs} binary runs, exits \
         {exit_codes:?}; {} failures",
        failures.len()
    );
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
    // The draw reaches every outcome (a test that only ever refuses would prove little).
    assert!(
        refused > 0 && solved > 0,
        "refused {refused}, solved {solved}"
    );
}
