//! The command lines `testbench sweep`, `merge`, `worst`, `sweep-gains` and `platoon` (the
//! binary dispatches to these functions); [`USAGE`] lists them.

use super::error::SweepError;
use super::plan::{Plan, Shard};
use super::runner::{SweepOptions, controller_name, default_jobs, run_plan};
use super::{figures, gains, merge, output, platoon, worst};
use crate::run::ControllerKind;
use crate::scenario::{PlantKind, Scenario};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

pub const USAGE: &str = "usage:
  testbench sweep SCENARIO --seeds N [--jobs J] [--shard K/M] [--out DIR]
                  [--plant rapier|unicycle] [--controller fmi|law] [--fmu PATH]
  testbench merge DIR... --out DIR [--scenario FILE] [--fmu PATH]
  testbench worst SCENARIO [--out DIR] [--plant rapier|unicycle] [--controller fmi|law] [--fmu PATH]
  testbench sweep-gains SCENARIO (--gains A.json B.json ... [--design SPEC.toml]
                                  | --grid b|s_max|alpha=FROM:TO:N --design SPEC.toml)
                  --seeds N [--jobs J] [--out DIR] [--plant ...] [--controller ...] [--fmu PATH]
  testbench platoon SCENARIO [--out DIR] [--seeds N] [--noise-pos LO:HI] [--noise-vel LO:HI]
                  [--jobs J] [--plant ...] [--controller ...] [--fmu PATH]";

/// Positional arguments, `--flag value` pairs, and lists (`--gains A B ...`: the values up to
/// the next `--flag`).
struct Args {
    positional: Vec<String>,
    flags: Vec<(String, String)>,
    lists: Vec<(String, Vec<String>)>,
}

impl Args {
    fn parse(args: &[String], known: &[&str]) -> Result<Args, SweepError> {
        Args::parse_with_lists(args, known, &[])
    }

    fn parse_with_lists(
        args: &[String],
        known: &[&str],
        lists: &[&str],
    ) -> Result<Args, SweepError> {
        let mut out = Args {
            positional: Vec::new(),
            flags: Vec::new(),
            lists: Vec::new(),
        };
        let mut it = args.iter().peekable();
        while let Some(a) = it.next() {
            if lists.contains(&a.as_str()) {
                let mut values = Vec::new();
                while let Some(v) = it.next_if(|v| !v.starts_with("--")) {
                    values.push(v.clone());
                }
                if values.is_empty() {
                    return Err(SweepError::Usage(format!(
                        "{a} needs at least one value\n{USAGE}"
                    )));
                }
                out.lists.push((a.clone(), values));
            } else if known.contains(&a.as_str()) {
                let v = it
                    .next()
                    .ok_or_else(|| SweepError::Usage(format!("{a} needs a value\n{USAGE}")))?;
                out.flags.push((a.clone(), v.clone()));
            } else if a.starts_with("--") {
                return Err(SweepError::Usage(format!("unknown option {a}\n{USAGE}")));
            } else {
                out.positional.push(a.clone());
            }
        }
        Ok(out)
    }

