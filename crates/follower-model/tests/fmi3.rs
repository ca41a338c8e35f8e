//! The FMI 3.0 exports of the follower's binary, called in process (compiled into this binary
//! from the cdylib's own source file, `crates/formation-follower/src/lib.rs`, beside the `fmi2*` exports of the
//! same file): FMI 3.0 and FMI 2.0 give bit-identical outputs on the same inputs (random inputs
//! over every branch of the law, and a closed loop whose inputs are the plant's response to the
//! outputs); the K array, `time`, derivatives and FMU states through FMI 3.0; and the misuse
//! rules (wrong token, wrong state, null pointers, an `fmi2Component` passed to `fmi3*`,
//! unsupported functions), each returning fmi3Error with a message naming the function; the
//! envelope's outputs `in_envelope` and `envelope_flags` (one test per condition bit through the
//! FMI 2.0 exports, FMU states, serialization and reset of the flags, and the bits and their
//! `logEnvelope` message through FMI 3.0).

// The shipped cdylib's source, so the functions called here are the ones it exports.
mod common;
#[path = "../../formation-follower/src/lib.rs"]
mod formation_follower;

use common::{Rng, input_sequence, law_outputs, limited_params};
use follower_model::abi::registry;
use follower_model::abi::types::{CallbackFunctions, Component, ERROR, OK, Status};
use follower_model::law::{Inputs, Params};
use follower_model::vars::{INPUTS, K_FLAT, REAL_OUTPUTS, Vr};
use formation_follower::exports::*;
use formation_follower::exports3::*;
use std::cell::RefCell;
use std::ffi::{CStr, CString, c_char, c_void};
use std::sync::Mutex;

/// The tests run one at a time: a freed address must not be handed to another test's new
/// instance between the free and a check (the registry checks by address), and the log capture
/// is per thread.
static SERIAL: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|p| p.into_inner())
}

thread_local! {
    /// (status, category, message) of every FMI 3.0 log call of this thread.
    static LOG: RefCell<Vec<(Status, String, String)>> = const { RefCell::new(Vec::new()) };
}

/// `fmi3LogMessageCallback`: not variadic, so a plain Rust function.
unsafe extern "C" fn capture(
    _env: *mut c_void,
    status: Status,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the FMU passes NUL-terminated strings that live for the call.
    let text = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    LOG.with(|l| l.borrow_mut().push((status, text(category), text(message))));
}

fn take_log() -> Vec<(Status, String, String)> {
    LOG.with(|l| std::mem::take(&mut *l.borrow_mut()))
}

/// The one error message logged since the last take, which must name `function`.
#[track_caller]
fn logged_error(function: &str) -> String {
    let log = take_log();
    assert_eq!(log.len(), 1, "{log:?}");
    let (status, category, text) = &log[0];
    assert_eq!(
        (*status, category.as_str()),
        (ERROR, "logStatusError"),
        "{text}"
    );
    assert!(
        text.starts_with(function),
        "`{text}` does not name {function}"
    );
    text.clone()
}

/// A resource directory with the default start values, as a packed FMU has it.
struct Resources {
    _dir: tempfile::TempDir,
    path: CString,
    uri: CString,
}

fn resources() -> Resources {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = follower_model::startfile::format(&follower_model::model::Model::default());
    std::fs::write(dir.path().join(follower_model::startfile::FILE_NAME), text)
        .expect("write start values");
    let path = CString::new(format!("{}/", dir.path().display())).expect("no NUL in path");
    let uri = CString::new(format!("file://{}", dir.path().display())).expect("no NUL in path");
    Resources {
        _dir: dir,
        path,
        uri,
    }
}

fn token() -> CString {
    CString::new(follower_model::description::instantiation_token()).unwrap()
}

/// `fmi3InstantiateCoSimulation` with the capturing logger; null on failure.
fn instantiate3(res: &Resources, token: &CStr, event_mode_used: bool) -> Component {
    let name = c"f3";
    // SAFETY: every pointer argument is a live, NUL-terminated string or null with length 0.
    unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            res.path.as_ptr(),
            false,
            false,
            event_mode_used,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            Some(capture),
            None,
        )
    }
}

/// The value reference of the FMI 3.0 array `K` (its first element's).
const K3: u32 = K_FLAT[0].raw();

/// The parameters of `p` other than K, with their value references (the same in both versions).
fn scalar_params(p: &Params) -> ([u32; 9], [f64; 9]) {
    let pairs = [
        (Vr::DX0, p.d0[0]),
        (Vr::DXF, p.df[0]),
        (Vr::DY0, p.d0[1]),
        (Vr::DYF, p.df[1]),
        (Vr::LambdaD, p.lambda_d),
        (Vr::VMin, p.v_min),
        (Vr::UMax, p.u_max),
        (Vr::AMax, p.a_max),
        (Vr::OmegaMax, p.omega_max),
    ];
    (pairs.map(|(v, _)| v.raw()), pairs.map(|(_, x)| x))
}

/// The controller under test through one of the two ABIs, in process.
trait Controller {
    fn set_inputs(&mut self, x: &Inputs);
    /// The eight Float64/Real outputs (order of REAL_OUTPUTS) and `limited`.
    fn outputs(&mut self) -> ([f64; 8], i32);
    fn step(&mut self, t: f64, h: f64);
}

struct Fmi2(Component);
struct Fmi3(Component);

impl Fmi2 {
    fn new(res: &Resources, p: &Params, t0: f64) -> Fmi2 {
        Fmi2::with(res, p, t0, &[])
    }

