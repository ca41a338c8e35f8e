//! The sweep's figures, the parameter sweep over gains and the platoon study, through their
//! command-line entry points (the packed FMU through the fmi crate, unicycle plant unless
//! stated): the files are written, the PNGs are valid images of non-trivial size, every point
//! of a b grid holds its certified bound, and the platoon's noise-free errors are below the
//! noisy ones under biased noise.

mod common;

use std::path::Path;
use std::process::ExitCode;
use testbench::sweep::{
    figures, gains, output, platoon, platoon_main, sweep_gains_main, sweep_main,
};

fn args(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

fn model(name: &str) -> String {
    common::root()
        .join("models")
        .join(name)
        .display()
        .to_string()
}

/// A PNG: the 8-byte signature, an IHDR chunk first with the expected width and height, and
/// more than `min_bytes` (a blank canvas of that size compresses to ~2-4 kB; a figure with
/// axes, labels and data is several times that).
fn assert_png(path: &Path, size: (u32, u32), min_bytes: usize) {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(
        &b[..8],
        b"\x89PNG\r\n\x1a\n",
        "{}: not a PNG",
        path.display()
    );
    assert_eq!(&b[12..16], b"IHDR", "{}", path.display());
    let w = u32::from_be_bytes(b[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(b[20..24].try_into().unwrap());
    assert_eq!((w, h), size, "{}", path.display());
    assert!(
        b.len() > min_bytes,
        "{}: {} bytes, a near-empty image",
        path.display(),
        b.len()
    );
    assert_eq!(
        &b[b.len() - 8..b.len() - 4],
        b"IEND",
        "{}: truncated",
        path.display()
    );
    // Decodes, and is a figure rather than a blank canvas.
    assert_eq!(common::assert_png(path), size, "{}", path.display());
}

/// The bytes of a blank white PNG of the size (plotters' encoder), the floor for "non-trivial".
fn blank_png_bytes(size: (u32, u32)) -> usize {
    use plotters::prelude::*;
    let p = common::scratch("blank").join(format!("{}x{}.png", size.0, size.1));
    {
        let root = BitMapBackend::new(&p, size).into_drawing_area();
        root.fill(&WHITE).unwrap();
        root.present().unwrap();
    }
    std::fs::metadata(&p).unwrap().len() as usize
}

// Over 80 lines: one scenario (sweep, merge, each figure decoded and checked) read top to bottom.
#[test]
fn sweep_and_merge_write_the_histogram_and_the_worst_seed_figures() {
    let dir = common::scratch("figures");
    let fmu = common::fmu().display().to_string();
    let sc = model("example2.toml");
    let out = dir.join("sweep");
    let a = args(&[
        &sc,
        "--seeds",
        "8",
        "--plant",
        "unicycle",
        "--jobs",
        "2",
        "--fmu",
        &fmu,
        "--out",
        &out.display().to_string(),
    ]);
    assert_eq!(sweep_main(&a), ExitCode::SUCCESS);
    let floor_hist = blank_png_bytes((900, 1040));
    let floor = blank_png_bytes((900, 520));
    assert_png(&out.join(figures::HISTOGRAM), (900, 1040), 3 * floor_hist);
    let (meta, records) = output::read(&out).unwrap();
    let stats = testbench::sweep::stats::SweepStats::of(&records);
    let worst = stats.worst_follower.clone().unwrap();
    let wdir = out.join(figures::WORST_DIR);
    assert_png(
        &wdir.join(format!("{worst}_error_norm.png")),
        (900, 520),
        3 * floor,
    );
    // The re-run is the sweep's worst seed: its summary has that seed and the record's figure.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(wdir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["seed"].as_u64(), stats.worst_seed);
    let rec = records
        .iter()
        .find(|r| Some(r.seed) == stats.worst_seed)
        .unwrap();
    let f = rec.followers.iter().find(|f| f.name == worst).unwrap();
    let s = summary["followers"]
        .as_array()
        .unwrap()
        .iter()
        .find(|x| x["name"] == worst.as_str())
        .unwrap();
    assert_eq!(
        s["e_p_ss"].as_f64(),
        f.e_p_ss,
        "the re-run reproduces the record"
    );

    // merge of the (whole) sweep draws the same figures from the scenario sweep.json names.
    let merged = dir.join("merged");
    let m = args(&[
        &out.display().to_string(),
        "--out",
        &merged.display().to_string(),
        "--fmu",
        &fmu,
    ]);
    assert_eq!(testbench::sweep::merge_main(&m), ExitCode::SUCCESS);
    assert_png(
        &merged.join(figures::HISTOGRAM),
        (900, 1040),
        3 * floor_hist,
    );
    assert_png(
        &merged
            .join(figures::WORST_DIR)
            .join(format!("{worst}_error_norm.png")),
        (900, 520),
        3 * floor,
    );
    // A scenario that is not the swept one is refused by name.
    let other = args(&[
        &out.display().to_string(),
        "--out",
        &dir.join("m2").display().to_string(),
        "--scenario",
        &model("example1.toml"),
    ]);
    assert_eq!(testbench::sweep::merge_main(&other), ExitCode::from(1));
    assert!(
        !dir.join("m2").exists(),
        "nothing written for a refused merge"
    );
    assert_eq!(meta.plan.total_runs, 8);
}

fn read_rows(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), header.len(), "{l}");
            header
                .iter()
                .cloned()
                .zip(f.iter().map(|s| s.to_string()))
                .collect()
        })
        .collect()
}

