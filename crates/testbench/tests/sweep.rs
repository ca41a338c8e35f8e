//! The sweep and the worst-case noise study on Example 2 (unicycle plant, the packed FMU through
//! the fmi crate): 200 seeds all hold the bound; shards merged equal the unsharded sweep byte for
//! byte; the designer's worst-case noise stays in the box sample by sample, attains the L1
//! figure in simulation within a derived tolerance and beats every random seed.

mod common;

use formation_sim::noise::NoiseSource;
use formation_sim::plant::PlantKind;
use formation_sim::scenario::Scenario;
use std::collections::HashMap;
use std::path::Path;
use std::process::ExitCode;
use std::sync::OnceLock;
use testbench::sweep::worst::{self, Case};
use testbench::sweep::{Plan, SweepOptions, SweepRuns, merge_main, output, run_plan, sweep_main};
use testbench::{ControllerKind, RunOutput};

fn fmi() -> ControllerKind {
    ControllerKind::Fmi(common::fmu().to_path_buf())
}

/// 200 seeds of Example 2 on the unicycle plant, computed once for the tests that need them.
fn random_200() -> &'static SweepRuns {
    static RUNS: OnceLock<SweepRuns> = OnceLock::new();
    RUNS.get_or_init(|| {
        let sc = common::scenario("example2");
        let plan = Plan::new(sc.seed, 200, None).unwrap();
        let mut opt = SweepOptions::new(fmi());
        opt.plant = Some(PlantKind::Unicycle);
        let runs = run_plan(&sc, &plan, &opt).unwrap_or_else(|e| panic!("{e}"));
        eprintln!(
            "200 seeds of example2 (unicycle): {:.1} s on {} threads, {:.2} runs/s",
            runs.wall_seconds,
            opt.jobs,
            runs.runs_per_second()
        );
        runs
    })
}

#[test]
fn two_hundred_seeds_of_example2_all_hold_the_bound() {
    let runs = random_200();
    let stats = testbench::sweep::stats::SweepStats::of(&runs.records);
    assert_eq!(stats.runs, 200);
    let seeds: Vec<u64> = runs.records.iter().map(|r| r.seed).collect();
    assert_eq!(
        seeds,
        (2..202).collect::<Vec<u64>>(),
        "seed of run i = 2 + i"
    );
    for f in &stats.followers {
        assert_eq!(f.no_window, 0, "{}: runs without a steady window", f.name);
        assert_eq!(f.held, 200, "{} held in only {} runs", f.name, f.held);
    }
    assert_eq!(stats.held, 200, "not held: {:?}", stats.not_held_seeds);
    let max = stats.max_ratio.expect("a ratio");
    assert!(max < 1.0, "max e_p_ss / bound = {max}");
    // Different seeds are different noise: the errors must spread (a sweep that ran one seed
    // 200 times would not).
    let q = stats.quantiles.expect("quantiles");
    assert!(q.max > q.min, "{q:?}");
    eprintln!(
        "example2 x 200: max ratio {max:.4} (seed {:?}), {q:?}",
        stats.worst_seed
    );
}

