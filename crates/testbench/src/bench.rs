//! The testbench benchmark: real-time factor (simulated seconds per wall second) and cost per
//! robot-step for Example 2 (N = 3) and platoons of N robots, physics at 1 kHz, control at
//! 100 Hz, each robot's FMU instance and the CSV included (plots are not).
//!
//! A platoon is generated as scenario TOML and read by [`Scenario::from_toml_str`], so it is
//! validated like any scenario: robot i follows robot i-1 at the constant offset (-0.5, 0) on
//! the ramp x = 0.05 t, everyone starting on station at 0.05 m/s, K1 for all.

use crate::controller::ControllerKind;
use crate::run::{RunOptions, run};
use formation_sim::error::SimError;
use formation_sim::plant::rapier;
use formation_sim::scenario::Scenario;
use rapier2d_f64::math::Vector;
use rapier2d_f64::prelude::ChannelEventCollector;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// The platoon scenario with `n` robots over `duration` seconds.
pub fn platoon_toml(n: usize, duration: f64) -> String {
    let k = "[[-19.7203, 0.0, -47.1743, 0.0], [0.0, -19.7203, 0.0, -47.1743]]";
    let mut s = format!(
        "name = \"platoon{n}\"\nseed = 1\nduration = {duration:?}\nphysics_step = 0.001\n\
         control_period = 0.01\nplant = \"rapier\"\n\n[reference]\nkind = \"ramp\"\n\
         start = [0.0, 0.0]\nvelocity = [0.05, 0.0]\n\n[certify]\nmethod = \"theorem1\"\n\
         alpha = 0.8\nrho = 0.04\neps0 = 1e-6\ntheorem1 = {{ s_max = 63.0 }}\n"
    );
    for i in 0..n {
        let _ = write!(
            s,
            "\n[[robots]]\nname = \"r{i}\"\nx = {:?}\ny = 0.0\ntheta = 0.0\nv = 0.05\nK = {k}\n",
            -0.5 * i as f64
        );
        if i > 0 {
            let _ = write!(s, "leader = \"r{}\"\nd0 = [-0.5, 0.0]\n", i - 1);
        }
        if i == n - 1 {
            s += "body = { accel_limit = 1.0 }\n";
        }
    }
    s
}

/// One benchmark measurement.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchRow {
    pub label: String,
    pub robots: usize,
    pub simulated: f64,
    /// Wall time of the loop (s): every step's FMU calls, physics and CSV rows.
    pub wall: f64,
    /// Wall time before the loop (s): FMU import and instantiation, world set-up.
    pub setup: f64,
    /// Simulated seconds per wall second.
    pub real_time_factor: f64,
    /// Wall time per robot and physics step (us).
    pub us_per_robot_step: f64,
    /// The same per robot and physics step of bare rapier2d ([`bare_rapier`]), timed in the
    /// same run just before (us).
    pub bare_us_per_robot_step: f64,
}

/// Bare rapier2d with the rapier plant's world (`plant::rapier`): the same bodies, footprint
/// colliders with collision and contact-force events, sensor discs, collision groups, wheel
/// forces at the wheels' contact points, lateral no-slip impulse within the friction limit,
/// physics step, and the events drained every step; no controller, no inner loop, no CSV, no
/// distance queries. The wheels push a constant a = 0 (the robots coast at their initial speed,
/// as the platoon does on its ramp). Returns the loop's wall time per robot and physics step (us).
pub fn bare_rapier(sc: &Scenario) -> f64 {
    let mut world = rapier::new_world(sc.physics_step);
    let bodies: Vec<_> = sc
        .robots
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let (body, _) = rapier::insert_robot(&mut world, i, &r.init, &r.body, sc.proximity);
            (body, r.body)
        })
        .collect();
    let (ctx, crx) = std::sync::mpsc::channel();
    let (ftx, frx) = std::sync::mpsc::channel();
    let (stx, _srx) = std::sync::mpsc::channel();
    let collector = ChannelEventCollector::new(ctx, ftx, stx);
    let steps = sc.steps() * sc.substeps();
    // The commanded acceleration (m/s^2), split over the two wheels.
    let a = 0.0;
    let started = Instant::now();
    for _ in 0..steps {
        for (h, b) in &bodies {
            let rb = &mut world.bodies[*h];
            let (sn, cs) = rb.rotation().angle().sin_cos();
            let frame = (Vector::new(cs, sn), Vector::new(-sn, cs), rb.linvel());
            let force = 0.5 * b.mass * a;
            rapier::drive(rb, b, frame, [force, force], sc.physics_step);
        }
        world.step_with_events(&(), &collector);
        while crx.try_recv().is_ok() {}
        while frx.try_recv().is_ok() {}
    }
    1e6 * started.elapsed().as_secs_f64() / (sc.robots.len() * steps) as f64
}