#[test]
fn a_b_grid_holds_its_bound_at_every_point() {
    let dir = common::scratch("gains-grid");
    let fmu = common::fmu().display().to_string();
    let a = args(&[
        &model("example2.toml"),
        "--grid",
        "b=5:20:3",
        "--design",
        &model("example2.design.toml"),
        "--seeds",
        "4",
        "--plant",
        "unicycle",
        "--jobs",
        "2",
        "--fmu",
        &fmu,
        "--out",
        &dir.display().to_string(),
    ]);
    assert_eq!(sweep_gains_main(&a), ExitCode::SUCCESS);
    let rows = read_rows(&dir.join(gains::CSV));
    assert_eq!(rows.len(), 3, "one row per grid point");
    for (r, b) in rows.iter().zip([5.0, 12.5, 20.0]) {
        let f = |k: &str| -> f64 { r[k].parse().unwrap_or_else(|_| panic!("{k}: {:?}", r[k])) };
        assert_eq!(f("value"), b);
        assert_eq!(r["status"], "held", "{r:?}");
        assert_eq!((f("runs"), f("held")), (4.0, 4.0), "{r:?}");
        let (bound, worst) = (f("bound"), f("worst_e_p_ss"));
        assert!(
            worst < bound && f("ratio") < 1.0,
            "b = {b}: {worst} vs {bound}"
        );
        // The designed K reached the followers: Theorem 2 forces kv = -b (docs/paper.md; 1e-4
        // relative covers the solver's tolerance, the printed kv differ from -b by < 2e-5 b).
        assert!(
            (f("K13") + b).abs() < 1e-4 * b,
            "b = {b}: kv = {}",
            f("K13")
        );
        // certify minimises (38) over R with this K fixed at this b; the design's own R is one
        // feasible point of that problem, so the certified bound is at most the design's (up
        // to the solver's relative gap, 1e-6 is far above it).
        assert!(
            bound <= f("design_bound") * (1.0 + 1e-6),
            "b = {b}: certify {bound} above the design's {}",
            f("design_bound")
        );
    }
    let png = dir.join(gains::PLOT);
    assert_png(&png, (900, 520), 3 * blank_png_bytes((900, 520)));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(gains::JSON)).unwrap()).unwrap();
    assert_eq!(json["points"].as_array().unwrap().len(), 3);
    assert_eq!(json["counterexamples"], 0);
}

