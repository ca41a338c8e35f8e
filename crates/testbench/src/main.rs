//! `testbench`: run a scenario on the rapier (or unicycle) plant through the packed FMU, time
//! the platoon benchmark, or run the sweep studies ([`testbench::sweep::cli`]). `testbench
//! --help` and `testbench CMD --help` print the usage; the manuals are docs/testbench.md and
//! docs/sweeps.md. Exit codes (docs/testbench.md#exit-codes): 0 done, 1 refused or failed, 2 a
//! usage error (clap's), 130 / 143 stopped by SIGINT / SIGTERM (its partial outputs removed).

use clap::{Args, Parser, Subcommand};
use formation_sim::Scenario;
use std::path::PathBuf;
use std::process::ExitCode;
use testbench::staging::Staged;
use testbench::sweep::cli::{self as sweep, SimFlags, exit_code, finish, positive_count};
use testbench::{RunOptions, bench, plots, report, run};

#[derive(Debug, Parser)]
#[command(
    name = "testbench",
    version,
    propagate_version = true,
    about = "The physics testbench of the leader-follower formation FMU"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Debug, Subcommand)]
enum Cmd {
    /// Run a scenario: trajectory.csv, summary.json, plots and report.html
    Run(RunArgs),
    /// Time the platoon benchmark (one FMU instance per robot)
    Bench(BenchArgs),
    /// Monte-Carlo sweep over seeds: sweep.csv, sweep.json, histogram, worst seed
    Sweep(sweep::SweepArgs),
    /// Merge shard folders into the files one unsharded sweep writes
    Merge(sweep::MergeArgs),
    /// Simulate the designer's worst-case noise (worst_noise.csv, worst.json)
    Worst(sweep::WorstArgs),
    /// Sweep over gains: gains files, or a grid of b / s_max / alpha designed
    SweepGains(sweep::SweepGainsArgs),
    /// The error along a chain of followers (Remark 3), with and without noise
    Platoon(sweep::PlatoonArgs),
    /// Write the scenario's world (plant, reference, noise) as an FMI 2.0 co-simulation FMU
    ExportWorld(ExportWorldArgs),
    /// Write the whole formation (world FMU + one controller FMU per robot) as an SSP 1.0 package
    ExportSsp(ExportSspArgs),
}

/// `testbench export-world`.
#[derive(Debug, Args)]
struct ExportWorldArgs {
    /// The scenario TOML (embedded in the FMU with the gains files it names)
    scenario: PathBuf,
    /// The FMU to write
    #[arg(short, long, value_name = "FILE")]
    out: PathBuf,
    /// The formation-world cdylib [default: target/fmu/libformation_world.so (make world), else the one beside this executable]
    #[arg(long, value_name = "PATH")]
    lib: Option<PathBuf>,
}

fn cmd_export_world(a: ExportWorldArgs) -> Result<(), String> {
    let lib = a.lib.unwrap_or_else(testbench::world_fmu::default_library);
    testbench::world_fmu::export(&a.scenario, &lib, &a.out).map_err(|e| e.to_string())?;
    println!("wrote {}", a.out.display());
    Ok(())
}

/// `testbench export-ssp`.
#[derive(Debug, Args)]
struct ExportSspArgs {
    /// The scenario TOML
    scenario: PathBuf,
    /// The .ssp archive to write
    #[arg(short, long, value_name = "FILE")]
    out: PathBuf,
    /// The controller FMU [default: target/fmu/FormationFollower.fmu]
    #[arg(long, value_name = "FILE")]
    fmu: Option<PathBuf>,
    /// The formation-world cdylib [default: target/fmu/libformation_world.so (make world), else the one beside this executable]
    #[arg(long, value_name = "PATH")]
    lib: Option<PathBuf>,
    /// Also write the unpacked package into this folder (libcosim reads folders too)
    #[arg(long, value_name = "DIR")]
    folder: Option<PathBuf>,
    /// Also write fmucontainer's JSON description of the same system (the FMUs beside it)
    #[arg(long, value_name = "FILE")]
    container_json: Option<PathBuf>,
}

fn cmd_export_ssp(a: ExportSspArgs) -> Result<(), String> {
    let lib = a.lib.unwrap_or_else(testbench::world_fmu::default_library);
    let fmu = a.fmu.unwrap_or_else(follower_model::locate::default_fmu);
    let extras = testbench::world_fmu::ssp::Extras {
        folder: a.folder.clone(),
        container: a.container_json.clone(),
    };
    testbench::world_fmu::ssp::export(&a.scenario, &lib, &fmu, &a.out, &extras)
        .map_err(|e| e.to_string())?;
    println!("wrote {}", a.out.display());
    for p in [&a.folder, &a.container_json].into_iter().flatten() {
        println!("wrote {}", p.display());
    }
    Ok(())
}

/// `testbench run`.
#[derive(Debug, Args)]
struct RunArgs {
    /// The scenario TOML
    scenario: PathBuf,
    /// Output folder [default: run/NAME]
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Write the measurement noise the run used (replayable with --noise-in)
    #[arg(long, value_name = "FILE")]
    noise_out: Option<PathBuf>,
    /// Replay the measurement noise from a file written by --noise-out
    #[arg(long, value_name = "FILE")]
    noise_in: Option<PathBuf>,
    /// Write trajectory.csv and summary.json only (no PNGs, no report.html)
    #[arg(long)]
    no_plots: bool,
    /// Also write run.mcap: poses, transforms, the scene (footprints, error tubes), states,
    /// commands, errors and contacts for Foxglove and Rerun
    #[arg(long)]
    mcap: bool,
    #[command(flatten)]
    sim: SimFlags,
}

