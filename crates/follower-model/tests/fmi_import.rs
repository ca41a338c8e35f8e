//! The packed FMU loaded through the `fmi` crate (the importer the testbench uses) against the
//! pure law, plus isolation, FMU-state and lifetime properties of the binary.

mod common;

use common::*;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::{FmiImport, FmiInstance, FmiStatus};
use follower_model::law::{Inputs, Params};
use follower_model::vars::{Causality, OUTPUTS, REAL_OUTPUTS, VARIABLES, VarType, Vr};

/// Outputs through FMI equal the in-process law bit for bit: both run the same compiled
/// function on the same f64 inputs and time, so any difference is a wiring error (wrong value
/// reference, wrong time, stale cache), not rounding.
#[test]
fn outputs_equal_the_pure_law_on_every_branch() {
    let imp = import(packed_fmu());
    let p = limited_params();
    let t0 = 0.25;
    let mut inst = start(&imp, "law", &p, t0);
    let mut t = t0;
    let mut engaged = follower_model::law::Active::default();
    for (i, x) in input_sequence(400).iter().enumerate() {
        set_inputs(&mut inst, x);
        let got = get_outputs(&mut inst);
        assert_eq!(got, law_outputs(&p, t, x), "step {i} at t = {t}");
        let a = follower_model::law::evaluate(&p, t, x).active;
        engaged.v_guard |= a.v_guard;
        engaged.u_bounded |= a.u_bounded;
        engaged.a_saturated |= a.a_saturated;
        engaged.omega_saturated |= a.omega_saturated;
        let h = 0.01 + 0.001 * (i % 3) as f64;
        inst.do_step(t, h, true).expect("doStep");
        t += h;
    }
    assert!(
        engaged.v_guard && engaged.u_bounded && engaged.a_saturated && engaged.omega_saturated,
        "the sequence must visit every branch: {engaged:?}"
    );
}

/// `limited` read through fmi2GetInteger is the law's own `Active::bits()` at the same point,
/// over random gains, limits and inputs drawn so that each limit engages on a good share of the
/// points (and is checked to): the FMU reports the branch the law took, not a guess from outputs.
#[test]
fn limited_equals_the_laws_active_bits() {
    let imp = import(packed_fmu());
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut seen = [0usize; 4];
    let mut none = 0usize;
    let n_instances = 40;
    let n_points = 100;
    for i in 0..n_instances {
        let mut k = [[0.0; 4]; 2];
        for row in k.iter_mut() {
            for g in row.iter_mut() {
                *g = rng.range(-30.0, 5.0);
            }
        }
        // Limits around the size of K e and of the commands for these inputs, so each one is
        // on either side of its threshold on a good share of the points.
        let p = Params {
            k,
            d0: [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)],
            df: [rng.range(-1.5, 1.5), rng.range(-1.5, 1.5)],
            lambda_d: rng.range(0.0, 2.0),
            v_min: rng.range(0.005, 0.1),
            u_max: rng.range(1.0, 20.0),
            a_max: rng.range(0.5, 10.0),
            omega_max: rng.range(5.0, 200.0),
        };
        let t0 = rng.range(0.0, 3.0);
        let mut inst = start(&imp, &format!("limited {i}"), &p, t0);
        let mut t = t0;
        for j in 0..n_points {
            let v = if rng.unit() < 0.3 {
                rng.range(-0.1, 0.1)
            } else {
                rng.range(-1.0, 1.0)
            };
            let x = Inputs {
                rel_x: rng.range(-2.0, 2.0),
                rel_y: rng.range(-2.0, 2.0),
                rel_vx: rng.range(-0.5, 0.5),
                rel_vy: rng.range(-0.5, 0.5),
                theta: rng.range(-4.0, 4.0),
                v,
            };
            set_inputs(&mut inst, &x);
            let want = follower_model::law::evaluate(&p, t, &x).active;
            let got = get_limited(&mut inst);
            assert_eq!(
                got,
                want.bits(),
                "instance {i} point {j} at t = {t}: {want:?}"
            );
            assert_eq!(follower_model::law::Active::from_bits(got), want);
            for (b, count) in seen.iter_mut().enumerate() {
                *count += usize::from(got & (1 << b) != 0);
            }
            none += usize::from(got == 0);
            let h = rng.range(0.001, 0.05);
            inst.do_step(t, h, true).expect("doStep");
            t += h;
        }
    }
    // Each bit (and "none") must occur on at least 5 % of the 4,000 points, or the test would
    // not exercise that branch of the mapping.
    let floor = n_instances * n_points / 20;
    assert!(
        seen.iter().all(|&c| c >= floor) && none >= floor,
        "bits 1, 2, 4, 8 seen {seen:?} times, none {none} times (floor {floor})"
    );
}