#[test]
fn a_gains_file_point_gets_that_k_and_the_scenarios_certificate() {
    // example2's own K2 from a gains file: the point's bound is the scenario's certified bound
    // for K2, and its errors those of a sweep.
    let dir = common::scratch("gains-files");
    let k2 = dir.join("k2.json");
    std::fs::write(
        &k2,
        r#"{"K": [[-8.6539, 0.0, -6.1034, 0.0], [0.0, -8.6539, 0.0, -6.1034]]}"#,
    )
    .unwrap();
    let bad = dir.join("bad.json");
    std::fs::write(&bad, r#"{"K": [[1.0, 2.0]]}"#).unwrap();
    let fmu = common::fmu().display().to_string();
    let base = |files: &[&str], out: &str| {
        let mut a = args(&[&model("example2.toml"), "--gains"]);
        a.extend(args(files));
        a.extend(args(&[
            "--seeds", "2", "--plant", "unicycle", "--fmu", &fmu, "--out", out,
        ]));
        a
    };
    let out = dir.join("out").display().to_string();
    assert_eq!(
        sweep_gains_main(&base(&[&k2.display().to_string()], &out)),
        ExitCode::SUCCESS
    );
    let rows = read_rows(&dir.join("out").join(gains::CSV));
    assert_eq!(rows.len(), 1);
    let bound: f64 = rows[0]["bound"].parse().unwrap();
    // The designer's certify result for the same K and the scenario's spec, computed here: the
    // point reports the worst follower's, and the CSV prints f64 to the shortest round trip, so
    // it is one of these to the last bit (same solver, same data).
    let sc = common::scenario("example2");
    let km = nalgebra::DMatrix::from_row_slice(
        2,
        4,
        &[-8.6539, 0.0, -6.1034, 0.0, 0.0, -8.6539, 0.0, -6.1034],
    );
    let certified: Vec<f64> = sc
        .robots
        .iter()
        .filter_map(|r| r.certify.as_ref())
        .map(|spec| {
            let r = designer::certify(spec, &km).unwrap_or_else(|e| panic!("certify: {e}"));
            match spec.method() {
                formation_spec::Method::Theorem1 => r.bounds.r,
                _ => r.bounds.e_p_bar,
            }
            .expect("the designer certifies K2 under example2's spec")
        })
        .collect();
    assert!(!certified.is_empty());
    assert!(
        certified.contains(&bound),
        "bound {bound} is none of the designer's {certified:?}"
    );
    assert_eq!(rows[0]["K11"], "-8.6539");
    // A malformed gains file fails (exit code 1) before anything runs.
    assert_eq!(
        sweep_gains_main(&base(&[&bad.display().to_string()], &out)),
        ExitCode::from(1)
    );
    let e = gains::read_gains(&bad).unwrap_err().to_string();
    assert!(
        e.contains("bad.json") && e.contains("`K`") && e.contains("2 x 4"),
        "{e}"
    );
}

#[test]
fn bad_grids_and_specs_are_refused_with_file_key_and_value() {
    let sc = model("example2.toml");
    let spec = model("example2.design.toml");
    for bad in [
        vec![sc.as_str(), "--grid", "b=5:20:3", "--seeds", "2"], // no --design
        vec![
            sc.as_str(),
            "--grid",
            "kp=5:20:3",
            "--design",
            &spec,
            "--seeds",
            "2",
        ],
        vec![sc.as_str(), "--design", &spec, "--seeds", "2"], // neither --grid nor --gains
        vec![sc.as_str(), "--gains", "--seeds", "2"],         // an empty list
    ] {
        assert_eq!(sweep_gains_main(&args(&bad)), ExitCode::from(2), "{bad:?}");
    }
    let d = gains::DesignSpec::read(Path::new(&spec)).unwrap();
    // Theorem 2 has no s_max: the error names the spec file and its method.
    let e = d
        .at(Some(gains::GridKey::SMax), 63.0, 0.01)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("example2.design.toml") && e.contains("`method`"),
        "{e}"
    );
    // alpha below eps0 is refused by the designer's check, naming the point and the key.
    let e = d
        .at(Some(gains::GridKey::Alpha), 5e-4, 0.01)
        .unwrap_err()
        .to_string();
    assert!(e.contains("alpha = 0.0005") && e.contains("eps0"), "{e}");
    // A spec whose noise bounds are below the scenario's noise certifies nothing: refused.
    let small = common::scratch("small-noise").join("small.toml");
    std::fs::write(
        &small,
        std::fs::read_to_string(&spec)
            .unwrap()
            .replace("pos_bound = 8e-4", "pos_bound = 4e-4"),
    )
    .unwrap();
    let s = gains::DesignSpec::read(&small)
        .unwrap()
        .at(None, 0.0, 0.01)
        .unwrap();
    let sc = common::scenario("example2");
    let k = formation_spec::Gain::from_follower(sc.robots[1].params.k).unwrap();
    let e = gains::with_gain(&sc, &k, Some(&s)).unwrap_err().to_string();
    assert!(
        e.contains("small.toml") && e.contains("`noise`") && e.contains("follower1"),
        "{e}"
    );
}