fn args(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

fn code(c: ExitCode) -> bool {
    c == ExitCode::SUCCESS
}

// Over 80 lines: one scenario (sweep, shard, merge, compare every output file) read top to bottom.
#[test]
fn merged_shards_equal_the_unsharded_sweep_byte_for_byte() {
    // 12 seeds (not 200: the property is per run, and 200 more runs would double the suite);
    // 3 shards of 4, through the command-line entry points.
    let dir = common::scratch("shards");
    let scenario = common::root().join("models/example2.toml");
    let fmu = common::fmu().display().to_string();
    let sc_arg = scenario.display().to_string();
    let base = [
        "--seeds",
        "12",
        "--plant",
        "unicycle",
        "--fmu",
        fmu.as_str(),
    ];
    let whole = dir.join("whole");
    let mut a = args(&[&sc_arg]);
    a.extend(args(&base));
    a.extend(args(&[
        "--out",
        &whole.display().to_string(),
        "--jobs",
        "2",
    ]));
    assert!(code(sweep_main(&a)));
    let mut shard_dirs = Vec::new();
    for k in 1..=3 {
        let d = dir.join(format!("shard-{k}"));
        let mut a = args(&[&sc_arg]);
        a.extend(args(&base));
        a.extend(args(&[
            "--shard",
            &format!("{k}/3"),
            "--out",
            &d.display().to_string(),
            "--jobs",
            "1",
        ]));
        assert!(code(sweep_main(&a)));
        shard_dirs.push(d.display().to_string());
    }
    // Merge in a scrambled order: the result must not depend on it.
    let merged = dir.join("merged");
    let mut m: Vec<String> = vec![
        shard_dirs[2].clone(),
        shard_dirs[0].clone(),
        shard_dirs[1].clone(),
    ];
    m.extend(args(&[
        "--out",
        &merged.display().to_string(),
        "--fmu",
        fmu.as_str(),
    ]));
    assert!(code(merge_main(&m)));
    for file in [output::CSV, output::JSON] {
        let (w, g) = (
            std::fs::read(whole.join(file)).unwrap(),
            std::fs::read(merged.join(file)).unwrap(),
        );
        assert!(
            w == g,
            "{file}: merged shards differ from the unsharded sweep"
        );
    }
    let (meta, records) = output::read(&whole).unwrap();
    assert_eq!((meta.plan.total_runs, records.len()), (12, 12));
    // A shard on its own is not the sweep: its sweep.json says which shard it is.
    let shard1 = std::fs::read_to_string(Path::new(&shard_dirs[0]).join(output::JSON)).unwrap();
    assert!(
        shard1.contains("\"k\": 1") && shard1.contains("\"m\": 3"),
        "{shard1}"
    );

    // Merging an incomplete set names the missing runs.
    let (meta, _) = output::read(Path::new(&shard_dirs[0])).unwrap();
    let err = testbench::sweep::merge::merge(&[shard_dirs[0].clone().into()])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("4 of the sweep's 12") && err.contains("missing indices 1, 2"),
        "{err}"
    );
    // The same shard twice names the duplicate run and both directories.
    let err = testbench::sweep::merge::merge(&[
        shard_dirs[0].clone().into(),
        shard_dirs[0].clone().into(),
    ])
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("run 0 is also in") && err.contains("sweep.csv"),
        "{err}"
    );
    // A shard of another sweep (another base seed) is refused with the key and value.
    let other = dir.join("other");
    output::write(
        &other,
        &output::SweepMeta {
            plan: Plan {
                base_seed: 99,
                ..meta.plan
            },
            ..meta.clone()
        },
        &[],
    )
    .unwrap();
    let err = testbench::sweep::merge::merge(&[shard_dirs[0].clone().into(), other.clone()])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("plan.base_seed") && err.contains("99") && err.contains("other"),
        "{err}"
    );
}

#[test]
fn bad_command_lines_exit_2_and_failed_jobs_exit_1() {
    let sc = common::root()
        .join("models/example2.toml")
        .display()
        .to_string();
    for bad in [
        vec![sc.as_str()],                 // no --seeds
        vec![sc.as_str(), "--seeds", "x"], // not a count
        vec![sc.as_str(), "--seeds", "4", "--shard", "3/2"],
        vec![sc.as_str(), "--seeds", "4", "--jobs", "0"],
        vec![sc.as_str(), "--seeds", "4", "--plant", "mars"],
        vec![sc.as_str(), "--seeds", "4", "--frobnicate", "1"],
        vec![sc.as_str(), "--seeds", "4", "--seeds", "5"], // a single-value flag repeated
    ] {
        assert_eq!(sweep_main(&args(&bad)), ExitCode::from(2), "{bad:?}");
    }
    assert_eq!(
        sweep_main(&args(&["/nonexistent.toml", "--seeds", "4"])),
        ExitCode::from(1),
        "a scenario that cannot be read is a failed job"
    );
    assert_eq!(
        merge_main(&args(&["/nonexistent-dir", "--out", "/tmp/x"])),
        ExitCode::from(1)
    );
    assert_eq!(
        merge_main(&args(&["somewhere"])),
        ExitCode::from(2),
        "merge needs --out"
    );
}

/// Per follower and control step: the column values of trajectory.csv.
type Rows = HashMap<String, Vec<HashMap<String, f64>>>;

