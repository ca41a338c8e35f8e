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

#[path = "../common/mod.rs"]
mod common;
// The shipped cdylib's source, so the functions called here are the ones it exports.
#[path = "../../../formation-follower/src/lib.rs"]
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

// The tests by topic.
mod envelope;
mod misuse;
mod model_description;