/// After doStep the outputs are those of the new time even without new inputs (d(t) moved).
#[test]
fn outputs_follow_the_fmu_time_without_new_inputs() {
    let imp = import(packed_fmu());
    let p = Params::default();
    let mut inst = start(&imp, "time", &p, 0.0);
    let x = input_sequence(2)[1];
    set_inputs(&mut inst, &x);
    let mut t = 0.0;
    for _ in 0..20 {
        assert_eq!(get_outputs(&mut inst), law_outputs(&p, t, &x), "t = {t}");
        inst.do_step(t, 0.05, true).unwrap();
        t += 0.05;
    }
    assert_ne!(law_outputs(&p, 0.0, &x), law_outputs(&p, t, &x));
}

#[test]
fn model_description_agrees_with_the_table() {
    let imp = import(packed_fmu());
    let md = imp.model_description();
    assert_eq!(md.guid, follower_model::description::guid());
    assert_eq!(md.model_name, "FormationFollower");
    assert_eq!(md.variable_naming_convention.as_deref(), Some("structured"));
    let cs = md.co_simulation.as_ref().expect("CoSimulation element");
    assert_eq!(cs.model_identifier, "FormationFollower");
    let vars: Vec<_> = md.get_model_variables().collect();
    assert_eq!(vars.len(), VARIABLES.len());
    let start = follower_model::model::Model::default();
    for (sv, v) in vars.iter().zip(VARIABLES) {
        assert_eq!(sv.name, v.name);
        assert_eq!(sv.value_reference, v.vr.raw(), "{}", v.name);
        assert_eq!(sv.description.as_deref(), Some(v.description));
        let want = match v.causality {
            Causality::Parameter => fmi::fmi2::schema::Causality::Parameter,
            Causality::Input => fmi::fmi2::schema::Causality::Input,
            Causality::Output => fmi::fmi2::schema::Causality::Output,
        };
        assert_eq!(sv.causality, want, "{}", v.name);
        match (&sv.elem, v.ty) {
            (fmi::fmi2::schema::ScalarVariableElement::Real(real), VarType::Real) => {
                assert_eq!(real.start, start.get(v.vr), "{}", v.name);
            }
            (fmi::fmi2::schema::ScalarVariableElement::Integer(int), VarType::Integer) => {
                // An output with initial="calculated" has no start value.
                assert_eq!(int.start, None, "{}", v.name);
                assert_eq!(
                    sv.variability,
                    Some(fmi::fmi2::schema::Variability::Discrete)
                );
            }
            (fmi::fmi2::schema::ScalarVariableElement::Boolean(b), VarType::Boolean) => {
                assert_eq!(b.start, None, "{}", v.name);
                assert_eq!(
                    sv.variability,
                    Some(fmi::fmi2::schema::Variability::Discrete)
                );
            }
            (elem, ty) => panic!("{}: element {elem:?}, table says {ty:?}", v.name),
        }
        // Found by name, as the testbench does.
        let by_name = md.model_variable_by_name(v.name).expect("by name");
        assert_eq!(by_name.value_reference, v.vr.raw());
    }
    // ModelStructure: 1-based indices, dependencies exactly the table's.
    let outputs = &md.model_structure.outputs.unknowns;
    assert_eq!(outputs.len(), OUTPUTS.len());
    for (u, vr) in outputs.iter().zip(OUTPUTS) {
        assert_eq!(u.index, vr.raw() + 1);
        let deps: Vec<u32> = vr
            .output_dependencies()
            .unwrap()
            .iter()
            .map(|d| d.raw() + 1)
            .collect();
        assert_eq!(u.dependencies, deps, "{vr:?}");
    }
    let initial = &md.model_structure.initial_unknowns.unknowns;
    assert_eq!(initial.len(), OUTPUTS.len());
}

