//! Sweep throughput: runs per second of Example 2 stretched to 100 s (the packed FMU through the
//! fmi crate, no per-run files), for --jobs 1 and 2, on the unicycle and the rapier plant, and
//! the speed-up. Prints a Markdown table.
//!
//! `cargo bench -p testbench --bench sweep` (needs `make fmu`); `SWEEP_BENCH_RUNS` sets the
//! runs per row (default 20 on the unicycle, a quarter of that on rapier).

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
}