/// Runs `sc` through the FMU with the CSV written to a scratch file and times the loop.
pub fn measure(fmu: &Path, sc: &Scenario, label: &str) -> Result<BenchRow, SimError> {
    // A scratch folder output-guard removes at the end, on an error and on SIGINT / SIGTERM.
    let scratch = output_guard::Scratch::beside(std::env::temp_dir().join("testbench-bench"))?;
    let dir = scratch.dir();
    // Bare rapier before and after the testbench's run (the better of the two: the first call
    // also warms the allocator and caches), so both are timed in the same conditions.
    let bare_before = bare_rapier(sc);
    let mut opt = RunOptions::new(ControllerKind::Fmi(fmu.to_path_buf()));
    opt.trajectory = Some(dir.join("trajectory.csv"));
    let started = Instant::now();
    let out = run(sc, &opt)?;
    let total = started.elapsed().as_secs_f64();
    let wall = out.summary.wall_seconds;
    drop(scratch);
    let bare = bare_before.min(bare_rapier(sc));
    let robot_steps = sc.robots.len() as f64 * (sc.steps() * sc.substeps()) as f64;
    Ok(BenchRow {
        label: label.to_string(),
        robots: sc.robots.len(),
        simulated: sc.duration,
        wall,
        setup: (total - wall).max(0.0),
        real_time_factor: out.summary.duration / wall,
        us_per_robot_step: 1e6 * wall / robot_steps,
        bare_us_per_robot_step: bare,
    })
}

/// Example 2 for N = 3, a platoon otherwise; `duration` simulated seconds each.
pub fn table(fmu: &Path, sizes: &[usize], duration: f64) -> Result<Vec<BenchRow>, SimError> {
    // models/ under the working directory (the workspace root), else beside this crate.
    let models = if Path::new("models/example2.toml").is_file() {
        Path::new("models").to_path_buf()
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models")
    };
    let mut rows = Vec::new();
    for &n in sizes {
        let (sc, label) = if n == 3 {
            (example2_for(&models, duration)?, "Example 2".to_string())
        } else {
            (
                Scenario::from_toml_str(&platoon_toml(n, duration), "platoon", &models)?,
                format!("platoon of {n}"),
            )
        };
        rows.push(measure(fmu, &sc, &label)?);
    }
    Ok(rows)
}

/// Example 2 (`models/example2.toml` in `models`) lasting `duration` s: its table with
/// `duration` set and `steady_from` removed (so the steady window is the default second half),
/// validated by the loader like any scenario.
pub fn example2_for(models: &Path, duration: f64) -> Result<Scenario, SimError> {
    let file = models.join("example2.toml");
    let name = file.display().to_string();
    let text = std::fs::read_to_string(&file).map_err(|e| SimError::parse(&name, "", e))?;
    let mut table: toml::Table =
        toml::from_str(&text).map_err(|e| SimError::parse(&name, "", e))?;
    table.insert("duration".into(), toml::Value::Float(duration));
    table.remove("steady_from");
    Scenario::from_toml_str(&table.to_string(), "models/example2.toml", models)
}

/// The table as Markdown (the README's format), with the per-robot cost relative to N = 10.
pub fn markdown(rows: &[BenchRow]) -> String {
    let base = rows
        .iter()
        .find(|r| r.robots == 10)
        .map(|r| r.us_per_robot_step);
    let mut s = String::from(
        "| scenario | robots | simulated [s] | loop wall [s] | set-up [s] | real-time factor | us per robot-step | vs N = 10 | bare rapier [us] | vs bare rapier |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.3} | {:.3} | {:.1} | {:.3} | {} | {:.3} | {:.2}x |",
            r.label,
            r.robots,
            r.simulated,
            r.wall,
            r.setup,
            r.real_time_factor,
            r.us_per_robot_step,
            base.map_or("-".into(), |b| format!("{:.2}x", r.us_per_robot_step / b)),
            r.bare_us_per_robot_step,
            r.us_per_robot_step / r.bare_us_per_robot_step
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_platoon_is_a_valid_chain() {
        let sc = Scenario::from_toml_str(&platoon_toml(5, 2.0), "platoon", Path::new(".")).unwrap();
        assert_eq!(sc.robots.len(), 5);
        for (i, r) in sc.robots.iter().enumerate() {
            assert_eq!(r.leader, i.checked_sub(1));
        }
        // Every robot that leads another runs with u_max = rho = 0.04 (Remark 3).
        assert_eq!(sc.robots[3].params.u_max, 0.04);
        assert!(sc.robots[4].params.u_max > 1.0);
    }
}
