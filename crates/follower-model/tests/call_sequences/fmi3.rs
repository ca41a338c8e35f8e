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
use calls::*;
use follower_model::abi::registry;
use follower_model::abi::types::{CallbackFunctions, Component, ERROR, FmuState, OK, Status};
use follower_model::vars::{Causality, K_FLAT, Rule, VARIABLES, VarType, Vr};
use proptest::prelude::*;
use proptest::test_runner::TestError;
use std::cell::RefCell;
use std::collections::BTreeMap;

mod calls;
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
    std::fs::write(dir.path().join(follower_model::startfile::FILE_NAME), text)
        .expect("start values");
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

// The arms of World::run by FMI 3.0 function group (declared after `expect!`, which they use).
mod derivatives;
mod state;
mod values;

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
