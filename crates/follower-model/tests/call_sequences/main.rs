//! A randomized state-machine test of the C ABI (issue 12, "FMI call sequences").
//!
//! Sequences of 1 to 50 calls are drawn from every exported `fmi2*` function, with valid and
//! invalid arguments: null, dangling and foreign instance and state pointers, NaN and Inf,
//! unknown value references, wrong types, zero, negative, tiny and huge step sizes, steps off the
//! FMU's clock, FMU states got, set, freed, serialized and deserialized in any order (also from
//! corrupted buffers), and several instances interleaved. A reference model of the FMI 2.0
//! co-simulation state machine, written here independently of the crate (the allowed-call masks
//! of the Reference FMUs' `fmi2Functions.c`, the argument rules of docs/fmu.md), predicts each
//! call's status and, for a live instance, the values it reads back; a rejected call must log a
//! message naming the function (when its category is enabled), a call on no live instance must log
//! nothing, and after the sequence every live instance is freed (the registry is empty again).
//!
//! The same for FMI 3.0 (`call_sequences/fmi3.rs`, its own reference model of the FMI 3.0
//! co-simulation state machine), with the same number of sequences and seed.
//!
//! The exported functions are called directly, compiled into this binary from the cdylib's own
//! source file (`crates/formation-follower/src/lib.rs`), so a sequence runs in microseconds. `FMU_FUZZ_CASES` sets
//! the number of sequences (default 10^4, `make fuzz-fmu` runs 10^6), `FMU_FUZZ_SEED` the seed
//! (default fixed: every run is reproducible); a failure prints the seed and the shrunk, minimal
//! sequence.
//!
//! The logger is declared variadic by FMI; stable Rust cannot define a variadic function, so a
//! function of the six fixed arguments the FMU always passes (`..., "%s", message`) is called
//! through the variadic type. On the Linux x86_64 and aarch64 C ABIs a variadic call passes these
//! arguments exactly as a call of the fixed-argument function would, hence the `cfg`.
#![cfg(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
))]

// The shipped cdylib's source, so the functions called here are the ones it exports.
#[path = "../../../formation-follower/src/lib.rs"]
mod formation_follower;

mod calls;
mod log;

use calls::*;
use follower_model::abi::registry;
use follower_model::abi::types::{
    Boolean, CallbackFunctions, Component, DISCARD, ERROR, FALSE, FmuState, OK, Status,
};
use follower_model::vars::{Causality, VARIABLES, VarType};
use formation_follower::exports::*;
use log::{logger, take_log};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestError, TestRng, TestRunner};
use std::collections::BTreeMap;
use std::ffi::{CStr, CString, c_char, c_int};

// ---------------------------------------------------------------------------------------------
// The reference model
// ---------------------------------------------------------------------------------------------

/// The modes a sequence can reach (Step In Progress, Step Failed, Step Canceled and Fatal
/// cannot be: steps are synchronous and never fail part-way, and nothing panics).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Mode {
    Instantiated,
    Initialization,
    StepComplete,
    Terminated,
    Error,
}

use Mode::*;

/// The Reference FMUs' allowed-call masks (`MASK_fmi2*`), restricted to the reachable modes.
mod allowed {
    use super::Mode::{self, *};
    pub const ANY: &[Mode] = &[
        Instantiated,
        Initialization,
        StepComplete,
        Terminated,
        Error,
    ];
    pub const SETUP: &[Mode] = &[Instantiated];
    pub const EXIT_INIT: &[Mode] = &[Initialization];
    pub const TERMINATE: &[Mode] = &[StepComplete];
    pub const GET: &[Mode] = &[Initialization, StepComplete, Terminated, Error];
    pub const SET: &[Mode] = &[Instantiated, Initialization, StepComplete];
    pub const OUTPUT_DERIVATIVES: &[Mode] = &[StepComplete, Terminated, Error];
    pub const DO_STEP: &[Mode] = &[StepComplete];
    pub const CANCEL_STEP: &[Mode] = &[];
    pub const STATUS: &[Mode] = &[StepComplete, Terminated];
}