    fn value(&self, name: &str) -> Option<&str> {
        self.flags
            .iter()
            .rev()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    fn list(&self, name: &str) -> Vec<String> {
        self.lists
            .iter()
            .filter(|(n, _)| n == name)
            .flat_map(|(_, v)| v.iter().cloned())
            .collect()
    }

    fn count(&self, name: &str) -> Result<Option<usize>, SweepError> {
        self.value(name)
            .map(|v| {
                v.parse()
                    .map_err(|_| SweepError::Usage(format!("{name} `{v}`: not a count")))
            })
            .transpose()
    }

    fn one_scenario(&self, cmd: &str) -> Result<Scenario, SweepError> {
        let [path] = self.positional.as_slice() else {
            return Err(SweepError::Usage(format!(
                "{cmd} takes one SCENARIO\n{USAGE}"
            )));
        };
        Ok(Scenario::from_file(Path::new(path))?)
    }

    fn plant(&self) -> Result<Option<PlantKind>, SweepError> {
        self.value("--plant").map(plant_kind).transpose()
    }

    fn controller(&self) -> Result<ControllerKind, SweepError> {
        controller_kind(
            self.value("--controller").unwrap_or("fmi"),
            self.value("--fmu"),
        )
    }

    /// The sweep options every simulating command shares: controller, plant, --jobs, and a
    /// progress bar on a terminal.
    fn sweep_options(&self) -> Result<SweepOptions, SweepError> {
        let mut opt = SweepOptions::new(self.controller()?);
        opt.plant = self.plant()?;
        opt.jobs = self.count("--jobs")?.unwrap_or_else(default_jobs);
        opt.progress = std::io::IsTerminal::is_terminal(&std::io::stderr());
        Ok(opt)
    }
}

fn plant_kind(text: &str) -> Result<PlantKind, SweepError> {
    PlantKind::from_name(text)
        .ok_or_else(|| SweepError::Usage(format!("--plant {text}: must be rapier or unicycle")))
}

/// `fmi` (the FMU at `fmu`, else [`crate::controller::default_fmu`]) or `law`.
fn controller_kind(text: &str, fmu: Option<&str>) -> Result<ControllerKind, SweepError> {
    ControllerKind::from_name(text, fmu)
        .ok_or_else(|| SweepError::Usage(format!("--controller {text}: must be fmi or law")))
}

fn finish(args: &[String], run: fn(&[String]) -> Result<(), SweepError>, cmd: &str) -> ExitCode {
    if args.iter().any(|a| a == "-h" || a == "--help") {
        println!("{USAGE}");
        return ExitCode::SUCCESS;
    }
    match run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("testbench {cmd}: {e}");
            ExitCode::from(2)
        }
    }
}

fn print_stats(dir: &Path, json: &output::SweepJson) {
    let s = &json.stats;
    let ratio = s.max_ratio.map_or("-".to_string(), |r| format!("{r:.4}"));
    println!(
        "{} ({} plant): {} runs, {} held the bound, max e_p_ss/bound = {ratio} (seed {}, {})",
        json.meta.scenario,
        json.meta.plant,
        s.runs,
        s.held,
        s.worst_seed.map_or("-".into(), |x| x.to_string()),
        s.worst_follower.as_deref().unwrap_or("-"),
    );
    if s.max_ratio.is_some_and(|r| r >= 1.0) {
        println!("COUNTEREXAMPLE: a steady-state error reached its certified bound");
    }
    println!("wrote {}", dir.display());
}

/// `testbench sweep ...` (the arguments after `sweep`).
pub fn sweep_main(args: &[String]) -> ExitCode {
    finish(args, sweep, "sweep")
}

fn sweep(args: &[String]) -> Result<(), SweepError> {
    let a = Args::parse(
        args,
        &[
            "--seeds",
            "--jobs",
            "--shard",
            "--out",
            "--plant",
            "--controller",
            "--fmu",
        ],
    )?;
    let sc = a.one_scenario("sweep")?;
    let n = a
        .count("--seeds")?
        .ok_or_else(|| SweepError::Usage(format!("sweep needs --seeds N\n{USAGE}")))?;
    let shard = a.value("--shard").map(Shard::parse).transpose()?;
    let plan = Plan::new(sc.seed, n, shard)?;
    let opt = a.sweep_options()?;
    let out = a.value("--out").map(PathBuf::from).unwrap_or_else(|| {
        let base = PathBuf::from("sweep").join(&sc.name);
        match shard {
            Some(s) => base.join(format!("shard-{}-of-{}", s.k, s.m)),
            None => base,
        }
    });
    let runs = run_plan(&sc, &plan, &opt)?;
    let meta = output::SweepMeta {
        scenario: sc.name.clone(),
        file: sc.file.clone(),
        plant: opt.plant.unwrap_or(sc.plant).as_str().to_string(),
        controller: controller_name(&opt.controller).to_string(),
        plan,
    };
    let json = output::write(&out, &meta, &runs.records)?;
    eprintln!(
        "{} runs in {:.2} s on {} threads: {:.2} runs/s",
        runs.records.len(),
        runs.wall_seconds,
        opt.jobs,
        runs.runs_per_second()
    );
    print_stats(&out, &json);
    write_figures(&out, &sc, &plan, &runs.records, &opt)
}

