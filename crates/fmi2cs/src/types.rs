//! The C types of the FMI 2.0 headers (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`).

use std::ffi::{c_char, c_int, c_void};

pub type Component = *mut c_void;
pub type FmuState = *mut c_void;
pub type ValueReference = u32;
pub type Boolean = c_int;
pub type Status = c_int;

pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;
/// `fmi2Pending`: only `fmi2DoStep` of an asynchronous FMU returns it (this layer never does).
pub const PENDING: Status = 5;

pub const TRUE: Boolean = 1;
pub const FALSE: Boolean = 0;

/// `fmi2Type`.
pub const MODEL_EXCHANGE: c_int = 0;
pub const CO_SIMULATION: c_int = 1;

/// `fmi2StatusKind`.
pub const DO_STEP_STATUS: c_int = 0;
pub const PENDING_STATUS: c_int = 1;
pub const LAST_SUCCESSFUL_TIME: c_int = 2;
pub const TERMINATED: c_int = 3;

/// `fmi2CallbackLogger`: variadic, always called here as `(..., "%s", message)`.
pub type Logger = Option<
    unsafe extern "C" fn(
        env: *mut c_void,
        instance_name: *const c_char,
        status: Status,
        category: *const c_char,
        message: *const c_char,
        ...
    ),
>;

/// `fmi2CallbackFunctions`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct CallbackFunctions {
    pub logger: Logger,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    pub component_environment: *mut c_void,
}

impl CallbackFunctions {
    /// No logger, the default allocator, no environment: what an importer passes that wants no
    /// messages (the tests use it).
    pub const fn silent() -> Self {
        CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        }
    }
}

/// A readable status name for messages.
pub fn status_name(s: Status) -> &'static str {
    match s {
        OK => "fmi2OK",
        WARNING => "fmi2Warning",
        DISCARD => "fmi2Discard",
        ERROR => "fmi2Error",
        FATAL => "fmi2Fatal",
        PENDING => "fmi2Pending",
        // A c_int is an open set: anything else is no fmi2Status, not fmi2Pending.
        _ => "not an fmi2Status",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_names_follow_the_header_and_unknown_codes_are_not_named_pending() {
        let named = [OK, WARNING, DISCARD, ERROR, FATAL, PENDING].map(status_name);
        assert_eq!(
            named,
            [
                "fmi2OK",
                "fmi2Warning",
                "fmi2Discard",
                "fmi2Error",
                "fmi2Fatal",
                "fmi2Pending"
            ]
        );
        for code in [-1, 6, 42] {
            assert_eq!(status_name(code), "not an fmi2Status", "{code}");
        }
    }
}