/// The number of variables: value references 0..N_VARS (docs/fmu.md's table).
const N_VARS: u32 = 39;

fn variable(vr: u32) -> Option<&'static follower_model::vars::Variable> {
    VARIABLES.get(vr as usize)
}

/// docs/fmu.md, "Parameter checks", written out by name.
fn value_ok(name: &str, x: f64) -> bool {
    x.is_finite()
        && match name {
            "v_min" => x > 0.0,
            "lambda_d" | "u_max" | "a_max" | "omega_max" => x >= 0.0,
            "h" | "speed_max" | "e_p_bound" | "noise_p" => x >= 0.0,
            _ => true,
        }
}

/// The stored values of a state (parameters and inputs by value reference) and the time.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Snap {
    values: [f64; N_VARS as usize],
    time: f64,
}

fn stored(vr: u32) -> bool {
    variable(vr).is_some_and(|v| v.causality != Causality::Output)
}

/// The serialized layout of docs/fmu.md: magic 8, version 4, GUID 38, count 4, time 8, values,
/// flags 1, envelope_flags 4.
const TIME_AT: usize = 8 + 4 + 38 + 4;
const VALUES_AT: usize = TIME_AT + 8;

fn n_stored() -> usize {
    (0..N_VARS).filter(|&vr| stored(vr)).count()
}

fn serialized_len() -> usize {
    VALUES_AT + 8 * n_stored() + 1 + 4
}

/// The model's view of one live instance.
#[derive(Debug, Clone)]
struct Model {
    env: usize,
    logger: bool,
    mode: Mode,
    now: Snap,
    stop: Option<f64>,
    /// logEvents, logStatusWarning, logStatusError, logEnvelope.
    enabled: [bool; 4],
    states: BTreeMap<usize, Snap>,
}

/// The crate's model at the state `snap` holds (every value was accepted, so `set` succeeds).
fn crate_model(snap: &Snap) -> follower_model::model::Model {
    let mut m = follower_model::model::Model {
        time: snap.time,
        ..follower_model::model::Model::default()
    };
    for var in VARIABLES
        .iter()
        .filter(|v| v.causality != Causality::Output)
    {
        m.set(var.vr, snap.values[var.vr.raw() as usize])
            .expect("a stored value the FMU accepted");
    }
    m
}

/// Whether the law overflows at `snap` for Real output `vr` (its value is not finite): the one
/// case where reading a Real output is refused (the law is the oracle of overflow only).
fn overflows(snap: &Snap, vr: u32) -> bool {
    let v = follower_model::vars::Vr::from_raw(vr).expect("a value reference");
    follower_model::model::output(&crate_model(snap).outputs(), v).is_some_and(|x| !x.is_finite())
}

fn start_snap() -> Snap {
    let m = follower_model::model::Model::default();
    let mut values = [0.0; N_VARS as usize];
    for var in VARIABLES.iter() {
        if let Some(x) = m.get(var.vr) {
            values[var.vr.raw() as usize] = x;
        }
    }
    Snap { values, time: 0.0 }
}

/// A serialized state the sequence produced, with the state it holds.
struct Buffer {
    bytes: Vec<u8>,
    snap: Snap,
}

/// What the test expects of one call's log.
#[derive(Debug)]
enum Logs {
    /// Nothing may be logged (no live instance, or no logger).
    Nothing,
    /// Messages go to `env` only. For `status` OK: no error message. Otherwise, if `on` (its
    /// category enabled): at least one message of that status naming the function; if not `on`:
    /// none of that status.
    Status {
        env: usize,
        status: Status,
        on: bool,
    },
}

fn logs(m: &Model, status: Status) -> Logs {
    if !m.logger {
        return Logs::Nothing;
    }
    let on = match status {
        OK => false,
        ERROR => m.enabled[2],
        _ => m.enabled[1],
    };
    Logs::Status {
        env: m.env,
        status,
        on,
    }
}

struct Resources {
    _dir: tempfile::TempDir,
    uri: CString,
    missing: CString,
}