    /// An initialized instance with parameters `p` and the further parameters `extra` (e.g. the
    /// envelope's).
    fn with(res: &Resources, p: &Params, t0: f64, extra: &[(Vr, f64)]) -> Fmi2 {
        let guid = CString::new(follower_model::description::guid()).unwrap();
        let cb = CallbackFunctions::silent();
        // SAFETY: live strings and callback struct; the calls after take the live component and
        // arrays of the stated lengths.
        unsafe {
            let c = fmi2Instantiate(
                c"f2".as_ptr(),
                1,
                guid.as_ptr(),
                res.uri.as_ptr(),
                &cb,
                0,
                0,
            );
            assert!(!c.is_null());
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, t0, 0, 0.0), OK);
            let k: Vec<f64> = p.k.iter().flatten().copied().collect();
            let kv: Vec<u32> = K_FLAT.iter().map(|v| v.raw()).collect();
            assert_eq!(fmi2SetReal(c, kv.as_ptr(), 8, k.as_ptr()), OK);
            let (vrs, vals) = scalar_params(p);
            assert_eq!(fmi2SetReal(c, vrs.as_ptr(), 9, vals.as_ptr()), OK);
            let (evrs, evals): (Vec<u32>, Vec<f64>) =
                extra.iter().map(|(v, x)| (v.raw(), *x)).unzip();
            assert_eq!(
                fmi2SetReal(c, evrs.as_ptr(), evrs.len(), evals.as_ptr()),
                OK
            );
            assert_eq!(fmi2EnterInitializationMode(c), OK);
            assert_eq!(fmi2ExitInitializationMode(c), OK);
            Fmi2(c)
        }
    }
}

impl Drop for Fmi2 {
    fn drop(&mut self) {
        // SAFETY: the component is looked up, never trusted.
        unsafe { fmi2FreeInstance(self.0) };
    }
}

impl Controller for Fmi2 {
    fn set_inputs(&mut self, x: &Inputs) {
        let vrs = INPUTS.map(Vr::raw);
        let vals = [x.rel_x, x.rel_y, x.rel_vx, x.rel_vy, x.theta, x.v];
        // SAFETY: live component, arrays of 6.
        assert_eq!(
            unsafe { fmi2SetReal(self.0, vrs.as_ptr(), 6, vals.as_ptr()) },
            OK
        );
    }

    fn outputs(&mut self) -> ([f64; 8], i32) {
        let vrs = REAL_OUTPUTS.map(Vr::raw);
        let mut out = [0.0; 8];
        let mut limited = [0];
        // SAFETY: live component, arrays of 8 and 1.
        unsafe {
            assert_eq!(fmi2GetReal(self.0, vrs.as_ptr(), 8, out.as_mut_ptr()), OK);
            let l = [Vr::Limited.raw()];
            assert_eq!(
                fmi2GetInteger(self.0, l.as_ptr(), 1, limited.as_mut_ptr()),
                OK
            );
        }
        (out, limited[0])
    }

    fn step(&mut self, t: f64, h: f64) {
        // SAFETY: the component is looked up; no pointer argument.
        assert_eq!(unsafe { fmi2DoStep(self.0, t, h, 1) }, OK);
    }
}

impl Fmi3 {
    fn new(res: &Resources, p: &Params, t0: f64) -> Fmi3 {
        Fmi3::with(res, p, t0, &[])
    }

    /// An initialized instance with parameters `p` and the further parameters `extra`.
    fn with(res: &Resources, p: &Params, t0: f64, extra: &[(Vr, f64)]) -> Fmi3 {
        let c = instantiate3(res, &token(), false);
        assert!(!c.is_null(), "{:?}", take_log());
        // SAFETY: live component; arrays of the stated lengths.
        unsafe {
            let k: Vec<f64> = p.k.iter().flatten().copied().collect();
            // K is one array: one value reference, eight values row-major.
            assert_eq!(fmi3SetFloat64(c, [K3].as_ptr(), 1, k.as_ptr(), 8), OK);
            let (vrs, vals) = scalar_params(p);
            assert_eq!(fmi3SetFloat64(c, vrs.as_ptr(), 9, vals.as_ptr(), 9), OK);
            let (evrs, evals): (Vec<u32>, Vec<f64>) =
                extra.iter().map(|(v, x)| (v.raw(), *x)).unzip();
            let n = evrs.len();
            assert_eq!(fmi3SetFloat64(c, evrs.as_ptr(), n, evals.as_ptr(), n), OK);
            assert_eq!(
                fmi3EnterInitializationMode(c, false, 0.0, t0, false, 0.0),
                OK
            );
            assert_eq!(fmi3ExitInitializationMode(c), OK);
        }
        Fmi3(c)
    }

    fn get(&self, vrs: &[u32], n: usize) -> Vec<f64> {
        let mut out = vec![0.0; n];
        // SAFETY: live component, arrays of the stated lengths.
        let s = unsafe { fmi3GetFloat64(self.0, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), n) };
        assert_eq!(s, OK, "{:?}", take_log());
        out
    }
}

impl Drop for Fmi3 {
    fn drop(&mut self) {
        fmi3FreeInstance(self.0);
    }
}

impl Controller for Fmi3 {
    fn set_inputs(&mut self, x: &Inputs) {
        let vrs = INPUTS.map(Vr::raw);
        let vals = [x.rel_x, x.rel_y, x.rel_vx, x.rel_vy, x.theta, x.v];
        // SAFETY: live component, arrays of 6.
        let s = unsafe { fmi3SetFloat64(self.0, vrs.as_ptr(), 6, vals.as_ptr(), 6) };
        assert_eq!(s, OK);
    }

    fn outputs(&mut self) -> ([f64; 8], i32) {
        let vrs = REAL_OUTPUTS.map(Vr::raw);
        let out: [f64; 8] = self.get(&vrs, 8).try_into().unwrap();
        let mut limited = [0];
        let l = [Vr::Limited.raw()];
        // SAFETY: live component, arrays of 1.
        let s = unsafe { fmi3GetInt32(self.0, l.as_ptr(), 1, limited.as_mut_ptr(), 1) };
        assert_eq!(s, OK);
        (out, limited[0])
    }