/// `testbench bench`.
#[derive(Debug, Args)]
struct BenchArgs {
    /// The FMU [default: target/fmu/FormationFollower.fmu]
    #[arg(long, value_name = "PATH")]
    fmu: Option<PathBuf>,
    /// Platoon sizes (robots), comma-separated
    #[arg(long, value_name = "N,N,...", value_delimiter = ',', value_parser = positive_count,
          default_value = "3,10,100,1000")]
    sizes: Vec<usize>,
    /// Simulated seconds per size
    #[arg(long, value_name = "SECONDS", default_value_t = 10.0)]
    duration: f64,
}

/// What `testbench run` writes into its folder (a re-run replaces these, and removes those it
/// no longer writes, e.g. the PNGs and the report after `--no-plots`).
const RUN_FILES: &[&str] = &[
    "trajectory.csv",
    "summary.json",
    "report.html",
    "*.png",
    "run.mcap",
];

fn cmd_run(a: RunArgs) -> Result<(), String> {
    let sc = Scenario::from_file(&a.scenario).map_err(|e| e.to_string())?;
    let out = a
        .out
        .unwrap_or_else(|| PathBuf::from("run").join(&sc.file_stem));
    let plots_on = !a.no_plots;
    let mut opt = RunOptions::new(a.sim.controller());
    // Everything a user can get wrong is refused before the pre-flight and the run: the FMU,
    // the output folder, the noise file.
    opt.controller.check_exists().map_err(|e| e.to_string())?;
    opt.plant = a.sim.plant();
    opt.noise_in = a.noise_in;
    opt.progress = std::io::IsTerminal::is_terminal(&std::io::stderr());
    // The plots' and the replay's series: 4000 samples per robot, at most a million in all (a
    // 1000-robot run keeps 1000 per robot: its series stays near 130 MB).
    opt.series_points = if plots_on {
        (1_000_000 / sc.robots.len().max(1)).clamp(300, 4000)
    } else {
        0
    };
    let stage = Staged::new(&out, RUN_FILES).map_err(|e| e.to_string())?;
    let dir = stage.dir();
    // A noise file inside --out is staged with the rest (and moved into place with it); one
    // elsewhere is a partial file beside its destination until the run is done.
    let mut noise_file = None;
    opt.noise_out = match a.noise_out {
        None => None,
        Some(p) => match p.strip_prefix(&out) {
            Ok(rel) => {
                let rel = output_guard::relative_inside(rel).map_err(|e| e.to_string())?;
                Some(dir.join(rel))
            }
            Err(_) => {
                let mut f = output_guard::PartialFile::create(&p).map_err(|e| e.to_string())?;
                f.close();
                let path = f.path().to_path_buf();
                noise_file = Some(f);
                Some(path)
            }
        },
    };
    opt.trajectory = Some(dir.join("trajectory.csv"));
    opt.mcap = a.mcap.then(|| dir.join("run.mcap"));
    // Certify and check the actuators once, before the run, and say what to expect.
    let certs = testbench::bound::Certificates::of(&sc);
    for (i, r) in sc.robots.iter().enumerate() {
        if let Some(p) = r
            .certify
            .as_ref()
            .and_then(|spec| certs.preflight(i, spec, &r.params.k))
        {
            println!("pre-flight {}: {}", r.name, p.verdict);
        }
    }
    opt.certificates = Some(std::sync::Arc::new(certs));
    // A run's own errors (an FMU call refused mid-run) name the scenario that made them.
    let result = run(&sc, &opt).map_err(|e| format!("{}: {e}", sc.file))?;
    result
        .summary
        .write(&dir.join("summary.json"))
        .map_err(|e| e.to_string())?;
    if plots_on {
        let figures = plots::write_all(&sc, &result, dir).map_err(|e| e.to_string())?;
        report::write(&sc, &result, &figures, &dir.join("report.html"))
            .map_err(|e| e.to_string())?;
    }
    let out = stage.commit().map_err(|e| e.to_string())?;
    if let Some(f) = noise_file {
        f.commit().map_err(|e| e.to_string())?;
    }
    print!("{}", report::text_table(&result.summary));
    print!("{}", report::envelope_lines(&result.summary));
    println!("wrote {}", out.display());
    Ok(())
}

fn cmd_bench(a: BenchArgs) -> Result<(), String> {
    let fmu = a.fmu.unwrap_or_else(follower_model::locate::default_fmu);
    let rows = bench::table(&fmu, &a.sizes, a.duration).map_err(|e| e.to_string())?;
    print!("{}", bench::markdown(&rows));
    Ok(())
}

fn main() -> ExitCode {
    // SIGINT / SIGTERM from here on: partial outputs removed, exit 130 / 143.
    output_guard::install();
    match Cli::parse().cmd {
        Cmd::Run(a) => exit_code("run", cmd_run(a), false),
        Cmd::Bench(a) => exit_code("bench", cmd_bench(a), false),
        Cmd::Sweep(a) => finish("sweep", sweep::sweep(a)),
        Cmd::Merge(a) => finish("merge", sweep::merge_cmd(a)),
        Cmd::Worst(a) => finish("worst", sweep::worst_cmd(a)),
        Cmd::SweepGains(a) => finish("sweep-gains", sweep::sweep_gains(a)),
        Cmd::Platoon(a) => finish("platoon", sweep::platoon_cmd(a)),
        Cmd::ExportWorld(a) => exit_code("export-world", cmd_export_world(a), false),
        Cmd::ExportSsp(a) => exit_code("export-ssp", cmd_export_ssp(a), false),
    }
}
