//! `cargo bench -p follower-model`: the pure law alone, the envelope's monitor alone (one commit, as each
//! doStep makes), and one control cycle through the `fmi` crate on the packed FMU (set the 6
//! inputs, doStep, get the 2 commands), as the testbench runs it, without and with a certificate
//! (then also reading `in_envelope` and `envelope_flags`). The monitor's share of a cycle is
//! `envelope/commit` over `fmi/cycle` (docs/fmu.md).

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{Criterion, black_box, criterion_group, criterion_main};
use fmi::fmi2::instance::{CoSimulation, Common};
use follower_model::law::envelope::{Envelope, Monitor};
use follower_model::law::{Inputs, Params, evaluate};
use follower_model::vars::{INPUTS, Vr};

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

/// Example 2's envelope, entered (so every condition is watched).
const ENV: Envelope = Envelope {
    h: 0.01,
    speed_min: 0.05,
    speed_max: 0.2,
    e_p_bound: 9.1e-3,
    noise_p: 1.28e-3,
};

fn monitor(c: &mut Criterion) {
    let p = Params::default();
    let x = inputs();
    let out = evaluate(&p, 3.0, &x);
    let mut m = Monitor {
        entered: true,
        ..Monitor::new()
    };
    c.bench_function("envelope/commit", |b| {
        b.iter(|| {
            m.commit(
                black_box(&ENV),
                black_box(&p),
                black_box(3.0),
                black_box(&x),
                black_box(&out),
                black_box(0.01),
            )
        })
    });
}

fn fmi_cycle(c: &mut Criterion) {
    cycle(c, "fmi/cycle (set 6, doStep, get 2)", false);
    cycle(
        c,
        "fmi/cycle certified (set 6, doStep, get 2 + in_envelope + envelope_flags)",
        true,
    );
}

fn cycle(c: &mut Criterion, name: &str, certified: bool) {
    let imp = common::import(common::packed_fmu());
    let mut inst = imp
        .instantiate_cs("bench", false, false)
        .expect("instantiate");
    common::set_params(&mut inst, &Params::default());
    if certified {
        let vrs = common::raw(&follower_model::vars::ENVELOPE_PARAMETERS);
        let e = ENV;
        let vals = [e.h, e.speed_min, e.speed_max, e.e_p_bound, e.noise_p];
        inst.set_real(&vrs, &vals).expect("set the envelope");
    }
    fmi::traits::FmiInstance::enter_initialization_mode(&mut inst, None, 0.0, None)
        .expect("enter init");
    fmi::traits::FmiInstance::exit_initialization_mode(&mut inst).expect("exit init");
    let in_vrs = common::raw(&INPUTS);
    let out_vrs = [Vr::A.raw(), Vr::Omega.raw()];
    let x = inputs();
    let vals = [x.rel_x, x.rel_y, x.rel_vx, x.rel_vy, x.theta, x.v];
    let mut out = [0.0; 2];
    let mut t = 0.0;
    let h = 0.01;
    let (in_env, flags) = ([Vr::InEnvelope.raw()], [Vr::EnvelopeFlags.raw()]);
    let (mut b_out, mut i_out) = ([0], [0]);
    c.bench_function(name, |b| {
        b.iter(|| {
            inst.set_real(&in_vrs, black_box(&vals)).unwrap();
            inst.do_step(t, h, true).unwrap();
            t += h;
            inst.get_real(&out_vrs, &mut out).unwrap();
            if certified {
                inst.get_boolean(&in_env, &mut b_out).unwrap();
                inst.get_integer(&flags, &mut i_out).unwrap();
            }
            black_box((out, b_out, i_out))
        })
    });
}

criterion_group!(benches, law, monitor, fmi_cycle);
criterion_main!(benches);
