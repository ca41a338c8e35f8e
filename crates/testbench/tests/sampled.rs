//! Issue 10 part 1: the sampled-loop bound (`summary.json`'s `sampled_bound`, the designer's
//! `designer::sampled` figure at the scenario's control period) is never below the exact worst
//! case that `testbench worst` computes and simulates, on every bundled scenario with followers
//! and a certify table and on random specs (random K in the stable region of the sampled loop,
//! random h, random noise boxes; seeded), on both plants.
//!
//! Two comparisons per follower:
//! - the designer's exact worst case at the sample instants over the scenario's noise box and
//!   ||s^l|| <= rho (`worst.total`, the L1 figure of the impulse response) <= the sampled bound:
//!   the bound ranges over the spec's box, which contains the scenario's, and adds the proven
//!   tail and the inter-sample peak (asserted: at most 5 % above the exact figure on the bundled
//!   scenarios, issue 10's tightness goal; the random boxes are smaller than their spec's, so
//!   there the ratio is larger);
//! - the simulated steady ||e_p|| under that worst noise (the `testbench worst` run) < the
//!   sampled bound, wherever the run has a steady window (a settled stretch in which no limit
//!   engaged and the leader kept within rho: the bound's premise).
//!
//! Runtime: each run is the scenario's full duration (60 s simulated; about 0.6 s of wall time
//! on rapier for three robots), so no run is shortened: the worst noise is aimed at the last
//! step and needs the steady window's settled state before it. `SAMPLED_RANDOM_SPECS` sets the
//! number of random specs (default 20).

mod common;

use formation_sim::plant::PlantKind;
use formation_sim::scenario::Scenario;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use testbench::sweep::worst;
use testbench::{ControllerKind, RunOptions};

/// What one follower's comparison found.
struct Line {
    name: String,
    total: f64,
    sampled: f64,
    simulated: Option<f64>,
    saturated: f64,
}

/// `testbench worst`'s analysis and simulation of `sc` on `plant`, against the sampled bound of
/// every follower in the run's summary. Asserts the scenario's noise lies inside each spec's box
/// (the premise under which the sampled bound is claimed).
fn compare(sc: &Scenario, plant: PlantKind, label: &str) -> Vec<Line> {
    let cases = worst::cases(sc).unwrap_or_else(|e| panic!("{label}: {e}"));
    assert!(
        !cases.is_empty(),
        "{label}: no follower with a certify spec"
    );
    let dir = common::scratch(&format!("sampled-{label}-{plant:?}"));
    let noise = dir.join(worst::NOISE_FILE);
    worst::write_noise(&noise, &worst::worst_samples(sc, &cases)).unwrap();
    let controller = ControllerKind::Fmi(common::fmu().to_path_buf());
    let mut opt = RunOptions::new(controller);
    opt.plant = Some(plant);
    opt.noise_in = Some(noise);
    let out = testbench::run(sc, &opt).unwrap_or_else(|e| panic!("{label}: {e}"));
    cases
        .iter()
        .map(|c| {
            // A spec without noise bounds (Theorem 1) covers only the noise-free scenario.
            let noise_free = c
                .noise_box
                .lo
                .iter()
                .chain(&c.noise_box.hi)
                .all(|x| *x == 0.0);
            assert!(
                c.box_certified.unwrap_or(noise_free),
                "{label}/{}: the scenario's noise box {:?}..{:?} is outside the spec's",
                c.name,
                c.noise_box.lo,
                c.noise_box.hi
            );
            let f = out
                .summary
                .followers
                .iter()
                .find(|f| f.name == c.name)
                .unwrap();
            let sampled = f
                .sampled_bound
                .unwrap_or_else(|| panic!("{label}/{}: no sampled bound: {:?}", c.name, f.sampled));
            Line {
                name: c.name.clone(),
                total: c.worst.total,
                sampled,
                simulated: f.e_p_ss,
                saturated: f.saturated_fraction,
            }
        })
        .collect()
}

/// The two comparisons of the module comment; returns the largest sampled / exact ratio.
fn check(lines: &[Line], label: &str, plant: PlantKind) -> f64 {
    let mut worst_ratio: f64 = 0.0;
    for l in lines {
        let ratio = l.sampled / l.total;
        eprintln!(
            "{label} ({plant:?}) {}: exact worst {:.6e} m, sampled bound {:.6e} m (ratio \
             {ratio:.4}), simulated {:?}, saturated {:.3}",
            l.name, l.total, l.sampled, l.simulated, l.saturated
        );
        assert!(
            l.total <= l.sampled,
            "{label}/{}: exact worst {} above the sampled bound {}",
            l.name,
            l.total,
            l.sampled
        );
        if let Some(sim) = l.simulated {
            assert!(
                sim < l.sampled,
                "{label}/{}: simulated worst {sim} >= sampled bound {}",
                l.name,
                l.sampled
            );
        }
        worst_ratio = worst_ratio.max(ratio);
    }
    worst_ratio
}

const PLANTS: [PlantKind; 2] = [PlantKind::Unicycle, PlantKind::Rapier];

