//! The FMI 2.0 co-simulation functions, generic over the hosted [`Model`];
//! [`crate::export_fmi2!`] exports them under their `fmi2*` names for one model. Each one looks
//! the instance up in the registry of live instances (a freed, foreign or random pointer, or an
//! instance of another model, is rejected without being read), checks the allowed-call mask, the
//! value references against the model's table and its pointer arguments, runs inside `catch_unwind` (no panic crosses
//! the C boundary), and reports every rejection through the logger with a message naming the
//! function and the offending argument.
//!
//! # Safety of the exported functions
//!
//! Every `fmi2*` function with pointer arguments (and the function here it forwards to) is
//! `unsafe` for the one reason FMI 2.0 gives: its array and out-pointer arguments are read and
//! written as the standard describes them, which the function cannot check beyond null. So, for each function:
//! - the component `c` may be any value: it is looked up, never trusted;
//! - FMU states (`fmi2FMUstate`) may be any value: they are looked up among the instance's own;
//! - a non-null array argument points to as many valid elements as its length argument says
//!   (`vr`/`value` to `nvr`, `serializedState` to `size` bytes, ...), a non-null out-pointer
//!   points to writable memory of its type, a non-null C string is NUL-terminated;
//! - one instance is not called from two threads at once (FMI 2.0, section 2.1.5).

use crate::boundary::{self, c_str, null_message, slice, slice_mut};
use crate::instance::{Instance, Mode, mask};
use crate::log::{Log, LogCategory, log_to};
use crate::model::{Causality, Model, VarType, Variable};
use crate::registry;
use crate::states::foreign_state;
use crate::step::{StepRefused, take_step};
use crate::types::*;
use std::ffi::{CStr, CString, c_char, c_int};
use std::panic::{AssertUnwindSafe, catch_unwind};

static VERSION: &CStr = c"2.0";
static TYPES_PLATFORM: &CStr = c"default";

/// Runs `body` on the FMI 2.0 instance behind `c` ([`boundary::with_instance`]: looked up,
/// mask checked, inside `catch_unwind`).
fn with_instance<M: Model>(
    c: Component,
    function: &str,
    allowed: u32,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> Status {
    boundary::with_instance::<Instance<M>>(c, function, allowed, body)
}

fn null<M: Model>(inst: &Instance<M>, function: &str, argument: &str) -> Status {
    inst.error(&null_message(function, argument))
}

// ---------------------------------------------------------------------------------------------
// Inquire platform and version, logging
// ---------------------------------------------------------------------------------------------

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

// ---------------------------------------------------------------------------------------------
// Creation, initialization, termination
// ---------------------------------------------------------------------------------------------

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

// ---------------------------------------------------------------------------------------------
// Getting and setting variable values
// ---------------------------------------------------------------------------------------------

/// The variable `raw` (argument `vr[i]` of `function`) if it is one of this model's and of type
/// `want`; otherwise the logged error.
fn resolve<'a, M: Model>(
    inst: &'a Instance<M>,
    function: &str,
    i: usize,
    raw: ValueReference,
    want: VarType,
) -> Result<&'a Variable<M::Name>, Status> {
    let Some(var) = inst.model.variable(raw) else {
        return Err(inst.error(&format!(
            "{function}: vr[{i}] = {raw} is not a value reference of this FMU"
        )));
    };
    if var.ty != want {
        return Err(inst.error(&format!(
            "{function}: vr[{i}] = {raw} is the {} variable `{}`, not of type {} (use \
             fmi2Get{}/fmi2Set{})",
            var.ty.name(),
            var.name.as_ref(),
            want.name(),
            var.ty.name(),
            var.ty.name()
        )));
    }
    Ok(var)
}

/// Whether `var` may be set in the current mode; logs why not. Outputs are never settable; a
/// fixed parameter only before fmi2ExitInitializationMode.
fn settable<M: Model>(
    inst: &Instance<M>,
    function: &str,
    var: &Variable<M::Name>,
) -> Result<(), Status> {
    crate::model::check_settable(
        function,
        var,
        inst.mode == Mode::StepComplete,
        "fmi2ExitInitializationMode",
    )
    .map_err(|m| inst.error(&m))
}

