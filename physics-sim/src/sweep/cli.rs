//! The command lines `testbench sweep`, `testbench merge` and `testbench worst` (the binary
//! dispatches to these functions).
//!
//! ```text
//! testbench sweep SCENARIO --seeds N [--jobs J] [--shard K/M] [--out DIR]
//!                 [--plant rapier|unicycle] [--controller fmi|law] [--fmu PATH]
//! testbench merge DIR... --out DIR
//! testbench worst SCENARIO [--out DIR] [--plant rapier|unicycle] [--controller fmi|law] [--fmu PATH]
//! ```

use super::error::SweepError;
use super::plan::{Plan, Shard};
use super::runner::{SweepOptions, default_jobs, run_plan};
use super::{merge, output, worst};
use crate::run::ControllerKind;
use crate::scenario::{PlantKind, Scenario};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

pub const USAGE: &str = "usage:
  testbench sweep SCENARIO --seeds N [--jobs J] [--shard K/M] [--out DIR]
                  [--plant rapier|unicycle] [--controller fmi|law] [--fmu PATH]
  testbench merge DIR... --out DIR
  testbench worst SCENARIO [--out DIR] [--plant rapier|unicycle] [--controller fmi|law] [--fmu PATH]";

/// Positional arguments and `--flag value` pairs (every flag here takes a value).
struct Args {
    positional: Vec<String>,
    flags: Vec<(String, String)>,
}

impl Args {
    fn parse(args: &[String], known: &[&str]) -> Result<Args, SweepError> {
        let mut out = Args {
            positional: Vec::new(),
            flags: Vec::new(),
        };
        let mut it = args.iter();
        while let Some(a) = it.next() {
            if known.contains(&a.as_str()) {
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
        match self.value("--plant") {
            None => Ok(None),
            Some("rapier") => Ok(Some(PlantKind::Rapier)),
            Some("unicycle") => Ok(Some(PlantKind::Unicycle)),
            Some(o) => Err(SweepError::Usage(format!(
                "--plant {o}: must be rapier or unicycle"
            ))),
        }
    }

    fn controller(&self) -> Result<ControllerKind, SweepError> {
        let fmu = self
            .value("--fmu")
            .map(PathBuf::from)
            .unwrap_or_else(default_fmu);
        match self.value("--controller").unwrap_or("fmi") {
            "fmi" => Ok(ControllerKind::Fmi(fmu)),
            "law" => Ok(ControllerKind::Law),
            o => Err(SweepError::Usage(format!(
                "--controller {o}: must be fmi or law"
            ))),
        }
    }
}

/// `target/fmu/FormationFollower.fmu` under the working directory, else beside the executable's
/// target folder (where `testbench run` looks for it too).
pub fn default_fmu() -> PathBuf {
    let here = PathBuf::from("target/fmu/FormationFollower.fmu");
    if here.is_file() {
        return here;
    }
    std::env::current_exe()
        .ok()
        .and_then(|exe| {
            exe.parent()
                .and_then(Path::parent)
                .map(|t| t.join("fmu/FormationFollower.fmu"))
        })
        .filter(|p| p.is_file())
        .unwrap_or(here)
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
    let mut opt = SweepOptions::new(a.controller()?);
    opt.plant = a.plant()?;
    opt.jobs = a.count("--jobs")?.unwrap_or_else(default_jobs);
    opt.progress = std::io::IsTerminal::is_terminal(&std::io::stderr());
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
        controller: match opt.controller {
            ControllerKind::Fmi(_) => "fmi",
            ControllerKind::Law => "law",
        }
        .to_string(),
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
    Ok(())
}

/// `testbench merge DIR... --out DIR` (the arguments after `merge`).
pub fn merge_main(args: &[String]) -> ExitCode {
    finish(args, merge_cmd, "merge")
}

fn merge_cmd(args: &[String]) -> Result<(), SweepError> {
    let a = Args::parse(args, &["--out"])?;
    let out = a
        .value("--out")
        .map(PathBuf::from)
        .ok_or_else(|| SweepError::Usage(format!("merge needs --out DIR\n{USAGE}")))?;
    let dirs: Vec<PathBuf> = a.positional.iter().map(PathBuf::from).collect();
    let (meta, records) = merge::merge(&dirs)?;
    let json = output::write(&out, &meta, &records)?;
    print_stats(&out, &json);
    Ok(())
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
