//! One FMI 3.0 co-simulation instance: the state machine of the standard (FMI 3.0, section
//! 4.2.4, co-simulation without event mode) with allowed-call masks taken from the Reference
//! FMUs' `fmi3Functions.c` (v0.0.39) restricted to the co-simulation states this layer enters,
//! the logger, the hosted model, its FMU states (`fmi2cs`'s store) and the FMI 3.0 variable
//! table. Event mode, configuration mode, intermediate update and clocks are not used
//! (`hasEventMode="false"`, no structural parameters, `providesIntermediateUpdate="false"`), so
//! their states are never entered.

use crate::table::{Variable3, table, time_vr};
use fmi2cs::Model;
use fmi2cs::log::Log;
use fmi2cs::states::States;
use fmi2cs::types::Status;
use std::collections::BTreeMap;

/// The states of the FMI 3.0 co-simulation state machine this layer enters, as bits for the
/// masks. `StepDiscarded` is kept for the masks' sake: a step is never discarded here.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum Mode {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepMode = 1 << 2,
    StepDiscarded = 1 << 3,
    Terminated = 1 << 4,
    /// After a call returned fmi3Error for a failed step or a bad step argument: only
    /// fmi3GetXXX, the FMU-state functions, fmi3Reset and fmi3FreeInstance (FMI 3.0, 2.3.1).
    Error = 1 << 5,
    /// After a caught panic: only fmi3FreeInstance.
    Fatal = 1 << 6,
}

/// Allowed-call masks: the Reference FMUs' `MASK_fmi3*` restricted to the states above; `Error`
/// allows what FMI 3.0 allows after fmi3Error (getting values and states, restoring a state,
/// reset, free); the getters are not allowed in Instantiated (nothing is computed before
/// initialization, as in `fmi2cs`).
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
    /// Every state but Fatal.
    pub const ANY: u32 = m(&[
        Instantiated,
        InitializationMode,
        StepMode,
        StepDiscarded,
        Terminated,
        Error,
    ]);
    pub const SET_DEBUG_LOGGING: u32 = ANY;
    pub const RESET: u32 = ANY;
    pub const ENTER_INITIALIZATION_MODE: u32 = m(&[Instantiated]);
    pub const EXIT_INITIALIZATION_MODE: u32 = m(&[InitializationMode]);
    pub const TERMINATE: u32 = m(&[StepMode, StepDiscarded]);
    pub const GET: u32 = m(&[
        InitializationMode,
        StepMode,
        StepDiscarded,
        Terminated,
        Error,
    ]);
    pub const SET: u32 = m(&[Instantiated, InitializationMode, StepMode]);
    pub const FMU_STATE: u32 = ANY;
    pub const DERIVATIVES: u32 = m(&[InitializationMode, StepMode, Terminated, Error]);
    pub const DO_STEP: u32 = m(&[StepMode]);
    /// The functions this FMU does not support answer in every state but Fatal (with fmi3Error
    /// and a message saying why).
    pub const UNSUPPORTED: u32 = ANY;
}

/// One FMI 3.0 instance of model `M`.
pub struct Instance3<M: Model> {
    pub log: Log,
    pub mode: Mode,
    pub model: M,
    /// The model as instantiated (restored by fmi3Reset).
    pub start: M,
    pub stop_time: Option<f64>,
    /// The FMI 3.0 variable table ([`crate::table`]) and its index by value reference.
    pub table: Vec<Variable3>,
    index: BTreeMap<u32, usize>,
    /// The value reference of `time`.
    pub time_vr: u32,
    states: States<M::State>,
}

impl<M: Model> fmi2cs::boundary::Hosted for Instance3<M> {
    fn allowed(&self, function: &str, mask: u32) -> bool {
        if self.mode as u32 & mask != 0 {
            true
        } else {
            self.error(&format!(
                "{function}: illegal call sequence: not allowed in state {:?}",
                self.mode
            ));
            false
        }
    }

    fn log(&self) -> &Log {
        &self.log
    }

    fn set_fatal(&mut self) {
        self.mode = Mode::Fatal;
    }
}

impl<M: Model> fmi2cs::state_calls::StateHost for Instance3<M> {
    type Model = M;
    fn parts(&mut self) -> (&mut M, &mut States<M::State>) {
        (&mut self.model, &mut self.states)
    }
}

impl<M: Model> Instance3<M> {
    /// A new instance in state Instantiated; an `Err` if the model's arrays cannot be declared.
    pub fn new(log: Log, start: M) -> Result<Instance3<M>, String> {
        let table = table(&start)?;
        let index = table.iter().enumerate().map(|(i, v)| (v.vr, i)).collect();
        let time_vr = time_vr(start.variables());
        Ok(Instance3 {
            log,
            mode: Mode::Instantiated,
            model: start.clone(),
            start,
            stop_time: None,
            table,
            index,
            time_vr,
            states: States::default(),
        })
    }

    /// The FMI 3.0 variable with value reference `vr`.
    pub fn variable(&self, vr: u32) -> Option<&Variable3> {
        self.index.get(&vr).map(|&i| &self.table[i])
    }

    /// The number of live FMU states of this instance.
    pub fn state_count(&self) -> usize {
        self.states.len()
    }

    /// Logs `message` as an error and returns fmi3Error (the state is left as it is).
    pub fn error(&self, message: &str) -> Status {
        self.log.error(message)
    }

    /// Logs `message` as an error, moves to state Error and returns fmi3Error.
    pub fn fail(&mut self, message: &str) -> Status {
        self.mode = Mode::Error;
        self.error(message)
    }

    /// Whether the fixed parameters are frozen (after fmi3ExitInitializationMode).
    pub fn initialized(&self) -> bool {
        !matches!(self.mode, Mode::Instantiated | Mode::InitializationMode)
    }

    /// Back to state Instantiated with the model as instantiated (fmi3Reset).
    pub fn reset(&mut self) {
        self.mode = Mode::Instantiated;
        self.model = self.start.clone();
        self.stop_time = None;
    }
}