fn resources() -> Resources {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = follower_model::startfile::format(&follower_model::model::Model::default());
    std::fs::write(dir.path().join(follower_model::startfile::FILE_NAME), text)
        .expect("write start values");
    let uri = CString::new(format!("file://{}", dir.path().display())).expect("no NUL");
    let missing =
        CString::new(format!("file://{}/no-such-dir", dir.path().display())).expect("no NUL");
    Resources {
        _dir: dir,
        uri,
        missing,
    }
}

type Outcome = Result<(), String>;

macro_rules! expect {
    ($cond:expr, $($fmt:tt)*) => {
        if !$cond {
            return Err(format!($($fmt)*));
        }
    };
}

fn ptr<T>(v: &[T], null: bool) -> *const T {
    if null { std::ptr::null() } else { v.as_ptr() }
}

fn ptr_mut<T>(v: &mut [T], null: bool) -> *mut T {
    if null {
        std::ptr::null_mut()
    } else {
        v.as_mut_ptr()
    }
}

fn stored_vrs() -> Vec<u32> {
    (0..N_VARS).filter(|&vr| stored(vr)).collect()
}

/// A real as the model expects it read back (`==`, so also -0.0 equals 0.0; NaN is never stored).
fn same(a: f64, b: f64) -> bool {
    a == b
}

/// One sequence: the real handles and the model.
struct World<'a> {
    res: &'a Resources,
    foreign: Component,
    comps: Vec<Component>,
    handles: Vec<FmuState>,
    buffers: Vec<Buffer>,
    live: BTreeMap<usize, Model>,
    next_env: usize,
}

impl<'a> World<'a> {
    fn new(res: &'a Resources, foreign: Component) -> Self {
        World {
            res,
            foreign,
            comps: Vec::new(),
            handles: Vec::new(),
            buffers: Vec::new(),
            live: BTreeMap::new(),
            next_env: 1,
        }
    }

    fn comp(&self, c: Inst) -> Component {
        match c {
            Inst::Recent(i) if !self.comps.is_empty() => {
                self.comps[self.comps.len() - 1 - i % self.comps.len()]
            }
            Inst::Recent(_) | Inst::Null => std::ptr::null_mut(),
            Inst::Foreign => self.foreign,
        }
    }

    fn state(&self, s: StateRef) -> FmuState {
        let recent = |i: usize| self.handles[self.handles.len() - 1 - i % self.handles.len()];
        match s {
            StateRef::Recent(i) if !self.handles.is_empty() => recent(i),
            StateRef::Shifted(i) if !self.handles.is_empty() => recent(i).wrapping_byte_add(1),
            StateRef::Recent(_) | StateRef::Shifted(_) | StateRef::Null => std::ptr::null_mut(),
            StateRef::Foreign => self.foreign.wrapping_byte_add(64),
        }
    }

    /// The model's status for a call on `comp` allowed in `modes`: Error without a live instance
    /// or in another mode (the mode is kept), else what `body` predicts (it updates the model).
    fn check(
        &mut self,
        comp: Component,
        modes: &[Mode],
        body: impl FnOnce(&mut Model) -> Result<Status, String>,
    ) -> Result<(Status, Logs), String> {
        let Some(m) = self.live.get_mut(&comp.addr()) else {
            return Ok((ERROR, Logs::Nothing));
        };
        if !modes.contains(&m.mode) {
            return Ok((ERROR, logs(m, ERROR)));
        }
        let want = body(m)?;
        Ok((want, logs(m, want)))
    }