/// # Safety
/// See the module's safety contract: `vr` points to `nvr` value references, `value` to `nvr`
/// writable reals.
pub unsafe fn get_real<M: Model>(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut f64,
) -> Status {
    const F: &str = "fmi2GetReal";
    with_instance::<M>(c, F, mask::GET, |inst| {
        // SAFETY: vr points to nvr value references (this function's contract).
        let Some(vrs) = (unsafe { slice(vr, nvr) }) else {
            return null(inst, F, "vr[]");
        };
        // SAFETY: value points to nvr writable reals (this function's contract).
        let Some(values) = (unsafe { slice_mut(value, nvr) }) else {
            return null(inst, F, "value[]");
        };
        for (i, (&raw, slot)) in vrs.iter().zip(values.iter_mut()).enumerate() {
            if let Err(status) = resolve(inst, F, i, raw, VarType::Real) {
                return status;
            }
            match inst.model.get_real(raw, &inst.log) {
                Ok(x) => *slot = x,
                Err(e) => return inst.error(&format!("{F}: vr[{i}] = {raw}: {e}")),
            }
        }
        OK
    })
}

/// # Safety
/// See the module's safety contract: `vr` and `value` point to `nvr` elements each.
pub unsafe fn set_real<M: Model>(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const f64,
) -> Status {
    const F: &str = "fmi2SetReal";
    with_instance::<M>(c, F, mask::SET_REAL, |inst| {
        // SAFETY: vr points to nvr value references (this function's contract).
        let Some(vrs) = (unsafe { slice(vr, nvr) }) else {
            return null(inst, F, "vr[]");
        };
        // SAFETY: value points to nvr reals (this function's contract).
        let Some(values) = (unsafe { slice(value, nvr) }) else {
            return null(inst, F, "value[]");
        };
        // Check everything first: a rejected call stores nothing.
        for (i, (&raw, &x)) in vrs.iter().zip(values).enumerate() {
            let var = match resolve(inst, F, i, raw, VarType::Real) {
                Ok(var) => var,
                Err(status) => return status,
            };
            if let Err(status) = settable(inst, F, var) {
                return status;
            }
            if let Err(e) = inst.model.check_real(raw, x) {
                return inst.error(&format!("{F}: value[{i}]: {e}"));
            }
        }
        for (&raw, &x) in vrs.iter().zip(values) {
            inst.model.set_real(raw, x);
        }
        OK
    })
}

/// # Safety
/// See the module's safety contract: `vr` points to `nvr` value references, `value` to `nvr`
/// writable integers.
pub unsafe fn get_integer<M: Model>(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut c_int,
) -> Status {
    const F: &str = "fmi2GetInteger";
    with_instance::<M>(c, F, mask::GET, |inst| {
        // SAFETY: vr points to nvr value references (this function's contract).
        let Some(vrs) = (unsafe { slice(vr, nvr) }) else {
            return null(inst, F, "vr[]");
        };
        // SAFETY: value points to nvr writable integers (this function's contract).
        let Some(values) = (unsafe { slice_mut(value, nvr) }) else {
            return null(inst, F, "value[]");
        };
        // Check every value reference first: a rejected call writes nothing.
        for (i, &raw) in vrs.iter().enumerate() {
            if let Err(status) = resolve(inst, F, i, raw, VarType::Integer) {
                return status;
            }
        }
        let mut got = Vec::with_capacity(nvr);
        for (i, &raw) in vrs.iter().enumerate() {
            match inst.model.get_integer(raw, &inst.log) {
                Ok(x) => got.push(x),
                Err(e) => return inst.error(&format!("{F}: vr[{i}] = {raw}: {e}")),
            }
        }
        values.copy_from_slice(&got);
        OK
    })
}

/// # Safety
/// See the module's safety contract: `vr` and `value` point to `nvr` elements each.
pub unsafe fn set_integer<M: Model>(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const c_int,
) -> Status {
    const F: &str = "fmi2SetInteger";
    with_instance::<M>(c, F, mask::SET_OTHER, |inst| {
        // SAFETY: vr points to nvr value references (this function's contract).
        let Some(vrs) = (unsafe { slice(vr, nvr) }) else {
            return null(inst, F, "vr[]");
        };
        // Every value reference is checked before a value is read, so a call naming an output
        // is rejected for that (and not for its values) whatever they are.
        for (i, &raw) in vrs.iter().enumerate() {
            let var = match resolve(inst, F, i, raw, VarType::Integer) {
                Ok(var) => var,
                Err(status) => return status,
            };
            if let Err(status) = settable(inst, F, var) {
                return status;
            }
        }
        // SAFETY: value points to nvr integers (this function's contract).
        let Some(values) = (unsafe { slice(value, nvr) }) else {
            return null(inst, F, "value[]");
        };
        for (i, (&raw, &x)) in vrs.iter().zip(values).enumerate() {
            if let Err(e) = inst.model.check_integer(raw, x) {
                return inst.error(&format!("{F}: value[{i}]: {e}"));
            }
        }
        for (&raw, &x) in vrs.iter().zip(values) {
            inst.model.set_integer(raw, x);
        }
        OK
    })
}

