//! The command lines `testbench sweep`, `merge`, `worst`, `sweep-gains` and `platoon`: their
//! arguments (clap, derive; the binary embeds them as subcommands) and what each one does. The
//! `*_main` functions parse and run one of them from its arguments (for tests). Exit codes:
//! 0 done, 2 a usage error (bad or missing argument), 1 a failed job. Each command writes its
//! folder through [`crate::staging`]: all or nothing.

use super::error::SweepError;
use super::plan::{Plan, Shard};
use super::record::RunRecord;
use super::runner::{SweepOptions, default_jobs, run_indices_map};
use super::{figures, gains, journal, merge, output, platoon, worst};
use crate::controller::ControllerKind;
use crate::staging::Staged;
use crate::summary::RunMeta;
use clap::{Args, FromArgMatches, ValueEnum};
use formation_sim::noise::NoiseModel;
use formation_sim::plant::PlantKind;
use formation_sim::scenario::Scenario;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `--plant`'s parser: the names and one-line descriptions of [`PlantKind::ALL`] (what `--help`
/// lists), parsed by [`PlantKind`]'s `FromStr`.
fn plant_parser() -> impl clap::builder::TypedValueParser<Value = PlantKind> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
    PossibleValuesParser::new(
        PlantKind::ALL.map(|p| PossibleValue::new(p.as_str()).help(p.description())),
    )
    .try_map(|name| name.parse::<PlantKind>())
}

/// The controller (`--controller`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ControllerArg {
    /// the packed FMU through the fmi crate
    Fmi,
    /// the same law (formation_law) in process
    Law,
}

/// `--plant`, `--controller`, `--fmu`: who simulates.
#[derive(Debug, Clone, Args)]
pub struct SimFlags {
    /// The plant [default: the scenario's `plant`]
    #[arg(long, value_parser = plant_parser())]
    pub plant: Option<PlantKind>,
    /// The controller
    #[arg(long, value_enum, default_value = "fmi")]
    pub controller: ControllerArg,
    /// The FMU for `--controller fmi` [default: target/fmu/FormationFollower.fmu]
    #[arg(long, value_name = "PATH")]
    pub fmu: Option<PathBuf>,
}

impl SimFlags {
    pub fn plant(&self) -> Option<PlantKind> {
        self.plant
    }

    pub fn controller(&self) -> ControllerKind {
        controller_of(self.controller, self.fmu.as_deref())
    }
}

/// `fmi` (the FMU at `fmu`, else [`follower_model::locate::default_fmu`]) or `law`.
fn controller_of(c: ControllerArg, fmu: Option<&Path>) -> ControllerKind {
    match c {
        ControllerArg::Fmi => ControllerKind::Fmi(
            fmu.map(Path::to_path_buf)
                .unwrap_or_else(follower_model::locate::default_fmu),
        ),
        ControllerArg::Law => ControllerKind::Law,
    }
}

/// A count of at least 1 (`--seeds`, `--jobs`).
pub fn positive_count(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        Ok(_) => Err("must be at least 1".into()),
        Err(_) => Err(format!("`{text}` is not a count")),
    }
}

fn shard_arg(text: &str) -> Result<Shard, String> {
    Shard::parse(text).map_err(|e| e.to_string())
}

fn grid_arg(text: &str) -> Result<gains::Grid, String> {
    gains::Grid::parse(text).map_err(|e| e.to_string())
}

fn noise_pos(text: &str) -> Result<NoiseModel, String> {
    platoon::parse_uniform("--noise-pos", text).map_err(|e| e.to_string())
}

fn noise_vel(text: &str) -> Result<NoiseModel, String> {
    platoon::parse_uniform("--noise-vel", text).map_err(|e| e.to_string())
}

