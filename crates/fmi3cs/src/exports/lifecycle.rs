//! The instance's life cycle (FMI 3.0, section 2.3.1-2.3.4): `fmi3GetVersion`,
//! `fmi3SetDebugLogging`, `fmi3InstantiateCoSimulation`, `fmi3FreeInstance`,
//! `fmi3Enter/ExitInitializationMode`, `fmi3Terminate` and `fmi3Reset`.

use super::guard::{null, with_instance};
use crate::instance::{Instance3, Mode, mask};
use crate::types::*;
use fmi2cs::Model;
use fmi2cs::boundary::{c_str, slice};
use fmi2cs::log::{Log, LogCategory, log_to3};
use fmi2cs::registry;
use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

static VERSION: &CStr = c"3.0";

pub fn get_version() -> *const c_char {
    VERSION.as_ptr()
}

/// # Safety
/// See the module's safety contract: `categories` points to `n_categories` C strings.
pub unsafe fn set_debug_logging<M: Model>(
    c: Instance,
    logging_on: Boolean,
    n_categories: usize,
    categories: *const FmiString,
) -> Status {
    const F: &str = "fmi3SetDebugLogging";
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
        match inst.log.set_debug_logging(logging_on, &names) {
            Ok(()) => OK,
            Err(e) => inst.error(&format!("{F}: {e}")),
        }
    })
}

/// What `fmi3InstantiateCoSimulation` reads besides the strings.
pub struct InstantiateArgs {
    pub logging_on: bool,
    pub event_mode_used: bool,
    pub n_required_intermediate: usize,
    pub env: InstanceEnvironment,
    pub log_message: LogMessageCallback,
}

/// The twelve arguments of `fmi3InstantiateCoSimulation`, in the order of `fmi3Functions.h`,
/// packed by the export ([`crate::export_fmi3!`]) into one.
pub struct InstantiateCoSimulationArgs {
    pub instance_name: FmiString,
    pub instantiation_token: FmiString,
    pub resource_path: FmiString,
    pub visible: Boolean,
    pub logging_on: Boolean,
    pub event_mode_used: Boolean,
    pub early_return_allowed: Boolean,
    pub required_intermediate_variables: *const ValueReference,
    pub n_required_intermediate_variables: usize,
    pub instance_environment: InstanceEnvironment,
    pub log_message: LogMessageCallback,
    pub intermediate_update: IntermediateUpdateCallback,
}

/// # Safety
/// See the module's safety contract: the three strings are NUL-terminated (or null, which is
/// rejected), `log_message`, if any, is a function of the standard's `fmi3LogMessageCallback`
/// type, to be called with `instance_environment`.
pub unsafe fn instantiate_co_simulation<M: Model>(call: InstantiateCoSimulationArgs) -> Instance {
    let InstantiateCoSimulationArgs {
        instance_name,
        instantiation_token,
        resource_path,
        visible: _,
        logging_on,
        event_mode_used,
        early_return_allowed: _,
        required_intermediate_variables: _,
        n_required_intermediate_variables,
        instance_environment,
        log_message,
        intermediate_update: _,
    } = call;
    let args = InstantiateArgs {
        logging_on,
        event_mode_used,
        n_required_intermediate: n_required_intermediate_variables,
        env: instance_environment,
        log_message,
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the string arguments are as this function's contract says.
        unsafe { new_instance::<M>(instance_name, instantiation_token, resource_path, &args) }
    }));
    match result {
        Ok(Ok(inst)) => registry::register_any(inst),
        Ok(Err(message)) => {
            // SAFETY: callback and environment are the pair the importer passed together.
            unsafe {
                log_to3(
                    log_message,
                    instance_environment,
                    ERROR,
                    LogCategory::Error,
                    &format!("fmi3InstantiateCoSimulation: {message}"),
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
    instance_name: FmiString,
    token: FmiString,
    resource_path: FmiString,
    args: &InstantiateArgs,
) -> Result<Instance3<M>, String> {
    if instance_name.is_null() {
        return Err("argument instanceName is a null pointer".into());
    }
    // SAFETY: non-null and NUL-terminated (this function's contract).
    let name = unsafe { CStr::from_ptr(instance_name) }.to_owned();
    if args.event_mode_used {
        return Err(
            "eventModeUsed = true: this FMU declares hasEventMode=\"false\" (it has no \
                    events; call it with eventModeUsed = false)"
                .into(),
        );
    }
    if args.n_required_intermediate != 0 {
        return Err(format!(
            "nRequiredIntermediateVariables = {}: this FMU declares \
             providesIntermediateUpdate=\"false\"",
            args.n_required_intermediate
        ));
    }
    // SAFETY: null or NUL-terminated (this function's contract).
    let Some(token) = (unsafe { c_str(token) }) else {
        return Err("argument instantiationToken is a null pointer".into());
    };
    // SAFETY: null or NUL-terminated (this function's contract).
    let Some(path) = (unsafe { c_str(resource_path) }) else {
        return Err(
            "argument resourcePath is a null pointer (the model reads its resources folder)".into(),
        );
    };
    let dir = std::path::PathBuf::from(path);
    let log = Log::fmi3(name, args.log_message, args.env, args.logging_on);
    let start = M::instantiate(&dir, &log)?;
    let want = start.instantiation_token();
    if token != want {
        return Err(format!(
            "instantiationToken `{token}` does not match this binary's `{want}` \
             (modelDescription.xml and binary come from different builds)"
        ));
    }
    Instance3::new(log, start)
}
/// Frees a live instance and all its FMU states; any other value is ignored.
pub fn free_instance<M: Model>(c: Instance) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        drop(registry::unregister_any::<Instance3<M>>(c))
    }));
}
/// `c` may be any value: it is looked up, never trusted.
pub fn enter_initialization_mode<M: Model>(
    c: Instance,
    _tolerance_defined: Boolean,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: Boolean,
    stop_time: f64,
) -> Status {
    const F: &str = "fmi3EnterInitializationMode";
    with_instance::<M>(c, F, mask::ENTER_INITIALIZATION_MODE, |inst| {
        if !start_time.is_finite() {
            return inst.error(&format!("{F}: startTime = {start_time} is not finite"));
        }
        let stop = if stop_time_defined {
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
        inst.mode = Mode::InitializationMode;
        OK
    })
}

/// `c` may be any value: it is looked up, never trusted.
pub fn exit_initialization_mode<M: Model>(c: Instance) -> Status {
    const F: &str = "fmi3ExitInitializationMode";
    with_instance::<M>(c, F, mask::EXIT_INITIALIZATION_MODE, |inst| {
        // Without event mode, co-simulation goes straight to Step Mode (FMI 3.0, 4.2.4).
        inst.mode = Mode::StepMode;
        inst.model.exit_initialization(&inst.log);
        OK
    })
}

/// `c` may be any value: it is looked up, never trusted.
pub fn terminate<M: Model>(c: Instance) -> Status {
    with_instance::<M>(c, "fmi3Terminate", mask::TERMINATE, |inst| {
        inst.mode = Mode::Terminated;
        OK
    })
}

/// `c` may be any value: it is looked up, never trusted.
pub fn reset<M: Model>(c: Instance) -> Status {
    with_instance::<M>(c, "fmi3Reset", mask::RESET, |inst| {
        inst.reset();
        OK
    })
}
