//! The randomized call-sequence test for FMI 3.0 (issue 21): sequences of 1 to 50 calls drawn
//! from the `fmi3*` exports with valid and invalid arguments (null, dangling and foreign instance
//! and state pointers, an `fmi2Component` from the FMI 2.0 exports of the same binary, wrong
//! instantiation tokens, NaN and Inf, unknown value references and wrong types, wrong `nValues`,
//! the K array and `time`, zero, negative and huge step sizes, steps off the FMU's clock, FMU
//! states got, set, freed and round-tripped through serialization in any order, derivatives,
//! unsupported functions), several instances interleaved. A reference model of the FMI 3.0
//! co-simulation state machine written here (the Reference FMUs' `MASK_fmi3*` restricted to
//! co-simulation without event mode, the rules of docs/fmu.md's FMI 3.0 section) predicts each
//! call's status and, for a live instance, what it reads back; a rejected call on a live
//! instance must log an error naming the function (when its category is on), a call on no live
//! instance must log nothing, and after the sequence every instance is freed (the registry is
//! empty again).

use super::formation_follower::exports::{fmi2FreeInstance, fmi2Instantiate};
use super::formation_follower::exports3::*;
use super::{fuzz_runner, serial};
use follower_model::abi::registry;
use follower_model::abi::types::{CallbackFunctions, Component, ERROR, FmuState, OK, Status};
use follower_model::vars::{Causality, K_FLAT, Rule, VARIABLES, VarType, Vr};
use proptest::prelude::*;
use proptest::test_runner::TestError;
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::ffi::{CStr, CString, c_char, c_void};

// ---------------------------------------------------------------------------------------------
// The captured log
// ---------------------------------------------------------------------------------------------

/// One log call: the environment (the instance's id), status, text.
#[derive(Debug, Clone)]
struct Message {
    env: usize,
    status: Status,
    text: String,
}

thread_local! {
    static LOG: RefCell<Vec<Message>> = const { RefCell::new(Vec::new()) };
}

unsafe extern "C" fn capture(
    env: *mut c_void,
    status: Status,
    _category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the FMU passes a NUL-terminated message that lives for the call.
    let text = unsafe { CStr::from_ptr(message) }
        .to_string_lossy()
        .into_owned();
    let env = env as usize;
    LOG.with(|l| l.borrow_mut().push(Message { env, status, text }));
}

fn take_log() -> Vec<Message> {
    LOG.with(|l| std::mem::take(&mut *l.borrow_mut()))
}

// ---------------------------------------------------------------------------------------------
// The calls
// ---------------------------------------------------------------------------------------------

/// An instance argument: the i-th most recent FMI 3.0 instance of this sequence (live or freed),
/// null, the test's own memory, or a live FMI 2.0 component of the same binary.
#[derive(Debug, Clone, Copy)]
enum Inst {
    Recent(usize),
    Null,
    Foreign,
    Fmi2,
}

/// An FMU state argument: the i-th most recent handle of this sequence, that plus one byte, null,
/// or the test's own memory.
#[derive(Debug, Clone, Copy)]
enum StateRef {
    Recent(usize),
    Shifted(usize),
    Null,
    Foreign,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Token {
    Good,
    Guid,
    Null,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Path {
    Good,
    Missing,
    Null,
}

/// Unsupported functions (one per feature) and a getter of a type without variables.
#[derive(Debug, Clone, Copy)]
enum Other {
    EnterEventMode,
    EnterStepMode,
    EnterConfigurationMode,
    SetTime,
    GetClock,
    GetOutputDerivatives,
    GetNumberOfVariableDependencies,
    GetBoolean { nvr: usize },
    SetString { nvr: usize },
}

#[derive(Debug, Clone)]
enum Call {
    Instantiate {
        token: Token,
        path: Path,
        event_mode: bool,
        logger: bool,
        logging_on: bool,
    },
    Free(Inst),
    SetDebugLogging {
        c: Inst,
        on: bool,
        categories: Vec<Option<&'static str>>,
    },
    EnterInit {
        c: Inst,
        start: f64,
        stop: Option<f64>,
    },
    ExitInit(Inst),
    Terminate(Inst),
    Reset(Inst),
    GetFloat64 {
        c: Inst,
        vrs: Vec<u32>,
        n_delta: isize,
        null_vr: bool,
        null_value: bool,
    },
    SetFloat64 {
        c: Inst,
        vrs: Vec<u32>,
        values: Vec<f64>,
        n_delta: isize,
        null_value: bool,
    },
    GetInt32 {
        c: Inst,
        vrs: Vec<u32>,
        n_delta: isize,
    },
    DoStep {
        c: Inst,
        offset: f64,
        h: f64,
        null_out: bool,
    },
    GetState {
        c: Inst,
        slot: Option<StateRef>,
    },
    SetState {
        c: Inst,
        s: StateRef,
    },
    FreeState {
        c: Inst,
        slot: Option<StateRef>,
    },
    RoundTrip {
        c: Inst,
        s: StateRef,
    },
    Derivative {
        c: Inst,
        adjoint: bool,
        unknowns: Vec<u32>,
        knowns: Vec<u32>,
        n_seed_delta: isize,
    },
    Other {
        c: Inst,
        which: Other,
    },
}

/// The value reference of `time` and of the array K.
const TIME: u32 = VARIABLES.len() as u32;
const K3: u32 = K_FLAT[0].raw();

fn inst() -> impl Strategy<Value = Inst> {
    prop_oneof![
        12 => Just(Inst::Recent(0)),
        4 => (1..4usize).prop_map(Inst::Recent),
        1 => Just(Inst::Null),
        1 => Just(Inst::Foreign),
        1 => Just(Inst::Fmi2),
    ]
}

fn state_ref() -> impl Strategy<Value = StateRef> {
    prop_oneof![
        8 => (0..4usize).prop_map(StateRef::Recent),
        1 => (0..4usize).prop_map(StateRef::Shifted),
        1 => Just(StateRef::Null),
        1 => Just(StateRef::Foreign),
    ]
}

/// Value references: the FMI 3.0 ones (K, the scalars, time), K's later elements (no FMI 3.0
/// value references) and beyond.
fn vr() -> impl Strategy<Value = u32> {
    prop_oneof![
        2 => Just(K3),
        6 => 8..TIME,
        1 => Just(TIME),
        1 => 1..8u32,
        1 => TIME + 1..TIME + 5,
    ]
}

fn real() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -3.0..3.0f64,
        1 => Just(0.0),
        1 => Just(-1e-300),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(1e300),
    ]
}

