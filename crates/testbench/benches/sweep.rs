//! Sweep throughput: runs per second of Example 2 stretched to 100 s (the packed FMU through the
//! fmi crate, no per-run files), for --jobs 1 and 2, on the unicycle and the rapier plant, and
//! the speed-up. Prints a Markdown table.
//!
//! `cargo bench -p testbench --bench sweep` (needs `make fmu`); `SWEEP_BENCH_RUNS` sets the
//! runs per row (default 20 on the unicycle, a quarter of that on rapier).
//!
//! Then the cost of the sweep's Parquet table ([`testbench::sweep::columnar`]): a
//! `PARQUET_BENCH_SEEDS`-seed sweep (default 200, the unicycle, 2 jobs) and the time to write its
//! files with and without `sweep.parquet`, median of five writes each, as a share of the sweep.

use formation_sim::plant::PlantKind;
use formation_sim::scenario::Scenario;
use testbench::ControllerKind;
use testbench::sweep::{Plan, SweepOptions, run_plan};

fn main() {
    let fmu = formation_testkit::try_follower_fmu().unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let runs: usize = match std::env::var("SWEEP_BENCH_RUNS") {
        Ok(v) => v.parse().unwrap_or_else(|_| {
            eprintln!("SWEEP_BENCH_RUNS = `{v}`: not a count");
            std::process::exit(2)
        }),
        Err(_) => 20,
    };
    let mut sc =
        Scenario::from_file(&formation_testkit::model("example2.toml")).unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(2)
        });
    sc.duration = 100.0;
    // Other processes on the machine skew a 2-thread figure: say how busy it was.
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("Example 2, 100 s simulated (10 ms control, 1 ms physics), FMU via the fmi crate");
    println!(
        "{} cores; load average before the runs: {}\n",
        testbench::sweep::runner::default_jobs(),
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    println!("| plant | jobs | runs | wall [s] | runs/s | speed-up |");
    println!("|---|---|---|---|---|---|");
    for (plant, n) in [
        (PlantKind::Unicycle, runs),
        (PlantKind::Rapier, runs.div_ceil(4).max(2)),
    ] {
        let mut single = None;
        for jobs in [1, 2] {
            let plan = Plan::new(sc.seed, n, None).expect("runs >= 1");
            let mut opt = SweepOptions::new(ControllerKind::Fmi(fmu.clone()));
            opt.plant = Some(plant);
            opt.jobs = jobs;
            let r = run_plan(&sc, &plan, &opt).unwrap_or_else(|e| {
                eprintln!("{e}");
                std::process::exit(1)
            });
            let rate = r.runs_per_second();
            let base = *single.get_or_insert(rate);
            println!(
                "| {} | {jobs} | {n} | {:.2} | {rate:.2} | {:.2}x |",
                plant.as_str(),
                r.wall_seconds,
                rate / base
            );
        }
    }
    parquet_cost(&sc, &fmu);
}

/// The share of a sweep's time that writing `sweep.parquet` adds (median of five writes).
fn parquet_cost(sc: &Scenario, fmu: &std::path::Path) {
    let seeds: usize = std::env::var("PARQUET_BENCH_SEEDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(200);
    let controller = ControllerKind::Fmi(fmu.to_path_buf());
    let plan = Plan::new(sc.seed, seeds, None).expect("seeds >= 1");
    let mut opt = SweepOptions::new(controller.clone());
    opt.plant = Some(PlantKind::Unicycle);
    opt.jobs = 2;
    let r = run_plan(sc, &plan, &opt).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1)
    });
    let meta = testbench::sweep::output::SweepMeta::new(sc, PlantKind::Unicycle, &controller, plan)
        .unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(1)
        });
    let dir = tempfile::tempdir().expect("scratch dir");
    let median = |f: &dyn Fn()| {
        let mut t: Vec<f64> = (0..5)
            .map(|_| {
                let s = std::time::Instant::now();
                f();
                s.elapsed().as_secs_f64()
            })
            .collect();
        t.sort_by(f64::total_cmp);
        t[2]
    };
    let all = median(&|| {
        testbench::sweep::output::write(dir.path(), &meta, &r.records).expect("sweep files");
    });
    let rows: Vec<_> = r
        .records
        .iter()
        .flat_map(testbench::sweep::record::RunRecord::csv_rows)
        .collect();
    let parquet = median(&|| {
        testbench::sweep::columnar::write_parquet(&dir.path().join("p.parquet"), &rows)
            .expect("parquet");
    });
    let sweep = r.wall_seconds + all;
    println!(
        "\n| {seeds}-seed sweep [s] | its files [ms] | of which sweep.parquet [ms] | share of the sweep |"
    );
    println!("|---|---|---|---|");
    println!(
        "| {:.2} | {:.2} | {:.2} | {:.3} % |",
        sweep,
        1e3 * all,
        1e3 * parquet,
        100.0 * parquet / sweep
    );
}