    fn step(&mut self, t: f64, h: f64) {
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
        // SAFETY: live component, four writable out-values.
        let s = unsafe {
            fmi3DoStep(
                self.0,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        assert_eq!(s, OK, "{:?}", take_log());
        assert!(!event && !terminate && !early);
        assert_eq!(last, t + h);
    }
}

/// The bits of every output, to compare bit for bit (NaN-safe, -0.0 != 0.0).
fn bits((reals, limited): ([f64; 8], i32)) -> ([u64; 8], i32) {
    (reals.map(f64::to_bits), limited)
}

#[test]
fn fmi3_and_fmi2_give_bit_identical_outputs_on_random_inputs() {
    let _s = serial();
    let res = resources();
    let p = limited_params();
    let (mut c2, mut c3) = (Fmi2::new(&res, &p, 0.5), Fmi3::new(&res, &p, 0.5));
    let mut rng = Rng(0x5eed_f1f3);
    // Every branch of the law (input_sequence), then wide random inputs.
    let mut inputs = input_sequence(140);
    for _ in 0..2000 {
        inputs.push(Inputs {
            rel_x: rng.range(-5.0, 5.0),
            rel_y: rng.range(-5.0, 5.0),
            rel_vx: rng.range(-2.0, 2.0),
            rel_vy: rng.range(-2.0, 2.0),
            theta: rng.range(-7.0, 7.0),
            v: rng.range(-0.05, 1.5),
        });
    }
    let mut t = 0.5;
    let mut limited_seen = 0;
    for (i, x) in inputs.iter().enumerate() {
        c2.set_inputs(x);
        c3.set_inputs(x);
        let (o2, o3) = (c2.outputs(), c3.outputs());
        assert_eq!(bits(o2), bits(o3), "step {i} at t = {t}, inputs {x:?}");
        // And both are the law's.
        assert_eq!(o3.0, law_outputs(&p, t, x), "step {i}");
        limited_seen |= o3.1;
        let h = 0.001 + 0.01 * rng.unit();
        c2.step(t, h);
        c3.step(t, h);
        t += h;
    }
    // Every limit engaged somewhere, so every branch was compared.
    assert_eq!(limited_seen, 0b1111);
}

/// A closed loop: a unicycle follower (Euler, h) behind a leader on a circle, measuring its
/// relative position and velocity, driven by `c`'s a and omega. Returns the follower's states.
fn closed_loop(c: &mut dyn Controller, n: usize, h: f64) -> Vec<[f64; 4]> {
    let (mut x, mut y, mut theta, mut v): (f64, f64, f64, f64) = (-1.0, 0.3, 0.2, 0.1);
    let mut out = Vec::with_capacity(n);
    let mut t: f64 = 0.0;
    for _ in 0..n {
        let (xl, yl) = (2.0 * (0.2 * t).cos(), 2.0 * (0.2 * t).sin());
        let (vxl, vyl) = (-0.4 * (0.2 * t).sin(), 0.4 * (0.2 * t).cos());
        c.set_inputs(&Inputs {
            rel_x: x - xl,
            rel_y: y - yl,
            rel_vx: v * theta.cos() - vxl,
            rel_vy: v * theta.sin() - vyl,
            theta,
            v,
        });
        let (o, _) = c.outputs();
        let (a, omega) = (o[0], o[1]);
        x += h * v * theta.cos();
        y += h * v * theta.sin();
        theta += h * omega;
        v += h * a;
        out.push([x, y, theta, v]);
        c.step(t, h);
        t += h;
    }
    out
}

#[test]
fn fmi3_and_fmi2_give_bit_identical_closed_loops() {
    let _s = serial();
    let res = resources();
    let p = Params {
        a_max: 3.0,
        omega_max: 5.0,
        ..Params::default()
    };
    let (mut c2, mut c3) = (Fmi2::new(&res, &p, 0.0), Fmi3::new(&res, &p, 0.0));
    let h = 0.01;
    let (s2, s3) = (closed_loop(&mut c2, 3000, h), closed_loop(&mut c3, 3000, h));
    for (k, (a, b)) in s2.iter().zip(&s3).enumerate() {
        assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "step {k}");
    }
    // The loop did something: the follower moved and stayed finite.
    let last = s3.last().unwrap();
    assert!(last.iter().all(|x| x.is_finite()), "{last:?}");
    assert!((last[0] - s3[0][0]).abs() > 0.1, "{last:?}");
}

#[test]
fn k_is_one_row_major_array_and_time_is_the_fmus_time() {
    let _s = serial();
    let res = resources();
    let p = limited_params();
    let c = Fmi3::new(&res, &p, 2.0);
    let k = c.get(&[K3], 8);
    let want: Vec<f64> = p.k.iter().flatten().copied().collect();
    assert_eq!(k, want);
    let time_vr = fmi3cs::table::time_vr(&follower_model::vars::SCALARS);
    assert_eq!(c.get(&[time_vr], 1), [2.0]);
    // Arrays count their elements in nValues: 8 for K plus 1 for time.
    assert_eq!(c.get(&[K3, time_vr], 9)[8], 2.0);
    let mut buf = [0.0; 8];
    // SAFETY: live instance, a buffer of 8 doubles; nValues 8 is one short of K and time.
    let s = unsafe { fmi3GetFloat64(c.0, [K3, time_vr].as_ptr(), 2, buf.as_mut_ptr(), 8) };
    assert_eq!(s, ERROR);
    let m = logged_error("fmi3GetFloat64");
    assert!(m.contains("nValues = 8") && m.contains("9 values"), "{m}");
    // The elements of K other than the first are no FMI 3.0 value references.
    // SAFETY: as above.
    let s = unsafe { fmi3GetFloat64(c.0, [K_FLAT[1].raw()].as_ptr(), 1, buf.as_mut_ptr(), 1) };
    assert_eq!(s, ERROR);
    assert!(logged_error("fmi3GetFloat64").contains("valueReferences[0] = 1 is not"));
    // K and time cannot be set in Step Mode (a fixed parameter; the independent variable).
    // SAFETY: as above.
    let s = unsafe { fmi3SetFloat64(c.0, [K3].as_ptr(), 1, buf.as_ptr(), 8) };
    assert_eq!(s, ERROR);
    assert!(logged_error("fmi3SetFloat64").contains("fixed parameter"));
    // SAFETY: as above.
    let s = unsafe { fmi3SetFloat64(c.0, [time_vr].as_ptr(), 1, buf.as_ptr(), 1) };
    assert_eq!(s, ERROR);
    assert!(logged_error("fmi3SetFloat64").contains("independent variable"));
}

#[test]
fn a_rejected_element_of_k_stores_nothing_and_names_the_element() {
    let _s = serial();
    let res = resources();
    let c = instantiate3(&res, &token(), false);
    assert!(!c.is_null());
    let mut k = [1.0; 8];
    k[5] = f64::NAN;
    // SAFETY: live instance, arrays of the stated lengths.
    unsafe {
        assert_eq!(fmi3SetFloat64(c, [K3].as_ptr(), 1, k.as_ptr(), 8), ERROR);
        let m = logged_error("fmi3SetFloat64");
        assert!(m.contains("values[5] = NaN for `K` element 5"), "{m}");
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            OK
        );
        let mut got = [0.0; 8];
        assert_eq!(fmi3GetFloat64(c, [K3].as_ptr(), 1, got.as_mut_ptr(), 8), OK);
        let default: Vec<f64> = Params::default().k.iter().flatten().copied().collect();
        assert_eq!(got.to_vec(), default);
        fmi3FreeInstance(c);
    }
}