#[test]
fn the_sampled_bound_covers_the_worst_case_on_every_bundled_scenario() {
    let models = common::root().join("models");
    let mut checked = 0;
    for entry in std::fs::read_dir(&models).unwrap() {
        let path = entry.unwrap().path();
        let file = path.file_name().unwrap().to_string_lossy().to_string();
        if !file.ends_with(".toml") || file.ends_with(".design.toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        // Scenarios with followers and a certify table (a design spec has neither).
        if !text.contains("leader =") || !text.contains("certify") {
            continue;
        }
        let sc = Scenario::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
        for plant in PLANTS {
            let lines = compare(&sc, plant, &sc.name);
            // Every bundled follower has a steady window under its worst noise: the simulated
            // comparison is made for each of them, not skipped.
            for l in &lines {
                let name = (&sc.name, &l.name);
                assert!(
                    l.simulated.is_some(),
                    "{name:?} ({plant:?}): no steady window"
                );
            }
            let ratio = check(&lines, &sc.name, plant);
            // Issue 10's tightness goal: within 5 % of the exact worst case.
            assert!(ratio <= 1.05, "{}: sampled / exact = {ratio}", sc.name);
        }
        checked += 1;
    }
    assert!(checked >= 6, "only {checked} bundled scenarios found");
}

/// A random (kp, kv) per axis and control period h (s).
fn random_gain(rng: &mut ChaCha8Rng) -> (f64, f64, f64) {
    // Gains from the continuous poles: kp = -w^2, kv = -2 zeta w, w in [1.5, 6] rad/s, zeta in
    // [0.4, 1.5] (every such K is Hurwitz; slowest decay >= 0.39 1/s, so the 30 s before the
    // steady window settle the transient); h a multiple of the 1 ms physics step in [2, 30] ms,
    // redrawn until the sampled loop's spectral radius is below 0.98.
    loop {
        let w: f64 = rng.random_range(1.5..6.0);
        let zeta: f64 = rng.random_range(0.4..1.5);
        let h = 1e-3 * rng.random_range(2..=30) as f64;
        let (kp, kv) = (-w * w, -2.0 * zeta * w);
        let m = nalgebra::Matrix2::new(
            1.0 + h * h / 2.0 * kp,
            h + h * h / 2.0 * kv,
            h * kp,
            1.0 + h * kv,
        );
        let radius = m
            .complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max);
        if radius < 0.98 {
            break (kp, kv, h);
        }
    }
}

/// Example 2 with gain K = (kp, kv) per axis, control period h, noise uniform on
/// (lo, hi) per component of position and velocity, and a certify spec whose Deltas enclose it.
fn random_scenario(i: usize, rng: &mut ChaCha8Rng) -> Scenario {
    let (kp, kv, h) = random_gain(rng);
    // Noise boxes inside the spec's per-component bounds a_p, a_v (norm2: Delta = 2 a^2), up to
    // about Example 2's size (8e-4 m, 1e-3 m/s), not necessarily centred or containing 0.
    let mut channel = |a_max: f64| {
        let a: f64 = rng.random_range(0.1 * a_max..a_max);
        let (x, y): (f64, f64) = (rng.random_range(-a..a), rng.random_range(-a..a));
        (a, x.min(y), x.max(y))
    };
    let (a_p, p_lo, p_hi) = channel(1e-3);
    let (a_v, v_lo, v_hi) = channel(1.2e-3);
    let k = format!("K = [[{kp:?}, 0.0, {kv:?}, 0.0], [0.0, {kp:?}, 0.0, {kv:?}]]");
    let noise = format!(
        "noise = {{ pos = {{ kind = \"uniform\", lo = {p_lo:?}, hi = {p_hi:?} }}, vel = {{ kind = \
         \"uniform\", lo = {v_lo:?}, hi = {v_hi:?} }} }}"
    );
    let mut text = std::fs::read_to_string(common::root().join("models/example2.toml")).unwrap();
    for (from, to) in [
        ("name = \"example2\"", format!("name = \"random{i}\"")),
        (
            "control_period = 0.01\nplant",
            format!("control_period = {h:?}\nplant"),
        ),
        (
            "control_period = 0.01\ntheorem2",
            format!("control_period = {h:?}\ntheorem2"),
        ),
        (
            "noise = { pos_bound = 8e-4, vel_bound = 1e-3, convention = \"norm2\" }",
            format!(
                "noise = {{ pos_bound = {a_p:?}, vel_bound = {a_v:?}, convention = \"norm2\" }}"
            ),
        ),
    ] {
        assert!(text.contains(from), "`{from}` not in example2.toml");
        text = text.replacen(from, &to, 1);
    }
    let k2 = "K = [[-8.6539, 0.0, -6.1034, 0.0], [0.0, -8.6539, 0.0, -6.1034]]";
    let n2 = "noise = { pos = { kind = \"uniform\", lo = 0.0, hi = 8e-4 }, vel = { kind = \
              \"uniform\", lo = 0.0, hi = 1e-3 } }";
    assert_eq!(text.matches(k2).count(), 3);
    assert_eq!(text.matches(n2).count(), 2);
    let text = text.replace(k2, &k).replace(n2, &noise);
    Scenario::from_toml_str(&text, &format!("random{i}"), &common::root().join("models"))
        .unwrap_or_else(|e| panic!("random{i}: {e}\n{text}"))
}

#[test]
fn the_sampled_bound_covers_the_worst_case_on_random_specs() {
    let count: usize = std::env::var("SAMPLED_RANDOM_SPECS")
        .ok()
        .map(|s| s.parse().expect("SAMPLED_RANDOM_SPECS: a count"))
        .unwrap_or(20);
    let mut rng = ChaCha8Rng::seed_from_u64(10);
    let (mut simulated, mut ratio): (usize, f64) = (0, 0.0);
    for i in 0..count {
        let sc = random_scenario(i, &mut rng);
        for plant in PLANTS {
            let label = format!("random{i} (h = {})", sc.control_period);
            let lines = compare(&sc, plant, &label);
            simulated += lines.iter().filter(|l| l.simulated.is_some()).count();
            ratio = ratio.max(check(&lines, &label, plant));
        }
    }
    eprintln!("{count} random specs: largest sampled / exact {ratio:.4}");
    // The simulated comparison must be made for most followers, or the ranges above are wrong.
    assert!(
        simulated >= 3 * count,
        "only {simulated} of {} follower runs have a steady window",
        4 * count
    );
}