#[test]
fn two_instances_with_different_k_do_not_interfere() {
    let imp = import(packed_fmu());
    let p1 = Params::default();
    let p2 = Params {
        k: [[-8.6539, 0.0, -6.1034, 0.0], [0.0, -8.6539, 0.0, -6.1034]],
        ..Params::default()
    };
    let mut a = start(&imp, "one", &p1, 0.0);
    let mut b = start(&imp, "two", &p2, 0.0);
    let xs = input_sequence(50);
    let mut t = 0.0;
    for (i, x) in xs.iter().enumerate() {
        // Different inputs for b, interleaved calls.
        let xb = Inputs {
            rel_x: -x.rel_x,
            ..*x
        };
        set_inputs(&mut a, x);
        set_inputs(&mut b, &xb);
        assert_eq!(get_outputs(&mut a), law_outputs(&p1, t, x), "a at {i}");
        assert_eq!(get_outputs(&mut b), law_outputs(&p2, t, &xb), "b at {i}");
        a.do_step(t, 0.01, true).unwrap();
        b.do_step(t, 0.01, true).unwrap();
        t += 0.01;
    }
}

/// Instances in different threads, each with its own K, running concurrently.
#[test]
fn instances_in_threads_are_independent() {
    let path = packed_fmu().to_path_buf();
    let handles: Vec<_> = (0..4)
        .map(|k| {
            let path = path.clone();
            std::thread::spawn(move || {
                let imp = import(&path);
                let p = Params {
                    k: [
                        [-1.0 - k as f64, 0.0, -2.0, 0.0],
                        [0.0, -3.0, 0.0, -4.0 - k as f64],
                    ],
                    ..limited_params()
                };
                let mut inst = start(&imp, &format!("thread {k}"), &p, 0.0);
                let mut t = 0.0;
                for x in input_sequence(500) {
                    set_inputs(&mut inst, &x);
                    assert_eq!(get_outputs(&mut inst), law_outputs(&p, t, &x));
                    inst.do_step(t, 0.01, true).unwrap();
                    t += 0.01;
                }
            })
        })
        .collect();
    for h in handles {
        h.join().expect("thread");
    }
}

#[test]
fn fmu_state_round_trips_in_place_and_across_instances() {
    let imp = import(packed_fmu());
    let p = limited_params();
    let mut a = start(&imp, "a", &p, 0.0);
    let xs = input_sequence(20);
    let mut t = 0.0;
    for x in &xs[..10] {
        set_inputs(&mut a, x);
        a.do_step(t, 0.02, true).unwrap();
        t += 0.02;
    }
    let saved = a.get_fmu_state().expect("get state");
    let at_save = get_outputs(&mut a);
    let bytes = a.serialize_fmu_state(&saved).expect("serialize");
    // Move on, then rewind.
    for x in &xs[10..] {
        set_inputs(&mut a, x);
        a.do_step(t, 0.02, true).unwrap();
        t += 0.02;
    }
    assert_ne!(get_outputs(&mut a), at_save);
    a.set_fmu_state(&saved).ok().expect("set state");
    assert_eq!(get_outputs(&mut a), at_save);

    // Another import (another unzip and dlopen) and instance with other parameters.
    let imp2 = import(packed_fmu());
    let mut b = start(&imp2, "b", &Params::default(), 5.0);
    let restored = b.deserialize_fmu_state(&bytes).expect("deserialize");
    b.set_fmu_state(&restored).ok().expect("set state");
    assert_eq!(get_outputs(&mut b), at_save);
    let mut k = [0.0; 8];
    b.get_real(&raw(&K_VRS), &mut k).unwrap();
    assert_eq!(
        k.to_vec(),
        p.k.iter().flatten().copied().collect::<Vec<_>>()
    );
    // b continues exactly like a from the saved point (the time came along).
    let t_saved = 0.2;
    b.do_step(t_saved, 0.02, true)
        .expect("b steps from the restored time");
    a.do_step(t_saved, 0.02, true)
        .expect("a steps from the restored time");
    assert_eq!(get_outputs(&mut a), get_outputs(&mut b));
}

