//! The FMI layer's pointer checks, through the exported C functions (compiled into this binary from
//! the cdylib's own source file, `crates/formation-follower/src/lib.rs`): a freed instance, a random heap block, a
//! freed FMU state and a state of another instance are each rejected with fmi2Error, without being
//! dereferenced (run this binary under `valgrind --error-exitcode=1` to see no invalid read).

// The shipped cdylib's source, so the functions called here are the ones it exports.
#[path = "../../formation-follower/src/lib.rs"]
mod formation_follower;

use follower_model::abi::registry;
use follower_model::abi::types::{CallbackFunctions, Component, ERROR, FmuState, OK};
use follower_model::vars::Vr;
use formation_follower::exports::*;
use std::ffi::{CString, c_void};
use std::sync::Mutex;

/// The tests run one at a time: a freed address must not be handed to another test's new
/// instance between the free and the check (the registry checks by address; see its docs).
static SERIAL: Mutex<()> = Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|p| p.into_inner())
}

/// A resource directory with the default start values, as a packed FMU has it.
struct Resources {
    _dir: tempfile::TempDir,
    uri: CString,
}

fn resources() -> Resources {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = follower_model::startfile::format(&follower_model::model::Model::default());
    std::fs::write(dir.path().join(follower_model::startfile::FILE_NAME), text)
        .expect("write start values");
    let uri = CString::new(format!("file://{}", dir.path().display())).expect("no NUL in path");
    Resources { _dir: dir, uri }
}

fn callbacks() -> CallbackFunctions {
    CallbackFunctions::silent()
}

/// An initialized instance (Step Complete mode).
fn instance(res: &Resources, name: &str) -> Component {
    let name = CString::new(name).unwrap();
    let guid = CString::new(follower_model::description::guid()).unwrap();
    let cb = callbacks();
    // SAFETY: every pointer argument is a live, NUL-terminated string or the callback struct.
    let c =
        unsafe { fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), res.uri.as_ptr(), &cb, 0, 0) };
    assert!(!c.is_null(), "fmi2Instantiate failed");
    // SAFETY: c is live; the calls take no pointer arguments.
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
    }
    c
}

fn get_a(c: Component) -> (i32, f64) {
    let vr = [Vr::A.raw()];
    let mut out = [f64::NAN];
    // SAFETY: one value reference and one writable real.
    let status = unsafe { fmi2GetReal(c, vr.as_ptr(), 1, out.as_mut_ptr()) };
    (status, out[0])
}

fn get_state(c: Component) -> FmuState {
    let mut s: FmuState = std::ptr::null_mut();
    // SAFETY: s is a writable fmi2FMUstate.
    assert_eq!(unsafe { fmi2GetFMUstate(c, &mut s) }, OK);
    assert!(!s.is_null());
    s
}

#[test]
fn a_freed_instance_pointer_is_rejected() {
    let _g = serial();
    let res = resources();
    let before = registry::live_count();
    let c = instance(&res, "freed");
    assert_eq!(get_a(c).0, OK);
    assert_eq!(registry::live_count(), before + 1);
    // SAFETY: c is live.
    unsafe { fmi2FreeInstance(c) };
    assert_eq!(registry::live_count(), before);
    let (status, value) = get_a(c);
    assert_eq!(status, ERROR);
    assert!(value.is_nan(), "nothing written through a freed instance");
    // SAFETY: the calls must reject c without reading it; this is what is tested.
    unsafe {
        assert_eq!(fmi2DoStep(c, 0.0, 0.01, 1), ERROR);
        assert_eq!(fmi2Terminate(c), ERROR);
        assert_eq!(fmi2Reset(c), ERROR);
        fmi2FreeInstance(c); // a second free is ignored
    }
    assert_eq!(registry::live_count(), before);
}

#[test]
fn a_random_heap_block_is_not_an_instance() {
    let _g = serial();
    // A block whose first word is the old tag of a live instance ("FORMATIO"): the former check
    // read it and accepted such a block; the registry never looks at it.
    let mut block = vec![0x464f_524d_4154_494f_u64; 64];
    let c: Component = block.as_mut_ptr().cast::<c_void>();
    let (status, value) = get_a(c);
    assert_eq!(status, ERROR);
    assert!(value.is_nan());
    let mut s: FmuState = std::ptr::null_mut();
    // SAFETY: c must be rejected without being read; s is a writable fmi2FMUstate.
    unsafe {
        assert_eq!(fmi2GetFMUstate(c, &mut s), ERROR);
        assert_eq!(fmi2DoStep(c, 0.0, 0.01, 1), ERROR);
        fmi2FreeInstance(c); // not ours: ignored, the block stays the caller's
    }
    assert!(s.is_null());
    assert!(
        block.iter().all(|&w| w == 0x464f_524d_4154_494f),
        "block untouched"
    );
    // A null component too.
    assert_eq!(get_a(std::ptr::null_mut()).0, ERROR);
}

