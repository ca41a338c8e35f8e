//! The envelope's outputs `in_envelope` and `envelope_flags`: one test per condition bit through
//! the FMI 2.0 exports, FMU states, serialization and reset of the flags, and the bits and their
//! `logEnvelope` message through FMI 3.0.

use super::*;
use follower_model::abi::types::FmuState;
use follower_model::law::envelope::flag;

/// Example 2's envelope: h = 10 ms, speeds 0.05-0.2 m/s, a bound of 9.1 mm, noise 1.28 mm
/// (the error set has radius 10.38 mm).
const ENV: [(Vr, f64); 5] = [
    (Vr::H, 0.01),
    (Vr::SpeedMin, 0.05),
    (Vr::SpeedMax, 0.2),
    (Vr::EPBound, 9.1e-3),
    (Vr::NoiseP, 1.28e-3),
];
const H: f64 = 0.01;

/// K1 with a constant offset d = d_f (so e_p = rel - d_f at any time) and `limits` applied.
fn params(limits: impl FnOnce(&mut Params)) -> Params {
    let mut p = Params::default();
    p.d0 = p.df;
    limits(&mut p);
    p
}

/// Inputs with position error `e_p` (no velocity error), heading 0, speed `v`.
fn at(e_p: [f64; 2], v: f64) -> Inputs {
    let df = Params::default().df;
    Inputs {
        rel_x: df[0] + e_p[0],
        rel_y: df[1] + e_p[1],
        v,
        ..Inputs::default()
    }
}

/// Inside the error set at a speed inside the range.
const INSIDE: [f64; 2] = [1e-3, 1e-3];
const V_OK: f64 = 0.1;

fn verdict2(c: Component) -> (bool, i32) {
    let (mut b, mut i) = ([0], [0]);
    // SAFETY: live component, arrays of 1.
    unsafe {
        assert_eq!(
            fmi2GetBoolean(c, [Vr::InEnvelope.raw()].as_ptr(), 1, b.as_mut_ptr()),
            OK
        );
        assert_eq!(
            fmi2GetInteger(c, [Vr::EnvelopeFlags.raw()].as_ptr(), 1, i.as_mut_ptr()),
            OK
        );
    }
    (b[0] != 0, i[0])
}

/// An FMI 2.0 instance that entered the error set at t = 0 (one certified step inside), then
/// one step of size `h` from inputs `x`; returns the verdict after it.
fn one_condition(p: &Params, x: Inputs, h: f64) -> (bool, i32) {
    let res = resources();
    let mut f = Fmi2::with(&res, p, 0.0, &ENV);
    f.set_inputs(&at(INSIDE, V_OK));
    f.step(0.0, H);
    f.set_inputs(&x);
    f.step(H, h);
    verdict2(f.0)
}

#[test]
fn inside_at_the_certified_step_no_bit_is_set_and_in_envelope_holds() {
    let _s = serial();
    assert_eq!(
        one_condition(&params(|_| {}), at(INSIDE, V_OK), H),
        (true, 0)
    );
}

#[test]
fn the_transient_is_not_watched_and_in_envelope_waits_for_entry() {
    let _s = serial();
    let res = resources();
    let mut f = Fmi2::with(&res, &params(|_| {}), 0.0, &ENV);
    // Far outside the set (0.5 m) and below speed_min: only the step is watched.
    f.set_inputs(&at([0.5, 0.0], 0.01));
    f.step(0.0, H);
    assert_eq!(verdict2(f.0), (false, 0));
    f.set_inputs(&at(INSIDE, V_OK));
    assert_eq!(verdict2(f.0), (true, 0), "inside from this instant");
}

#[test]
fn step_bit_a_step_of_twice_h() {
    let _s = serial();
    let (inside, flags) = one_condition(&params(|_| {}), at(INSIDE, V_OK), 2.0 * H);
    assert_eq!((inside, flags), (false, flag::STEP));
    // 1e-9 relative is the tolerance: a step 1e-10 off is the certified one.
    assert_eq!(
        one_condition(&params(|_| {}), at(INSIDE, V_OK), H * (1.0 + 1e-10)),
        (true, 0)
    );
}

#[test]
fn speed_bit_below_speed_min_and_above_speed_max() {
    let _s = serial();
    assert_eq!(
        one_condition(&params(|_| {}), at(INSIDE, 0.04), H),
        (false, flag::SPEED)
    );
    assert_eq!(
        one_condition(&params(|_| {}), at(INSIDE, 0.25), H),
        (false, flag::SPEED)
    );
}

#[test]
fn u_max_bit_when_u_is_bounded() {
    let _s = serial();
    let p = params(|p| p.u_max = 1e-6);
    // The bound engages at entry already: the first committed step sets the bit.
    assert_eq!(
        one_condition(&p, at(INSIDE, V_OK), H),
        (false, flag::U_BOUNDED)
    );
}

#[test]
fn a_max_bit_when_a_is_clipped() {
    let _s = serial();
    let p = params(|p| p.a_max = 1e-9);
    assert_eq!(
        one_condition(&p, at(INSIDE, V_OK), H),
        (false, flag::A_SATURATED)
    );
}

