//! The instance's life cycle (FMI 2.0, section 2.1.4-2.1.6): `fmi2GetTypesPlatform`,
//! `fmi2GetVersion`, `fmi2SetDebugLogging`, `fmi2Instantiate`, `fmi2FreeInstance`,
//! `fmi2SetupExperiment`, `fmi2Enter/ExitInitializationMode`, `fmi2Terminate` and `fmi2Reset`.

use super::guard::{null, with_instance};
use crate::boundary::c_str;
use crate::boundary::slice;
use crate::instance::{Instance, Mode, mask};
use crate::log::{Log, LogCategory, log_to};
use crate::model::Model;
use crate::registry;
use crate::types::*;
use std::ffi::{CStr, CString, c_char, c_int};
use std::panic::{AssertUnwindSafe, catch_unwind};

static VERSION: &CStr = c"2.0";
static TYPES_PLATFORM: &CStr = c"default";

pub fn get_types_platform() -> *const c_char {
    TYPES_PLATFORM.as_ptr()
}

pub fn get_version() -> *const c_char {
    VERSION.as_ptr()
}

/// # Safety
/// See the module's safety contract: `categories` points to `n_categories` C strings.
pub unsafe fn set_debug_logging<M: Model>(
    c: Component,
    logging_on: Boolean,
    n_categories: usize,
    categories: *const *const c_char,
) -> Status {
    const F: &str = "fmi2SetDebugLogging";
    with_instance::<M>(c, F, mask::SET_DEBUG_LOGGING, |inst| {
        // SAFETY: categories points to n_categories pointers (this function's contract).
        let Some(ptrs) = (unsafe { slice(categories, n_categories) }) else {
            return null(inst, F, "categories[]");
        };
        let mut names = Vec::with_capacity(ptrs.len());
        for (i, &p) in ptrs.iter().enumerate() {
            // SAFETY: each category is a NUL-terminated C string (this function's contract).
            match unsafe { c_str(p) } {
                Some(name) => names.push(name),
                None => {
                    return inst.error(&format!(
                        "{F}: categories[{i}] is a null pointer or not UTF-8"
                    ));
                }
            }
        }
        match inst.log.set_debug_logging(logging_on != FALSE, &names) {
            Ok(()) => OK,
            Err(e) => inst.error(&format!("{F}: {e}")),
        }
    })
}

/// # Safety
/// See the module's safety contract: the three strings are NUL-terminated (or null, which is
/// rejected), `functions` points to the importer's `fmi2CallbackFunctions` (or is null), and
/// its logger, if any, is a function of the standard's `fmi2CallbackLogger` type.
pub unsafe fn instantiate<M: Model>(
    instance_name: *const c_char,
    fmu_type: c_int,
    fmu_guid: *const c_char,
    fmu_resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: Boolean,
    logging_on: Boolean,
) -> Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    // SAFETY: non-null, points to the importer's callback struct (this function's contract);
    // copied here, so the importer may free it after the call.
    let callbacks = unsafe { *functions };
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the string arguments are as this function's contract says.
        unsafe {
            new_instance::<M>(
                instance_name,
                fmu_type,
                fmu_guid,
                fmu_resource_location,
                &callbacks,
                logging_on != FALSE,
            )
        }
    }));
    match result {
        Ok(Ok(inst)) => registry::register(inst),
        Ok(Err((name, message))) => {
            // SAFETY: logger and environment are the pair the importer passed together.
            unsafe {
                log_to(
                    callbacks.logger,
                    callbacks.component_environment,
                    &name,
                    ERROR,
                    LogCategory::Error,
                    &format!("fmi2Instantiate: {message}"),
                )
            };
            std::ptr::null_mut()
        }
        Err(_) => std::ptr::null_mut(),
    }
}