/// The largest deviation of the simulated loop from the ZOH-sampled linear model of (30) that
/// `designer::worst_case` analyses, as seen in ||e_p|| at the steps of the steady window.
///
/// The linear model holds the follower's Cartesian acceleration at u_k over [t_k, t_k + h] and
/// takes the leader's as the input s^l. On the unicycle under held (a, omega), the inversion (6)
/// gives R(theta_k) (a, v_k omega) = u_k exactly at t_k (no limit engaged, v above v_min: the
/// steady window guarantees both); within the period theta turns by omega tau and v grows by
/// a tau, so ||s^f(t) - u_k|| <= |omega| h ||u_k|| + |a| |omega| h =: w_k. The leader's own
/// acceleration is bounded by its mean over the period (ax, ay) plus its w_k. Both act on e_p
/// like a leader acceleration, whose impulse response to e_p is g(t) = h_p(t) / kp (the noise
/// response is g times K1 = (kp, kv)), so at step k
///   |Delta e_p(k)| <= sum_lag |g(lag)| (w^f + s^l)_(k - lag - 1).
/// RK4 at the physics step is exact for the double integrator and its error on the unicycle is
/// O((omega dt)^5) relative, far below these terms (omega -> 0 in the steady state of a ramp).
fn model_deviation(
    rows: &Rows,
    follower: &str,
    leader: &str,
    case: &Case,
    h: f64,
    window: (usize, usize),
) -> f64 {
    let kp = -case_kp(case);
    let w = |r: &HashMap<String, f64>| {
        let u = r["u1"].hypot(r["u2"]);
        r["omega_cmd"].abs() * h * (u + r["a"].abs())
    };
    let d: Vec<f64> = rows[follower]
        .iter()
        .zip(&rows[leader])
        .map(|(f, l)| w(f) + w(l) + l["ax"].hypot(l["ay"]))
        .collect();
    let g: Vec<f64> = case
        .worst
        .impulse
        .iter()
        .map(|hn| (hn[0] / kp).abs())
        .collect();
    (window.0..=window.1)
        .map(|k| {
            g.iter()
                .enumerate()
                .take_while(|(lag, _)| *lag < k)
                .map(|(lag, gl)| gl * d[k - lag - 1])
                .sum::<f64>()
        })
        .fold(0.0, f64::max)
}

/// The largest |x| or |y| of any robot over the run (m).
fn max_coordinate(rows: &Rows) -> f64 {
    rows.values()
        .flatten()
        .map(|r| r["x"].abs().max(r["y"].abs()))
        .fold(0.0, f64::max)
}

fn case_kp(case: &Case) -> f64 {
    // h_p(1) = C Gamma kp with C Gamma = h^2 / 2 for the ZOH double integrator.
    let h = case.worst.control_period;
    case.worst.impulse[0][0] / (h * h / 2.0)
}

struct WorstRun {
    sc: Scenario,
    cases: Vec<Case>,
    worst: RunOutput,
    free: RunOutput,
    worst_rows: Rows,
    free_rows: Rows,
}

/// Writes the worst noise (and an all-zero noise file) for `name`, checks every sample of the
/// file against the box as the run reads it, and simulates both.
fn worst_run(name: &str, plant: PlantKind) -> WorstRun {
    let sc = common::scenario(name);
    let cases = worst::cases(&sc).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(cases.len(), 2, "two followers with certificates");
    let dir = common::scratch(&format!("worst-{name}-{}", plant.as_str()));
    let noise = dir.join(worst::NOISE_FILE);
    worst::write_noise(&noise, &worst::worst_samples(&sc, &cases)).unwrap();
    let (n, steps) = (sc.robots.len(), sc.steps());
    let mut replay = NoiseSource::replay(&noise, n, steps).unwrap_or_else(|e| panic!("{e}"));
    for k in 0..steps {
        for c in &cases {
            let d = replay.sample(k, c.robot);
            for (ch, x) in d.iter().enumerate() {
                let (lo, hi) = (c.noise_box.lo[ch], c.noise_box.hi[ch]);
                assert!(
                    lo <= *x && *x <= hi,
                    "{}: step {k} channel {ch}: {x} outside [{lo}, {hi}]",
                    c.name
                );
            }
        }
    }
    let zero = dir.join("zero_noise.csv");
    worst::write_noise(&zero, &worst::worst_samples(&sc, &[])).unwrap();
    let (wc, fc) = (dir.join("worst.csv"), dir.join("free.csv"));
    let worst = worst::simulate(&sc, &fmi(), Some(plant), &noise, Some(wc.clone())).unwrap();
    let free = worst::simulate(&sc, &fmi(), Some(plant), &zero, Some(fc.clone())).unwrap();
    WorstRun {
        worst_rows: common::read_csv(&wc),
        free_rows: common::read_csv(&fc),
        sc,
        cases,
        worst,
        free,
    }
}