#[test]
fn directional_and_adjoint_derivatives_are_the_laws_jacobian() {
    let _s = serial();
    let res = resources();
    let p = limited_params();
    let mut c = Fmi3::new(&res, &p, 0.0);
    let outs = REAL_OUTPUTS.map(Vr::raw);
    let ins = INPUTS.map(Vr::raw);
    let mut rng = Rng(7);
    let mut t = 0.0;
    for x in input_sequence(40) {
        c.set_inputs(&x);
        let jac = follower_model::law::jacobian(&p, t, &x);
        let row = |o: Vr| *follower_model::model::jacobian_row(&jac, o).unwrap();
        // Directional: a unit seed per input gives a column of the Jacobian, exactly.
        for (j, &input) in ins.iter().enumerate() {
            let mut col = [0.0; 8];
            // SAFETY: live instance; arrays of the stated lengths.
            let s = unsafe {
                fmi3GetDirectionalDerivative(
                    c.0,
                    outs.as_ptr(),
                    8,
                    [input].as_ptr(),
                    1,
                    [1.0].as_ptr(),
                    1,
                    col.as_mut_ptr(),
                    8,
                )
            };
            assert_eq!(s, OK);
            for (g, &o) in col.iter().zip(&REAL_OUTPUTS) {
                assert_eq!(*g, row(o)[j], "d {o:?} / d {input} at t = {t}");
            }
        }
        // Adjoint: seed^T J over all inputs, equal to the sum over the Jacobian's rows within
        // the rounding of the same eight products summed (1e-15 relative, 8 terms of order 1e2).
        let seed: Vec<f64> = (0..8).map(|_| rng.range(-1.0, 1.0)).collect();
        let mut sens = [0.0; 6];
        // SAFETY: as above.
        let s = unsafe {
            fmi3GetAdjointDerivative(
                c.0,
                outs.as_ptr(),
                8,
                ins.as_ptr(),
                6,
                seed.as_ptr(),
                8,
                sens.as_mut_ptr(),
                6,
            )
        };
        assert_eq!(s, OK);
        for (j, g) in sens.iter().enumerate() {
            let want: f64 = REAL_OUTPUTS
                .iter()
                .zip(&seed)
                .map(|(&o, s)| row(o)[j] * s)
                .sum();
            let scale: f64 = REAL_OUTPUTS.iter().map(|&o| row(o)[j].abs()).sum::<f64>() + 1.0;
            assert!(
                (g - want).abs() <= 1e-15 * scale,
                "adjoint {j}: {g} vs {want}"
            );
        }
        c.step(t, 0.01);
        t += 0.01;
    }
    // Where no limit engages, d u / d (rel_x, rel_y, rel_vx, rel_vy) is K itself.
    let q = Params::default();
    let c = Fmi3::new(&res, &q, 0.0);
    for (i, u) in [Vr::U1, Vr::U2].into_iter().enumerate() {
        let mut row = [0.0; 4];
        // SAFETY: as above.
        let s = unsafe {
            fmi3GetAdjointDerivative(
                c.0,
                [u.raw()].as_ptr(),
                1,
                ins.as_ptr(),
                4,
                [1.0].as_ptr(),
                1,
                row.as_mut_ptr(),
                4,
            )
        };
        assert_eq!(s, OK);
        assert_eq!(row, q.k[i]);
    }
    take_log();
}