#[test]
fn directional_derivatives_are_the_laws_jacobian() {
    let imp = import(packed_fmu());
    let p = limited_params();
    let mut inst = start(&imp, "jac", &p, 0.0);
    let mut t = 0.0;
    for x in input_sequence(40) {
        set_inputs(&mut inst, &x);
        let jac = follower_model::law::jacobian(&p, t, &x);
        // One column per input: seed e_j, read six of the outputs (the fmi crate requires
        // as many unknowns as knowns).
        for (j, &input) in follower_model::vars::INPUTS.iter().enumerate() {
            for outs in [&REAL_OUTPUTS[..6], &REAL_OUTPUTS[2..]] {
                let mut got = [0.0; 6];
                let mut seed = [0.0; 6];
                seed[0] = 1.0;
                let known = [input, Vr::RelX, Vr::RelX, Vr::RelX, Vr::RelX, Vr::RelX];
                // Only the first seed is non-zero; the repeated knowns add nothing.
                inst.get_directional_derivative(&raw(outs), &raw(&known), &seed, &mut got)
                    .expect("directional derivative");
                for (g, &o) in got.iter().zip(outs) {
                    let want = follower_model::model::jacobian_row(&jac, o).unwrap()[j];
                    assert_eq!(*g, want, "d {o:?} / d {input:?} at t = {t}");
                }
            }
        }
        inst.do_step(t, 0.01, true).unwrap();
        t += 0.01;
    }
}

#[test]
fn exported_fmu_starts_with_the_designed_gains() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("designed.fmu");
    let k = [[-12.5, 0.0, -20.0, 0.0], [0.0, -12.5, 0.0, -20.0]];
    let note = "<p>certified ||e_p(inf)|| &lt;= 1.339e-2 m</p>";
    follower_model::pack::export_with_gains(packed_fmu(), k, note, &out).expect("export");
    let imp = import(&out);
    assert_eq!(
        imp.model_description().guid,
        follower_model::description::guid()
    );
    for (vr, want) in K_VRS.iter().zip(k.iter().flatten()) {
        let sv = imp
            .model_description()
            .model_variable_by_name(vr.variable().name)
            .unwrap();
        let fmi::fmi2::schema::ScalarVariableElement::Real(real) = &sv.elem else {
            panic!()
        };
        assert_eq!(real.start, Some(*want), "XML start of {}", sv.name);
    }
    // Without setting K, the binary uses the designed gains (read from the resource).
    let mut inst = imp.instantiate_cs("designed", false, false).unwrap();
    FmiInstance::enter_initialization_mode(&mut inst, None, 0.0, None).unwrap();
    FmiInstance::exit_initialization_mode(&mut inst).unwrap();
    let mut got = [0.0; 8];
    inst.get_real(&raw(&K_VRS), &mut got).unwrap();
    assert_eq!(
        got.to_vec(),
        k.iter().flatten().copied().collect::<Vec<_>>()
    );
    let x = input_sequence(3)[2];
    set_inputs(&mut inst, &x);
    let p = Params {
        k,
        ..Params::default()
    };
    assert_eq!(get_outputs(&mut inst), law_outputs(&p, 0.0, &x));
    let html = follower_model::pack::read_entry(&out, "documentation/index.html").unwrap();
    assert!(String::from_utf8(html).unwrap().contains(note));

    let bad = [[f64::NAN, 0.0, 0.0, 0.0], [0.0; 4]];
    let e = follower_model::pack::export_with_gains(packed_fmu(), bad, "", &out).unwrap_err();
    assert_eq!(e.to_string(), "K[1,1] = NaN is not a finite number");
    let e = follower_model::pack::export_with_gains(&dir.path().join("none.fmu"), k, "", &out)
        .unwrap_err();
    assert!(e.to_string().contains("none.fmu"), "{e}");
}