/// The histogram and the worst seed's figures ([`figures`]), and what was written.
fn write_figures(
    out: &Path,
    sc: &Scenario,
    plan: &Plan,
    records: &[super::record::RunRecord],
    opt: &SweepOptions,
) -> Result<(), SweepError> {
    if records
        .iter()
        .flat_map(|r| &r.followers)
        .all(|f| f.e_p_ss.is_none())
    {
        println!("no run has a steady-state figure: no histogram, no worst seed");
        return Ok(());
    }
    let h = figures::histogram(out, &sc.name, records)?;
    println!("wrote {}", h.display());
    if let Some(w) = figures::worst_seed(out, sc, plan, records, opt)? {
        println!(
            "worst seed {} (run {}, {}) again with its time series: wrote {} ({} figures, \
             summary.json)",
            w.seed,
            w.index,
            w.follower,
            w.dir.display(),
            w.figures.len()
        );
    }
    Ok(())
}

/// `testbench merge DIR... --out DIR` (the arguments after `merge`).
pub fn merge_main(args: &[String]) -> ExitCode {
    finish(args, merge_cmd, "merge")
}

fn merge_cmd(args: &[String]) -> Result<(), SweepError> {
    let a = Args::parse(args, &["--out", "--scenario", "--fmu"])?;
    let out = a
        .value("--out")
        .map(PathBuf::from)
        .ok_or_else(|| SweepError::Usage(format!("merge needs --out DIR\n{USAGE}")))?;
    let dirs: Vec<PathBuf> = a.positional.iter().map(PathBuf::from).collect();
    let (meta, records) = merge::merge(&dirs)?;
    // The worst seed is re-run from the scenario the shards name (or --scenario), on their
    // plant and controller; without a scenario only the histogram can be drawn. A scenario
    // given but not the swept one is refused before anything is written.
    let scenario = match a.value("--scenario") {
        Some(f) => Some(Scenario::from_file(Path::new(f))?),
        None => Scenario::from_file(Path::new(&meta.file))
            .map_err(|e| {
                eprintln!("testbench merge: {e}: worst-seed figures skipped (give --scenario FILE)")
            })
            .ok(),
    };
    if let Some(sc) = scenario.as_ref().filter(|sc| sc.name != meta.scenario) {
        return Err(super::error::invalid(
            &sc.file,
            "name",
            format!("\"{}\"", sc.name),
            format!("the shards swept \"{}\"", meta.scenario),
        ));
    }
    let json = output::write(&out, &meta, &records)?;
    print_stats(&out, &json);
    let Some(sc) = scenario else {
        let h = figures::histogram(&out, &meta.scenario, &records)?;
        println!("wrote {}", h.display());
        return Ok(());
    };
    let mut opt = SweepOptions::new(controller_kind(&meta.controller, a.value("--fmu"))?);
    opt.plant = Some(plant_kind(&meta.plant)?);
    if let ControllerKind::Fmi(fmu) = &opt.controller
        && a.value("--fmu").is_none()
        && !fmu.is_file()
    {
        eprintln!(
            "testbench merge: no FMU at {}: worst-seed figures skipped (give --fmu PATH)",
            fmu.display()
        );
        let h = figures::histogram(&out, &meta.scenario, &records)?;
        println!("wrote {}", h.display());
        return Ok(());
    }
    write_figures(&out, &sc, &meta.plan, &records, &opt)
}

/// `testbench worst SCENARIO ...` (the arguments after `worst`).
pub fn worst_main(args: &[String]) -> ExitCode {
    finish(args, worst_cmd, "worst")
}

fn worst_cmd(args: &[String]) -> Result<(), SweepError> {
    let a = Args::parse(args, &["--out", "--plant", "--controller", "--fmu"])?;
    let sc = a.one_scenario("worst")?;
    let out = a
        .value("--out")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("worst").join(&sc.name));
    let study = worst::study(&sc, &a.controller()?, a.plant()?, &out)?;
    print!("{}", worst::text_table(&study));
    println!("wrote {}", out.display());
    Ok(())
}

