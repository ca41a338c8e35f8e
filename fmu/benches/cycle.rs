//! `cargo bench -p fmu`: the pure law alone, and one control cycle through the `fmi` crate on the
//! packed FMU (set the 6 inputs, doStep, get the 2 commands), as physics-sim runs it.

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{Criterion, black_box, criterion_group, criterion_main};
use fmi::fmi2::instance::{CoSimulation, Common};
use fmu::law::{Inputs, Params, evaluate};
use fmu::vars::{INPUTS, Vr};

fn inputs() -> Inputs {
    Inputs {
        rel_x: 1.2,
        rel_y: 0.35,
        rel_vx: 0.01,
        rel_vy: -0.02,
        theta: 0.8,
        v: 0.05,
    }
}

fn law(c: &mut Criterion) {
    let p = Params::default();
    let x = inputs();
    c.bench_function("law/evaluate", |b| {
        b.iter(|| evaluate(black_box(&p), black_box(3.0), black_box(&x)))
    });
}

fn fmi_cycle(c: &mut Criterion) {
    let imp = common::import(common::packed_fmu());
    let mut inst = common::start(&imp, "bench", &Params::default(), 0.0);
    let in_vrs = common::raw(&INPUTS);
    let out_vrs = [Vr::A.raw(), Vr::Omega.raw()];
    let x = inputs();
    let vals = [x.rel_x, x.rel_y, x.rel_vx, x.rel_vy, x.theta, x.v];
    let mut out = [0.0; 2];
    let mut t = 0.0;
    let h = 0.01;
    c.bench_function("fmi/cycle (set 6, doStep, get 2)", |b| {
        b.iter(|| {
            inst.set_real(&in_vrs, black_box(&vals)).unwrap();
            inst.do_step(t, h, true).unwrap();
            t += h;
            inst.get_real(&out_vrs, &mut out).unwrap();
            black_box(out)
        })
    });
}

criterion_group!(benches, law, fmi_cycle);
criterion_main!(benches);