    /// Runs `call`, checks its status, values and log against the model.
    fn run(&mut self, call: &Call) -> Outcome {
        take_log();
        let (function, got, (want, expected)) = self.dispatch(call)?;
        let log = take_log();
        expect!(
            got == want,
            "{function} returned {got}, the model expects {want} (log: {log:?})"
        );
        match expected {
            Logs::Nothing => expect!(
                log.is_empty(),
                "{function} logged {log:?} with no instance or logger to log for"
            ),
            Logs::Status { env, status, on } => {
                let elsewhere: Vec<_> = log.iter().filter(|m| m.env != env).collect();
                expect!(
                    elsewhere.is_empty(),
                    "{function} logged to another environment: {elsewhere:?}"
                );
                if status == OK {
                    expect!(
                        log.iter().all(|m| m.status != ERROR),
                        "{function} returned fmi2OK but logged errors: {log:?}"
                    );
                } else if on {
                    expect!(
                        log.iter()
                            .any(|m| m.status == status && m.text.contains(function)),
                        "{function} returned {status} without a message naming it: {log:?}"
                    );
                } else {
                    expect!(
                        log.iter().all(|m| m.status != status),
                        "{function} logged {log:?} in a disabled category"
                    );
                }
            }
        }
        for m in &log {
            let declared = [
                "logEvents",
                "logStatusWarning",
                "logStatusError",
                "logEnvelope",
            ];
            expect!(
                declared.contains(&m.category.as_str()),
                "undeclared category in {m:?}"
            );
        }
        expect!(
            registry::live_count() == self.live.len(),
            "after {function}: {} live instances, the model has {}",
            registry::live_count(),
            self.live.len()
        );
        Ok(())
    }

    /// Frees every live instance; the registry must then be empty.
    fn finish(&mut self) -> Outcome {
        for addr in std::mem::take(&mut self.live).into_keys() {
            // SAFETY: addr is a live component of this sequence.
            unsafe { fmi2FreeInstance(std::ptr::with_exposed_provenance_mut(addr)) };
        }
        expect!(
            registry::live_count() == 0,
            "{} instances still live after freeing every instance of the sequence",
            registry::live_count()
        );
        Ok(())
    }

    /// Calls `fmi2Instantiate` with the arguments `a` describes, for the environment `env`.
    fn call_instantiate(&self, a: &InstantiateArgs, env: usize) -> Component {
        let name = CString::new(format!("fuzz{env}")).unwrap();
        let guid = CString::new(match a.guid {
            Guid::Wrong => "{00000000-0000-0000-0000-000000000000}".to_string(),
            _ => follower_model::description::guid(),
        })
        .unwrap();
        let not_file = c"http://localhost/resources";
        let resource = match a.resource {
            Resource::Good => self.res.uri.as_ptr(),
            Resource::Missing => self.res.missing.as_ptr(),
            Resource::NotFile => not_file.as_ptr(),
            Resource::Null => std::ptr::null(),
        };
        let callbacks = CallbackFunctions {
            logger: if a.functions == Functions::WithLogger {
                logger()
            } else {
                None
            },
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::without_provenance_mut(env),
        };
        // SAFETY: the strings are NUL-terminated or null, the callbacks struct lives for the call.
        unsafe {
            fmi2Instantiate(
                if a.named {
                    name.as_ptr()
                } else {
                    std::ptr::null()
                },
                a.fmu_type,
                if a.guid == Guid::Null {
                    std::ptr::null()
                } else {
                    guid.as_ptr()
                },
                resource,
                if a.functions == Functions::Null {
                    std::ptr::null()
                } else {
                    &callbacks
                },
                FALSE,
                Boolean::from(a.logging_on),
            )
        }
    }

    /// `fmi2Instantiate` and the model's prediction: a component for good arguments (recorded as
    /// a live instance in mode Instantiated), else null with an error message if there is a logger.
    fn instantiate(
        &mut self,
        a: &InstantiateArgs,
    ) -> Result<(&'static str, Status, (Status, Logs)), String> {
        let env = self.next_env;
        self.next_env += 1;
        let comp = self.call_instantiate(a, env);
        let got = if comp.is_null() { ERROR } else { OK };
        const F: &str = "fmi2Instantiate";
        if a.functions == Functions::Null {
            return Ok((F, got, (ERROR, Logs::Nothing)));
        }
        let good =
            a.named && a.fmu_type == 1 && a.guid == Guid::Good && a.resource == Resource::Good;
        let logger = a.functions == Functions::WithLogger;
        let logs = |status| {
            if logger {
                Logs::Status {
                    env,
                    status,
                    on: true,
                }
            } else {
                Logs::Nothing
            }
        };
        if !good {
            return Ok((F, got, (ERROR, logs(ERROR))));
        }
        if !comp.is_null() {
            expect!(
                !self.live.contains_key(&comp.addr()),
                "fmi2Instantiate returned a live component again"
            );
            self.comps.push(comp);
            self.live.insert(
                comp.addr(),
                Model {
                    env,
                    logger,
                    mode: Instantiated,
                    now: start_snap(),
                    stop: None,
                    enabled: [a.logging_on, true, true, a.logging_on],
                    states: BTreeMap::new(),
                },
            );
        }
        Ok((F, got, (OK, logs(OK))))
    }