#[test]
fn fmu_states_round_trip_and_serialize_under_fmi3() {
    let _s = serial();
    let res = resources();
    let p = limited_params();
    let mut a = Fmi3::new(&res, &p, 0.0);
    let x = input_sequence(3)[2];
    a.set_inputs(&x);
    a.step(0.0, 0.25);
    let mut state = std::ptr::null_mut();
    // SAFETY: live instance and a writable state handle; the serialized buffer has its size.
    unsafe {
        assert_eq!(fmi3GetFMUState(a.0, &mut state), OK);
        let before = a.outputs();
        a.set_inputs(&Inputs::default());
        a.step(0.25, 0.5);
        assert_ne!(bits(a.outputs()), bits(before));
        assert_eq!(fmi3SetFMUState(a.0, state), OK);
        assert_eq!(bits(a.outputs()), bits(before));
        let mut size = 0;
        assert_eq!(fmi3SerializedFMUStateSize(a.0, state, &mut size), OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(
            fmi3SerializeFMUState(a.0, state, bytes.as_mut_ptr(), size),
            OK
        );
        // Into a fresh instance with other parameters: the state carries them.
        let b = Fmi3::new(&res, &Params::default(), 0.0);
        let mut other = std::ptr::null_mut();
        assert_eq!(
            fmi3DeserializeFMUState(b.0, bytes.as_ptr(), size, &mut other),
            OK
        );
        assert_eq!(fmi3SetFMUState(b.0, other), OK);
        let mut b = b;
        assert_eq!(bits(b.outputs()), bits(before));
        // A state of `a` is not one of `b`.
        assert_eq!(fmi3SetFMUState(b.0, state), ERROR);
        assert!(logged_error("fmi3SetFMUState").contains("not a live FMU state"));
        assert_eq!(fmi3FreeFMUState(b.0, &mut other), OK);
        assert!(other.is_null());
        assert_eq!(fmi3FreeFMUState(a.0, &mut state), OK);
    }
}

#[test]
fn misuse_returns_fmi3_error_with_a_message() {
    let _s = serial();
    let res = resources();
    let before = registry::live_count();
    // Wrong token: null, and the message says why.
    assert!(instantiate3(&res, c"{not-the-token}", false).is_null());
    let m = logged_error("fmi3InstantiateCoSimulation");
    assert!(
        m.contains("instantiationToken `{not-the-token}` does not match"),
        "{m}"
    );
    // The FMI 2.0 GUID is not the FMI 3.0 token.
    let guid = CString::new(follower_model::description::guid()).unwrap();
    assert!(instantiate3(&res, &guid, false).is_null());
    take_log();
    // Event mode asked for but not declared.
    assert!(instantiate3(&res, &token(), true).is_null());
    assert!(logged_error("fmi3InstantiateCoSimulation").contains("hasEventMode=\"false\""));
    // A null resource path.
    // SAFETY: the strings are live or null.
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            c"x".as_ptr(),
            token().as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            Some(capture),
            None,
        )
    };
    assert!(c.is_null());
    assert!(logged_error("fmi3InstantiateCoSimulation").contains("resourcePath is a null"));
    // Model Exchange and Scheduled Execution: null with a message.
    // SAFETY: unsupported; only the callback and environment are used.
    unsafe {
        let me = fmi3InstantiateModelExchange(
            c"x".as_ptr(),
            token().as_ptr(),
            res.path.as_ptr(),
            false,
            false,
            std::ptr::null_mut(),
            Some(capture),
        );
        assert!(me.is_null());
        assert!(logged_error("fmi3InstantiateModelExchange").contains("Co-Simulation only"));
        let se = fmi3InstantiateScheduledExecution(
            c"x".as_ptr(),
            token().as_ptr(),
            res.path.as_ptr(),
            false,
            false,
            std::ptr::null_mut(),
            Some(capture),
            None,
            None,
            None,
        );
        assert!(se.is_null());
        assert!(logged_error("fmi3InstantiateScheduledExecution").contains("Co-Simulation only"));
    }
    assert_eq!(registry::live_count(), before);

    let c = instantiate3(&res, &token(), false);
    assert!(!c.is_null());
    take_log();
    let (mut ev, mut term, mut early, mut last) = (false, false, false, 0.0);
    let mut buf = [0.0; 8];
    // SAFETY: c is live; the pointers are live, null (rejected) or unused by the callee.
    unsafe {
        // Wrong state: no step, no get before initialization; no init twice.
        assert_eq!(
            fmi3DoStep(c, 0.0, 0.1, true, &mut ev, &mut term, &mut early, &mut last),
            ERROR
        );
        assert!(logged_error("fmi3DoStep").contains("illegal call sequence"));
        let a = [Vr::A.raw()];
        assert_eq!(fmi3GetFloat64(c, a.as_ptr(), 1, buf.as_mut_ptr(), 1), ERROR);
        assert!(logged_error("fmi3GetFloat64").contains("not allowed in state Instantiated"));
        assert_eq!(fmi3ExitInitializationMode(c), ERROR);
        logged_error("fmi3ExitInitializationMode");
        assert_eq!(fmi3Terminate(c), ERROR);
        logged_error("fmi3Terminate");
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, f64::NAN, false, 0.0),
            ERROR
        );
        assert!(logged_error("fmi3EnterInitializationMode").contains("startTime = NaN"));
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, true, 1.0),
            OK
        );
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            ERROR
        );
        logged_error("fmi3EnterInitializationMode");
        assert_eq!(fmi3ExitInitializationMode(c), OK);
        take_log();
        // Null pointers, each named.
        assert_eq!(
            fmi3GetFloat64(c, std::ptr::null(), 1, buf.as_mut_ptr(), 1),
            ERROR
        );
        assert!(logged_error("fmi3GetFloat64").contains("valueReferences[] is a null"));
        assert_eq!(
            fmi3GetFloat64(c, a.as_ptr(), 1, std::ptr::null_mut(), 1),
            ERROR
        );
        assert!(logged_error("fmi3GetFloat64").contains("values[] is a null"));
        let s = fmi3DoStep(
            c,
            0.0,
            0.1,
            true,
            std::ptr::null_mut(),
            &mut term,
            &mut early,
            &mut last,
        );
        assert_eq!(s, ERROR);
        assert!(logged_error("fmi3DoStep").contains("eventHandlingNeeded is a null"));
        assert_eq!(fmi3GetFMUState(c, std::ptr::null_mut()), ERROR);
        assert!(logged_error("fmi3GetFMUState").contains("FMUState is a null"));
        let s = fmi3GetDirectionalDerivative(
            c,
            a.as_ptr(),
            1,
            std::ptr::null(),
            1,
            buf.as_ptr(),
            1,
            buf.as_mut_ptr(),
            1,
        );
        assert_eq!(s, ERROR);
        assert!(logged_error("fmi3GetDirectionalDerivative").contains("knowns[] is a null"));
        // Wrong types and roles.
        let mut i = [0];
        assert_eq!(fmi3GetInt32(c, a.as_ptr(), 1, i.as_mut_ptr(), 1), ERROR);
        assert!(logged_error("fmi3GetInt32").contains("is the Float64 variable `a`"));
        assert_eq!(fmi3SetFloat64(c, a.as_ptr(), 1, buf.as_ptr(), 1), ERROR);
        assert!(logged_error("fmi3SetFloat64").contains("is an output"));
        let mut b = [false];
        assert_eq!(fmi3GetBoolean(c, a.as_ptr(), 1, b.as_mut_ptr(), 1), ERROR);
        assert!(logged_error("fmi3GetBoolean").contains("is the Float64 variable `a`"));
        assert_eq!(
            fmi3GetBoolean(c, std::ptr::null(), 0, b.as_mut_ptr(), 0),
            OK
        );
        // A step past the stop time is an error and the instance is then in state Error.
        assert_eq!(
            fmi3DoStep(c, 0.0, 2.0, true, &mut ev, &mut term, &mut early, &mut last),
            ERROR
        );
        assert!(logged_error("fmi3DoStep").contains("passes stopTime = 1"));
        assert_eq!(last, 0.0);
        assert_eq!(
            fmi3DoStep(c, 0.0, 0.5, true, &mut ev, &mut term, &mut early, &mut last),
            ERROR
        );
        assert!(logged_error("fmi3DoStep").contains("not allowed in state Error"));
        // Reset recovers.
        assert_eq!(fmi3Reset(c), OK);
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            OK
        );
        assert_eq!(fmi3ExitInitializationMode(c), OK);
        assert_eq!(
            fmi3DoStep(c, 0.0, 0.5, true, &mut ev, &mut term, &mut early, &mut last),
            OK
        );
        assert_eq!(last, 0.5);
        take_log();
    }
    // Every unsupported function: fmi3Error and a message naming it and the feature.
    type Call = fn(Component) -> Status;
    let unsupported: [(&str, Call, &str); 12] = [
        (
            "fmi3EnterEventMode",
            |c| fmi3EnterEventMode(c),
            "hasEventMode",
        ),
        (
            "fmi3EnterStepMode",
            |c| fmi3EnterStepMode(c),
            "hasEventMode",
        ),
        (
            "fmi3EvaluateDiscreteStates",
            |c| fmi3EvaluateDiscreteStates(c),
            "hasEventMode",
        ),
        (
            "fmi3EnterConfigurationMode",
            |c| fmi3EnterConfigurationMode(c),
            "structural parameters",
        ),
        (
            "fmi3ExitConfigurationMode",
            |c| fmi3ExitConfigurationMode(c),
            "structural parameters",
        ),
        (
            "fmi3EnterContinuousTimeMode",
            |c| fmi3EnterContinuousTimeMode(c),
            "Model Exchange",
        ),
        ("fmi3SetTime", |c| fmi3SetTime(c, 1.0), "Model Exchange"),
        (
            "fmi3GetNumberOfContinuousStates",
            |c| fmi3GetNumberOfContinuousStates(c, std::ptr::null_mut()),
            "Model Exchange",
        ),
        (
            "fmi3GetClock",
            |c| fmi3GetClock(c, std::ptr::null(), 3, std::ptr::null_mut()),
            "no Clock variables",
        ),
        (
            "fmi3SetIntervalDecimal",
            |c| fmi3SetIntervalDecimal(c, std::ptr::null(), 1, std::ptr::null()),
            "no Clock variables",
        ),
        (
            "fmi3ActivateModelPartition",
            |c| fmi3ActivateModelPartition(c, 0, 0.0),
            "Scheduled Execution",
        ),
        (
            "fmi3GetOutputDerivatives",
            |c| {
                fmi3GetOutputDerivatives(
                    c,
                    std::ptr::null(),
                    1,
                    std::ptr::null(),
                    std::ptr::null_mut(),
                    1,
                )
            },
            "maxOutputDerivativeOrder",
        ),
    ];
    for (name, f, why) in unsupported {
        assert_eq!(f(c), ERROR, "{name}");
        let m = logged_error(name);
        assert!(m.contains("not supported") && m.contains(why), "{m}");
        // ... and on no live instance: fmi3Error without a message (no logger to reach).
        assert_eq!(f(std::ptr::null_mut()), ERROR, "{name}");
        assert!(take_log().is_empty());
    }
    // The instance still works after all of them.
    // SAFETY: c is live.
    unsafe {
        assert_eq!(
            fmi3DoStep(c, 0.5, 0.5, true, &mut ev, &mut term, &mut early, &mut last),
            OK
        );
    }
    fmi3FreeInstance(c);
    assert_eq!(registry::live_count(), before);
}