/// `testbench sweep-gains SCENARIO ...` (the arguments after `sweep-gains`).
pub fn sweep_gains_main(args: &[String]) -> ExitCode {
    finish(args, sweep_gains, "sweep-gains")
}

fn sweep_gains(args: &[String]) -> Result<(), SweepError> {
    let a = Args::parse_with_lists(
        args,
        &[
            "--grid",
            "--design",
            "--seeds",
            "--jobs",
            "--out",
            "--plant",
            "--controller",
            "--fmu",
        ],
        &["--gains"],
    )?;
    let sc = a.one_scenario("sweep-gains")?;
    let seeds = a
        .count("--seeds")?
        .ok_or_else(|| SweepError::Usage(format!("sweep-gains needs --seeds N\n{USAGE}")))?;
    let design = a
        .value("--design")
        .map(|d| gains::DesignSpec::read(Path::new(d)))
        .transpose()?;
    let files: Vec<PathBuf> = a.list("--gains").into_iter().map(PathBuf::from).collect();
    let h = sc.control_period;
    let points = match (a.value("--grid"), files.is_empty(), &design) {
        (Some(g), true, Some(d)) => gains::grid_points(&gains::Grid::parse(g)?, d, h)?,
        (Some(_), true, None) => {
            return Err(SweepError::Usage(format!(
                "--grid needs --design SPEC.toml (the spec the designer designs from)\n{USAGE}"
            )));
        }
        (None, false, d) => gains::file_points(&files, d.as_ref(), h)?,
        (Some(_), false, _) => {
            return Err(SweepError::Usage(format!(
                "give --gains or --grid, not both\n{USAGE}"
            )));
        }
        (None, true, _) => {
            return Err(SweepError::Usage(format!(
                "sweep-gains needs --gains FILE... or --grid KEY=FROM:TO:N\n{USAGE}"
            )));
        }
    };
    let opt = a.sweep_options()?;
    let results = gains::simulate(&sc, &points, seeds, &opt)?;
    let sweep = gains::GainsSweep {
        scenario: sc.name.clone(),
        file: sc.file.clone(),
        plant: opt.plant.unwrap_or(sc.plant).as_str().to_string(),
        controller: controller_name(&opt.controller).to_string(),
        seeds,
        design: design.map(|d| d.file),
        counterexamples: results
            .iter()
            .filter(|p| p.ratio.is_some_and(|r| r >= 1.0))
            .count(),
        points: results,
    };
    let out = a
        .value("--out")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("sweep-gains").join(&sc.name));
    gains::write(&out, &sweep)?;
    print!("{}", gains::text_table(&sweep));
    if sweep.counterexamples > 0 {
        println!(
            "COUNTEREXAMPLE: at {} point(s) a steady-state error reached its certified bound",
            sweep.counterexamples
        );
    }
    println!("wrote {}", out.display());
    Ok(())
}

/// `testbench platoon SCENARIO ...` (the arguments after `platoon`).
pub fn platoon_main(args: &[String]) -> ExitCode {
    finish(args, platoon_cmd, "platoon")
}

fn platoon_cmd(args: &[String]) -> Result<(), SweepError> {
    let a = Args::parse(
        args,
        &[
            "--out",
            "--seeds",
            "--noise-pos",
            "--noise-vel",
            "--jobs",
            "--plant",
            "--controller",
            "--fmu",
        ],
    )?;
    let sc = a.one_scenario("platoon")?;
    let over = platoon::NoiseOverride {
        pos: a
            .value("--noise-pos")
            .map(|t| platoon::parse_uniform("--noise-pos", t))
            .transpose()?,
        vel: a
            .value("--noise-vel")
            .map(|t| platoon::parse_uniform("--noise-vel", t))
            .transpose()?,
    };
    let seeds = a.count("--seeds")?.unwrap_or(10);
    let study = platoon::study(&sc, over, seeds, &a.sweep_options()?)?;
    let out = a
        .value("--out")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("platoon").join(&sc.name));
    platoon::write(&out, &study)?;
    print!("{}", platoon::text_table(&study));
    println!("wrote {}", out.display());
    Ok(())
}
