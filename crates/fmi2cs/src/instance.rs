//! One FMU instance: the FMI 2.0 co-simulation state machine with the Reference FMUs'
//! allowed-call masks, the logger ([`Log`]), the hosted model and the instance's FMU states. The
//! only global is the registry of live instances ([`crate::registry`]): everything else an
//! instance needs lives here, so instances are independent and may live in different
//! threads.

use crate::log::Log;
use crate::model::Model;
use crate::states::States;
use crate::types::Status;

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

/// One instance of model `M`.
pub struct Instance<M: Model> {
    pub log: Log,
    pub mode: Mode,
    pub model: M,
    /// The model as instantiated (restored by fmi2Reset).
    pub start: M,
    pub stop_time: Option<f64>,
    /// The live FMU states of this instance ([`States`]: looked up by handle, never trusted).
    states: States<M::State>,
}

impl<M: Model> crate::hosted::Hosted for Instance<M> {
    fn allowed(&self, function: &str, mask: u32) -> bool {
        Instance::allowed(self, function, mask)
    }

    fn log(&self) -> &Log {
        &self.log
    }

    fn set_fatal(&mut self) {
        self.mode = Mode::Fatal;
    }
}

impl<M: Model> crate::hosted::StateHost for Instance<M> {
    type Model = M;
    fn parts(&mut self) -> (&mut M, &mut States<M::State>) {
        (&mut self.model, &mut self.states)
    }
}

impl<M: Model> Instance<M> {
    /// A new instance in mode Instantiated.
    pub fn new(log: Log, start: M) -> Instance<M> {
        Instance {
            log,
            mode: Mode::Instantiated,
            model: start.clone(),
            start,
            stop_time: None,
            states: States::default(),
        }
    }

    /// The number of live FMU states of this instance.
    pub fn state_count(&self) -> usize {
        self.states.len()
    }

    /// Logs `message` as an error and returns fmi2Error (the state is left as it is).
    pub fn error(&self, message: &str) -> Status {
        self.log.error(message)
    }

    /// Logs `message` as an error, moves to mode Error and returns fmi2Error.
    pub fn fail(&mut self, message: &str) -> Status {
        self.mode = Mode::Error;
        self.error(message)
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

    /// Back to mode Instantiated with the model as instantiated (fmi2Reset).
    pub fn reset(&mut self) {
        self.mode = Mode::Instantiated;
        self.model = self.start.clone();
        self.stop_time = None;
    }
}