#[test]
fn a_freed_fmu_state_is_rejected() {
    let _g = serial();
    let res = resources();
    let c = instance(&res, "states");
    let s = get_state(c);
    let mut slot = s;
    let mut size = 0usize;
    let mut buf = vec![0u8; follower_model::snapshot::serialized_size()];
    // SAFETY: slot and size are writable; buf has room for a state; s must be rejected after
    // the free without being read.
    unsafe {
        assert_eq!(fmi2FreeFMUstate(c, &mut slot), OK);
        assert!(slot.is_null(), "the importer's variable is cleared");
        assert_eq!(fmi2SetFMUstate(c, s), ERROR);
        assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut size), ERROR);
        assert_eq!(
            fmi2SerializeFMUstate(c, s, buf.as_mut_ptr(), buf.len()),
            ERROR
        );
        let mut again = s;
        assert_eq!(
            fmi2FreeFMUstate(c, &mut again),
            ERROR,
            "double free rejected"
        );
        assert_eq!(again, s, "a rejected free leaves the variable alone");
        fmi2FreeInstance(c);
    }
    assert_eq!(size, 0);
    assert!(buf.iter().all(|&b| b == 0));
}

#[test]
fn a_state_of_another_instance_is_rejected() {
    let _g = serial();
    let res = resources();
    let a = instance(&res, "a");
    let b = instance(&res, "b");
    let sa = get_state(a);
    // SAFETY: a and b are live; sa must be rejected by b without being read.
    unsafe {
        assert_eq!(fmi2SetFMUstate(b, sa), ERROR);
        let mut slot = sa;
        assert_eq!(fmi2FreeFMUstate(b, &mut slot), ERROR);
        assert_eq!(slot, sa);
        // Still a's: usable there, and serialization is the way to move a state across.
        assert_eq!(fmi2SetFMUstate(a, sa), OK);
        let mut buf = vec![0u8; follower_model::snapshot::serialized_size()];
        assert_eq!(
            fmi2SerializeFMUstate(a, sa, buf.as_mut_ptr(), buf.len()),
            OK
        );
        let mut sb: FmuState = std::ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(b, buf.as_ptr(), buf.len(), &mut sb),
            OK
        );
        assert_eq!(fmi2SetFMUstate(b, sb), OK);
        assert_eq!(fmi2SetFMUstate(a, sb), ERROR, "b's copy is b's");
        // Freeing an instance frees its states (no leak; valgrind checks the memory).
        fmi2FreeInstance(a);
        fmi2FreeInstance(b);
    }
}

/// Found by tests/call_sequences (main.rs): a finite step whose end overflows f64 (h = f64::MAX, or
/// 1e300 from there) made the FMU's time infinite, after which no step, serialized state or
/// d(t) was usable. Such a step is now an error that moves the instance to mode Error.
#[test]
fn a_step_that_overflows_the_time_is_rejected() {
    let _g = serial();
    let res = resources();
    let c = instance(&res, "overflow");
    let mut t = 0.0;
    // SAFETY: c is live; t is a writable real.
    unsafe {
        assert_eq!(fmi2DoStep(c, 0.0, f64::MAX, 1), OK);
        assert_eq!(fmi2GetRealStatus(c, 2, &mut t), OK);
        assert_eq!(t, f64::MAX);
        assert_eq!(fmi2DoStep(c, f64::MAX, 1e300, 1), ERROR);
        // Mode Error: no further step; the time is still the last finite one.
        assert_eq!(fmi2DoStep(c, f64::MAX, 1.0, 1), ERROR);
        fmi2FreeInstance(c);
    }
}

/// Found by tests/call_sequences (main.rs): with rel_y = 1e300 and K[2,2] = 1e300 (each accepted: they
/// are finite) the law overflows and `a` came back as NaN with fmi2OK. Such a read is now
/// fmi2Error naming the output, and nothing else changes (the inputs stay readable).
#[test]
fn an_overflowing_law_is_an_error_not_a_nan() {
    let _g = serial();
    let res = resources();
    let name = CString::new("overflow").unwrap();
    let guid = CString::new(follower_model::description::guid()).unwrap();
    let cb = callbacks();
    // SAFETY: live strings and callbacks; one value reference and one real per array.
    unsafe {
        let c = fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), res.uri.as_ptr(), &cb, 0, 0);
        assert!(!c.is_null());
        let vrs = [Vr::RelY.raw(), Vr::K22.raw()];
        assert_eq!(fmi2SetReal(c, vrs.as_ptr(), 2, [1e300, 1e300].as_ptr()), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        let (status, a) = get_a(c);
        assert_eq!(status, ERROR, "a = {a} returned with fmi2OK");
        let mut y = f64::NAN;
        assert_eq!(fmi2GetReal(c, [Vr::RelY.raw()].as_ptr(), 1, &mut y), OK);
        assert_eq!(y, 1e300);
        fmi2FreeInstance(c);
    }
}