fn n_delta() -> impl Strategy<Value = isize> {
    prop_oneof![10 => Just(0isize), 1 => Just(-1isize), 1 => Just(1isize)]
}

fn other() -> impl Strategy<Value = Other> {
    prop_oneof![
        Just(Other::EnterEventMode),
        Just(Other::EnterStepMode),
        Just(Other::EnterConfigurationMode),
        Just(Other::SetTime),
        Just(Other::GetClock),
        Just(Other::GetOutputDerivatives),
        Just(Other::GetNumberOfVariableDependencies),
        (0..2usize).prop_map(|nvr| Other::GetBoolean { nvr }),
        (0..2usize).prop_map(|nvr| Other::SetString { nvr }),
    ]
}

fn call() -> impl Strategy<Value = Call> {
    let instantiate = (
        prop_oneof![8 => Just(Token::Good), 1 => Just(Token::Guid), 1 => Just(Token::Null)],
        prop_oneof![8 => Just(Path::Good), 1 => Just(Path::Missing), 1 => Just(Path::Null)],
        prop::bool::weighted(0.1),
        prop::bool::weighted(0.9),
        any::<bool>(),
    )
        .prop_map(
            |(token, path, event_mode, logger, logging_on)| Call::Instantiate {
                token,
                path,
                event_mode,
                logger,
                logging_on,
            },
        );
    let category = prop_oneof![
        4 => Just(Some("logEvents")),
        4 => Just(Some("logStatusError")),
        2 => Just(Some("logStatusWarning")),
        1 => Just(Some("logNothing")),
        1 => Just(None),
    ];
    prop_oneof![
        3 => instantiate,
        1 => inst().prop_map(Call::Free),
        1 => (inst(), any::<bool>(), prop::collection::vec(category, 0..3))
            .prop_map(|(c, on, categories)| Call::SetDebugLogging { c, on, categories }),
        3 => (inst(), prop_oneof![8 => -2.0..2.0f64, 1 => Just(f64::NAN)],
              prop::option::weighted(0.3, prop_oneof![8 => 0.0..5.0f64, 1 => Just(-10.0)]))
            .prop_map(|(c, start, stop)| Call::EnterInit { c, start, stop }),
        3 => inst().prop_map(Call::ExitInit),
        1 => inst().prop_map(Call::Terminate),
        1 => inst().prop_map(Call::Reset),
        6 => (inst(), prop::collection::vec(vr(), 0..4), n_delta(), prop::bool::weighted(0.05),
              prop::bool::weighted(0.05))
            .prop_map(|(c, vrs, n_delta, null_vr, null_value)| Call::GetFloat64 {
                c, vrs, n_delta, null_vr, null_value,
            }),
        6 => (inst(), prop::collection::vec(vr(), 0..3), prop::collection::vec(real(), 12),
              n_delta(), prop::bool::weighted(0.05))
            .prop_map(|(c, vrs, values, n_delta, null_value)| Call::SetFloat64 {
                c, vrs, values, n_delta, null_value,
            }),
        2 => (inst(), prop::collection::vec(prop_oneof![3 => Just(Vr::Limited.raw()), 1 => vr()], 0..3),
              n_delta())
            .prop_map(|(c, vrs, n_delta)| Call::GetInt32 { c, vrs, n_delta }),
        6 => (inst(),
              prop_oneof![8 => Just(0.0), 1 => Just(1e-12), 1 => Just(-1e-6), 1 => Just(f64::NAN)],
              prop_oneof![8 => 0.001..0.2f64, 1 => Just(0.0), 1 => Just(-0.1), 1 => Just(1e308),
                          1 => Just(f64::INFINITY), 1 => Just(3.0)],
              prop::bool::weighted(0.05))
            .prop_map(|(c, offset, h, null_out)| Call::DoStep { c, offset, h, null_out }),
        2 => (inst(), prop::option::weighted(0.9, state_ref()))
            .prop_map(|(c, slot)| Call::GetState { c, slot }),
        2 => (inst(), state_ref()).prop_map(|(c, s)| Call::SetState { c, s }),
        1 => (inst(), prop::option::weighted(0.9, state_ref()))
            .prop_map(|(c, slot)| Call::FreeState { c, slot }),
        1 => (inst(), state_ref()).prop_map(|(c, s)| Call::RoundTrip { c, s }),
        2 => (inst(), any::<bool>(),
              prop::collection::vec(prop_oneof![4 => 23..31u32, 1 => vr()], 0..3),
              prop::collection::vec(prop_oneof![4 => 17..23u32, 1 => vr()], 0..3), n_delta())
            .prop_map(|(c, adjoint, unknowns, knowns, n_seed_delta)| Call::Derivative {
                c, adjoint, unknowns, knowns, n_seed_delta,
            }),
        1 => (inst(), other()).prop_map(|(c, which)| Call::Other { c, which }),
    ]
}

