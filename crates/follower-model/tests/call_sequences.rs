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
#[path = "../../formation-follower/src/lib.rs"]
mod formation_follower;

use follower_model::abi::registry;
use follower_model::abi::types::{
    Boolean, CallbackFunctions, Component, DISCARD, ERROR, FALSE, FmuState, Logger, OK, Status,
};
use follower_model::vars::{Causality, VARIABLES, VarType};
use formation_follower::exports::*;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestError, TestRng, TestRunner};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::ffi::{CStr, CString, c_char, c_int, c_void};

// ---------------------------------------------------------------------------------------------
// The captured log
// ---------------------------------------------------------------------------------------------

/// One logger call: the environment (the id of the instance's callbacks), status, category, text.
#[derive(Debug, Clone)]
struct Message {
    env: usize,
    status: Status,
    category: String,
    text: String,
}

thread_local! {
    static LOG: RefCell<Vec<Message>> = const { RefCell::new(Vec::new()) };
}

/// The logger with the fixed arguments the FMU always passes (see the module doc).
unsafe extern "C" fn capture(
    env: *mut c_void,
    _name: *const c_char,
    status: Status,
    category: *const c_char,
    _format: *const c_char,
    message: *const c_char,
) {
    let text = |p: *const c_char| {
        if p.is_null() {
            "<null>".to_string()
        } else {
            // SAFETY: the FMU passes NUL-terminated strings that live for the call.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    let m = Message {
        env: env as usize,
        status,
        category: text(category),
        text: text(message),
    };
    LOG.with(|l| l.borrow_mut().push(m));
}

type Fixed = unsafe extern "C" fn(
    *mut c_void,
    *const c_char,
    Status,
    *const c_char,
    *const c_char,
    *const c_char,
);

fn logger() -> Logger {
    // SAFETY: both are function pointers of the C ABI; the FMU calls the logger with exactly the
    // six arguments `capture` takes, which the targets in this file's `cfg` pass identically to
    // a variadic and a fixed-argument function (see the module doc).
    Some(unsafe {
        std::mem::transmute::<
            Fixed,
            unsafe extern "C" fn(
                *mut c_void,
                *const c_char,
                Status,
                *const c_char,
                *const c_char,
                ...
            ),
        >(capture)
    })
}

fn take_log() -> Vec<Message> {
    LOG.with(|l| std::mem::take(&mut *l.borrow_mut()))
}

// ---------------------------------------------------------------------------------------------
// The calls
// ---------------------------------------------------------------------------------------------

/// An instance argument: the i-th most recently instantiated component of this sequence (live,
/// or freed and so dangling), null, or a block of the test's own memory.
#[derive(Debug, Clone, Copy)]
enum Inst {
    Recent(usize),
    Null,
    Foreign,
}

/// An FMU state argument: the i-th most recent handle any instance returned in this sequence,
/// that handle plus one byte (a corrupted pointer), null, or the test's own memory.
#[derive(Debug, Clone, Copy)]
enum StateRef {
    Recent(usize),
    Shifted(usize),
    Null,
    Foreign,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Guid {
    Good,
    Wrong,
    Null,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Resource {
    Good,
    Missing,
    NotFile,
    Null,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Functions {
    WithLogger,
    NoLogger,
    Null,
}

#[derive(Debug, Clone)]
struct InstantiateArgs {
    named: bool,
    fmu_type: c_int,
    guid: Guid,
    resource: Resource,
    functions: Functions,
    logging_on: bool,
}

/// `fmi2Get/SetBoolean` (the one Boolean, `in_envelope`, is an output), `fmi2Get/SetString` (no variables).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Absent {
    GetBoolean,
    SetBoolean,
    GetString,
    SetString,
}

/// A corruption of a serialized state (offsets from docs/fmu.md's table).
#[derive(Debug, Clone, Copy)]
enum Corrupt {
    None,
    Magic(usize),
    Version,
    Guid(usize),
    Count,
    Flags(u8),
    /// Slot 0 is the time, slot k >= 1 the k-th stored value.
    Value(usize, f64),
    Truncate(usize),
    Extend(usize),
    /// A null buffer pointer with this size.
    NullPointer(usize),
}

/// The output pointer of `fmi2Get*Status`.
#[derive(Debug, Clone, Copy)]
enum StatusFn {
    Status,
    Real,
    Integer,
    Boolean,
    String,
}

#[derive(Debug, Clone)]
enum Call {
    GetTypesPlatform,
    GetVersion,
    SetDebugLogging {
        c: Inst,
        on: bool,
        /// `None`: a null array with this many categories.
        categories: Result<Vec<Option<&'static str>>, usize>,
    },
    Instantiate(InstantiateArgs),
    FreeInstance(Inst),
    SetupExperiment {
        c: Inst,
        start: f64,
        stop: Option<f64>,
    },
    EnterInitializationMode(Inst),
    ExitInitializationMode(Inst),
    Terminate(Inst),
    Reset(Inst),
    GetReal {
        c: Inst,
        vrs: Vec<u32>,
        null_vr: bool,
        null_value: bool,
    },
    SetReal {
        c: Inst,
        pairs: Vec<(u32, f64)>,
        null_vr: bool,
        null_value: bool,
    },
    GetInteger {
        c: Inst,
        vrs: Vec<u32>,
        null_vr: bool,
        null_value: bool,
    },
    SetInteger {
        c: Inst,
        pairs: Vec<(u32, i32)>,
        null_vr: bool,
        null_value: bool,
    },
    Absent {
        which: Absent,
        c: Inst,
        vrs: Vec<u32>,
        null_vr: bool,
        null_value: bool,
    },
    GetFmuState {
        c: Inst,
        /// `None`: a null `FMUstate*`; else the value the importer's variable holds.
        slot: Option<StateRef>,
    },
    SetFmuState {
        c: Inst,
        s: StateRef,
    },
    FreeFmuState {
        c: Inst,
        slot: Option<StateRef>,
    },
    SerializedSize {
        c: Inst,
        s: StateRef,
        null_size: bool,
    },
    Serialize {
        c: Inst,
        s: StateRef,
        /// Room given relative to the needed size; `None`: a null buffer (with enough room).
        room: Option<isize>,
    },
    Deserialize {
        c: Inst,
        buffer: usize,
        corrupt: Corrupt,
        slot: Option<StateRef>,
    },
    DirectionalDerivative {
        c: Inst,
        unknown: Vec<u32>,
        known: Vec<(u32, f64)>,
        null_unknown: bool,
    },
    SetRealInputDerivatives(Inst),
    GetRealOutputDerivatives(Inst),
    DoStep {
        c: Inst,
        /// Offset of the communication point from the FMU's time, in units of max(|t|, 1).
        offset: f64,
        h: f64,
    },
    CancelStep(Inst),
    GetStatus {
        c: Inst,
        which: StatusFn,
        kind: c_int,
        null_value: bool,
    },
}

// ---------------------------------------------------------------------------------------------
// Strategies
// ---------------------------------------------------------------------------------------------

fn inst() -> impl Strategy<Value = Inst> {
    prop_oneof![
        10 => Just(Inst::Recent(0)),
        4 => (1..4usize).prop_map(Inst::Recent),
        1 => Just(Inst::Null),
        1 => Just(Inst::Foreign),
    ]
}

fn state_ref() -> impl Strategy<Value = StateRef> {
    prop_oneof![
        8 => (0..4usize).prop_map(StateRef::Recent),
        1 => (0..4usize).prop_map(StateRef::Shifted),
        2 => Just(StateRef::Null),
        1 => Just(StateRef::Foreign),
    ]
}

/// Value references: every variable's, and unknown ones.
fn vr() -> impl Strategy<Value = u32> {
    prop_oneof![
        12 => 0..32u32,
        1 => prop::sample::select(vec![32u32, 33, 1000, u32::MAX]),
    ]
}

/// Reals: ordinary, zero, negative, huge, NaN and Inf.
fn real() -> impl Strategy<Value = f64> {
    prop::sample::select(vec![
        0.5,
        0.5,
        0.2,
        -1.0,
        0.0,
        1e6,
        1e300,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ])
}

fn step_size() -> impl Strategy<Value = f64> {
    prop::sample::select(vec![
        0.01,
        0.01,
        0.01,
        0.5,
        1e-300,
        0.0,
        -0.01,
        1e300,
        f64::MAX,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ])
}

fn offset() -> impl Strategy<Value = f64> {
    prop::sample::select(vec![
        0.0,
        0.0,
        0.0,
        0.0,
        1e-12,
        -1e-12,
        1e-6,
        -1.0,
        f64::NAN,
    ])
}

fn null_flag() -> impl Strategy<Value = bool> {
    prop::bool::weighted(0.05)
}

fn instantiate_args() -> impl Strategy<Value = InstantiateArgs> {
    (
        prop::bool::weighted(0.97),
        prop::sample::select(vec![1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 2]),
        prop::sample::select(
            vec![Guid::Good; 14]
                .into_iter()
                .chain([Guid::Wrong, Guid::Null])
                .collect::<Vec<_>>(),
        ),
        prop::sample::select(
            vec![Resource::Good; 14]
                .into_iter()
                .chain([Resource::Missing, Resource::NotFile, Resource::Null])
                .collect::<Vec<_>>(),
        ),
        prop::sample::select(
            vec![Functions::WithLogger; 10]
                .into_iter()
                .chain([Functions::NoLogger, Functions::Null])
                .collect::<Vec<_>>(),
        ),
        any::<bool>(),
    )
        .prop_map(
            |(named, fmu_type, guid, resource, functions, logging_on)| InstantiateArgs {
                named,
                fmu_type,
                guid,
                resource,
                functions,
                logging_on,
            },
        )
}

fn corrupt() -> impl Strategy<Value = Corrupt> {
    prop_oneof![
        6 => Just(Corrupt::None),
        1 => (0..8usize).prop_map(Corrupt::Magic),
        1 => Just(Corrupt::Version),
        1 => (0..38usize).prop_map(Corrupt::Guid),
        1 => Just(Corrupt::Count),
        1 => any::<u8>().prop_map(Corrupt::Flags),
        3 => ((0..24usize), real()).prop_map(|(k, x)| Corrupt::Value(k, x)),
        1 => (0..300usize).prop_map(Corrupt::Truncate),
        1 => (1..9usize).prop_map(Corrupt::Extend),
        1 => (0..3usize).prop_map(Corrupt::NullPointer),
    ]
}

fn categories() -> impl Strategy<Value = Result<Vec<Option<&'static str>>, usize>> {
    let name = prop_oneof![
        12 => prop::sample::select(vec!["logEvents", "logStatusWarning", "logStatusError", "logEnvelope"]).prop_map(Some),
        1 => Just(Some("logAll")),
        1 => Just(None),
    ];
    prop_oneof![
        12 => prop::collection::vec(name, 0..3).prop_map(Ok),
        1 => (1..3usize).prop_map(Err),
    ]
}

fn call() -> impl Strategy<Value = Call> {
    let vrs = || prop::collection::vec(vr(), 0..4);
    prop_oneof![
        1 => Just(Call::GetTypesPlatform),
        1 => Just(Call::GetVersion),
        2 => (inst(), any::<bool>(), categories())
            .prop_map(|(c, on, categories)| Call::SetDebugLogging { c, on, categories }),
        6 => instantiate_args().prop_map(Call::Instantiate),
        3 => inst().prop_map(Call::FreeInstance),
        2 => (inst(), prop::sample::select(vec![0.0, 0.0, 5.0, -3.0, 1e300, f64::NAN, f64::INFINITY]),
              prop::sample::select(vec![None, None, Some(10.0), Some(0.0), Some(-1.0), Some(f64::NAN)]))
            .prop_map(|(c, start, stop)| Call::SetupExperiment {
                c,
                start,
                stop: stop.map(|d| if start.is_finite() && d.is_finite() { start + d } else { d }),
            }),
        5 => inst().prop_map(Call::EnterInitializationMode),
        5 => inst().prop_map(Call::ExitInitializationMode),
        1 => inst().prop_map(Call::Terminate),
        1 => inst().prop_map(Call::Reset),
        6 => (inst(), vrs(), null_flag(), null_flag())
            .prop_map(|(c, vrs, null_vr, null_value)| Call::GetReal { c, vrs, null_vr, null_value }),
        6 => (inst(), prop::collection::vec((vr(), real()), 0..4), null_flag(), null_flag())
            .prop_map(|(c, pairs, null_vr, null_value)| Call::SetReal { c, pairs, null_vr, null_value }),
        2 => (inst(), vrs(), null_flag(), null_flag())
            .prop_map(|(c, vrs, null_vr, null_value)| Call::GetInteger { c, vrs, null_vr, null_value }),
        1 => (inst(), prop::collection::vec((vr(), any::<i32>()), 0..3), null_flag(), null_flag())
            .prop_map(|(c, pairs, null_vr, null_value)| Call::SetInteger { c, pairs, null_vr, null_value }),
        2 => (prop::sample::select(vec![Absent::GetBoolean, Absent::SetBoolean, Absent::GetString, Absent::SetString]),
              inst(), vrs(), null_flag(), null_flag())
            .prop_map(|(which, c, vrs, null_vr, null_value)| Call::Absent { which, c, vrs, null_vr, null_value }),
        4 => (inst(), prop::option::weighted(0.95, state_ref()))
            .prop_map(|(c, slot)| Call::GetFmuState { c, slot }),
        3 => (inst(), state_ref()).prop_map(|(c, s)| Call::SetFmuState { c, s }),
        3 => (inst(), prop::option::weighted(0.95, state_ref()))
            .prop_map(|(c, slot)| Call::FreeFmuState { c, slot }),
        1 => (inst(), state_ref(), null_flag())
            .prop_map(|(c, s, null_size)| Call::SerializedSize { c, s, null_size }),
        3 => (inst(), state_ref(), prop::option::weighted(0.95, prop::sample::select(vec![0isize, 0, 0, 5, -1, -100])))
            .prop_map(|(c, s, room)| Call::Serialize { c, s, room }),
        3 => (inst(), 0..4usize, corrupt(), prop::option::weighted(0.95, state_ref()))
            .prop_map(|(c, buffer, corrupt, slot)| Call::Deserialize { c, buffer, corrupt, slot }),
        2 => (inst(), vrs(), prop::collection::vec((vr(), real()), 0..4), null_flag())
            .prop_map(|(c, unknown, known, null_unknown)| Call::DirectionalDerivative { c, unknown, known, null_unknown }),
        1 => inst().prop_map(Call::SetRealInputDerivatives),
        1 => inst().prop_map(Call::GetRealOutputDerivatives),
        8 => (inst(), offset(), step_size()).prop_map(|(c, offset, h)| Call::DoStep { c, offset, h }),
        1 => inst().prop_map(Call::CancelStep),
        2 => (inst(),
              prop::sample::select(vec![StatusFn::Status, StatusFn::Real, StatusFn::Integer, StatusFn::Boolean, StatusFn::String]),
              prop::sample::select(vec![0, 1, 2, 3, 99]),
              null_flag())
            .prop_map(|(c, which, kind, null_value)| Call::GetStatus { c, which, kind, null_value }),
    ]
}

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
    std::fs::write(dir.path().join(follower_model::startfile::FILE_NAME), text).expect("write start values");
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

    // One arm per call variant (27, covering the 34 fmi2* functions), each self-contained: the
    // real call beside the model's prediction, sharing only `self` and the masks. Its length is the size of the API, not
    // entangled logic; one fn per arm would only repeat each variant's fields in a signature.
    fn dispatch(&mut self, call: &Call) -> Result<(&'static str, Status, (Status, Logs)), String> {
        use allowed::*;
        // SAFETY (every call below): each array argument points to as many elements as its
        // length argument says, or is null; out-pointers point to writable memory or are null;
        // instance and state arguments may be anything (that is what is tested).
        Ok(match call {
            Call::GetTypesPlatform => {
                // SAFETY: no arguments; a static C string is returned.
                let s = unsafe { CStr::from_ptr(fmi2GetTypesPlatform()) };
                expect!(s == c"default", "fmi2GetTypesPlatform = {s:?}");
                ("fmi2GetTypesPlatform", OK, (OK, Logs::Nothing))
            }
            Call::GetVersion => {
                // SAFETY: as above.
                let s = unsafe { CStr::from_ptr(fmi2GetVersion()) };
                expect!(s == c"2.0", "fmi2GetVersion = {s:?}");
                ("fmi2GetVersion", OK, (OK, Logs::Nothing))
            }
            Call::SetDebugLogging { c, on, categories } => {
                let comp = self.comp(*c);
                let names: Vec<Option<CString>> = match categories {
                    Ok(v) => v
                        .iter()
                        .map(|n| n.map(|n| CString::new(n).unwrap()))
                        .collect(),
                    Err(_) => Vec::new(),
                };
                let ptrs: Vec<*const c_char> = names
                    .iter()
                    .map(|n| n.as_ref().map_or(std::ptr::null(), |n| n.as_ptr()))
                    .collect();
                let (n, p) = match categories {
                    Ok(_) => (ptrs.len(), ptrs.as_ptr()),
                    Err(n) => (*n, std::ptr::null()),
                };
                // SAFETY: see above.
                let got = unsafe { fmi2SetDebugLogging(comp, Boolean::from(*on), n, p) };
                let expect = self.check(comp, ANY, |m| {
                    let Ok(names) = categories else {
                        return Ok(ERROR);
                    };
                    let declared = [
                        "logEvents",
                        "logStatusWarning",
                        "logStatusError",
                        "logEnvelope",
                    ];
                    let mut picked = Vec::new();
                    for name in names {
                        match name.and_then(|n| declared.iter().position(|&d| d == n)) {
                            Some(i) => picked.push(i),
                            None => return Ok(ERROR),
                        }
                    }
                    if picked.is_empty() {
                        m.enabled = [*on; 4];
                    }
                    for i in picked {
                        m.enabled[i] = *on;
                    }
                    Ok(OK)
                })?;
                ("fmi2SetDebugLogging", got, expect)
            }
            Call::Instantiate(a) => self.instantiate(a)?,
            Call::FreeInstance(c) => {
                let comp = self.comp(*c);
                // SAFETY: see above.
                unsafe { fmi2FreeInstance(comp) };
                self.live.remove(&comp.addr());
                ("fmi2FreeInstance", OK, (OK, Logs::Nothing))
            }
            Call::SetupExperiment { c, start, stop } => {
                let comp = self.comp(*c);
                let (defined, s) = (stop.is_some(), stop.unwrap_or(0.0));
                // SAFETY: see above.
                let got = unsafe {
                    fmi2SetupExperiment(comp, FALSE, 0.0, *start, Boolean::from(defined), s)
                };
                let expect = self.check(comp, SETUP, |m| {
                    if !start.is_finite() || stop.is_some_and(|s| !(s.is_finite() && s >= *start)) {
                        return Ok(ERROR);
                    }
                    m.now.time = *start;
                    m.stop = *stop;
                    Ok(OK)
                })?;
                ("fmi2SetupExperiment", got, expect)
            }
            Call::EnterInitializationMode(c) => {
                let comp = self.comp(*c);
                // SAFETY: see above.
                let got = unsafe { fmi2EnterInitializationMode(comp) };
                let expect = self.check(comp, SETUP, |m| {
                    m.mode = Initialization;
                    Ok(OK)
                })?;
                ("fmi2EnterInitializationMode", got, expect)
            }
            Call::ExitInitializationMode(c) => {
                let comp = self.comp(*c);
                // SAFETY: see above.
                let got = unsafe { fmi2ExitInitializationMode(comp) };
                let expect = self.check(comp, EXIT_INIT, |m| {
                    m.mode = StepComplete;
                    Ok(OK)
                })?;
                ("fmi2ExitInitializationMode", got, expect)
            }
            Call::Terminate(c) => {
                let comp = self.comp(*c);
                // SAFETY: see above.
                let got = unsafe { fmi2Terminate(comp) };
                let expect = self.check(comp, TERMINATE, |m| {
                    m.mode = Terminated;
                    Ok(OK)
                })?;
                ("fmi2Terminate", got, expect)
            }
            Call::Reset(c) => {
                let comp = self.comp(*c);
                // SAFETY: see above.
                let got = unsafe { fmi2Reset(comp) };
                let expect = self.check(comp, ANY, |m| {
                    m.mode = Instantiated;
                    m.now = start_snap();
                    m.stop = None;
                    Ok(OK)
                })?;
                ("fmi2Reset", got, expect)
            }
            Call::GetReal {
                c,
                vrs,
                null_vr,
                null_value,
            } => {
                let comp = self.comp(*c);
                let mut out = vec![f64::NAN; vrs.len()];
                // SAFETY: see above.
                let got = unsafe {
                    fmi2GetReal(
                        comp,
                        ptr(vrs, *null_vr),
                        vrs.len(),
                        ptr_mut(&mut out, *null_value),
                    )
                };
                let expect = self.check(comp, GET, |m| {
                    if !vrs.is_empty() && (*null_vr || *null_value) {
                        return Ok(ERROR);
                    }
                    if vrs
                        .iter()
                        .any(|&vr| variable(vr).is_none_or(|v| v.ty != VarType::Real))
                    {
                        return Ok(ERROR);
                    }
                    if vrs.iter().any(|&vr| !stored(vr) && overflows(&m.now, vr)) {
                        return Ok(ERROR);
                    }
                    if got == OK {
                        for (&vr, &x) in vrs.iter().zip(&out) {
                            if stored(vr) {
                                let want = m.now.values[vr as usize];
                                expect!(same(x, want), "fmi2GetReal vr {vr} = {x}, set {want}");
                            } else {
                                expect!(x.is_finite(), "fmi2GetReal output vr {vr} = {x}");
                            }
                        }
                    }
                    Ok(OK)
                })?;
                ("fmi2GetReal", got, expect)
            }
            Call::SetReal {
                c,
                pairs,
                null_vr,
                null_value,
            } => {
                let comp = self.comp(*c);
                let (vrs, xs): (Vec<u32>, Vec<f64>) = pairs.iter().copied().unzip();
                // SAFETY: see above.
                let got = unsafe {
                    fmi2SetReal(comp, ptr(&vrs, *null_vr), vrs.len(), ptr(&xs, *null_value))
                };
                let expect = self.check(comp, SET, |m| {
                    if !vrs.is_empty() && (*null_vr || *null_value) {
                        return Ok(ERROR);
                    }
                    for &(vr, x) in pairs {
                        let Some(v) = variable(vr) else {
                            return Ok(ERROR);
                        };
                        let fixed = v.causality == Causality::Parameter && m.mode == StepComplete;
                        if v.ty != VarType::Real
                            || v.causality == Causality::Output
                            || fixed
                            || !value_ok(v.name, x)
                        {
                            return Ok(ERROR);
                        }
                    }
                    for &(vr, x) in pairs {
                        m.now.values[vr as usize] = x;
                    }
                    Ok(OK)
                })?;
                ("fmi2SetReal", got, expect)
            }
            Call::GetInteger {
                c,
                vrs,
                null_vr,
                null_value,
            } => {
                let comp = self.comp(*c);
                let mut out = vec![-1; vrs.len()];
                // SAFETY: see above.
                let got = unsafe {
                    fmi2GetInteger(
                        comp,
                        ptr(vrs, *null_vr),
                        vrs.len(),
                        ptr_mut(&mut out, *null_value),
                    )
                };
                let expect = self.check(comp, GET, |_| {
                    if !vrs.is_empty() && (*null_vr || *null_value) {
                        return Ok(ERROR);
                    }
                    if vrs
                        .iter()
                        .any(|&vr| variable(vr).is_none_or(|v| v.ty != VarType::Integer))
                    {
                        return Ok(ERROR);
                    }
                    if got == OK {
                        for (&vr, &x) in vrs.iter().zip(&out) {
                            // limited: 4 bits; envelope_flags: the envelope's 6.
                            let n = if vr == follower_model::vars::Vr::Limited.raw() {
                                4
                            } else {
                                6
                            };
                            expect!(
                                (0..1 << n).contains(&x),
                                "vr {vr} = {x} is not a {n}-bit set"
                            );
                        }
                    }
                    Ok(OK)
                })?;
                ("fmi2GetInteger", got, expect)
            }
            Call::SetInteger {
                c,
                pairs,
                null_vr,
                null_value,
            } => {
                let comp = self.comp(*c);
                let (vrs, xs): (Vec<u32>, Vec<i32>) = pairs.iter().copied().unzip();
                // SAFETY: see above.
                let got = unsafe {
                    fmi2SetInteger(comp, ptr(&vrs, *null_vr), vrs.len(), ptr(&xs, *null_value))
                };
                // The only Integer variable is an output: every non-empty call is an error.
                let expect =
                    self.check(comp, SET, |_| Ok(if vrs.is_empty() { OK } else { ERROR }))?;
                ("fmi2SetInteger", got, expect)
            }
            Call::Absent {
                which,
                c,
                vrs,
                null_vr,
                null_value,
            } => {
                let comp = self.comp(*c);
                let n = vrs.len();
                let v = ptr(vrs, *null_vr);
                let mut bools = vec![0 as Boolean; n];
                let mut strs = vec![std::ptr::null::<c_char>(); n];
                // SAFETY: see above.
                let (function, got, modes) = unsafe {
                    match which {
                        Absent::GetBoolean => (
                            "fmi2GetBoolean",
                            fmi2GetBoolean(comp, v, n, ptr_mut(&mut bools, *null_value)),
                            GET,
                        ),
                        Absent::SetBoolean => (
                            "fmi2SetBoolean",
                            fmi2SetBoolean(comp, v, n, ptr(&bools, *null_value)),
                            SET,
                        ),
                        Absent::GetString => (
                            "fmi2GetString",
                            fmi2GetString(comp, v, n, ptr_mut(&mut strs, *null_value)),
                            GET,
                        ),
                        Absent::SetString => (
                            "fmi2SetString",
                            fmi2SetString(comp, v, n, ptr(&strs, *null_value)),
                            SET,
                        ),
                    }
                };
                // The one Boolean variable, in_envelope, is an output: it can be read, never set.
                let readable = *which == Absent::GetBoolean
                    && !*null_vr
                    && !*null_value
                    && vrs
                        .iter()
                        .all(|&vr| variable(vr).is_some_and(|v| v.ty == VarType::Boolean));
                let expect = self.check(comp, modes, |_| {
                    Ok(if n == 0 || readable { OK } else { ERROR })
                })?;
                (function, got, expect)
            }
            Call::GetFmuState { c, slot } => {
                let comp = self.comp(*c);
                let before = slot.map_or(std::ptr::null_mut(), |s| self.state(s));
                let mut var = before;
                let p: *mut FmuState = if slot.is_some() {
                    &mut var
                } else {
                    std::ptr::null_mut()
                };
                // SAFETY: see above.
                let got = unsafe { fmi2GetFMUstate(comp, p) };
                let expect = self.check(comp, ANY, |m| {
                    if slot.is_none() {
                        return Ok(ERROR);
                    }
                    put_state(m, before, var, m.now)?;
                    Ok(OK)
                })?;
                if got == OK {
                    self.handles.push(var);
                }
                ("fmi2GetFMUstate", got, expect)
            }
            Call::SetFmuState { c, s } => {
                let comp = self.comp(*c);
                let s = self.state(*s);
                // SAFETY: see above.
                let got = unsafe { fmi2SetFMUstate(comp, s) };
                let expect = self.check(comp, ANY, |m| match m.states.get(&s.addr()) {
                    Some(snap) if !s.is_null() => {
                        m.now = *snap;
                        Ok(OK)
                    }
                    _ => Ok(ERROR),
                })?;
                ("fmi2SetFMUstate", got, expect)
            }
            Call::FreeFmuState { c, slot } => {
                let comp = self.comp(*c);
                let before = slot.map_or(std::ptr::null_mut(), |s| self.state(s));
                let mut var = before;
                let p: *mut FmuState = if slot.is_some() {
                    &mut var
                } else {
                    std::ptr::null_mut()
                };
                // SAFETY: see above.
                let got = unsafe { fmi2FreeFMUstate(comp, p) };
                let expect = self.check(comp, ANY, |m| {
                    if slot.is_none() {
                        return Ok(ERROR);
                    }
                    if before.is_null() {
                        return Ok(OK);
                    }
                    if m.states.remove(&before.addr()).is_some() {
                        expect!(var.is_null(), "fmi2FreeFMUstate left *FMUstate = {var:?}");
                        Ok(OK)
                    } else {
                        expect!(
                            var == before,
                            "a rejected fmi2FreeFMUstate changed *FMUstate"
                        );
                        Ok(ERROR)
                    }
                })?;
                ("fmi2FreeFMUstate", got, expect)
            }
            Call::SerializedSize { c, s, null_size } => {
                let comp = self.comp(*c);
                let s = self.state(*s);
                let mut size = 0usize;
                let p: *mut usize = if *null_size {
                    std::ptr::null_mut()
                } else {
                    &mut size
                };
                // SAFETY: see above.
                let got = unsafe { fmi2SerializedFMUstateSize(comp, s, p) };
                let expect = self.check(comp, ANY, |m| {
                    if *null_size || s.is_null() || !m.states.contains_key(&s.addr()) {
                        return Ok(ERROR);
                    }
                    if got == OK {
                        expect!(size == serialized_len(), "serialized size {size}");
                    }
                    Ok(OK)
                })?;
                ("fmi2SerializedFMUstateSize", got, expect)
            }
            Call::Serialize { c, s, room } => {
                let comp = self.comp(*c);
                let s = self.state(*s);
                let need = serialized_len();
                let size = (need as isize + room.unwrap_or(0)).max(0) as usize;
                let mut buf = vec![0u8; size];
                let p = ptr_mut(&mut buf, room.is_none());
                // SAFETY: see above.
                let got = unsafe { fmi2SerializeFMUstate(comp, s, p, size) };
                let mut made = None;
                let expect = self.check(comp, ANY, |m| {
                    let Some(snap) = m.states.get(&s.addr()).filter(|_| !s.is_null()) else {
                        return Ok(ERROR);
                    };
                    if size < need || room.is_none() {
                        return Ok(ERROR);
                    }
                    if got == OK {
                        check_layout(&buf[..need], snap)?;
                        made = Some(*snap);
                    }
                    Ok(OK)
                })?;
                if let Some(snap) = made {
                    buf.truncate(need);
                    self.buffers.push(Buffer { bytes: buf, snap });
                }
                ("fmi2SerializeFMUstate", got, expect)
            }
            Call::Deserialize {
                c,
                buffer,
                corrupt,
                slot,
            } => {
                let comp = self.comp(*c);
                let (bytes, null, decoded) = self.corrupted(*buffer, *corrupt);
                let before = slot.map_or(std::ptr::null_mut(), |s| self.state(s));
                let mut var = before;
                let p: *mut FmuState = if slot.is_some() {
                    &mut var
                } else {
                    std::ptr::null_mut()
                };
                let (b, n) = match null {
                    Some(n) => (std::ptr::null(), n),
                    None => (bytes.as_ptr(), bytes.len()),
                };
                // SAFETY: see above.
                let got = unsafe { fmi2DeSerializeFMUstate(comp, b, n, p) };
                let expect = self.check(comp, ANY, |m| {
                    let Some(snap) = decoded.filter(|_| slot.is_some()) else {
                        return Ok(ERROR);
                    };
                    put_state(m, before, var, snap)?;
                    Ok(OK)
                })?;
                if got == OK {
                    self.handles.push(var);
                }
                ("fmi2DeSerializeFMUstate", got, expect)
            }
            Call::DirectionalDerivative {
                c,
                unknown,
                known,
                null_unknown,
            } => {
                let comp = self.comp(*c);
                let (kv, dv): (Vec<u32>, Vec<f64>) = known.iter().copied().unzip();
                let mut out = vec![f64::NAN; unknown.len()];
                // SAFETY: see above.
                let got = unsafe {
                    fmi2GetDirectionalDerivative(
                        comp,
                        ptr(unknown, *null_unknown),
                        unknown.len(),
                        kv.as_ptr(),
                        kv.len(),
                        dv.as_ptr(),
                        out.as_mut_ptr(),
                    )
                };
                let expect = self.check(comp, GET, |m| {
                    if !unknown.is_empty() && *null_unknown {
                        return Ok(ERROR);
                    }
                    let input =
                        |vr: u32| variable(vr).is_some_and(|v| v.causality == Causality::Input);
                    if known.iter().any(|&(vr, x)| !input(vr) || !x.is_finite()) {
                        return Ok(ERROR);
                    }
                    let real_output = |vr: u32| {
                        variable(vr).is_some_and(|v| {
                            v.causality == Causality::Output && v.ty == VarType::Real
                        })
                    };
                    if !unknown.iter().all(|&vr| real_output(vr)) {
                        return Ok(ERROR);
                    }
                    // Overflow of the law's Jacobian times the seed (the law as oracle).
                    let jac = crate_model(&m.now).jacobian();
                    let col = |vr: u32| {
                        follower_model::vars::INPUTS
                            .iter()
                            .position(|i| i.raw() == vr)
                            .expect("an input")
                    };
                    let overflow = unknown.iter().any(|&vr| {
                        let v = follower_model::vars::Vr::from_raw(vr).expect("an output");
                        let row = follower_model::model::jacobian_row(&jac, v).expect("a Real output");
                        let d: f64 = known.iter().map(|&(k, dv)| row[col(k)] * dv).sum();
                        !d.is_finite()
                    });
                    if overflow {
                        return Ok(ERROR);
                    }
                    if got == OK {
                        expect!(
                            out.iter().all(|x| x.is_finite()),
                            "directional derivative {out:?}"
                        );
                    }
                    Ok(OK)
                })?;
                ("fmi2GetDirectionalDerivative", got, expect)
            }
            Call::SetRealInputDerivatives(c) => {
                let comp = self.comp(*c);
                // SAFETY: see above (nvr = 0 with null arrays).
                let got = unsafe {
                    fmi2SetRealInputDerivatives(
                        comp,
                        std::ptr::null(),
                        0,
                        std::ptr::null(),
                        std::ptr::null(),
                    )
                };
                let expect = self.check(comp, SET, |_| Ok(ERROR))?;
                ("fmi2SetRealInputDerivatives", got, expect)
            }
            Call::GetRealOutputDerivatives(c) => {
                let comp = self.comp(*c);
                // SAFETY: see above (nvr = 0 with null arrays).
                let got = unsafe {
                    fmi2GetRealOutputDerivatives(
                        comp,
                        std::ptr::null(),
                        0,
                        std::ptr::null(),
                        std::ptr::null_mut(),
                    )
                };
                let expect = self.check(comp, OUTPUT_DERIVATIVES, |_| Ok(ERROR))?;
                ("fmi2GetRealOutputDerivatives", got, expect)
            }
            Call::DoStep { c, offset, h } => {
                let comp = self.comp(*c);
                let now = self.live.get(&comp.addr()).map_or(0.0, |m| m.now.time);
                let t = now + offset * now.abs().max(1.0);
                // SAFETY: see above.
                let got = unsafe { fmi2DoStep(comp, t, *h, FALSE) };
                let expect = self.check(comp, DO_STEP, |m| {
                    let tol = |t: f64| 1e-9 * t.abs().max(1.0);
                    let next = now + h;
                    let bad = !t.is_finite()
                        || !h.is_finite()
                        || *h <= 0.0
                        || (t - now).abs() > tol(now)
                        || m.stop.is_some_and(|s| next > s + tol(s))
                        || !next.is_finite();
                    if bad {
                        m.mode = Error;
                        return Ok(ERROR);
                    }
                    m.now.time = next;
                    Ok(OK)
                })?;
                ("fmi2DoStep", got, expect)
            }
            Call::CancelStep(c) => {
                let comp = self.comp(*c);
                // SAFETY: see above.
                let got = unsafe { fmi2CancelStep(comp) };
                let expect = self.check(comp, CANCEL_STEP, |_| Ok(OK))?;
                ("fmi2CancelStep", got, expect)
            }
            Call::GetStatus {
                c,
                which,
                kind,
                null_value,
            } => {
                let comp = self.comp(*c);
                let (mut st, mut re, mut int, mut b) = (-1 as Status, f64::NAN, -1 as c_int, -1);
                let mut s: *const c_char = std::ptr::null();
                let k = *kind;
                let nv = *null_value;
                fn out<T>(v: &mut T, null: bool) -> *mut T {
                    if null { std::ptr::null_mut() } else { v }
                }
                // SAFETY: see above.
                let (function, got) = unsafe {
                    match which {
                        StatusFn::Status => {
                            ("fmi2GetStatus", fmi2GetStatus(comp, k, out(&mut st, nv)))
                        }
                        StatusFn::Real => (
                            "fmi2GetRealStatus",
                            fmi2GetRealStatus(comp, k, out(&mut re, nv)),
                        ),
                        StatusFn::Integer => (
                            "fmi2GetIntegerStatus",
                            fmi2GetIntegerStatus(comp, k, out(&mut int, nv)),
                        ),
                        StatusFn::Boolean => (
                            "fmi2GetBooleanStatus",
                            fmi2GetBooleanStatus(comp, k, out(&mut b, nv)),
                        ),
                        StatusFn::String => (
                            "fmi2GetStringStatus",
                            fmi2GetStringStatus(comp, k, out(&mut s, nv)),
                        ),
                    }
                };
                let expect = self.check(comp, STATUS, |m| {
                    if nv {
                        return Ok(ERROR);
                    }
                    Ok(match which {
                        StatusFn::Real if k == 2 => {
                            expect!(
                                re == m.now.time,
                                "fmi2LastSuccessfulTime = {re}, time {}",
                                m.now.time
                            );
                            OK
                        }
                        StatusFn::Boolean if k == 3 => {
                            expect!(b == FALSE, "fmi2Terminated = {b}");
                            OK
                        }
                        _ => DISCARD,
                    })
                })?;
                (function, got, expect)
            }
        })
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

// The same test for FMI 3.0, with its own reference model of the FMI 3.0 state machine.
#[path = "call_sequences/fmi3.rs"]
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