/// Get/set of a type the layer hosts no variables of (String): fine for nvr = 0, an
/// error naming the first value reference otherwise. Only the pointers' nullness is looked at.
///
/// # Safety
/// A non-null `vr` points to `nvr` value references.
unsafe fn no_variables_of_type<M: Model, T>(
    c: Component,
    function: &str,
    allowed: u32,
    type_name: &str,
    vr: *const ValueReference,
    nvr: usize,
    value: *const T,
) -> Status {
    with_instance::<M>(c, function, allowed, |inst| {
        if nvr == 0 {
            return OK;
        }
        if vr.is_null() {
            return null(inst, function, "vr[]");
        }
        if value.is_null() {
            return null(inst, function, "value[]");
        }
        // SAFETY: vr is non-null and points to nvr >= 1 value references (this function's
        // contract).
        let raw = unsafe { *vr };
        let mut types: Vec<&str> = Vec::new();
        for v in inst.model.variables() {
            if !types.contains(&v.ty.name()) {
                types.push(v.ty.name());
            }
        }
        inst.error(&format!(
            "{function}: vr[0] = {raw}: this FMU has no {type_name} variables \
             (its variables are of type {})",
            types.join(", ")
        ))
    })
}

/// # Safety
/// See the module's safety contract: `vr` points to `nvr` value references, `value` to `nvr`
/// writable `fmi2Boolean`s.
pub unsafe fn get_boolean<M: Model>(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut Boolean,
) -> Status {
    const F: &str = "fmi2GetBoolean";
    with_instance::<M>(c, F, mask::GET, |inst| {
        // SAFETY: vr points to nvr value references (this function's contract).
        let Some(vrs) = (unsafe { slice(vr, nvr) }) else {
            return null(inst, F, "vr[]");
        };
        // SAFETY: value points to nvr writable booleans (this function's contract).
        let Some(values) = (unsafe { slice_mut(value, nvr) }) else {
            return null(inst, F, "value[]");
        };
        // Check every value reference first: a rejected call writes nothing.
        for (i, &raw) in vrs.iter().enumerate() {
            if let Err(status) = resolve(inst, F, i, raw, VarType::Boolean) {
                return status;
            }
        }
        let mut got = Vec::with_capacity(nvr);
        for (i, &raw) in vrs.iter().enumerate() {
            match inst.model.get_boolean(raw, &inst.log) {
                Ok(x) => got.push(if x { TRUE } else { FALSE }),
                Err(e) => return inst.error(&format!("{F}: vr[{i}] = {raw}: {e}")),
            }
        }
        values.copy_from_slice(&got);
        OK
    })
}

/// # Safety
/// See the module's safety contract: `vr` and `value` point to `nvr` elements each.
pub unsafe fn get_string<M: Model>(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut *const c_char,
) -> Status {
    // SAFETY: forwarded with this function's contract.
    unsafe { no_variables_of_type::<M, _>(c, "fmi2GetString", mask::GET, "String", vr, nvr, value) }
}

/// # Safety
/// See the module's safety contract: `vr` and `value` point to `nvr` elements each.
pub unsafe fn set_boolean<M: Model>(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const Boolean,
) -> Status {
    const F: &str = "fmi2SetBoolean";
    with_instance::<M>(c, F, mask::SET_OTHER, |inst| {
        // SAFETY: vr points to nvr value references (this function's contract).
        let Some(vrs) = (unsafe { slice(vr, nvr) }) else {
            return null(inst, F, "vr[]");
        };
        // Every value reference is checked before a value is read (as fmi2SetInteger does).
        for (i, &raw) in vrs.iter().enumerate() {
            let var = match resolve(inst, F, i, raw, VarType::Boolean) {
                Ok(var) => var,
                Err(status) => return status,
            };
            if let Err(status) = settable(inst, F, var) {
                return status;
            }
        }
        // SAFETY: value points to nvr booleans (this function's contract).
        let Some(values) = (unsafe { slice(value, nvr) }) else {
            return null(inst, F, "value[]");
        };
        for (&raw, &x) in vrs.iter().zip(values) {
            inst.model.set_boolean(raw, x != FALSE);
        }
        OK
    })
}