// ---------------------------------------------------------------------------------------------
// The reference model
// ---------------------------------------------------------------------------------------------

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Instantiated,
    Init,
    Step,
    Terminated,
    Error,
}

use Mode::*;

/// The allowed-call masks of docs/fmu.md's FMI 3.0 section (the Reference FMUs' `MASK_fmi3*`
/// restricted to co-simulation without event mode, plus the state Error).
mod allowed {
    use super::Mode::{self, *};
    pub const ANY: &[Mode] = &[Instantiated, Init, Step, Terminated, Error];
    pub const ENTER_INIT: &[Mode] = &[Instantiated];
    pub const EXIT_INIT: &[Mode] = &[Init];
    pub const TERMINATE: &[Mode] = &[Step];
    pub const GET: &[Mode] = &[Init, Step, Terminated, Error];
    pub const SET: &[Mode] = &[Instantiated, Init, Step];
    pub const DERIVATIVES: &[Mode] = &[Init, Step, Terminated, Error];
    pub const DO_STEP: &[Mode] = &[Step];
}

/// Parameters and inputs by value reference (outputs unused), and the time.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Snap {
    values: [f64; VARIABLES.len()],
    time: f64,
}

fn start_snap() -> Snap {
    let m = follower_model::model::Model::default();
    let mut values = [0.0; VARIABLES.len()];
    for v in VARIABLES {
        values[v.vr.raw() as usize] = m.get(v.vr).unwrap_or(0.0);
    }
    Snap { values, time: 0.0 }
}

/// The crate's model holding `snap` (the law is the oracle of the outputs' values).
fn crate_model(snap: &Snap) -> follower_model::model::Model {
    let mut m = follower_model::model::Model {
        time: snap.time,
        ..follower_model::model::Model::default()
    };
    for v in VARIABLES
        .iter()
        .filter(|v| v.causality != Causality::Output)
    {
        m.set(v.vr, snap.values[v.vr.raw() as usize])
            .expect("an accepted value");
    }
    m
}

/// The FMI 3.0 variable `vr`: its type and the scalar value references of its values (`time`:
/// none); `None` for no FMI 3.0 value reference.
fn var3(vr: u32) -> Option<(VarType, Vec<u32>)> {
    if vr == TIME {
        return Some((VarType::Real, vec![]));
    }
    if vr == K3 {
        return Some((VarType::Real, K_FLAT.iter().map(|k| k.raw()).collect()));
    }
    if K_FLAT.iter().any(|k| k.raw() == vr) {
        return None;
    }
    VARIABLES.get(vr as usize).map(|v| (v.ty, vec![vr]))
}

/// The number of values of `vr` (time counts one).
fn n_values(vr: u32) -> usize {
    var3(vr).map_or(0, |(_, e)| e.len().max(1))
}

