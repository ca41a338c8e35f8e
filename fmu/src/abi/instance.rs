//! One FMU instance: the FMI 2.0 co-simulation state machine with the Reference FMUs'
//! allowed-call masks, the copied callbacks, the per-category logging and the instance's FMU
//! states. The only global is the registry of live instances ([`super::registry`]): everything
//! else an instance needs lives here, so instances are independent and may live in different
//! threads.

use super::types::{CallbackFunctions, ERROR, FmuState, Logger, OK, Status, WARNING};
use crate::law::Outputs;
use crate::model::Model;
use crate::snapshot::Snapshot;
use crate::vars::LogCategory;
use std::collections::BTreeMap;
use std::ffi::{CString, c_void};

/// The states of the FMI 2.0 co-simulation state machine, as bits for the masks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum Mode {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepComplete = 1 << 2,
    StepInProgress = 1 << 3,
    StepFailed = 1 << 4,
    StepCanceled = 1 << 5,
    Terminated = 1 << 6,
    Error = 1 << 7,
    Fatal = 1 << 8,
}

/// Allowed-call masks (the Reference FMUs' `MASK_fmi2*` restricted to co-simulation).
pub mod mask {
    use super::Mode::*;
    const fn m(modes: &[super::Mode]) -> u32 {
        let mut bits = 0;
        let mut i = 0;
        while i < modes.len() {
            bits |= modes[i] as u32;
            i += 1;
        }
        bits
    }
    pub const SET_DEBUG_LOGGING: u32 = m(&[
        Instantiated,
        InitializationMode,
        StepComplete,
        StepInProgress,
        StepFailed,
        StepCanceled,
        Terminated,
        Error,
    ]);
    pub const FREE_INSTANCE: u32 = m(&[
        Instantiated,
        InitializationMode,
        StepComplete,
        StepFailed,
        StepCanceled,
        Terminated,
        Error,
    ]);
    pub const SETUP_EXPERIMENT: u32 = m(&[Instantiated]);
    pub const ENTER_INITIALIZATION_MODE: u32 = m(&[Instantiated]);
    pub const EXIT_INITIALIZATION_MODE: u32 = m(&[InitializationMode]);
    pub const TERMINATE: u32 = m(&[StepComplete, StepFailed]);
    pub const RESET: u32 = FREE_INSTANCE;
    pub const GET: u32 = m(&[
        InitializationMode,
        StepComplete,
        StepFailed,
        StepCanceled,
        Terminated,
        Error,
    ]);
    pub const SET_REAL: u32 = m(&[Instantiated, InitializationMode, StepComplete]);
    pub const SET_OTHER: u32 = m(&[Instantiated, InitializationMode, StepComplete]);
    pub const FMU_STATE: u32 = FREE_INSTANCE;
    pub const DIRECTIONAL_DERIVATIVE: u32 = GET;
    pub const SET_REAL_INPUT_DERIVATIVES: u32 =
        m(&[Instantiated, InitializationMode, StepComplete]);
    pub const GET_REAL_OUTPUT_DERIVATIVES: u32 =
        m(&[StepComplete, StepFailed, StepCanceled, Terminated, Error]);
    pub const DO_STEP: u32 = m(&[StepComplete]);
    pub const CANCEL_STEP: u32 = m(&[StepInProgress]);
    pub const GET_STATUS: u32 = m(&[StepComplete, StepInProgress, StepFailed, Terminated]);
}

pub struct Instance {
    name: CString,
    logger: Logger,
    env: *mut c_void,
    /// Per [`LogCategory`]: whether its messages reach the logger.
    enabled: [bool; 3],
    pub mode: Mode,
    pub model: Model,
    /// The start values read from the resource (restored by fmi2Reset).
    pub start: Model,
    pub stop_time: Option<f64>,
    pub guard_reported: bool,
    cache: Option<Outputs>,
    /// The live FMU states of this instance, by the address handed out as `fmi2FMUstate`. A
    /// state is only ever looked up here, so a freed state, one of another instance or a random
    /// pointer is simply not found (never dereferenced); all are freed with the instance.
    states: BTreeMap<usize, Box<Snapshot>>,
}

impl Instance {
    /// A new instance in mode Instantiated; the callbacks are copied.
    pub fn new(
        name: CString,
        callbacks: &CallbackFunctions,
        logging_on: bool,
        start: Model,
    ) -> Instance {
        Instance {
            name,
            logger: callbacks.logger,
            env: callbacks.component_environment,
            enabled: [logging_on, true, true],
            mode: Mode::Instantiated,
            model: start,
            start,
            stop_time: None,
            guard_reported: false,
            cache: None,
            states: BTreeMap::new(),
        }
    }

    /// Stores `snap` as an FMU state of this instance: into `reuse` if that is one of this
    /// instance's live states (FMI 2.0's "*FMUstate is not NULL"), else into a new one.
    pub fn put_state(&mut self, reuse: FmuState, snap: Snapshot) -> FmuState {
        if let Some(existing) = self.states.get_mut(&reuse.addr()) {
            **existing = snap;
            return reuse;
        }
        let mut boxed = Box::new(snap);
        // The box's address is the handle; moving the box into the map does not move its content.
        let handle: FmuState = (&raw mut *boxed).cast();
        self.states.insert(handle.addr(), boxed);
        handle
    }