/// Checks the simulated worst case against the L1 figure on the unicycle plant; returns the
/// (follower, simulated, L1, tolerance) lines. Over 80 lines: one derivation of the tolerance
/// beside the two runs it compares.
fn check_unicycle_worst(name: &str) -> Vec<(String, f64, f64, f64)> {
    let r = worst_run(name, PlantKind::Unicycle);
    let h = r.sc.control_period;
    let leader = r.sc.robots[0].name.clone();
    let mut lines = Vec::new();
    for c in &r.cases {
        let f = r
            .worst
            .summary
            .followers
            .iter()
            .find(|f| f.name == c.name)
            .unwrap();
        let f0 = r
            .free
            .summary
            .followers
            .iter()
            .find(|f| f.name == c.name)
            .unwrap();
        // The loop must be linear over the whole run for the comparison to mean anything.
        assert_eq!(
            f.saturated_fraction, 0.0,
            "{} saturated under the worst noise",
            c.name
        );
        assert_eq!(
            f0.saturated_fraction, 0.0,
            "{} saturated without noise",
            c.name
        );
        let w = f.steady_window.expect("a steady window");
        let window = ((w.from / h).round() as usize, (w.to / h).round() as usize);
        let sim = f.e_p_ss.unwrap();
        let l1 = c.worst.noise_only;
        // Tolerance: the simulated error = the linear model's response to the noise (the L1
        // figure at the aimed step, at most it elsewhere) + its free response to the initial
        // state and d(t) (bounded by the noise-free run's e_p_ss less that run's own model
        // deviation) + the model deviations of both runs + rounding: e_p is a difference of
        // absolute coordinates, each rounded to eps |x|, and a rounding error at one step reaches
        // e_p through at most `horizon` lags of a stable loop: horizon eps max|x|.
        let dev_w = model_deviation(&r.worst_rows, &c.name, &leader, c, h, window);
        let dev_0 = model_deviation(&r.free_rows, &c.name, &leader, c, h, window);
        let rounding = c.worst.horizon as f64 * f64::EPSILON * max_coordinate(&r.worst_rows);
        let tol = f0.e_p_ss.unwrap() + dev_0 + dev_w + rounding;
        eprintln!(
            "{name} {}: simulated {sim:.6e} m, L1 {l1:.6e} m, |diff| {:.3e}, tolerance {tol:.3e} \
             (free {:.3e}, deviation {:.3e} + {:.3e}, rounding {rounding:.3e})",
            c.name,
            (sim - l1).abs(),
            f0.e_p_ss.unwrap(),
            dev_w,
            dev_0
        );
        assert!(
            (sim - l1).abs() <= tol,
            "{}: simulated {sim} vs L1 {l1}, tolerance {tol}",
            c.name
        );
        assert!(
            tol < 1e-3 * l1,
            "tolerance {tol} too loose to test the figure {l1}"
        );
        // The bound must hold for the worst noise too (a failure is a counterexample).
        assert_eq!(
            f.holds,
            Some(true),
            "{}: worst case {sim} >= bound {:?}",
            c.name,
            f.bound
        );
        assert_eq!(
            f.sampled_holds,
            Some(true),
            "{}: worst case {sim} >= sampled bound {:?}",
            c.name,
            f.sampled_bound
        );
        lines.push((c.name.clone(), sim, l1, tol));
    }
    lines
}

#[test]
fn worst_case_noise_attains_the_l1_figure_on_the_unicycle_and_beats_every_random_seed() {
    let lines = check_unicycle_worst("example2");
    // K2 = (-8.6539, -6.1034) is overdamped: the constant extreme noise attains the peak, whose
    // DC value per axis is delta_p + (kv / kp) delta_v (docs/paper.md: 2.13e-3 m for both axes).
    let per_axis = 8e-4 + 6.1034 / 8.6539 * 1e-3;
    for (name, sim, l1, _) in &lines {
        assert!(
            (l1 - per_axis * 2f64.sqrt()).abs() < 1e-12,
            "{name}: L1 {l1}"
        );
        let largest_random = random_200()
            .records
            .iter()
            .flat_map(|r| r.followers.iter().filter(|f| &f.name == name))
            .filter_map(|f| f.e_p_ss)
            .fold(0.0, f64::max);
        eprintln!("{name}: worst case {sim:.6e} m >= largest of 200 seeds {largest_random:.6e} m");
        assert!(
            *sim >= largest_random,
            "{name}: a random seed beat the worst case"
        );
    }
}