/// # Safety
/// See the module's safety contract: `vr` and `value` point to `nvr` elements each.
pub unsafe fn set_string<M: Model>(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const *const c_char,
) -> Status {
    // SAFETY: forwarded with this function's contract.
    unsafe {
        no_variables_of_type::<M, _>(
            c,
            "fmi2SetString",
            mask::SET_OTHER,
            "String",
            vr,
            nvr,
            value,
        )
    }
}

// ---------------------------------------------------------------------------------------------
// FMU state
// ---------------------------------------------------------------------------------------------

/// # Safety
/// See the module's safety contract: `state` points to a readable and writable `fmi2FMUstate`
/// (null, or a state this instance returned, which is then overwritten in place).
pub unsafe fn get_fmu_state<M: Model>(c: Component, state: *mut FmuState) -> Status {
    const F: &str = "fmi2GetFMUstate";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        if state.is_null() {
            return null(inst, F, "FMUstate");
        }
        let snap = inst.model.state();
        // SAFETY: state is non-null and points to the importer's fmi2FMUstate variable (this
        // function's contract); its value is only compared with this instance's handles.
        unsafe { *state = inst.put_state(*state, snap) };
        OK
    })
}

/// `c` and `state` may be any values: they are looked up, never trusted.
pub fn set_fmu_state<M: Model>(c: Component, state: FmuState) -> Status {
    const F: &str = "fmi2SetFMUstate";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        if state.is_null() {
            return null(inst, F, "FMUstate");
        }
        match inst.state(state).cloned() {
            Some(snap) => {
                inst.model.restore(&snap);
                OK
            }
            None => inst.error(&foreign_state(F, "FMUstate")),
        }
    })
}

/// # Safety
/// See the module's safety contract: `state` points to a readable and writable `fmi2FMUstate`
/// (whose value may be anything; null is a no-op).
pub unsafe fn free_fmu_state<M: Model>(c: Component, state: *mut FmuState) -> Status {
    const F: &str = "fmi2FreeFMUstate";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        if state.is_null() {
            return null(inst, F, "FMUstate");
        }
        // SAFETY: non-null, points to the importer's fmi2FMUstate variable (this function's
        // contract).
        let handle = unsafe { *state };
        if handle.is_null() {
            return OK;
        }
        if !inst.free_state(handle) {
            return inst.error(&foreign_state(F, "*FMUstate"));
        }
        // SAFETY: as above.
        unsafe { *state = std::ptr::null_mut() };
        OK
    })
}

/// # Safety
/// See the module's safety contract: `size` points to a writable `size_t`.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: Component,
    state: FmuState,
    size: *mut usize,
) -> Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        if size.is_null() {
            return null(inst, F, "size");
        }
        let Some(snap) = inst.state(state) else {
            return inst.error(&foreign_state(F, "FMUstate"));
        };
        let n = M::encode(snap).len();
        // SAFETY: non-null and writable (this function's contract).
        unsafe { *size = n };
        OK
    })
}

/// # Safety
/// See the module's safety contract: `serialized` points to `size` writable bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: Component,
    state: FmuState,
    serialized: *mut u8,
    size: usize,
) -> Status {
    const F: &str = "fmi2SerializeFMUstate";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        let Some(snap) = inst.state(state) else {
            return inst.error(&foreign_state(F, "FMUstate"));
        };
        let bytes = M::encode(snap);
        let need = bytes.len();
        if size < need {
            return inst.error(&format!(
                "{F}: size = {size} is smaller than the {need} bytes of a state"
            ));
        }
        // SAFETY: serialized points to size >= need writable bytes (this function's contract).
        let Some(out) = (unsafe { slice_mut(serialized, need) }) else {
            return null(inst, F, "serializedState[]");
        };
        out.copy_from_slice(&bytes);
        OK
    })
}

/// # Safety
/// See the module's safety contract: `serialized` points to `size` bytes and `state` to a
/// readable and writable `fmi2FMUstate`.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: Component,
    serialized: *const u8,
    size: usize,
    state: *mut FmuState,
) -> Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        if state.is_null() {
            return null(inst, F, "FMUstate");
        }
        // SAFETY: serialized points to size bytes (this function's contract).
        let Some(bytes) = (unsafe { slice(serialized, size) }) else {
            return null(inst, F, "serializedState[]");
        };
        match inst.model.decode(bytes) {
            Ok(snap) => {
                // SAFETY: state is non-null and points to the importer's fmi2FMUstate variable
                // (this function's contract); its value is only compared with our handles.
                unsafe { *state = inst.put_state(*state, snap) };
                OK
            }
            Err(e) => inst.error(&format!("{F}: {e}")),
        }
    })
}

