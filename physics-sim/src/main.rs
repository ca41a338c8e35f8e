//! `testbench`: run a scenario on the rapier (or unicycle) plant through the packed FMU, or time
//! the platoon benchmark.
//!
//! ```text
//! testbench run SCENARIO [--fmu PATH] [--out DIR] [--plant rapier|unicycle]
//!                        [--controller fmi|law] [--noise-out FILE] [--noise-in FILE] [--no-plots]
//! testbench bench [--fmu PATH] [--sizes 3,10,100,1000] [--duration S]
//! testbench sweep | merge | worst ...   (physics_sim::sweep::cli)
//! ```

use physics_sim::scenario::PlantKind;
use physics_sim::{ControllerKind, RunOptions, Scenario, bench, plots, report, run};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const USAGE: &str = "usage:
  testbench run SCENARIO [--fmu PATH] [--out DIR] [--plant rapier|unicycle]
                         [--controller fmi|law] [--noise-out FILE] [--noise-in FILE] [--no-plots]
  testbench bench [--fmu PATH] [--sizes 3,10,100,1000] [--duration SECONDS]
  testbench sweep | merge | worst | sweep-gains | platoon ...  (`testbench sweep --help`)";

struct Args {
    positional: Vec<String>,
    flags: Vec<(String, Option<String>)>,
}

fn parse(args: &[String], with_value: &[&str], switches: &[&str]) -> Result<Args, String> {
    let mut out = Args {
        positional: Vec::new(),
        flags: Vec::new(),
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if with_value.contains(&a.as_str()) {
            let v = it.next().ok_or_else(|| format!("{a} needs a value"))?;
            out.flags.push((a.clone(), Some(v.clone())));
        } else if switches.contains(&a.as_str()) {
            out.flags.push((a.clone(), None));
        } else if a.starts_with("--") {
            return Err(format!("unknown option {a}"));
        } else {
            out.positional.push(a.clone());
        }
    }
    Ok(out)
}

impl Args {
    fn value(&self, name: &str) -> Option<&str> {
        self.flags
            .iter()
            .rev()
            .find(|(n, _)| n == name)
            .and_then(|(_, v)| v.as_deref())
    }
    fn has(&self, name: &str) -> bool {
        self.flags.iter().any(|(n, _)| n == name)
    }
}

fn cmd_run(args: &[String]) -> Result<(), String> {
    let a = parse(
        args,
        &[
            "--fmu",
            "--out",
            "--plant",
            "--controller",
            "--noise-out",
            "--noise-in",
        ],
        &["--no-plots"],
    )?;
    let [scenario_path] = a.positional.as_slice() else {
        return Err(format!("run takes one SCENARIO\n{USAGE}"));
    };
    let sc = Scenario::from_file(Path::new(scenario_path)).map_err(|e| e.to_string())?;
    let name = a.value("--controller").unwrap_or("fmi");
    let controller = ControllerKind::from_name(name, a.value("--fmu"))
        .ok_or_else(|| format!("--controller {name}: must be fmi or law"))?;
    let plant = match a.value("--plant") {
        None => None,
        Some(name) => Some(
            PlantKind::from_name(name)
                .ok_or_else(|| format!("--plant {name}: must be rapier or unicycle"))?,
        ),
    };
    let out = a
        .value("--out")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("run").join(&sc.name));
    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let plots_on = !a.has("--no-plots");
    let mut opt = RunOptions::new(controller);
    opt.plant = plant;
    opt.trajectory = Some(out.join("trajectory.csv"));
    opt.noise_out = a.value("--noise-out").map(PathBuf::from);
    opt.noise_in = a.value("--noise-in").map(PathBuf::from);
    opt.progress = std::io::IsTerminal::is_terminal(&std::io::stderr());
    opt.series_points = if plots_on { 4000 } else { 0 };
    let result = run(&sc, &opt).map_err(|e| e.to_string())?;
    result
        .summary
        .write(&out.join("summary.json"))
        .map_err(|e| e.to_string())?;
    if plots_on {
        let figures = plots::write_all(&sc, &result, &out).map_err(|e| e.to_string())?;
        report::write(&sc, &result.summary, &figures, &out.join("report.html"))
            .map_err(|e| e.to_string())?;
    }
    print!("{}", report::text_table(&result.summary));
    println!("wrote {}", out.display());
    Ok(())
}

fn cmd_bench(args: &[String]) -> Result<(), String> {
    let a = parse(args, &["--fmu", "--sizes", "--duration"], &[])?;
    if !a.positional.is_empty() {
        return Err(format!("bench takes no positional argument\n{USAGE}"));
    }
    let fmu = a
        .value("--fmu")
        .map(PathBuf::from)
        .unwrap_or_else(physics_sim::controller::default_fmu);
    let sizes: Vec<usize> = a
        .value("--sizes")
        .unwrap_or("3,10,100,1000")
        .split(',')
        .map(|s| {
            s.trim()
                .parse()
                .map_err(|_| format!("--sizes: `{s}` is not a count"))
        })
        .collect::<Result<_, _>>()?;
    let duration: f64 = match a.value("--duration") {
        Some(d) => d
            .parse()
            .map_err(|_| format!("--duration: `{d}` is not a number"))?,
        None => 10.0,
    };
    let rows = bench::table(&fmu, &sizes, duration).map_err(|e| e.to_string())?;
    print!("{}", bench::markdown(&rows));
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("sweep") => return physics_sim::sweep::sweep_main(&args[1..]),
        Some("merge") => return physics_sim::sweep::merge_main(&args[1..]),
        Some("worst") => return physics_sim::sweep::worst_main(&args[1..]),
        Some("sweep-gains") => return physics_sim::sweep::sweep_gains_main(&args[1..]),
        Some("platoon") => return physics_sim::sweep::platoon_main(&args[1..]),
        _ => {}
    }
    let result = match args.first().map(String::as_str) {
        Some("run") => cmd_run(&args[1..]),
        Some("bench") => cmd_bench(&args[1..]),
        Some("-h") | Some("--help") => {
            println!("{USAGE}");
            Ok(())
        }
        _ => Err(USAGE.to_string()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("testbench: {e}");
            ExitCode::from(2)
        }
    }
}