#[test]
fn omega_max_bit_when_omega_is_clipped() {
    let _s = serial();
    let p = params(|p| p.omega_max = 1e-9);
    assert_eq!(
        one_condition(&p, at(INSIDE, V_OK), H),
        (false, flag::OMEGA_SATURATED)
    );
}

#[test]
fn error_bit_when_the_error_leaves_its_set_after_entering() {
    let _s = serial();
    // 11 mm > 10.38 mm: outside; 10 mm: inside.
    assert_eq!(
        one_condition(&params(|_| {}), at([0.011, 0.0], V_OK), H),
        (false, flag::ERROR)
    );
    assert_eq!(
        one_condition(&params(|_| {}), at([0.010, 0.0], V_OK), H),
        (true, 0)
    );
}

#[test]
fn flags_stay_set_and_are_covered_by_fmu_states_serialization_and_reset() {
    let _s = serial();
    let res = resources();
    let p = params(|_| {});
    let mut f = Fmi2::with(&res, &p, 0.0, &ENV);
    f.set_inputs(&at(INSIDE, V_OK));
    f.step(0.0, H);
    let mut clean: FmuState = std::ptr::null_mut();
    // SAFETY: live component, writable state handles, buffers of the stated sizes.
    unsafe {
        assert_eq!(fmi2GetFMUstate(f.0, &mut clean), OK);
        // The speed condition fails once; the bit stays after the speed is back.
        f.set_inputs(&at(INSIDE, 0.01));
        f.step(H, H);
        f.set_inputs(&at(INSIDE, V_OK));
        f.step(2.0 * H, H);
        assert_eq!(verdict2(f.0), (true, flag::SPEED), "sticky flag, in again");
        let mut flagged: FmuState = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(f.0, &mut flagged), OK);
        assert_eq!(fmi2SetFMUstate(f.0, clean), OK);
        assert_eq!(verdict2(f.0), (true, 0), "restored before the failure");
        let mut size = 0;
        assert_eq!(fmi2SerializedFMUstateSize(f.0, flagged, &mut size), OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(
            fmi2SerializeFMUstate(f.0, flagged, bytes.as_mut_ptr(), size),
            OK
        );
        // Into a fresh instance that never failed: the flags come with the state.
        let g = Fmi2::with(&res, &p, 0.0, &ENV);
        let mut other: FmuState = std::ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(g.0, bytes.as_ptr(), size, &mut other),
            OK
        );
        assert_eq!(verdict2(g.0), (false, 0), "not yet entered");
        assert_eq!(fmi2SetFMUstate(g.0, other), OK);
        assert_eq!(verdict2(g.0), (true, flag::SPEED));
        for (c, mut s) in [(f.0, clean), (f.0, flagged), (g.0, other)] {
            assert_eq!(fmi2FreeFMUstate(c, &mut s), OK);
        }
        // Reset: the monitor starts again (not entered, nothing failed).
        assert_eq!(fmi2Reset(f.0), OK);
        let (evrs, evals): (Vec<u32>, Vec<f64>) = ENV.iter().map(|(v, x)| (v.raw(), *x)).unzip();
        assert_eq!(fmi2SetReal(f.0, evrs.as_ptr(), 5, evals.as_ptr()), OK);
        assert_eq!(fmi2EnterInitializationMode(f.0), OK);
        assert_eq!(fmi2ExitInitializationMode(f.0), OK);
        f.set_inputs(&at([0.5, 0.0], V_OK));
        assert_eq!(verdict2(f.0), (false, 0), "reset clears the flags");
    }
}

#[test]
fn fmi3_sets_the_same_bits_and_logs_each_first_failure_once() {
    let _s = serial();
    let res = resources();
    let mut f = Fmi3::with(&res, &params(|_| {}), 0.0, &ENV);
    // SAFETY: live component; a category array of one live string.
    unsafe {
        let cat = [c"logEnvelope".as_ptr()];
        assert_eq!(fmi3SetDebugLogging(f.0, true, 1, cat.as_ptr()), OK);
    }
    take_log();
    let verdict3 = |c: Component| {
        let (mut b, mut i) = ([false], [0]);
        // SAFETY: live component, arrays of 1.
        unsafe {
            let s = fmi3GetBoolean(c, [Vr::InEnvelope.raw()].as_ptr(), 1, b.as_mut_ptr(), 1);
            assert_eq!(s, OK, "{:?}", take_log());
            let s = fmi3GetInt32(c, [Vr::EnvelopeFlags.raw()].as_ptr(), 1, i.as_mut_ptr(), 1);
            assert_eq!(s, OK, "{:?}", take_log());
        }
        (b[0], i[0])
    };
    f.set_inputs(&at(INSIDE, V_OK));
    f.step(0.0, H);
    assert_eq!(verdict3(f.0), (true, 0));
    f.step(H, 2.0 * H);
    f.step(3.0 * H, 2.0 * H);
    assert_eq!(verdict3(f.0), (false, flag::STEP));
    let log = take_log();
    assert_eq!(log.len(), 1, "logged once: {log:?}");
    let (status, category, text) = &log[0];
    assert_eq!((*status, category.as_str()), (OK, "logEnvelope"));
    assert!(
        text.starts_with(
            "left the envelope at t = 0.01 s: step (bit 1): step 0.02 s differs from the \
             certified h = 0.01 s"
        ),
        "{text}"
    );
}