fn rule_ok(rule: Rule, x: f64) -> bool {
    x.is_finite()
        && match rule {
            Rule::Finite => true,
            Rule::NonNegative => x >= 0.0,
            Rule::Positive => x > 0.0,
        }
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

struct Resources {
    _dir: tempfile::TempDir,
    path: CString,
    missing: CString,
    uri: CString,
}

fn resources() -> Resources {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = follower_model::startfile::format(&follower_model::model::Model::default());
    std::fs::write(dir.path().join(follower_model::startfile::FILE_NAME), text).expect("start values");
    let d = dir.path().display();
    Resources {
        path: CString::new(format!("{d}/")).unwrap(),
        missing: CString::new(format!("{d}/no-such-dir/")).unwrap(),
        uri: CString::new(format!("file://{d}")).unwrap(),
        _dir: dir,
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

/// One sequence: the real handles and the model.
struct World<'a> {
    res: &'a Resources,
    foreign: Component,
    fmi2: Component,
    comps: Vec<Component>,
    handles: Vec<FmuState>,
    live: BTreeMap<usize, Model>,
    next_env: usize,
}

impl World<'_> {
    fn comp(&self, c: Inst) -> Component {
        match c {
            Inst::Recent(i) if !self.comps.is_empty() => {
                self.comps[self.comps.len() - 1 - i % self.comps.len()]
            }
            Inst::Recent(_) | Inst::Null => std::ptr::null_mut(),
            Inst::Foreign => self.foreign,
            Inst::Fmi2 => self.fmi2,
        }
    }

    fn state(&self, s: StateRef) -> FmuState {
        let pick = |i: usize| self.handles[self.handles.len() - 1 - i % self.handles.len()];
        match s {
            StateRef::Recent(i) if !self.handles.is_empty() => pick(i),
            StateRef::Shifted(i) if !self.handles.is_empty() => pick(i).wrapping_byte_add(1),
            StateRef::Recent(_) | StateRef::Shifted(_) | StateRef::Null => std::ptr::null_mut(),
            StateRef::Foreign => self.foreign,
        }
    }

    /// Checks the log of a call of `function` on `c` that returned `status`, when the model
    /// expected `want` (`None`: not a live instance, so no status to predict beyond fmi3Error
    /// and no message at all).
    fn check(&self, function: &str, c: Component, status: Status, want: Status) -> Outcome {
        let log = take_log();
        expect!(
            status == want,
            "{function}: status {status}, want {want}; log {log:?}"
        );
        let Some(m) = self.live.get(&c.addr()) else {
            expect!(
                log.is_empty(),
                "{function} on no live instance logged {log:?}"
            );
            return Ok(());
        };
        expect!(
            log.iter().all(|l| l.env == m.env),
            "{function}: foreign env in {log:?}"
        );
        let errors: Vec<&Message> = log.iter().filter(|l| l.status == ERROR).collect();
        if status == OK || !m.logger || !m.enabled[2] {
            expect!(
                errors.is_empty(),
                "{function}: unexpected errors {errors:?}"
            );
        } else {
            expect!(
                !errors.is_empty() && errors.iter().all(|l| l.text.starts_with(function)),
                "{function}: errors {errors:?} do not name it"
            );
        }
        Ok(())
    }

    /// The model of `c` if live and `function` allowed in its mode; the status to expect if not.
    fn allowed(&self, c: Component, modes: &[Mode]) -> Result<&Model, Status> {
        match self.live.get(&c.addr()) {
            Some(m) if modes.contains(&m.mode) => Ok(m),
            _ => Err(ERROR),
        }
    }

    fn run(&mut self, call: &Call) -> Outcome {
        match call {
            Call::Instantiate {
                token,
                path,
                event_mode,
                logger,
                logging_on,
            } => self.instantiate(*token, *path, *event_mode, *logger, *logging_on),
            Call::Free(i) => {
                let c = self.comp(*i);
                fmi3FreeInstance(c);
                let log = take_log();
                expect!(log.is_empty(), "fmi3FreeInstance logged {log:?}");
                self.live.remove(&c.addr());
                Ok(())
            }
            Call::SetDebugLogging { c, on, categories } => {
                let c = self.comp(*c);
                let names: Vec<CString> = categories
                    .iter()
                    .map(|n| CString::new(n.unwrap_or("")).unwrap())
                    .collect();
                let ptrs: Vec<*const c_char> = categories
                    .iter()
                    .zip(&names)
                    .map(|(n, s)| {
                        if n.is_some() {
                            s.as_ptr()
                        } else {
                            std::ptr::null()
                        }
                    })
                    .collect();
                // SAFETY: ptrs holds live strings or null; the instance is looked up.
                let status = unsafe { fmi3SetDebugLogging(c, *on, ptrs.len(), ptrs.as_ptr()) };
                let want = match self.allowed(c, allowed::ANY) {
                    Err(s) => s,
                    Ok(_) => {
                        let known = [
                            "logEvents",
                            "logStatusWarning",
                            "logStatusError",
                            "logEnvelope",
                        ];
                        if categories
                            .iter()
                            .all(|n| n.is_some_and(|n| known.contains(&n)))
                        {
                            OK
                        } else {
                            ERROR
                        }
                    }
                };
                self.check("fmi3SetDebugLogging", c, status, want)?;
                if want == OK {
                    let m = self.live.get_mut(&c.addr()).unwrap();
                    if categories.is_empty() {
                        m.enabled = [*on; 4];
                    }
                    for n in categories.iter().flatten() {
                        let i = [
                            "logEvents",
                            "logStatusWarning",
                            "logStatusError",
                            "logEnvelope",
                        ]
                        .iter()
                        .position(|k| k == n)
                        .unwrap();
                        m.enabled[i] = *on;
                    }
                }
                Ok(())
            }
            Call::EnterInit { c, start, stop } => {
                let c = self.comp(*c);
                let status = fmi3EnterInitializationMode(
                    c,
                    false,
                    0.0,
                    *start,
                    stop.is_some(),
                    stop.unwrap_or(0.0),
                );
                let want = match self.allowed(c, allowed::ENTER_INIT) {
                    Err(s) => s,
                    Ok(_) if !start.is_finite() => ERROR,
                    Ok(_) if stop.is_some_and(|s| s < *start) => ERROR,
                    Ok(_) => OK,
                };
                self.check("fmi3EnterInitializationMode", c, status, want)?;
                if want == OK {
                    let m = self.live.get_mut(&c.addr()).unwrap();
                    m.mode = Init;
                    m.now.time = *start;
                    m.stop = *stop;
                }
                Ok(())
            }
            Call::ExitInit(c) => {
                self.transition(*c, "fmi3ExitInitializationMode", allowed::EXIT_INIT, Step)
            }
            Call::Terminate(c) => {
                self.transition(*c, "fmi3Terminate", allowed::TERMINATE, Terminated)
            }
            Call::Reset(c) => self.transition(*c, "fmi3Reset", allowed::ANY, Instantiated),
            Call::GetFloat64 {
                c,
                vrs,
                n_delta,
                null_vr,
                null_value,
            } => self.get_float64(*c, vrs, *n_delta, *null_vr, *null_value),
            Call::SetFloat64 {
                c,
                vrs,
                values,
                n_delta,
                null_value,
            } => self.set_float64(*c, vrs, values, *n_delta, *null_value),
            Call::GetInt32 { c, vrs, n_delta } => self.get_int32(*c, vrs, *n_delta),
            Call::DoStep {
                c,
                offset,
                h,
                null_out,
            } => self.do_step(*c, *offset, *h, *null_out),
            Call::GetState { c, slot } => self.get_state(*c, *slot),
            Call::SetState { c, s } => {
                let c = self.comp(*c);
                let s = self.state(*s);
                let status = fmi3SetFMUState(c, s);
                let want = match self.allowed(c, allowed::ANY) {
                    Err(e) => e,
                    Ok(m) if m.states.contains_key(&s.addr()) => OK,
                    Ok(_) => ERROR,
                };
                self.check("fmi3SetFMUState", c, status, want)?;
                if want == OK {
                    let m = self.live.get_mut(&c.addr()).unwrap();
                    m.now = m.states[&s.addr()];
                }
                Ok(())
            }
            Call::FreeState { c, slot } => self.free_state(*c, *slot),
            Call::RoundTrip { c, s } => self.round_trip(*c, *s),
            Call::Derivative {
                c,
                adjoint,
                unknowns,
                knowns,
                n_seed_delta,
            } => self.derivative(*c, *adjoint, unknowns, knowns, *n_seed_delta),
            Call::Other { c, which } => self.other(*c, *which),
        }
    }

    fn instantiate(
        &mut self,
        token: Token,
        path: Path,
        event_mode: bool,
        logger: bool,
        logging_on: bool,
    ) -> Outcome {
        let env = self.next_env;
        self.next_env += 1;
        let tok = CString::new(match token {
            Token::Good => follower_model::description::instantiation_token(),
            _ => follower_model::description::guid(),
        })
        .unwrap();
        let tok_ptr = if token == Token::Null {
            std::ptr::null()
        } else {
            tok.as_ptr()
        };
        let path_ptr = match path {
            Path::Good => self.res.path.as_ptr(),
            Path::Missing => self.res.missing.as_ptr(),
            Path::Null => std::ptr::null(),
        };
        // SAFETY: the strings are live or null; the callback is `capture`.
        let c = unsafe {
            fmi3InstantiateCoSimulation(
                c"seq".as_ptr(),
                tok_ptr,
                path_ptr,
                false,
                logging_on,
                event_mode,
                false,
                std::ptr::null(),
                0,
                env as *mut c_void,
                if logger { Some(capture) } else { None },
                None,
            )
        };
        let log = take_log();
        let ok = token == Token::Good && path == Path::Good && !event_mode;
        expect!(
            c.is_null() != ok,
            "instantiate returned {c:?}, want success {ok}; {log:?}"
        );
        expect!(log.iter().all(|l| l.env == env), "foreign env in {log:?}");
        if !ok {
            let errors = log.iter().filter(|l| l.status == ERROR).count();
            expect!(errors == usize::from(logger), "instantiate errors {log:?}");
            return Ok(());
        }
        expect!(
            !self.live.contains_key(&c.addr()),
            "a live address handed out twice"
        );
        self.comps.push(c);
        self.live.insert(
            c.addr(),
            Model {
                env,
                logger,
                mode: Instantiated,
                now: start_snap(),
                stop: None,
                enabled: [logging_on, true, true, logging_on],
                states: BTreeMap::new(),
            },
        );
        Ok(())
    }

    fn transition(&mut self, c: Inst, function: &str, modes: &[Mode], to: Mode) -> Outcome {
        let c = self.comp(c);
        let status = match function {
            "fmi3ExitInitializationMode" => fmi3ExitInitializationMode(c),
            "fmi3Terminate" => fmi3Terminate(c),
            _ => fmi3Reset(c),
        };
        let want = self.allowed(c, modes).map_or_else(|e| e, |_| OK);
        self.check(function, c, status, want)?;
        if want == OK {
            let m = self.live.get_mut(&c.addr()).unwrap();
            m.mode = to;
            if to == Instantiated {
                m.now = start_snap();
                m.stop = None;
            }
        }
        Ok(())
    }

    /// What `vrs` read in `m` (Float64), or `None` if a read is refused (an output that
    /// overflows).
    fn read(m: &Model, vrs: &[u32]) -> Option<Vec<f64>> {
        let model = crate_model(&m.now);
        let out = model.outputs();
        let mut values = Vec::new();
        for &vr in vrs {
            let (_, elements) = var3(vr)?;
            if vr == TIME {
                values.push(m.now.time);
            }
            for e in elements {
                let v = Vr::from_raw(e)?;
                let x = match model.get(v) {
                    Some(x) => x,
                    None => follower_model::model::output(&out, v)?,
                };
                if !x.is_finite() {
                    return None;
                }
                values.push(x);
            }
        }
        Some(values)
    }

    fn get_float64(
        &mut self,
        c: Inst,
        vrs: &[u32],
        n_delta: isize,
        null_vr: bool,
        null_value: bool,
    ) -> Outcome {
        let c = self.comp(c);
        let total: usize = vrs.iter().map(|&v| n_values(v)).sum();
        let n = total.saturating_add_signed(n_delta);
        let mut buf = vec![f64::NAN; n.max(1)];
        let vr_ptr = if null_vr {
            std::ptr::null()
        } else {
            vrs.as_ptr()
        };
        let val_ptr = if null_value {
            std::ptr::null_mut()
        } else {
            buf.as_mut_ptr()
        };
        // SAFETY: vrs and buf hold at least vrs.len() and n elements (or are null).
        let status = unsafe { fmi3GetFloat64(c, vr_ptr, vrs.len(), val_ptr, n) };
        let mut expected = None;
        let want = match self.allowed(c, allowed::GET) {
            Err(e) => e,
            Ok(_) if null_vr && !vrs.is_empty() => ERROR,
            Ok(_) if null_value && n > 0 => ERROR,
            Ok(_)
                if vrs
                    .iter()
                    .any(|&v| var3(v).is_none_or(|(t, _)| t != VarType::Real)) =>
            {
                ERROR
            }
            Ok(_) if n != total => ERROR,
            Ok(m) => match Self::read(m, vrs) {
                Some(v) => {
                    expected = Some(v);
                    OK
                }
                None => ERROR,
            },
        };
        self.check("fmi3GetFloat64", c, status, want)?;
        if let Some(v) = expected {
            expect!(
                buf[..n] == v[..],
                "fmi3GetFloat64({vrs:?}) = {:?}, want {v:?}",
                &buf[..n]
            );
        }
        Ok(())
    }

    fn set_float64(
        &mut self,
        c: Inst,
        vrs: &[u32],
        values: &[f64],
        n_delta: isize,
        null_value: bool,
    ) -> Outcome {
        let c = self.comp(c);
        let total: usize = vrs.iter().map(|&v| n_values(v)).sum();
        let n = total.saturating_add_signed(n_delta).min(values.len());
        let val_ptr = if null_value {
            std::ptr::null()
        } else {
            values.as_ptr()
        };
        // SAFETY: vrs and values hold vrs.len() and at least n elements (or are null).
        let status = unsafe { fmi3SetFloat64(c, vrs.as_ptr(), vrs.len(), val_ptr, n) };
        let mut store = Vec::new();
        let want = match self.allowed(c, allowed::SET) {
            Err(e) => e,
            Ok(_)
                if vrs
                    .iter()
                    .any(|&v| var3(v).is_none_or(|(t, _)| t != VarType::Real)) =>
            {
                ERROR
            }
            Ok(_) if n != total => ERROR,
            Ok(m) => {
                let mut at = 0;
                let mut ok = true;
                for &v in vrs {
                    let (_, elements) = var3(v).unwrap();
                    if v == TIME {
                        ok = false;
                        break;
                    }
                    for e in elements {
                        let var = &VARIABLES[e as usize];
                        let fixed_after_init =
                            var.causality == Causality::Parameter && m.mode == Step;
                        if var.causality == Causality::Output || fixed_after_init {
                            ok = false;
                        }
                        let null = null_value && n > 0;
                        if null || (ok && !rule_ok(var.rule, values[at])) {
                            ok = false;
                        }
                        store.push((e, values.get(at).copied().unwrap_or(0.0)));
                        at += 1;
                    }
                }
                if ok { OK } else { ERROR }
            }
        };
        self.check("fmi3SetFloat64", c, status, want)?;
        if want == OK {
            let m = self.live.get_mut(&c.addr()).unwrap();
            for (e, x) in store {
                m.now.values[e as usize] = x;
            }
        }
        Ok(())
    }

    fn get_int32(&mut self, c: Inst, vrs: &[u32], n_delta: isize) -> Outcome {
        let c = self.comp(c);
        let total: usize = vrs.iter().map(|&v| n_values(v)).sum();
        let n = total.saturating_add_signed(n_delta);
        let mut buf = vec![-1i32; n.max(1)];
        // SAFETY: vrs and buf hold vrs.len() and at least n elements.
        let status = unsafe { fmi3GetInt32(c, vrs.as_ptr(), vrs.len(), buf.as_mut_ptr(), n) };
        let mut expected = None;
        let want = match self.allowed(c, allowed::GET) {
            Err(e) => e,
            Ok(_)
                if vrs
                    .iter()
                    .any(|&v| var3(v).is_none_or(|(t, _)| t != VarType::Integer)) =>
            {
                ERROR
            }
            Ok(_) if n != total => ERROR,
            Ok(m) => {
                // `limited` is the law's; `envelope_flags` the monitor's (not modelled here:
                // only its range is checked; tests/fmi3.rs checks its bits).
                let bits = crate_model(&m.now).outputs().active.bits();
                let want = |&v: &u32| (v == Vr::Limited.raw()).then_some(bits);
                expected = Some(vrs.iter().map(want).collect::<Vec<_>>());
                OK
            }
        };
        self.check("fmi3GetInt32", c, status, want)?;
        if let Some(v) = expected {
            for (got, want) in buf[..n].iter().zip(&v) {
                match want {
                    Some(w) => expect!(got == w, "fmi3GetInt32 = {:?}, want {v:?}", &buf[..n]),
                    None => expect!(
                        (0..64).contains(got),
                        "envelope_flags = {got} is not a 6-bit set"
                    ),
                }
            }
        }
        Ok(())
    }

    fn do_step(&mut self, c: Inst, offset: f64, h: f64, null_out: bool) -> Outcome {
        let c = self.comp(c);
        let now = self.live.get(&c.addr()).map_or(0.0, |m| m.now.time);
        let t = now + offset * now.abs().max(1.0);
        let (mut ev, mut term, mut early, mut last) = (true, true, true, f64::NAN);
        let ev_ptr: *mut bool = if null_out {
            std::ptr::null_mut()
        } else {
            &mut ev
        };
        // SAFETY: the out-pointers are writable or null; the instance is looked up.
        let status = unsafe { fmi3DoStep(c, t, h, true, ev_ptr, &mut term, &mut early, &mut last) };
        let mut fails = false;
        let want = match self.allowed(c, allowed::DO_STEP) {
            Err(e) => e,
            Ok(_) if null_out => ERROR,
            Ok(m) => {
                let on_clock = (t - now).abs() <= 1e-9 * now.abs().max(1.0);
                let past_stop = m
                    .stop
                    .is_some_and(|s| now + h > s + 1e-9 * s.abs().max(1.0));
                if !t.is_finite()
                    || !h.is_finite()
                    || h <= 0.0
                    || !on_clock
                    || past_stop
                    || !(now + h).is_finite()
                {
                    fails = true;
                    ERROR
                } else {
                    OK
                }
            }
        };
        self.check("fmi3DoStep", c, status, want)?;
        if let Some(m) = self.live.get_mut(&c.addr())
            && allowed::DO_STEP.contains(&m.mode)
            && !null_out
        {
            if want == OK {
                m.now.time = now + h;
            }
            if fails {
                m.mode = Error;
            }
            expect!(
                !ev && !term && !early,
                "fmi3DoStep flags {ev} {term} {early}"
            );
            expect!(
                last == m.now.time,
                "lastSuccessfulTime {last}, FMU time {}",
                m.now.time
            );
        }
        Ok(())
    }

    fn get_state(&mut self, c: Inst, slot: Option<StateRef>) -> Outcome {
        let c = self.comp(c);
        let mut handle = slot.map_or(std::ptr::null_mut(), |s| self.state(s));
        let before = handle;
        let p: *mut FmuState = if slot.is_some() {
            &mut handle
        } else {
            std::ptr::null_mut()
        };
        // SAFETY: p is a writable handle or null; the instance is looked up.
        let status = unsafe { fmi3GetFMUState(c, p) };
        let want = match self.allowed(c, allowed::ANY) {
            Err(e) => e,
            Ok(_) if slot.is_none() => ERROR,
            Ok(_) => OK,
        };
        self.check("fmi3GetFMUState", c, status, want)?;
        if want == OK {
            let m = self.live.get_mut(&c.addr()).unwrap();
            if m.states.contains_key(&before.addr()) {
                expect!(
                    handle == before,
                    "a live state was not overwritten in place"
                );
            } else {
                // A new state (its address may be that of a freed one).
                expect!(
                    !handle.is_null() && !m.states.contains_key(&handle.addr()),
                    "no new state handle"
                );
            }
            m.states.insert(handle.addr(), m.now);
            self.handles.push(handle);
        }
        Ok(())
    }

    fn free_state(&mut self, c: Inst, slot: Option<StateRef>) -> Outcome {
        let c = self.comp(c);
        let mut handle = slot.map_or(std::ptr::null_mut(), |s| self.state(s));
        let before = handle;
        let p: *mut FmuState = if slot.is_some() {
            &mut handle
        } else {
            std::ptr::null_mut()
        };
        // SAFETY: p is a writable handle or null; the instance is looked up.
        let status = unsafe { fmi3FreeFMUState(c, p) };
        let want = match self.allowed(c, allowed::ANY) {
            Err(e) => e,
            Ok(_) if slot.is_none() => ERROR,
            Ok(_) if before.is_null() => OK,
            Ok(m) if m.states.contains_key(&before.addr()) => OK,
            Ok(_) => ERROR,
        };
        self.check("fmi3FreeFMUState", c, status, want)?;
        if want == OK && !before.is_null() {
            self.live
                .get_mut(&c.addr())
                .unwrap()
                .states
                .remove(&before.addr());
            expect!(handle.is_null(), "the freed handle was not set to null");
        }
        Ok(())
    }

    fn round_trip(&mut self, c: Inst, s: StateRef) -> Outcome {
        let c = self.comp(c);
        let s = self.state(s);
        let mut size = 0usize;
        // SAFETY: size is writable; the instance and state are looked up.
        let status = unsafe { fmi3SerializedFMUStateSize(c, s, &mut size) };
        let want = match self.allowed(c, allowed::ANY) {
            Err(e) => e,
            Ok(m) if m.states.contains_key(&s.addr()) => OK,
            Ok(_) => ERROR,
        };
        self.check("fmi3SerializedFMUStateSize", c, status, want)?;
        if want != OK {
            return Ok(());
        }
        let mut bytes = vec![0u8; size];
        // SAFETY: bytes holds size writable bytes.
        let status = unsafe { fmi3SerializeFMUState(c, s, bytes.as_mut_ptr(), size) };
        self.check("fmi3SerializeFMUState", c, status, OK)?;
        let mut fresh: FmuState = std::ptr::null_mut();
        // SAFETY: bytes holds size bytes; fresh is a writable handle.
        let status = unsafe { fmi3DeserializeFMUState(c, bytes.as_ptr(), size, &mut fresh) };
        self.check("fmi3DeserializeFMUState", c, status, OK)?;
        let m = self.live.get_mut(&c.addr()).unwrap();
        let snap = m.states[&s.addr()];
        expect!(
            !fresh.is_null() && !m.states.contains_key(&fresh.addr()),
            "no new handle"
        );
        m.states.insert(fresh.addr(), snap);
        self.handles.push(fresh);
        Ok(())
    }

    fn derivative(
        &mut self,
        c: Inst,
        adjoint: bool,
        unknowns: &[u32],
        knowns: &[u32],
        n_seed_delta: isize,
    ) -> Outcome {
        let c = self.comp(c);
        let is = |vr: u32, causality: Causality| {
            vr != TIME
                && var3(vr).is_some()
                && VARIABLES
                    .get(vr as usize)
                    .is_some_and(|v| v.causality == causality && v.ty == VarType::Real)
        };
        let (n_seed, n_sens) = if adjoint {
            (unknowns.len(), knowns.len())
        } else {
            (knowns.len(), unknowns.len())
        };
        let n_seed_given = n_seed.saturating_add_signed(n_seed_delta);
        let seed = vec![0.5; n_seed_given.max(1)];
        let mut sens = vec![f64::NAN; n_sens.max(1)];
        let f = if adjoint {
            fmi3GetAdjointDerivative
        } else {
            fmi3GetDirectionalDerivative
        };
        // SAFETY: every array holds at least its stated number of elements.
        let status = unsafe {
            f(
                c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                n_seed_given,
                sens.as_mut_ptr(),
                n_sens,
            )
        };
        let want = match self.allowed(c, allowed::DERIVATIVES) {
            Err(e) => e,
            Ok(_) if !knowns.iter().all(|&k| is(k, Causality::Input)) => ERROR,
            Ok(_) if !unknowns.iter().all(|&u| is(u, Causality::Output)) => ERROR,
            Ok(_) if n_seed_given != n_seed => ERROR,
            // The sums the FMU forms from the law's Jacobian, finite or refused.
            Ok(m) => {
                let jac = crate_model(&m.now).jacobian();
                let col = |k: u32| follower_model::vars::INPUTS.iter().position(|i| i.raw() == k).unwrap();
                let row =
                    |u: u32| *follower_model::model::jacobian_row(&jac, Vr::from_raw(u).unwrap()).unwrap();
                let finite = if adjoint {
                    knowns.iter().all(|&k| {
                        let column: Vec<f64> =
                            unknowns.iter().map(|&u| row(u)[col(k)] * 1.0).collect();
                        column.iter().all(|x| x.is_finite())
                            && column.iter().map(|d| d * 0.5).sum::<f64>().is_finite()
                    })
                } else {
                    unknowns.iter().all(|&u| {
                        knowns
                            .iter()
                            .map(|&k| row(u)[col(k)] * 0.5)
                            .sum::<f64>()
                            .is_finite()
                    })
                };
                if finite { OK } else { ERROR }
            }
        };
        let name = if adjoint {
            "fmi3GetAdjointDerivative"
        } else {
            "fmi3GetDirectionalDerivative"
        };
        self.check(name, c, status, want)
    }

    fn other(&mut self, c: Inst, which: Other) -> Outcome {
        let c = self.comp(c);
        let vr = [Vr::A.raw()];
        let mut b = [false];
        let s = [std::ptr::null::<c_char>()];
        let (name, status, want) = match which {
            Other::EnterEventMode => ("fmi3EnterEventMode", fmi3EnterEventMode(c), ERROR),
            Other::EnterStepMode => ("fmi3EnterStepMode", fmi3EnterStepMode(c), ERROR),
            Other::EnterConfigurationMode => (
                "fmi3EnterConfigurationMode",
                fmi3EnterConfigurationMode(c),
                ERROR,
            ),
            Other::SetTime => ("fmi3SetTime", fmi3SetTime(c, 1.0), ERROR),
            Other::GetClock => (
                "fmi3GetClock",
                fmi3GetClock(c, vr.as_ptr(), 1, b.as_mut_ptr()),
                ERROR,
            ),
            Other::GetOutputDerivatives => (
                "fmi3GetOutputDerivatives",
                fmi3GetOutputDerivatives(c, vr.as_ptr(), 1, [1].as_ptr(), [0.0].as_mut_ptr(), 1),
                ERROR,
            ),
            Other::GetNumberOfVariableDependencies => (
                "fmi3GetNumberOfVariableDependencies",
                fmi3GetNumberOfVariableDependencies(c, 0, &mut 0),
                ERROR,
            ),
            Other::GetBoolean { nvr } => {
                // SAFETY: vr and b hold nvr <= 1 elements.
                let st = unsafe { fmi3GetBoolean(c, vr.as_ptr(), nvr, b.as_mut_ptr(), nvr) };
                let w = self
                    .allowed(c, allowed::GET)
                    .map_or(ERROR, |_| if nvr == 0 { OK } else { ERROR });
                ("fmi3GetBoolean", st, w)
            }
            Other::SetString { nvr } => {
                // SAFETY: vr and s hold nvr <= 1 elements.
                let st = unsafe { fmi3SetString(c, vr.as_ptr(), nvr, s.as_ptr(), nvr) };
                let w = self
                    .allowed(c, allowed::SET)
                    .map_or(ERROR, |_| if nvr == 0 { OK } else { ERROR });
                ("fmi3SetString", st, w)
            }
        };
        self.check(name, c, status, want)
    }

    /// Frees every live instance; the registry holds only the FMI 2.0 component, then nothing.
    fn finish(&mut self) -> Outcome {
        for &c in &self.comps {
            fmi3FreeInstance(c);
        }
        self.live.clear();
        take_log();
        let live = registry::live_count();
        // SAFETY: the FMI 2.0 component is live and freed once.
        unsafe { fmi2FreeInstance(self.fmi2) };
        expect!(
            live == 1,
            "{live} instances live after freeing all but the FMI 2.0 one"
        );
        expect!(registry::live_count() == 0, "the registry is not empty");
        Ok(())
    }
}

fn sequence(res: &Resources, foreign: Component, calls: &[Call]) -> Outcome {
    let guid = CString::new(follower_model::description::guid()).unwrap();
    let cb = CallbackFunctions::silent();
    // SAFETY: live strings and callback struct.
    let fmi2 = unsafe {
        fmi2Instantiate(
            c"two".as_ptr(),
            1,
            guid.as_ptr(),
            res.uri.as_ptr(),
            &cb,
            0,
            0,
        )
    };
    assert!(!fmi2.is_null());
    take_log();
    let mut world = World {
        res,
        foreign,
        fmi2,
        comps: Vec::new(),
        handles: Vec::new(),
        live: BTreeMap::new(),
        next_env: 1,
    };
    let mut result = Ok(());
    for (i, call) in calls.iter().enumerate() {
        if let Err(why) = world.run(call) {
            result = Err(format!("call {i} ({call:?}): {why}"));
            break;
        }
        let live = registry::live_count();
        if live != world.live.len() + 1 {
            result = Err(format!(
                "call {i}: {live} live in the registry, model has {}",
                world.live.len() + 1
            ));
            break;
        }
    }
    let end = world.finish();
    result.and(end)
}

#[test]
fn random_fmi3_call_sequences_follow_the_fmi3_state_machine() {
    let _serial = serial();
    let (cases, seed, mut runner) = fuzz_runner();
    let res = resources();
    let mut block = vec![0x464f_524d_4154_494f_u64; 64];
    let foreign: Component = block.as_mut_ptr().cast();
    let started = std::time::Instant::now();
    let result = runner.run(&prop::collection::vec(call(), 1..=50), |calls| {
        sequence(&res, foreign, &calls).map_err(TestCaseError::fail)
    });
    eprintln!(
        "{cases} FMI 3.0 call sequences (seed {seed:#x}) in {:.1} s",
        started.elapsed().as_secs_f64()
    );
    match result {
        Ok(()) => {}
        Err(TestError::Fail(why, calls)) => panic!(
            "FMU_FUZZ_SEED={seed:#x}: minimal failing FMI 3.0 sequence ({} calls):\n{calls:#?}\n{why}",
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