#[test]
fn an_instance_of_one_version_is_not_one_of_the_other() {
    let _s = serial();
    let res = resources();
    let p = Params::default();
    let c2 = Fmi2::new(&res, &p, 0.0);
    let c3 = Fmi3::new(&res, &p, 0.0);
    let mut buf = [0.0];
    let a = [Vr::A.raw()];
    // SAFETY: the handles are looked up, never trusted; the arrays have the stated lengths.
    unsafe {
        assert_eq!(
            fmi3GetFloat64(c2.0, a.as_ptr(), 1, buf.as_mut_ptr(), 1),
            ERROR
        );
        assert_eq!(fmi2GetReal(c3.0, a.as_ptr(), 1, buf.as_mut_ptr()), ERROR);
        // Freeing through the other version's function frees nothing.
        fmi3FreeInstance(c2.0);
        fmi2FreeInstance(c3.0);
        assert_eq!(fmi2GetReal(c2.0, a.as_ptr(), 1, buf.as_mut_ptr()), OK);
        assert_eq!(fmi3GetFloat64(c3.0, a.as_ptr(), 1, buf.as_mut_ptr(), 1), OK);
    }
    assert!(take_log().is_empty());
}

/// An XML element: tag, attributes in order, the `start` of its `<Dimension>` children.
type Element = (String, Vec<(String, String)>, Vec<u64>);

