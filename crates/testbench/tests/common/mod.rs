//! Shared by the integration tests: the FMU `make fmu` packs, the bundled
//! scenarios, and a reader for `trajectory.csv`.
#![allow(dead_code, reason = "each test binary uses only some of these helpers")]

use formation_sim::Scenario;
use formation_sim::plant::PlantKind;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use testbench::{ControllerKind, RunOptions, RunOutput};

/// The workspace root (formation-testkit's).
pub fn root() -> PathBuf {
    formation_testkit::root()
}

/// A scratch folder for one test: `target/tmp/<test binary>/<name>` (formation-testkit's).
pub fn scratch(name: &str) -> PathBuf {
    let base = Path::new(env!("CARGO_TARGET_TMPDIR")).join(env!("CARGO_CRATE_NAME"));
    formation_testkit::scratch(&base, name)
}

/// Environment variable naming the FMU the tests drive (formation-testkit's).
pub const FMU_ENV: &str = formation_testkit::FMU_ENV;

/// The FMU the tests drive: formation-testkit's one lookup (`$FORMATION_FMU`, else `make fmu`'s).
pub fn fmu() -> &'static Path {
    formation_testkit::follower_fmu()
}

pub fn scenario(name: &str) -> Scenario {
    Scenario::from_file(&root().join("models").join(format!("{name}.toml")))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// A bundled scenario with some text replaced (asserting each replacement happened).
pub fn scenario_with(name: &str, edits: &[(&str, &str)]) -> Scenario {
    let path = root().join("models").join(format!("{name}.toml"));
    let mut text = std::fs::read_to_string(&path).expect("read scenario");
    for (from, to) in edits {
        assert!(text.contains(from), "`{from}` not in {name}.toml");
        text = text.replacen(from, to, 1);
    }
    Scenario::from_toml_str(
        &text,
        &format!("{name}.toml (edited)"),
        &root().join("models"),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// Runs through the FMU (fmi crate), writing trajectory.csv to `csv` if given.
pub fn run(sc: &Scenario, plant: Option<PlantKind>, csv: Option<&Path>) -> RunOutput {
    run_with(sc, ControllerKind::Fmi(fmu().to_path_buf()), plant, csv)
}

pub fn run_with(
    sc: &Scenario,
    controller: ControllerKind,
    plant: Option<PlantKind>,
    csv: Option<&Path>,
) -> RunOutput {
    let mut opt = RunOptions::new(controller);
    opt.plant = plant;
    opt.trajectory = csv.map(Path::to_path_buf);
    testbench::run(sc, &opt).unwrap_or_else(|e| panic!("{e}"))
}

/// trajectory.csv as rows per robot: column name -> value (read with the csv crate, so a
/// robot name holding a comma, a quote or a newline is one field).
pub fn read_csv(path: &Path) -> HashMap<String, Vec<HashMap<String, f64>>> {
    let mut r = csv::Reader::from_path(path).expect("read csv");
    let header: Vec<String> = r
        .headers()
        .expect("header")
        .iter()
        .map(str::to_string)
        .collect();
    let mut out: HashMap<String, Vec<HashMap<String, f64>>> = HashMap::new();
    for rec in r.records() {
        let rec = rec.expect("a csv record");
        let mut row = HashMap::new();
        for (k, v) in header.iter().zip(&rec) {
            if k != "robot" {
                row.insert(k.clone(), v.parse::<f64>().expect("number"));
            }
        }
        out.entry(rec[1].to_string()).or_default().push(row);
    }
    out
}

/// Asserts that `path` is a PNG image that decodes to a non-trivial picture: at least 200 x 200
/// pixels, and more than one colour (a figure, not a blank canvas). Returns its size.
pub fn assert_png(path: &Path) -> (u32, u32) {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: not a decodable image: {e}", path.display()))
        .to_rgb8();
    let (w, h) = img.dimensions();
    assert!(w >= 200 && h >= 200, "{}: {w} x {h}", path.display());
    let first = img.get_pixel(0, 0);
    let other = img.pixels().filter(|p| *p != first).count();
    // A figure's axes, labels and curves cover well over 1 % of the canvas.
    assert!(
        other * 100 > (w * h) as usize,
        "{}: {other} of {} pixels differ from the background: blank",
        path.display(),
        w * h
    );
    (w, h)
}
