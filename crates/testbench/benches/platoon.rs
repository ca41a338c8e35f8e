//! `cargo bench -p testbench`: the testbench loop (rapier at 1 kHz, FMU at 100 Hz through the
//! fmi crate, CSV rows) for Example 2 (N = 3) and platoons of 10, 100 and 1000 robots, one
//! simulated second per iteration, set-up (FMU import, instantiation, world) included; the table
//! of `testbench bench` (run by `make bench-sim` first) separates the set-up and gives the
//! real-time factor and the cost per robot-step of longer runs. The `mcap_1s` group runs
//! Example 2 and the 100-robot platoon with trajectory.csv alone and with run.mcap beside it
//! (`testbench run --mcap`), so the MCAP writer's cost is the ratio of the two.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use formation_sim::Scenario;
use std::path::PathBuf;
use std::time::Duration;
use testbench::bench::{example2_for, platoon_toml};
use testbench::{ControllerKind, RunOptions, run};

fn fmu() -> PathBuf {
    formation_testkit::follower_fmu().to_path_buf()
}

fn scenario(n: usize) -> Scenario {
    let models = formation_testkit::root().join("models");
    if n == 3 {
        example2_for(&models, 1.0).expect("example2")
    } else {
        Scenario::from_toml_str(&platoon_toml(n, 1.0), "platoon", &models).expect("platoon")
    }
}

fn loop_cost(c: &mut Criterion) {
    let fmu = fmu();
    let base = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(env!("CARGO_CRATE_NAME"));
    let dir = formation_testkit::scratch(&base, "loop-cost");
    let mut g = c.benchmark_group("testbench_1s");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    for n in [3usize, 10, 100, 1000] {
        let sc = scenario(n);
        let mut opt = RunOptions::new(ControllerKind::Fmi(fmu.clone()));
        opt.trajectory = Some(dir.join("trajectory.csv"));
        // Throughput in robot-steps (robots x physics steps), so criterion reports the cost per
        // robot-step as its inverse.
        g.throughput(Throughput::Elements(
            (n * sc.steps() * sc.substeps()) as u64,
        ));
        g.bench_with_input(BenchmarkId::from_parameter(n), &sc, |b, sc| {
            b.iter(|| run(sc, &opt).expect("run"))
        });
    }
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

/// The same runs with and without run.mcap (its writer thread included).
fn mcap_cost(c: &mut Criterion) {
    let fmu = fmu();
    let base = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(env!("CARGO_CRATE_NAME"));
    let dir = formation_testkit::scratch(&base, "mcap-cost");
    let mut g = c.benchmark_group("mcap_1s");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    for n in [3usize, 100] {
        let sc = scenario(n);
        for mcap in [false, true] {
            let mut opt = RunOptions::new(ControllerKind::Fmi(fmu.clone()));
            opt.trajectory = Some(dir.join("trajectory.csv"));
            opt.mcap = mcap.then(|| dir.join("run.mcap"));
            let label = if mcap { "csv+mcap" } else { "csv" };
            g.bench_with_input(BenchmarkId::new(label, n), &sc, |b, sc| {
                b.iter(|| run(sc, &opt).expect("run"))
            });
        }
    }
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, loop_cost, mcap_cost);
criterion_main!(benches);