/// The elements `<tag .../>` or `<tag ...>...</tag>` of `xml` whose tag is one of `tags`, each
/// with its attributes (in order) and the `start` of its `<Dimension>` children: a reader of
/// exactly the XML the packer writes (one element per line, attribute values escaped), kept
/// independent of the packer's code.
fn elements(xml: &str, tags: &[&str]) -> Vec<Element> {
    let mut out: Vec<Element> = Vec::new();
    // Whether the lines are inside an element of `tags` (its Dimensions are its children).
    let mut open = false;
    for line in xml.lines().map(str::trim) {
        if let Some(rest) = line.strip_prefix("<Dimension start=\"") {
            if open {
                let d = rest.split('"').next().unwrap().parse().unwrap();
                out.last_mut().expect("an open element").2.push(d);
            }
            continue;
        }
        if line.starts_with("</") {
            open = false;
            continue;
        }
        let Some(rest) = line.strip_prefix('<') else {
            continue;
        };
        let tag = rest.split([' ', '>', '/']).next().unwrap();
        if !tags.contains(&tag) {
            continue;
        }
        let mut attrs = Vec::new();
        let mut body = &rest[tag.len()..];
        while let Some(eq) = body.find("=\"") {
            let name = body[..eq].trim().to_string();
            let value_and_rest = &body[eq + 2..];
            let end = value_and_rest.find('"').unwrap();
            attrs.push((name, value_and_rest[..end].to_string()));
            body = &value_and_rest[end + 1..];
        }
        open = !line.ends_with("/>");
        out.push((tag.to_string(), attrs, vec![]));
    }
    out
}

fn attr<'a>(attrs: &'a [(String, String)], name: &str) -> Option<&'a str> {
    attrs
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, v)| v.as_str())
}

