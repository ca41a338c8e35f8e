//! Designer benchmarks: Theorem 2 at one b (per axis and on the full 4 x 4 problem), its certify
//! call with and without the actuator check, the 200-point b sweep, Theorem 1, and the `designer` process end to end on Example 2.
//! Run with `cargo bench -p designer`; `make bench-designer` also runs the cvxpy reference.

use criterion::{Criterion, criterion_group, criterion_main};
use designer::{certify, design, sweep_b};
use formation_spec::Spec;
use std::path::Path;
use std::process::Command;

fn models() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models"))
}

fn spec(name: &str, prefix: &str) -> Spec {
    let path = models().join(name);
    let text = std::fs::read_to_string(&path).expect("bundled spec");
    Spec::from_toml_str(&format!("{prefix}{text}"), &path.display().to_string())
        .expect("valid spec")
}

fn benches(c: &mut Criterion) {
    let example2 = spec("example2.design.toml", "");
    let example2_full = spec("example2.design.toml", "reduce_axes = false\n");
    let example1 = spec("example1.design.toml", "");
    c.bench_function("theorem2_one_b_per_axis", |b| {
        b.iter(|| design(&example2).unwrap())
    });
    c.bench_function("theorem2_one_b_full_4x4", |b| {
        b.iter(|| design(&example2_full).unwrap())
    });
    c.bench_function("theorem1_s_max_63", |b| {
        b.iter(|| design(&example1).unwrap())
    });
    // The certify call of a scenario's pre-flight check: Theorem 2 at one b with its sampled
    // figure, plain and with the actuator check of a [body] (issue 10: <= 2 ms).
    let k = design(&example2).unwrap().k.to_dmatrix();
    let with_body = {
        let path = models().join("example2.design.toml");
        let text = std::fs::read_to_string(&path).expect("bundled spec");
        let body = "\n[body]\nlength = 0.2\nwidth = 0.15\nmass = 1.0\nwheel_radius = 0.03\n\
                    track = 0.14\ntau_max = 1.0\nspeed_min = 0.25\nspeed_max = 0.75\n";
        Spec::from_toml_str(&format!("{text}{body}"), "example2 with body").expect("valid spec")
    };
    c.bench_function("certify_theorem2_example2", |b| {
        b.iter(|| certify(&example2, &k).unwrap())
    });
    c.bench_function("certify_theorem2_example2_with_actuators", |b| {
        b.iter(|| certify(&with_body, &k).unwrap())
    });
    // The parts: the LMI certify alone (no control period: no sampled figure, no check) and the
    // actuator check alone.
    let mut lmi_only = example2.clone();
    lmi_only.control_period = None;
    c.bench_function("certify_theorem2_example2_lmi_only", |b| {
        b.iter(|| certify(&lmi_only, &k).unwrap())
    });
    let body = with_body.body.expect("a body");
    c.bench_function("actuator_check_example2", |b| {
        b.iter(|| designer::actuators::check(&with_body, &k, &body, None).unwrap())
    });
    let mut group = c.benchmark_group("sweep");
    group.sample_size(20);
    group.bench_function("theorem2_sweep_200_points", |b| {
        b.iter(|| sweep_b(&example2, 0.5, 40.0, 200).unwrap())
    });
    group.finish();
    let exe = env!("CARGO_BIN_EXE_designer");
    let spec_path = models().join("example2.design.toml");
    let mut group = c.benchmark_group("process");
    group.sample_size(30);
    group.bench_function("designer_design_example2_end_to_end", |b| {
        b.iter(|| {
            let out = Command::new(exe)
                .arg("design")
                .arg(&spec_path)
                .output()
                .expect("run designer");
            assert!(out.status.success());
        })
    });
    group.finish();
}

criterion_group!(designer_benches, benches);
criterion_main!(designer_benches);