    /// The bytes, a null-pointer size if the buffer pointer is null, and the state the FMU must
    /// decode from them (`None`: it must refuse them).
    fn corrupted(&self, i: usize, corrupt: Corrupt) -> (Vec<u8>, Option<usize>, Option<Snap>) {
        let Some(base) = (!self.buffers.is_empty())
            .then(|| &self.buffers[self.buffers.len() - 1 - i % self.buffers.len()])
        else {
            // Nothing serialized yet: a zeroed buffer, which has no magic.
            return (vec![0; serialized_len()], None, None);
        };
        let mut bytes = base.bytes.clone();
        let mut snap = Some(base.snap);
        let last = bytes.len() - 1;
        match corrupt {
            Corrupt::None => {}
            Corrupt::Magic(i) => (bytes[i], snap) = (bytes[i] ^ 0xff, None),
            Corrupt::Version => (bytes[8], snap) = (bytes[8] ^ 1, None),
            Corrupt::Guid(i) => (bytes[12 + i], snap) = (bytes[12 + i] ^ 1, None),
            Corrupt::Count => (bytes[50], snap) = (bytes[50] ^ 1, None),
            Corrupt::Flags(f) => {
                bytes[last] = f;
                if f > 1 {
                    snap = None;
                }
            }
            Corrupt::Value(k, x) => {
                let vrs = stored_vrs();
                let k = k % (vrs.len() + 1);
                let at = if k == 0 {
                    TIME_AT
                } else {
                    VALUES_AT + 8 * (k - 1)
                };
                bytes[at..at + 8].copy_from_slice(&x.to_le_bytes());
                snap = match (k, snap) {
                    (0, Some(mut s)) if x.is_finite() => {
                        s.time = x;
                        Some(s)
                    }
                    (k, Some(mut s))
                        if k > 0 && value_ok(VARIABLES[vrs[k - 1] as usize].name, x) =>
                    {
                        s.values[vrs[k - 1] as usize] = x;
                        Some(s)
                    }
                    _ => None,
                };
            }
            Corrupt::Truncate(n) => {
                bytes.truncate(n % bytes.len());
                snap = None;
            }
            Corrupt::Extend(n) => {
                bytes.extend(std::iter::repeat_n(0, n));
                snap = None;
            }
            Corrupt::NullPointer(n) => return (bytes, Some(n), None),
        }
        (bytes, None, snap)
    }
}

/// `fmi2GetFMUstate` / `fmi2DeSerializeFMUstate` store `snap` into the importer's variable:
/// in place if it held a live state of this instance (`before`), else into a new handle.
fn put_state(m: &mut Model, before: FmuState, after: FmuState, snap: Snap) -> Outcome {
    if !before.is_null() && m.states.contains_key(&before.addr()) {
        expect!(after == before, "a live state was not updated in place");
    } else {
        expect!(
            !after.is_null() && !m.states.contains_key(&after.addr()),
            "a new FMU state {after:?} is null or already live"
        );
    }
    m.states.insert(after.addr(), snap);
    Ok(())
}

