//! The world FMU through FMI against the testbench (issue 11): cost per robot-step of a master
//! of the world FMU + one FormationFollower FMU per robot (`testbench::master`, every FMI
//! call of every step) beside `testbench run`'s loop on the same scenario (its FMU calls, physics
//! and CSV), for Example 2 (N = 3) and the benchmark platoon of 100 robots
//! (`testbench::bench::platoon_toml`, 10 simulated seconds). Median of `WORLD_BENCH_REPEAT`
//! (default 3) alternating runs; prints a table.
//!
//! `make bench-world` (needs `make fmu`).

use formation_sim::Scenario;
use testbench::master::{self, WorldFmu};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), String> {
    let fmu = formation_testkit::try_follower_fmu()?;
    let lib = formation_testkit::try_world_library()?;
    let repeat: usize = std::env::var("WORLD_BENCH_REPEAT")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let platoon = dir.path().join("platoon100.toml");
    std::fs::write(&platoon, testbench::bench::platoon_toml(100, 10.0))
        .map_err(|e| e.to_string())?;
    println!(
        "| scenario | robots | testbench run [us/robot-step] | world FMU + controller FMUs [us/robot-step] | ratio |"
    );
    println!("|---|---:|---:|---:|---:|");
    for (label, path) in [
        ("Example 2", formation_testkit::model("example2.toml")),
        ("platoon", platoon),
    ] {
        let sc = Scenario::from_file(&path).map_err(|e| e.to_string())?;
        let world_path = dir.path().join(format!("{}.world.fmu", sc.name));
        testbench::world_fmu::export(&path, &lib, &world_path).map_err(|e| e.to_string())?;
        let world = WorldFmu::load(&world_path)?;
        let plant = sc.plant.code();
        let robot_steps = (sc.robots.len() * sc.steps() * sc.substeps()) as f64;
        let (mut tb, mut fmi) = (Vec::new(), Vec::new());
        for _ in 0..repeat {
            let row = testbench::bench::measure(&fmu, &sc, label).map_err(|e| e.to_string())?;
            tb.push(row.us_per_robot_step);
            let run = master::run(&world, &fmu, &sc, plant)?;
            fmi.push(1e6 * run.wall / robot_steps);
        }
        let (tb, fmi) = (median(tb), median(fmi));
        println!(
            "| {label} | {} | {tb:.3} | {fmi:.3} | {:.2}x |",
            sc.robots.len(),
            fmi / tb
        );
    }
    Ok(())
}