/// `testbench sweep`.
#[derive(Debug, Clone, Args)]
pub struct SweepArgs {
    /// The scenario TOML
    pub scenario: PathBuf,
    /// Runs in the whole sweep (run i has seed scenario.seed + i)
    #[arg(long, value_name = "N", value_parser = positive_count)]
    pub seeds: usize,
    /// Worker threads [default: the cores]
    #[arg(long, value_name = "J", value_parser = positive_count)]
    pub jobs: Option<usize>,
    /// Run only shard K of M (runs i with i mod M = K - 1)
    #[arg(long, value_name = "K/M", value_parser = shard_arg)]
    pub shard: Option<Shard>,
    /// Output folder [default: sweep/NAME, or sweep/NAME/shard-K-of-M]
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Go on with a killed sweep: skip the runs its journal (.NAME.journal beside the output
    /// folder) records [default: start afresh]
    #[arg(long)]
    pub resume: bool,
    #[command(flatten)]
    pub sim: SimFlags,
}

/// `testbench merge`.
#[derive(Debug, Clone, Args)]
pub struct MergeArgs {
    /// The shard folders
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Output folder
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The swept scenario, for the worst seed's figures [default: the one the shards name]
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// The FMU the worst seed is re-run with (if the shards used the FMU)
    #[arg(long, value_name = "PATH")]
    pub fmu: Option<PathBuf>,
}

/// `testbench worst`.
#[derive(Debug, Clone, Args)]
pub struct WorstArgs {
    /// The scenario TOML
    pub scenario: PathBuf,
    /// Output folder [default: worst/NAME]
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub sim: SimFlags,
}

/// `testbench sweep-gains`.
#[derive(Debug, Clone, Args)]
pub struct SweepGainsArgs {
    /// The scenario TOML
    pub scenario: PathBuf,
    /// Gains files (the designer's JSON), one point each
    #[arg(long, value_name = "FILE", num_args = 1.., required_unless_present = "grid",
          conflicts_with = "grid")]
    pub gains: Vec<PathBuf>,
    /// A grid designed from --design: KEY=FROM:TO:N with KEY b, s_max or alpha
    #[arg(long, value_name = "KEY=FROM:TO:N", value_parser = grid_arg, requires = "design")]
    pub grid: Option<gains::Grid>,
    /// The design spec the grid is designed from (with --gains: certify each file with it)
    #[arg(long, value_name = "SPEC.toml")]
    pub design: Option<PathBuf>,
    /// Seeds per point
    #[arg(long, value_name = "N", value_parser = positive_count)]
    pub seeds: usize,
    /// Worker threads [default: the cores]
    #[arg(long, value_name = "J", value_parser = positive_count)]
    pub jobs: Option<usize>,
    /// Output folder [default: sweep-gains/NAME]
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub sim: SimFlags,
}

/// `testbench platoon`.
#[derive(Debug, Clone, Args)]
pub struct PlatoonArgs {
    /// The scenario TOML (a chain: follower i follows robot i - 1)
    pub scenario: PathBuf,
    /// Output folder [default: platoon/NAME]
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Seeds of the noisy case
    #[arg(long, value_name = "N", value_parser = positive_count, default_value_t = 10)]
    pub seeds: usize,
    /// Uniform position noise on (LO, HI) for every follower in the noisy case
    #[arg(long, value_name = "LO:HI", value_parser = noise_pos)]
    pub noise_pos: Option<NoiseModel>,
    /// Uniform velocity noise on (LO, HI) for every follower in the noisy case
    #[arg(long, value_name = "LO:HI", value_parser = noise_vel)]
    pub noise_vel: Option<NoiseModel>,
    /// Worker threads [default: the cores]
    #[arg(long, value_name = "J", value_parser = positive_count)]
    pub jobs: Option<usize>,
    #[command(flatten)]
    pub sim: SimFlags,
}

/// The exit code of a finished command: 0, 2 for a usage error, 1 for a failed job (the error
/// printed as `testbench CMD: ...`).
pub fn exit_code<E: std::fmt::Display>(cmd: &str, r: Result<(), E>, usage: bool) -> ExitCode {
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("testbench {cmd}: {e}");
            ExitCode::from(if usage { 2 } else { 1 })
        }
    }
}

/// [`exit_code`] of a sweep command ([`SweepError::Usage`] is a usage error).
pub fn finish(cmd: &str, r: Result<(), SweepError>) -> ExitCode {
    let usage = matches!(r, Err(SweepError::Usage(_)));
    exit_code(cmd, r, usage)
}