#[test]
fn the_fmi3_model_description_agrees_with_the_table() {
    use follower_model::vars::{Causality, OUTPUTS, Rule, VARIABLES, VarType};
    let xml =
        follower_model::description::model_description3(&follower_model::model::Model::default())
            .unwrap();
    let root = &elements(&xml, &["fmiModelDescription"])[0].1;
    assert_eq!(attr(root, "fmiVersion"), Some("3.0"));
    assert_eq!(
        attr(root, "instantiationToken"),
        Some(follower_model::description::instantiation_token().as_str())
    );
    let cs = &elements(&xml, &["CoSimulation"])[0].1;
    for (name, want) in [
        ("modelIdentifier", "FormationFollower"),
        ("canGetAndSetFMUState", "true"),
        ("canSerializeFMUState", "true"),
        ("providesDirectionalDerivatives", "true"),
        ("providesAdjointDerivatives", "true"),
        ("hasEventMode", "false"),
        ("canHandleVariableCommunicationStepSize", "true"),
    ] {
        assert_eq!(attr(cs, name), Some(want), "{name}");
    }
    let start = follower_model::model::Model::default();
    // The expected variables, from the table alone: time, then the table in value-reference
    // order with K's eight scalars as one 2 x 4 array at K[1,1]'s value reference.
    type Want = (String, Vec<(&'static str, String)>, Vec<u64>);
    let mut want: Vec<Want> = vec![(
        "Float64".into(),
        vec![
            ("name", "time".into()),
            ("valueReference", VARIABLES.len().to_string()),
            ("causality", "independent".into()),
            ("variability", "continuous".into()),
            ("unit", "s".into()),
        ],
        vec![],
    )];
    for v in VARIABLES {
        let k_at = K_FLAT.iter().position(|k| *k == v.vr);
        if k_at.is_some_and(|i| i > 0) {
            continue;
        }
        let (tag, variability) = match (v.causality, v.ty) {
            (Causality::Parameter, _) => ("Float64", "fixed"),
            (_, VarType::Real) => ("Float64", "continuous"),
            (_, VarType::Integer) => ("Int32", "discrete"),
            (_, VarType::Boolean) => ("Boolean", "discrete"),
        };
        let mut a = vec![
            ("valueReference", v.vr.raw().to_string()),
            ("causality", v.causality.name().to_string()),
            ("variability", variability.to_string()),
        ];
        match v.causality {
            Causality::Parameter => a.push(("initial", "exact".into())),
            Causality::Output => a.push(("initial", "calculated".into())),
            Causality::Input => {}
        }
        if k_at.is_some() {
            let k: Vec<String> = K_FLAT
                .iter()
                .map(|k| format!("{:?}", start.get(*k).unwrap()))
                .collect();
            a.push(("name", "K".into()));
            a.push(("start", k.join(" ")));
            want.push((tag.into(), a, vec![2, 4]));
            continue;
        }
        a.push(("name", v.name.into()));
        if v.ty == VarType::Real {
            a.push(("unit", v.unit.into()));
        }
        if v.causality == Causality::Parameter && v.rule != Rule::Finite {
            a.push(("min", "0.0".into()));
        }
        if let Some(s) = start.get(v.vr) {
            a.push(("start", format!("{s:?}")));
        }
        want.push((tag.into(), a, vec![]));
    }
    let got = elements(&xml, &["Float64", "Int32", "Boolean"]);
    assert_eq!(got.len(), want.len());
    for ((tag, attrs, dims), (wtag, wattrs, wdims)) in got.iter().zip(&want) {
        assert_eq!((tag, dims), (wtag, wdims), "{attrs:?}");
        for (name, value) in wattrs {
            assert_eq!(
                attr(attrs, name),
                Some(value.as_str()),
                "{name} of {attrs:?}"
            );
        }
        // Nothing else but the description (and no unit on K, whose columns differ).
        let extra: Vec<&String> = attrs
            .iter()
            .map(|(n, _)| n)
            .filter(|n| *n != "description" && !wattrs.iter().any(|(w, _)| w == n))
            .collect();
        assert!(extra.is_empty(), "{extra:?} in {attrs:?}");
    }
    // ModelStructure by value reference; a dependency on any element of K is one on K.
    let k_of = |d: Vr| if K_FLAT.contains(&d) { K3 } else { d.raw() };
    let list = |deps: &[Vr]| {
        let mut out: Vec<u32> = Vec::new();
        for &d in deps {
            if !out.contains(&k_of(d)) {
                out.push(k_of(d));
            }
        }
        out.iter().map(u32::to_string).collect::<Vec<_>>().join(" ")
    };
    let outputs = elements(&xml, &["Output"]);
    let initial = elements(&xml, &["InitialUnknown"]);
    assert_eq!(
        (outputs.len(), initial.len()),
        (OUTPUTS.len(), OUTPUTS.len())
    );
    for ((o, i), vr) in outputs.iter().zip(&initial).zip(OUTPUTS) {
        assert_eq!(
            attr(&o.1, "valueReference"),
            Some(vr.raw().to_string().as_str())
        );
        assert_eq!(
            attr(&i.1, "valueReference"),
            Some(vr.raw().to_string().as_str())
        );
        let deps = list(vr.output_dependencies().unwrap());
        assert_eq!(attr(&o.1, "dependencies"), Some(deps.as_str()), "{vr:?}");
        let init = list(&follower_model::description::initial_dependencies(vr));
        assert_eq!(attr(&i.1, "dependencies"), Some(init.as_str()), "{vr:?}");
    }
    // `time` is in seconds, declared among the units.
    assert!(xml.contains(r#"<Unit name="s"><BaseUnit s="1"/></Unit>"#));
}

#[test]
fn export_with_gains_keeps_the_version_and_every_binary() {
    use follower_model::pack::{FmiVersion, Lib, Platform};
    let dir = tempfile::tempdir().unwrap();
    let lib = common::cdylib();
    // An FMI 3.0 base with two platforms (the same bytes stand in for the second binary).
    let base = dir.path().join("base3.fmu");
    let libs = [
        Lib {
            platform: Platform::X86_64Linux,
            path: lib.clone(),
        },
        Lib {
            platform: Platform::Aarch64Linux,
            path: lib.clone(),
        },
    ];
    follower_model::pack::pack_fmu(FmiVersion::V3, &libs, &base).unwrap();
    let k = [[-3.0, 0.25, -7.5, 0.0], [0.5, -3.0, 0.0, -7.5]];
    let out = dir.path().join("designed3.fmu");
    follower_model::pack::export_with_gains(&base, k, "<p>bounds</p>", &out).unwrap();
    assert_eq!(
        follower_model::pack::fmi_version(&out).unwrap(),
        FmiVersion::V3
    );
    let bins = fmi_pack::read_entries(&out, "binaries/").unwrap();
    let names: Vec<&str> = bins.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "binaries/x86_64-linux/FormationFollower.so",
            "binaries/aarch64-linux/FormationFollower.so"
        ]
    );
    assert_eq!(bins[0].1, std::fs::read(&lib).unwrap());
    let xml =
        String::from_utf8(follower_model::pack::read_entry(&out, "modelDescription.xml").unwrap())
            .unwrap();
    assert!(
        xml.contains(r#"start="-3.0 0.25 -7.5 0.0 0.5 -3.0 0.0 -7.5">"#),
        "{xml}"
    );
    assert!(xml.contains(&follower_model::description::instantiation_token()));
    let text = follower_model::pack::read_entry(&out, "resources/start-values.txt").unwrap();
    let start =
        follower_model::startfile::parse(&String::from_utf8(text).unwrap(), "start-values.txt")
            .unwrap();
    assert_eq!(start.params.k, k);
    let html = follower_model::pack::read_entry(&out, "documentation/index.html").unwrap();
    let html = String::from_utf8(html).unwrap();
    assert!(html.contains("FMI 3.0 co-simulation") && html.contains("<p>bounds</p>"));
    // The FMI 2.0 base still re-exports as FMI 2.0 with its one linux64 binary.
    let base2 = dir.path().join("base2.fmu");
    follower_model::pack::pack(&lib, &base2).unwrap();
    let out2 = dir.path().join("designed2.fmu");
    follower_model::pack::export_with_gains(&base2, k, "", &out2).unwrap();
    assert_eq!(
        follower_model::pack::fmi_version(&out2).unwrap(),
        FmiVersion::V2
    );
    let names2: Vec<String> = fmi_pack::read_entries(&out2, "binaries/")
        .unwrap()
        .into_iter()
        .map(|(n, _)| n)
        .collect();
    assert_eq!(names2, [follower_model::pack::binary_entry()]);
}

// ---------------------------------------------------------------------------------------------
// The envelope: in_envelope and envelope_flags
// ---------------------------------------------------------------------------------------------

mod envelope {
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
            let (evrs, evals): (Vec<u32>, Vec<f64>) =
                ENV.iter().map(|(v, x)| (v.raw(), *x)).unzip();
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
}
