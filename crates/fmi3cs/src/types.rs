//! The C types of the FMI 3.0 headers (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`) this layer
//! uses. `fmi3Status` has the values of `fmi2Status` without `fmi2Pending`, so the statuses are
//! `fmi2cs`'s.

use std::ffi::c_void;

pub use fmi2cs::types::{DISCARD, ERROR, FATAL, OK, Status, WARNING};

/// `fmi3Instance`.
pub type Instance = *mut c_void;
/// `fmi3InstanceEnvironment`.
pub type InstanceEnvironment = *mut c_void;
/// `fmi3FMUState`.
pub type FmuState = *mut c_void;
/// `fmi3ValueReference`.
pub type ValueReference = u32;
/// `fmi3Boolean` (C99 `bool`).
pub type Boolean = bool;
/// `fmi3Byte`.
pub type Byte = u8;
/// `fmi3Binary`.
pub type Binary = *const u8;
/// `fmi3Clock` (C99 `bool`).
pub type Clock = bool;
/// `fmi3String`.
pub type FmiString = *const std::ffi::c_char;
/// `fmi3DependencyKind` and `fmi3IntervalQualifier` (C enums).
pub type CEnum = std::ffi::c_int;

/// `fmi3LogMessageCallback`.
pub use fmi2cs::log::LogMessage3 as LogMessageCallback;

/// `fmi3IntermediateUpdateCallback` (never called: `providesIntermediateUpdate="false"`).
pub type IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        env: InstanceEnvironment,
        intermediate_update_time: f64,
        intermediate_variable_set_requested: Boolean,
        intermediate_variable_get_allowed: Boolean,
        intermediate_step_finished: Boolean,
        can_return_early: Boolean,
        early_return_requested: *mut Boolean,
        early_return_time: *mut f64,
    ),
>;

/// `fmi3ClockUpdateCallback` (Scheduled Execution, not supported).
pub type ClockUpdateCallback = Option<unsafe extern "C" fn(env: InstanceEnvironment)>;
/// `fmi3LockPreemptionCallback` / `fmi3UnlockPreemptionCallback` (Scheduled Execution).
pub type PreemptionCallback = Option<unsafe extern "C" fn()>;

/// A readable status name for messages.
pub fn status_name(s: Status) -> &'static str {
    match s {
        OK => "fmi3OK",
        WARNING => "fmi3Warning",
        DISCARD => "fmi3Discard",
        ERROR => "fmi3Error",
        FATAL => "fmi3Fatal",
        _ => "not an fmi3Status",
    }
}