/// Parses `args` (after the subcommand's name) as `A` and runs it: what the binary does for
/// `testbench CMD args...`.
fn main_of<A: Args + FromArgMatches>(
    cmd: &'static str,
    args: &[String],
    run: fn(A) -> Result<(), SweepError>,
) -> ExitCode {
    let command = A::augment_args(
        clap::Command::new(cmd)
            .bin_name(format!("testbench {cmd}"))
            .version(env!("CARGO_PKG_VERSION")),
    );
    let parsed = command
        .try_get_matches_from(std::iter::once(cmd.to_string()).chain(args.iter().cloned()))
        .and_then(|m| A::from_arg_matches(&m));
    match parsed {
        Ok(a) => finish(cmd, run(a)),
        Err(e) => {
            let _ = e.print();
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

fn jobs(j: Option<usize>) -> usize {
    j.unwrap_or_else(default_jobs)
}

/// The sweep options every simulating command shares: controller, plant, --jobs, and a
/// progress bar on a terminal.
fn sweep_options(sim: &SimFlags, j: Option<usize>) -> SweepOptions {
    let mut opt = SweepOptions::new(sim.controller());
    opt.plant = sim.plant();
    opt.jobs = jobs(j);
    opt.progress = std::io::IsTerminal::is_terminal(&std::io::stderr());
    opt
}

/// What a sweep (or merge) folder holds.
const SWEEP_FILES: &[&str] = &[
    output::CSV,
    output::JSON,
    figures::HISTOGRAM,
    figures::WORST_DIR,
];

fn print_stats(dir: &Path, json: &output::SweepJson) {
    let s = &json.stats;
    let ratio = s.max_ratio.map_or("-".to_string(), |r| format!("{r:.4}"));
    println!(
        "{} ({} plant): {} runs, {} held the bound, max e_p_ss/bound = {ratio} (seed {}, {})",
        json.meta.run.scenario,
        json.meta.run.plant,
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
    main_of("sweep", args, sweep)
}

pub fn sweep(a: SweepArgs) -> Result<(), SweepError> {
    let sc = Scenario::from_file(&a.scenario)?;
    let plan = Plan::new(sc.seed, a.seeds, a.shard)?;
    let opt = sweep_options(&a.sim, a.jobs);
    opt.controller.check_exists()?;
    let out = a.out.unwrap_or_else(|| {
        let base = PathBuf::from("sweep").join(&sc.file_stem);
        match a.shard {
            Some(s) => base.join(format!("shard-{}-of-{}", s.k, s.m)),
            None => base,
        }
    });
    // The output folder and the journal beside it are checked (and the folder staged) before
    // any run.
    output_guard::check_file(journal::path_for(&out))?;
    let stage = Staged::new(&out, SWEEP_FILES)?;
    let meta = output::SweepMeta::new(&sc, opt.plant.unwrap_or(sc.plant), &opt.controller, plan)?;
    let (runs, journal) = run_journaled(&sc, &meta, &out, a.resume, &opt)?;
    let json = output::write(stage.dir(), &meta, &runs.records)?;
    eprintln!(
        "{} runs in {:.2} s on {} threads: {:.2} runs/s",
        runs.made,
        runs.wall_seconds,
        opt.jobs,
        runs.made as f64 / runs.wall_seconds
    );
    let shown = write_figures(&stage, &sc, &plan, &runs.records, &opt)?;
    let out = stage.commit()?;
    journal.remove()?;
    print_stats(&out, &json);
    print!("{shown}");
    Ok(())
}

/// Every run of a journaled sweep, in index order; `made` of them run now, in `wall_seconds`.
struct Journaled {
    records: Vec<RunRecord>,
    made: usize,
    wall_seconds: f64,
}

/// The plan's runs with a [`journal`] beside `out`: each finished run appended as it
/// finishes; with `resume` the runs an earlier (killed) sweep recorded are taken from it and
/// only the others run. Returns every run in index order (the wall time and rate are of the
/// runs made now) and the open journal, to remove once the folder is committed.
fn run_journaled(
    sc: &Scenario,
    meta: &output::SweepMeta,
    out: &Path,
    resume: bool,
    opt: &SweepOptions,
) -> Result<(Journaled, journal::Journal), SweepError> {
    let path = journal::path_for(out);
    let indices = meta.plan.indices();
    let (journal, mut done) = if resume {
        let r = journal::Journal::resume(&path, meta, &indices)?;
        if r.torn_bytes > 0 {
            eprintln!(
                "{}: a torn last record ({} bytes) cut off: its run is redone",
                path.display(),
                r.torn_bytes
            );
        }
        eprintln!(
            "resuming: {} of {} runs recorded in {}",
            r.done.len(),
            indices.len(),
            path.display()
        );
        (r.journal, r.done)
    } else {
        (journal::Journal::create(&path, meta)?, Default::default())
    };
    let todo: Vec<usize> = indices
        .iter()
        .copied()
        .filter(|i| !done.contains_key(i))
        .collect();
    let (fresh, wall_seconds) = run_indices_map(
        sc,
        &meta.plan,
        &todo,
        opt,
        0,
        |i, _, o| RunRecord::from_summary(i, &o.summary),
        |r| journal.append(r),
    )?;
    let made_count = fresh.len();
    done.extend(fresh.into_iter().map(|r| (r.index, r)));
    Ok((
        Journaled {
            records: done.into_values().collect(),
            made: made_count,
            wall_seconds,
        },
        journal,
    ))
}

/// The histogram and the worst seed's figures ([`figures`]) into the staged folder; returns
/// what to print once they are in place.
fn write_figures(
    stage: &Staged,
    sc: &Scenario,
    plan: &Plan,
    records: &[super::record::RunRecord],
    opt: &SweepOptions,
) -> Result<String, SweepError> {
    if records
        .iter()
        .flat_map(|r| &r.followers)
        .all(|f| f.e_p_ss.is_none())
    {
        return Ok("no run has a steady-state figure: no histogram, no worst seed\n".into());
    }
    let h = figures::histogram(stage.dir(), &sc.name, records)?;
    let mut shown = format!("wrote {}\n", stage.shown(&h).display());
    if let Some(w) = figures::worst_seed(stage.dir(), sc, plan, records, opt)? {
        shown.push_str(&format!(
            "worst seed {} (run {}, {}) again with its time series: wrote {} ({} figures, \
             summary.json)\n",
            w.seed,
            w.index,
            w.follower,
            stage.shown(&w.dir).display(),
            w.figures.len()
        ));
    }
    Ok(shown)
}

/// `testbench merge DIR... --out DIR` (the arguments after `merge`).
pub fn merge_main(args: &[String]) -> ExitCode {
    main_of("merge", args, merge_cmd)
}

pub fn merge_cmd(a: MergeArgs) -> Result<(), SweepError> {
    let stage = Staged::new(&a.out, SWEEP_FILES)?;
    let (meta, records) = merge::merge(&a.dirs)?;
    let scenario = merge_scenario(&a, &meta)?;
    let (controller, plant) = swept_kinds(&a, &meta)?;
    let json = output::write(stage.dir(), &meta, &records)?;
    let histogram_only = |why: Option<String>| -> Result<String, SweepError> {
        let h = figures::histogram(stage.dir(), &meta.run.scenario, &records)?;
        Ok(why.unwrap_or_default() + &format!("wrote {}\n", stage.shown(&h).display()))
    };
    let shown = match scenario {
        None => histogram_only(None)?,
        Some(sc) => {
            let mut opt = SweepOptions::new(controller_of(controller, a.fmu.as_deref()));
            opt.plant = Some(plant);
            match &opt.controller {
                ControllerKind::Fmi(fmu) if a.fmu.is_none() && !fmu.is_file() => {
                    eprintln!(
                        "testbench merge: no FMU at {}: worst-seed figures skipped (give --fmu \
                         PATH)",
                        fmu.display()
                    );
                    histogram_only(None)?
                }
                _ => write_figures(&stage, &sc, &meta.plan, &records, &opt)?,
            }
        }
    };
    let out = stage.commit()?;
    print_stats(&out, &json);
    print!("{shown}");
    Ok(())
}

/// The scenario whose worst seed `merge` re-runs: `--scenario` or the one the shards name (none,
/// with a note, if that file is gone). Refused if it is not the swept one (name or content).
fn merge_scenario(a: &MergeArgs, meta: &output::SweepMeta) -> Result<Option<Scenario>, SweepError> {
    // The worst seed is re-run from the scenario the shards name (or --scenario), on their
    // plant and controller; without a scenario only the histogram can be drawn. A scenario
    // given but not the swept one is refused before anything is written.
    let scenario = match &a.scenario {
        Some(f) => Some(Scenario::from_file(f)?),
        None => Scenario::from_file(Path::new(&meta.run.file))
            .map_err(|e| {
                eprintln!("testbench merge: {e}: worst-seed figures skipped (give --scenario FILE)")
            })
            .ok(),
    };
    if let Some(sc) = scenario.as_ref().filter(|sc| sc.name != meta.run.scenario) {
        return Err(super::error::invalid(
            &sc.file,
            "name",
            format!("\"{}\"", sc.name),
            format!("the shards swept \"{}\"", meta.run.scenario),
        ));
    }
    // The same name but other content (an edited file or gains file) would re-run another
    // worst seed than the one swept.
    if let Some(sc) = scenario
        .as_ref()
        .filter(|sc| !meta.scenario_sha256.is_empty() && sc.content_sha256 != meta.scenario_sha256)
    {
        return Err(super::error::invalid(
            &sc.file,
            "(content sha256)",
            &sc.content_sha256,
            format!(
                "the shards swept a scenario with sha256 {}: the file or a gains file it names \
                 changed since",
                meta.scenario_sha256
            ),
        ));
    }
    Ok(scenario)
}

/// The plant and controller the shards ran on, from their meta.
fn swept_kinds(
    a: &MergeArgs,
    meta: &output::SweepMeta,
) -> Result<(ControllerArg, PlantKind), SweepError> {
    let controller = match meta.run.controller.as_str() {
        "fmi" => ControllerArg::Fmi,
        "law" => ControllerArg::Law,
        other => {
            return Err(super::error::invalid(
                &a.dirs[0].join(output::JSON).display().to_string(),
                "controller",
                format!("\"{other}\""),
                "must be fmi or law",
            ));
        }
    };
    let plant = meta.run.plant;
    Ok((controller, plant))
}

/// `testbench worst SCENARIO ...` (the arguments after `worst`).
pub fn worst_main(args: &[String]) -> ExitCode {
    main_of("worst", args, worst_cmd)
}

pub fn worst_cmd(a: WorstArgs) -> Result<(), SweepError> {
    let sc = Scenario::from_file(&a.scenario)?;
    let out = a
        .out
        .unwrap_or_else(|| PathBuf::from("worst").join(&sc.file_stem));
    let controller = a.sim.controller();
    controller.check_exists()?;
    let stage = Staged::new(&out, &[worst::NOISE_FILE, "worst.json"])?;
    let target = stage.target().to_path_buf();
    let study = worst::study_in(&sc, &controller, a.sim.plant(), stage.dir(), &target)?;
    let out = stage.commit()?;
    print!("{}", worst::text_table(&study));
    println!("wrote {}", out.display());
    Ok(())
}

/// `testbench sweep-gains SCENARIO ...` (the arguments after `sweep-gains`).
pub fn sweep_gains_main(args: &[String]) -> ExitCode {
    main_of("sweep-gains", args, sweep_gains)
}

pub fn sweep_gains(a: SweepGainsArgs) -> Result<(), SweepError> {
    let sc = Scenario::from_file(&a.scenario)?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("sweep-gains").join(&sc.file_stem));
    let stage = Staged::new(&out, &[gains::CSV, gains::JSON, gains::PLOT])?;
    let design = a
        .design
        .as_deref()
        .map(gains::DesignSpec::read)
        .transpose()?;
    let h = sc.control_period;
    let points = match (&a.grid, &design) {
        (Some(g), Some(d)) => gains::grid_points(g, d, h)?,
        (Some(_), None) => {
            return Err(SweepError::Usage(
                "--grid needs --design SPEC.toml (the spec the designer designs from)".into(),
            ));
        }
        (None, d) => gains::file_points(&a.gains, d.as_ref(), h)?,
    };
    let opt = sweep_options(&a.sim, a.jobs);
    opt.controller.check_exists()?;
    let results = gains::simulate(&sc, &points, a.seeds, &opt)?;
    let sweep = gains::GainsSweep {
        meta: RunMeta::new(&sc, opt.plant, &opt.controller),
        seeds: a.seeds,
        design: design.map(|d| d.file),
        counterexamples: results
            .iter()
            .filter(|p| p.ratio.is_some_and(|r| r >= 1.0))
            .count(),
        points: results,
    };
    gains::write(stage.dir(), &sweep)?;
    let out = stage.commit()?;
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
    main_of("platoon", args, platoon_cmd)
}

pub fn platoon_cmd(a: PlatoonArgs) -> Result<(), SweepError> {
    let sc = Scenario::from_file(&a.scenario)?;
    let out = a
        .out
        .unwrap_or_else(|| PathBuf::from("platoon").join(&sc.file_stem));
    let opt = sweep_options(&a.sim, a.jobs);
    opt.controller.check_exists()?;
    let stage = Staged::new(&out, &[platoon::CSV, platoon::JSON, platoon::PLOT])?;
    let over = platoon::NoiseOverride {
        pos: a.noise_pos,
        vel: a.noise_vel,
    };
    let study = platoon::study(&sc, over, a.seeds, &opt)?;
    platoon::write(stage.dir(), &study)?;
    let out = stage.commit()?;
    print!("{}", platoon::text_table(&study));
    println!("wrote {}", out.display());
    Ok(())
}