#[test]
fn platoon_study_has_a_row_per_follower_and_noise_raises_every_error() {
    let dir = common::scratch("platoon");
    let fmu = common::fmu().display().to_string();
    let a = args(&[
        &model("platoon.toml"),
        "--seeds",
        "3",
        "--plant",
        "unicycle",
        "--jobs",
        "2",
        "--fmu",
        &fmu,
        "--out",
        &dir.display().to_string(),
    ]);
    assert_eq!(platoon_main(&a), ExitCode::SUCCESS);
    let rows = read_rows(&dir.join(platoon::CSV));
    assert_eq!(rows.len(), 9, "platoon.toml has 9 followers");
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r["position"], (i + 1).to_string(), "chain order");
        assert_eq!(r["follower"], format!("r{}", i + 1));
        let free: f64 = r["e_p_ss_free"].parse().expect("a noise-free figure");
        let noisy: f64 = r["e_p_ss_noisy_median"].parse().expect("a noisy figure");
        // Uniform (0, a) noise has the mean a / 2: the steady bias (delta_p + (kv/kp) delta_v
        // per axis, 1.6e-4 m here) alone is far above the noise-free error.
        assert!(
            free < noisy,
            "{}: free {free} >= noisy {noisy}",
            r["follower"]
        );
        assert_eq!(r["noisy_no_window"], "0", "{r:?}");
        // Without saturation the steady window is the whole stretch from steady_from, so the
        // settled max (every step from steady_from) is the summary's e_p_ss to the bit; with
        // noise the settled max over seeds can only be at least the window's.
        assert_eq!(r["saturated_fraction_free"], "0.0", "{r:?}");
        assert_eq!(r["e_p_settled_free"], r["e_p_ss_free"], "{r:?}");
        let settled: f64 = r["e_p_settled_noisy_max"].parse().unwrap();
        let noisy_max: f64 = r["e_p_ss_noisy_max"].parse().unwrap();
        assert!(settled >= noisy_max, "{r:?}");
    }
    assert_png(
        &dir.join(platoon::PLOT),
        (900, 520),
        3 * blank_png_bytes((900, 520)),
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(platoon::JSON)).unwrap()).unwrap();
    assert_eq!(
        json["noise_certified"], false,
        "Theorem 1 certifies perfect sensing only"
    );
    assert!(
        json["growth"][1]["fit"]["ratio_per_step"].is_number(),
        "{json}"
    );
    // Bad noise flags fail with exit code 2.
    let mut b = a.clone();
    b.extend(args(&["--noise-pos", "1e-3:0"]));
    assert_eq!(platoon_main(&b), ExitCode::from(2));
}