    /// The snapshot of the live state `s` of this instance; `None` for null, freed, foreign or
    /// random handles.
    pub fn state(&self, s: FmuState) -> Option<&Snapshot> {
        self.states.get(&s.addr()).map(|b| &**b)
    }

    /// Frees the live state `s` of this instance; `false` if `s` is not one.
    pub fn free_state(&mut self, s: FmuState) -> bool {
        self.states.remove(&s.addr()).is_some()
    }

    /// The number of live FMU states of this instance.
    pub fn state_count(&self) -> usize {
        self.states.len()
    }

    /// Sends `message` to the logger if `category` is enabled, through the `"%s"` format.
    pub fn log(&self, status: Status, category: LogCategory, message: &str) {
        if self.enabled[category as usize] {
            // SAFETY: logger and env are the importer's, copied at fmi2Instantiate.
            unsafe { log_to(self.logger, self.env, &self.name, status, category, message) };
        }
    }

    /// Logs `message` as an error and returns fmi2Error (the state is left as it is).
    pub fn error(&self, message: &str) -> Status {
        self.log(ERROR, LogCategory::Error, message);
        ERROR
    }

    /// Logs `message` as an error, moves to mode Error and returns fmi2Error.
    pub fn fail(&mut self, message: &str) -> Status {
        self.mode = Mode::Error;
        self.error(message)
    }

    pub fn warn(&self, message: &str) -> Status {
        self.log(WARNING, LogCategory::Warning, message);
        WARNING
    }

    pub fn event(&self, message: &str) {
        self.log(OK, LogCategory::Events, message);
    }

    /// Whether `function` may be called in the current mode; logs the illegal call if not.
    pub fn allowed(&self, function: &str, mask: u32) -> bool {
        if self.mode as u32 & mask != 0 {
            true
        } else {
            self.error(&format!(
                "{function}: illegal call sequence: not allowed in mode {:?}",
                self.mode
            ));
            false
        }
    }

    /// Enables or disables categories (all when `names` is empty). Unknown names are rejected
    /// before anything changes.
    pub fn set_debug_logging(&mut self, on: bool, names: &[&str]) -> Result<(), String> {
        let mut picked = Vec::with_capacity(names.len());
        for name in names {
            match LogCategory::by_name(name) {
                Some(c) => picked.push(c),
                None => {
                    let declared: Vec<&str> = LogCategory::ALL.iter().map(|c| c.name()).collect();
                    return Err(format!(
                        "unknown log category `{name}`; declared: {}",
                        declared.join(", ")
                    ));
                }
            }
        }
        if picked.is_empty() {
            self.enabled = [on; 3];
        } else {
            for c in picked {
                self.enabled[c as usize] = on;
            }
        }
        Ok(())
    }

    /// Marks the outputs stale (after an input, parameter, time or state change).
    pub fn invalidate(&mut self) {
        self.cache = None;
    }

    /// The outputs at the current inputs and time, evaluated once per change. Reports the first
    /// engagement of the v_min guard (Remark 2) in category logEvents.
    pub fn outputs(&mut self) -> Outputs {
        if let Some(out) = self.cache {
            return out;
        }
        let out = self.model.outputs();
        if out.active.v_guard && !self.guard_reported {
            self.guard_reported = true;
            self.event(&format!(
                "v_min guard engaged at t = {}: |v| = {} < v_min = {}, omega uses v_eff = {} \
                 (Remark 2; reported once per instance)",
                self.model.time,
                self.model.inputs.v.abs(),
                self.model.params.v_min,
                crate::law::v_eff(self.model.inputs.v, self.model.params.v_min).0
            ));
        }
        self.cache = Some(out);
        out
    }

    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            model: self.model,
            guard_reported: self.guard_reported,
        }
    }

    pub fn restore(&mut self, s: &Snapshot) {
        self.model = s.model;
        self.guard_reported = s.guard_reported;
        self.invalidate();
    }

    /// Back to mode Instantiated with the start values (fmi2Reset).
    pub fn reset(&mut self) {
        self.mode = Mode::Instantiated;
        self.model = self.start;
        self.stop_time = None;
        self.guard_reported = false;
        self.invalidate();
    }
}

/// Calls `logger` (if any) as `logger(env, name, status, category, "%s", message)`.
///
/// # Safety
/// `logger` and `env` must be the pair the importer passed in its `fmi2CallbackFunctions`.
pub unsafe fn log_to(
    logger: Logger,
    env: *mut c_void,
    name: &CString,
    status: Status,
    category: LogCategory,
    message: &str,
) {
    let Some(logger) = logger else { return };
    let text = CString::new(message.replace('\0', "\\0")).unwrap_or_default();
    let cat = CString::new(category.name()).unwrap_or_default();
    // SAFETY: the importer's logger takes the format and one C string for "%s".
    unsafe {
        logger(
            env,
            name.as_ptr(),
            status,
            cat.as_ptr(),
            c"%s".as_ptr(),
            text.as_ptr(),
        )
    };
}