// ---------------------------------------------------------------------------------------------
// Directional derivatives
// ---------------------------------------------------------------------------------------------

/// # Safety
/// See the module's safety contract: `v_unknown_ref` and `dv_unknown` point to `n_unknown`
/// elements, `v_known_ref` and `dv_known` to `n_known`.
pub unsafe fn get_directional_derivative<M: Model>(
    c: Component,
    v_unknown_ref: *const ValueReference,
    n_unknown: usize,
    v_known_ref: *const ValueReference,
    n_known: usize,
    dv_known: *const f64,
    dv_unknown: *mut f64,
) -> Status {
    const F: &str = "fmi2GetDirectionalDerivative";
    with_instance::<M>(c, F, mask::DIRECTIONAL_DERIVATIVE, |inst| {
        // SAFETY: the four arrays have the lengths this function's contract says.
        let Some(unknown) = (unsafe { slice(v_unknown_ref, n_unknown) }) else {
            return null(inst, F, "vUnknown_ref[]");
        };
        // SAFETY: as above.
        let Some(known) = (unsafe { slice(v_known_ref, n_known) }) else {
            return null(inst, F, "vKnown_ref[]");
        };
        // SAFETY: as above.
        let Some(seed) = (unsafe { slice(dv_known, n_known) }) else {
            return null(inst, F, "dvKnown[]");
        };
        // SAFETY: as above.
        let Some(result) = (unsafe { slice_mut(dv_unknown, n_unknown) }) else {
            return null(inst, F, "dvUnknown[]");
        };
        if !M::PROVIDES_DIRECTIONAL_DERIVATIVE {
            return inst.error(&format!(
                "{F}: not supported: this FMU declares providesDirectionalDerivative=\"false\""
            ));
        }
        for (j, (&raw, &dv)) in known.iter().zip(seed).enumerate() {
            if !inst
                .model
                .variable(raw)
                .is_some_and(|v| v.causality == Causality::Input)
            {
                return inst.error(&format!(
                    "{F}: vKnown_ref[{j}] = {raw} is not an input of this FMU"
                ));
            }
            if !dv.is_finite() {
                return inst.error(&format!("{F}: dvKnown[{j}] = {dv} is not finite"));
            }
        }
        for (i, &raw) in unknown.iter().enumerate() {
            let var = inst.model.variable(raw);
            if let Some(v) = var.filter(|v| v.ty != VarType::Real) {
                return inst.error(&format!(
                    "{F}: vUnknown_ref[{i}] = {raw} is the {} {} `{}`, which has no \
                     derivative",
                    v.ty.name(),
                    v.causality.name(),
                    v.name.as_ref()
                ));
            }
            if !var.is_some_and(|v| v.causality == Causality::Output) {
                return inst.error(&format!(
                    "{F}: vUnknown_ref[{i}] = {raw} is not an output of this FMU"
                ));
            }
        }
        if let Err(e) = inst
            .model
            .directional_derivative(unknown, known, seed, result)
        {
            return inst.error(&format!("{F}: {e}"));
        }
        OK
    })
}

// ---------------------------------------------------------------------------------------------
// Co-simulation
// ---------------------------------------------------------------------------------------------

/// No array is read: the call is always rejected.
pub fn set_real_input_derivatives<M: Model>(
    c: Component,
    _vr: *const ValueReference,
    _nvr: usize,
    _order: *const c_int,
    _value: *const f64,
) -> Status {
    const F: &str = "fmi2SetRealInputDerivatives";
    with_instance::<M>(c, F, mask::SET_REAL_INPUT_DERIVATIVES, |inst| {
        inst.error(&format!(
            "{F}: not supported: this FMU declares canInterpolateInputs=\"false\""
        ))
    })
}