/// The serialized form of docs/fmu.md's table holds `snap`.
fn check_layout(bytes: &[u8], snap: &Snap) -> Outcome {
    let f64_at = |at: usize| f64::from_le_bytes(bytes[at..at + 8].try_into().unwrap());
    expect!(&bytes[..8] == b"FFSTATE\0", "magic {:?}", &bytes[..8]);
    expect!(
        &bytes[12..50] == follower_model::description::guid().as_bytes(),
        "GUID in the state"
    );
    expect!(
        u32::from_le_bytes(bytes[50..54].try_into().unwrap()) as usize == n_stored(),
        "stored count"
    );
    expect!(same(f64_at(TIME_AT), snap.time), "time in the state");
    for (k, vr) in stored_vrs().into_iter().enumerate() {
        let x = f64_at(VALUES_AT + 8 * k);
        expect!(
            same(x, snap.values[vr as usize]),
            "value of vr {vr} in the state: {x}, want {}",
            snap.values[vr as usize]
        );
    }
    Ok(())
}

/// One sequence from a fresh model; every live instance is freed at the end, also on failure.
fn sequence(res: &Resources, foreign: Component, calls: &[Call]) -> Outcome {
    let mut world = World::new(res, foreign);
    let mut result = Ok(());
    for (i, call) in calls.iter().enumerate() {
        if let Err(why) = world.run(call) {
            result = Err(format!("call {i} ({call:?}): {why}"));
            break;
        }
    }
    let end = world.finish();
    result.and(end)
}

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    match std::env::var(name) {
        Ok(s) => s
            .parse()
            .unwrap_or_else(|_| panic!("{name} = `{s}` is not a number")),
        Err(_) => default,
    }
}

/// The number of sequences (`FMU_FUZZ_CASES`, default 10^4), the seed (`FMU_FUZZ_SEED`, default
/// fixed) and a runner drawing from it: shared by the FMI 2.0 and the FMI 3.0 test.
fn fuzz_runner() -> (u32, u64, TestRunner) {
    let cases: u32 = env_or("FMU_FUZZ_CASES", 10_000);
    let seed: u64 = match std::env::var("FMU_FUZZ_SEED") {
        // Decimal or 0x-prefixed hexadecimal (the Makefile's FUZZ_SEED is written in hex).
        Ok(s) => match s.strip_prefix("0x").or_else(|| s.strip_prefix("0X")) {
            Some(hex) => u64::from_str_radix(hex, 16),
            None => s.parse(),
        }
        .unwrap_or_else(|_| panic!("FMU_FUZZ_SEED = `{s}` is not a decimal or 0x-hex u64")),
        Err(_) => 0x0f0e_2d3c_4b5a_6978,
    };
    let mut seed_bytes = [0u8; 32];
    seed_bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let runner = TestRunner::new_with_rng(
        config,
        TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes),
    );
    (cases, seed, runner)
}

/// The FMI 2.0 and FMI 3.0 tests run one at a time: each checks the registry's count of live
/// instances against its own model.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|p| p.into_inner())
}

// The arms of World::dispatch (declared after `expect!`, which they use).
mod dispatch;

// The same test for FMI 3.0, with its own reference model of the FMI 3.0 state machine.
mod fmi3;

#[test]
fn random_call_sequences_follow_the_fmi_state_machine() {
    let _serial = serial();
    let (cases, seed, mut runner) = fuzz_runner();
    let res = resources();
    // Not an instance and not a state: never freed or written by the FMU.
    let mut block = vec![0x464f_524d_4154_494f_u64; 64];
    let foreign: Component = block.as_mut_ptr().cast();
    let started = std::time::Instant::now();
    let result = runner.run(&prop::collection::vec(call(), 1..=50), |calls| {
        sequence(&res, foreign, &calls).map_err(TestCaseError::fail)
    });
    eprintln!(
        "{cases} call sequences (seed {seed:#x}) in {:.1} s",
        started.elapsed().as_secs_f64()
    );
    match result {
        Ok(()) => {}
        Err(TestError::Fail(why, calls)) => panic!(
            "FMU_FUZZ_SEED={seed:#x}: minimal failing sequence ({} calls):\n{calls:#?}\n{why}",
            calls.len()
        ),
        Err(TestError::Abort(why)) => panic!("FMU_FUZZ_SEED={seed:#x}: aborted: {why}"),
    }
    assert!(
        block.iter().all(|&w| w == 0x464f_524d_4154_494f),
        "the foreign block was written"
    );
    assert_eq!(registry::live_count(), 0);
}