#[test]
fn worst_case_noise_attains_the_l1_figure_with_the_theorem2_gains() {
    let lines = check_unicycle_worst("example2_theorem2");
    // docs/paper.md: 2.57e-3 m for the Theorem 2 gains (-19.7207, -20): sqrt2 (8e-4 + 20/19.7207 1e-3).
    let per_axis = 8e-4 + 20.0 / 19.7207 * 1e-3;
    for (name, _, l1, _) in &lines {
        assert!(
            (l1 - per_axis * 2f64.sqrt()).abs() < 1e-12,
            "{name}: L1 {l1}"
        );
    }
}

/// Example 2 with robot names holding a comma, quotes and a newline, written to `dir`.
fn hostile_scenario(dir: &Path) -> (std::path::PathBuf, [&'static str; 2]) {
    let names = ["follower,1", "say \"hi\"\nnext line"];
    let text = std::fs::read_to_string(common::root().join("models/example2.toml"))
        .unwrap()
        .replace("name = \"follower1\"", "name = \"follower,1\"")
        .replace(
            "name = \"follower2\"",
            "name = \"say \\\"hi\\\"\\nnext line\"",
        );
    let path = dir.join("hostile.toml");
    std::fs::write(&path, text).unwrap();
    let sc = Scenario::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let got: Vec<&str> = sc.robots.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(got, ["leader", names[0], names[1]], "the edits took");
    (path, names)
}

#[test]
fn names_with_commas_quotes_and_newlines_survive_sweep_shards_merge_and_noise_replay() {
    let dir = common::scratch("hostile");
    let (path, names) = hostile_scenario(&dir);
    let sc_arg = path.display().to_string();
    let base = ["--seeds", "4", "--plant", "unicycle", "--controller", "law"];
    let sweep_to = |out: &Path, extra: &[&str]| {
        let mut a = args(&[&sc_arg]);
        a.extend(args(&base));
        a.extend(args(extra));
        a.extend(args(&["--out", &out.display().to_string()]));
        assert!(code(sweep_main(&a)), "{a:?}");
    };
    let whole = dir.join("whole");
    sweep_to(&whole, &[]);
    let shards: Vec<String> = (1..=2)
        .map(|k| {
            let d = dir.join(format!("shard-{k}"));
            sweep_to(&d, &["--shard", &format!("{k}/2")]);
            d.display().to_string()
        })
        .collect();
    let merged = dir.join("merged");
    let mut m = shards.clone();
    m.extend(args(&["--out", &merged.display().to_string()]));
    assert!(code(merge_main(&m)));
    for file in [output::CSV, output::JSON] {
        assert!(
            std::fs::read(whole.join(file)).unwrap() == std::fs::read(merged.join(file)).unwrap(),
            "{file}: merged shards differ from the unsharded sweep"
        );
    }
    let (_, records) = output::read(&merged).unwrap();
    assert_eq!(records.len(), 4);
    for r in &records {
        let got: Vec<&str> = r.followers.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(got, names, "run {}", r.index);
        assert!(r.followers.iter().all(|f| f.e_p_ss.is_some()));
    }

    // The noise replay file: --noise-out then --noise-in gives the same run, byte for byte.
    let sc = Scenario::from_file(&path).unwrap();
    let noise = dir.join("noise.csv");
    let run = |noise_out: Option<&Path>, noise_in: Option<&Path>, csv: &Path| {
        let mut opt = testbench::RunOptions::new(ControllerKind::Law);
        opt.plant = Some(PlantKind::Unicycle);
        opt.noise_out = noise_out.map(Path::to_path_buf);
        opt.noise_in = noise_in.map(Path::to_path_buf);
        opt.trajectory = Some(csv.to_path_buf());
        testbench::run(&sc, &opt).unwrap_or_else(|e| panic!("{e}"))
    };
    let (t1, t2) = (dir.join("t1.csv"), dir.join("t2.csv"));
    let a = run(Some(&noise), None, &t1);
    let b = run(None, Some(&noise), &t2);
    assert!(std::fs::read(&t1).unwrap() == std::fs::read(&t2).unwrap());
    let ep = |o: &RunOutput| -> Vec<Option<f64>> {
        o.summary.followers.iter().map(|f| f.e_p_ss).collect()
    };
    assert_eq!(ep(&a), ep(&b));
    assert!(ep(&a).iter().all(Option::is_some));
    // trajectory.csv keeps the names whole: each robot has one row per control step.
    let rows = common::read_csv(&t1);
    for n in names {
        assert_eq!(rows[n].len(), sc.steps(), "{n:?}");
    }
}