/// # Safety
/// The three strings are null or NUL-terminated.
unsafe fn new_instance<M: Model>(
    instance_name: *const c_char,
    fmu_type: c_int,
    fmu_guid: *const c_char,
    fmu_resource_location: *const c_char,
    callbacks: &CallbackFunctions,
    logging_on: bool,
) -> Result<Instance<M>, (CString, String)> {
    let unnamed = || CString::new("?").unwrap_or_default();
    if instance_name.is_null() {
        return Err((unnamed(), "argument instanceName is a null pointer".into()));
    }
    // SAFETY: non-null and NUL-terminated (this function's contract).
    let name = unsafe { CStr::from_ptr(instance_name) }.to_owned();
    let fail = |m: String| Err((name.clone(), m));
    if fmu_type != CO_SIMULATION {
        return fail(format!(
            "fmuType = {fmu_type}: this FMU supports co-simulation only (fmi2CoSimulation = 1)"
        ));
    }
    // SAFETY: null or NUL-terminated (this function's contract).
    let Some(guid) = (unsafe { c_str(fmu_guid) }) else {
        return fail("argument fmuGUID is a null pointer".into());
    };
    // SAFETY: null or NUL-terminated (this function's contract).
    let Some(location) = (unsafe { c_str(fmu_resource_location) }) else {
        return fail(
            "argument fmuResourceLocation is a null pointer (the model reads its resources \
             folder)"
                .into(),
        );
    };
    let dir = crate::uri::file_uri_to_path(location).map_err(|m| (name.clone(), m))?;
    let log = Log::new(
        name.clone(),
        callbacks.logger,
        callbacks.component_environment,
        logging_on,
    );
    let start = M::instantiate(&dir, &log).map_err(|m| (name.clone(), m))?;
    let want = start.guid();
    if guid != want {
        return fail(format!(
            "fmuGUID `{guid}` does not match this binary's GUID `{want}` \
             (modelDescription.xml and binary come from different builds)"
        ));
    }
    Ok(Instance::new(log, start))
}

/// Frees a live instance and all its FMU states; any other value is ignored (the function
/// returns nothing to report it with).
///
/// `c` may be any value: it is looked up, never trusted.
pub fn free_instance<M: Model>(c: Component) {
    let _ = catch_unwind(AssertUnwindSafe(|| drop(registry::unregister::<M>(c))));
}

/// `c` may be any value: it is looked up, never trusted.
pub fn setup_experiment<M: Model>(
    c: Component,
    _tolerance_defined: Boolean,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: Boolean,
    stop_time: f64,
) -> Status {
    const F: &str = "fmi2SetupExperiment";
    with_instance::<M>(c, F, mask::SETUP_EXPERIMENT, |inst| {
        if !start_time.is_finite() {
            return inst.error(&format!("{F}: startTime = {start_time} is not finite"));
        }
        let stop = if stop_time_defined != FALSE {
            if !(stop_time.is_finite() && stop_time >= start_time) {
                return inst.error(&format!(
                    "{F}: stopTime = {stop_time} must be finite and >= startTime = {start_time}"
                ));
            }
            Some(stop_time)
        } else {
            None
        };
        inst.model.set_start_time(start_time);
        inst.stop_time = stop;
        OK
    })
}

/// `c` may be any value: it is looked up, never trusted.
pub fn enter_initialization_mode<M: Model>(c: Component) -> Status {
    with_instance::<M>(
        c,
        "fmi2EnterInitializationMode",
        mask::ENTER_INITIALIZATION_MODE,
        |inst| {
            inst.mode = Mode::InitializationMode;
            OK
        },
    )
}

/// `c` may be any value: it is looked up, never trusted.
pub fn exit_initialization_mode<M: Model>(c: Component) -> Status {
    with_instance::<M>(
        c,
        "fmi2ExitInitializationMode",
        mask::EXIT_INITIALIZATION_MODE,
        |inst| {
            inst.mode = Mode::StepComplete;
            inst.model.exit_initialization(&inst.log);
            OK
        },
    )
}

/// `c` may be any value: it is looked up, never trusted.
pub fn terminate<M: Model>(c: Component) -> Status {
    with_instance::<M>(c, "fmi2Terminate", mask::TERMINATE, |inst| {
        inst.mode = Mode::Terminated;
        OK
    })
}

/// `c` may be any value: it is looked up, never trusted.
pub fn reset<M: Model>(c: Component) -> Status {
    with_instance::<M>(c, "fmi2Reset", mask::RESET, |inst| {
        inst.reset();
        OK
    })
}