/// No array is written: the call is always rejected.
pub fn get_real_output_derivatives<M: Model>(
    c: Component,
    _vr: *const ValueReference,
    _nvr: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> Status {
    const F: &str = "fmi2GetRealOutputDerivatives";
    with_instance::<M>(c, F, mask::GET_REAL_OUTPUT_DERIVATIVES, |inst| {
        inst.error(&format!(
            "{F}: not supported: this FMU declares maxOutputDerivativeOrder=\"0\""
        ))
    })
}

/// `c` may be any value: it is looked up, never trusted.
pub fn do_step<M: Model>(
    c: Component,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior: Boolean,
) -> Status {
    const F: &str = "fmi2DoStep";
    let (t, h) = (current_communication_point, communication_step_size);
    with_instance::<M>(c, F, mask::DO_STEP, |inst| {
        match take_step(&mut inst.model, &inst.log, inst.stop_time, F, t, h) {
            Ok(()) => OK,
            Err(StepRefused::Fail(m)) => inst.fail(&m),
            // Refused before anything changed: the instance stays in mode StepComplete.
            Err(StepRefused::Refused(m)) => inst.error(&m),
        }
    })
}

/// `c` may be any value: it is looked up, never trusted.
pub fn cancel_step<M: Model>(c: Component) -> Status {
    // Steps are never asynchronous, so mode StepInProgress is never reached and the mask
    // rejects every call with "illegal call sequence".
    with_instance::<M>(c, "fmi2CancelStep", mask::CANCEL_STEP, |_| OK)
}

/// Runs `body` with the status out-pointer `value` (null is rejected).
///
/// # Safety
/// A non-null `value` points to a writable `T`.
unsafe fn status_query<M: Model, T>(
    c: Component,
    function: &str,
    value: *mut T,
    body: impl FnOnce(&mut Instance<M>, &mut T) -> Status,
) -> Status {
    with_instance::<M>(c, function, mask::GET_STATUS, |inst| {
        // SAFETY: non-null checked by as_mut; writable by this function's contract.
        match unsafe { value.as_mut() } {
            Some(v) => body(inst, v),
            None => null(inst, function, "value"),
        }
    })
}

fn not_available<M: Model>(inst: &Instance<M>, function: &str, kind: c_int) -> Status {
    inst.log.log(
        DISCARD,
        LogCategory::Warning,
        &format!("{function}: status kind {kind} is not available (steps complete synchronously)"),
    );
    DISCARD
}

/// # Safety
/// See the module's safety contract: `value` points to a writable `fmi2Status`.
pub unsafe fn get_status<M: Model>(c: Component, kind: c_int, value: *mut Status) -> Status {
    const F: &str = "fmi2GetStatus";
    // SAFETY: value is as this function's contract says.
    unsafe { status_query::<M, _>(c, F, value, |inst, _| not_available(inst, F, kind)) }
}

/// # Safety
/// See the module's safety contract: `value` points to a writable `fmi2Real`.
pub unsafe fn get_real_status<M: Model>(c: Component, kind: c_int, value: *mut f64) -> Status {
    const F: &str = "fmi2GetRealStatus";
    // SAFETY: value is as this function's contract says.
    unsafe {
        status_query::<M, _>(c, F, value, |inst, v| {
            if kind == LAST_SUCCESSFUL_TIME {
                *v = inst.model.time();
                OK
            } else {
                not_available(inst, F, kind)
            }
        })
    }
}

/// # Safety
/// See the module's safety contract: `value` points to a writable `fmi2Integer`.
pub unsafe fn get_integer_status<M: Model>(c: Component, kind: c_int, value: *mut c_int) -> Status {
    const F: &str = "fmi2GetIntegerStatus";
    // SAFETY: value is as this function's contract says.
    unsafe { status_query::<M, _>(c, F, value, |inst, _| not_available(inst, F, kind)) }
}

/// # Safety
/// See the module's safety contract: `value` points to a writable `fmi2Boolean`.
pub unsafe fn get_boolean_status<M: Model>(
    c: Component,
    kind: c_int,
    value: *mut Boolean,
) -> Status {
    const F: &str = "fmi2GetBooleanStatus";
    // SAFETY: value is as this function's contract says.
    unsafe {
        status_query::<M, _>(c, F, value, |inst, v| {
            if kind == TERMINATED {
                *v = if inst.model.terminated() { TRUE } else { FALSE };
                OK
            } else {
                not_available(inst, F, kind)
            }
        })
    }
}

/// # Safety
/// See the module's safety contract: `value` points to a writable `fmi2String`.
pub unsafe fn get_string_status<M: Model>(
    c: Component,
    kind: c_int,
    value: *mut *const c_char,
) -> Status {
    const F: &str = "fmi2GetStringStatus";
    // SAFETY: value is as this function's contract says.
    unsafe { status_query::<M, _>(c, F, value, |inst, _| not_available(inst, F, kind)) }
}
