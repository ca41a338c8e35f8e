//! The exported FMI 2.0 co-simulation functions. Each one looks the instance up in the registry
//! of live instances (a freed, foreign or random pointer is rejected without being read), checks
//! the allowed-call mask and its pointer arguments, runs inside `catch_unwind` (no panic crosses
//! the C boundary), and reports every rejection through the logger with a message naming the
//! function and the offending argument.
//!
//! # Safety of the exported functions
//!
//! Every `fmi2*` function is `unsafe` for the one reason FMI 2.0 gives: its array and
//! out-pointer arguments are read and written as the standard describes them, which the function
//! cannot check beyond null. So, for each function:
//! - the component `c` may be any value: it is looked up, never trusted;
//! - FMU states (`fmi2FMUstate`) may be any value: they are looked up among the instance's own;
//! - a non-null array argument points to as many valid elements as its length argument says
//!   (`vr`/`value` to `nvr`, `serializedState` to `size` bytes, ...), a non-null out-pointer
//!   points to writable memory of its type, a non-null C string is NUL-terminated;
//! - one instance is not called from two threads at once (FMI 2.0, section 2.1.5).
#![allow(non_snake_case)]

use super::instance::{Instance, Mode, log_to, mask};
use super::registry;
use super::types::*;
use crate::model::{self, Model};
use crate::snapshot::{self, Snapshot};
use crate::vars::{Causality, INPUTS, LogCategory, VarType, Vr};
use std::ffi::{CStr, CString, c_char, c_int};
use std::panic::{AssertUnwindSafe, catch_unwind};

static VERSION: &CStr = c"2.0";
static TYPES_PLATFORM: &CStr = c"default";

/// Runs `body` on the instance behind `c` if it is live and `function` is allowed in its mode.
/// A component that is not live (null, freed, foreign, random) gets fmi2Error and no message:
/// without an instance there is no logger to reach.
fn with_instance(
    c: Component,
    function: &str,
    allowed: u32,
    body: impl FnOnce(&mut Instance) -> Status,
) -> Status {
    let Some(ptr) = registry::lookup(c) else {
        return ERROR;
    };
    let ptr = ptr.as_ptr();
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `ptr` is live in the registry, so it is a boxed Instance that
        // fmi2FreeInstance has not freed; FMI 2.0 forbids concurrent calls on one instance, so
        // this is the only reference to it for the duration of the call.
        let inst = unsafe { &mut *ptr };
        if !inst.allowed(function, allowed) {
            return ERROR;
        }
        body(inst)
    }));
    match result {
        Ok(status) => status,
        Err(_) => {
            // SAFETY: as above; the reference of the unwound closure is gone.
            let inst = unsafe { &mut *ptr };
            inst.mode = Mode::Fatal;
            inst.log(
                FATAL,
                LogCategory::Error,
                &format!("{function}: internal error (panic caught at the FMI boundary)"),
            );
            FATAL
        }
    }
}

/// `ptr` may be null only when `n == 0`; otherwise the slice it points to.
///
/// # Safety
/// A non-null `ptr` points to `n` initialized `T` that stay valid and unaliased by writes for
/// `'a`.
unsafe fn slice<'a, T>(ptr: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if ptr.is_null() {
        None
    } else {
        // SAFETY: non-null and, by this function's contract, pointing to n valid elements.
        Some(unsafe { std::slice::from_raw_parts(ptr, n) })
    }
}

/// The mutable counterpart of [`slice`].
///
/// # Safety
/// A non-null `ptr` points to `n` writable `T`, not otherwise accessed during `'a`.
unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if ptr.is_null() {
        None
    } else {
        // SAFETY: non-null and, by this function's contract, pointing to n writable elements.
        Some(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
    }
}

fn null(inst: &Instance, function: &str, argument: &str) -> Status {
    inst.error(&format!(
        "{function}: argument {argument} is a null pointer"
    ))
}

/// The UTF-8 text of a C string; `None` for null or non-UTF-8.
///
/// # Safety
/// A non-null `p` points to a NUL-terminated string valid for `'a`.
unsafe fn c_str<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: non-null and NUL-terminated by this function's contract.
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
}

/// The message for an FMU state that is not one of this instance's live states.
fn foreign_state(function: &str, argument: &str) -> String {
    format!(
        "{function}: {argument} is not a live FMU state of this instance (null, already freed, \
         made by another instance, or not an FMU state at all)"
    )
}

// ---------------------------------------------------------------------------------------------
// Inquire platform and version, logging
// ---------------------------------------------------------------------------------------------

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    TYPES_PLATFORM.as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    VERSION.as_ptr()
}

/// # Safety
/// See the module's safety contract: `categories` points to `n_categories` C strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Component,
    logging_on: Boolean,
    n_categories: usize,
    categories: *const *const c_char,
) -> Status {
    const F: &str = "fmi2SetDebugLogging";
    with_instance(c, F, mask::SET_DEBUG_LOGGING, |inst| {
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
        match inst.set_debug_logging(logging_on != FALSE, &names) {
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
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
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
            instantiate(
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
unsafe fn instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    fmu_guid: *const c_char,
    fmu_resource_location: *const c_char,
    callbacks: &CallbackFunctions,
    logging_on: bool,
) -> Result<Instance, (CString, String)> {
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
    let want = crate::description::guid();
    if guid != want {
        return fail(format!(
            "fmuGUID `{guid}` does not match this binary's GUID `{want}` \
             (modelDescription.xml and binary come from different builds)"
        ));
    }
    // SAFETY: null or NUL-terminated (this function's contract).
    let Some(location) = (unsafe { c_str(fmu_resource_location) }) else {
        return fail(
            "argument fmuResourceLocation is a null pointer (the start values are read from \
             resources/start-values.txt)"
                .into(),
        );
    };
    let dir = crate::uri::file_uri_to_path(location).map_err(|m| (name.clone(), m))?;
    let start = crate::startfile::read(&dir).map_err(|e| (name.clone(), e.to_string()))?;
    let inst = Instance::new(name.clone(), callbacks, logging_on, start);
    inst.event(&format!(
        "fmi2Instantiate: resources at {} (start values read from {})",
        dir.display(),
        crate::startfile::FILE_NAME
    ));
    Ok(inst)
}

/// Frees a live instance and all its FMU states; any other value is ignored (the function
/// returns nothing to report it with).
///
/// # Safety
/// See the module's safety contract (`c` may be any value).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
    let _ = catch_unwind(AssertUnwindSafe(|| drop(registry::unregister(c))));
}

/// # Safety
/// See the module's safety contract (`c` may be any value).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Component,
    _tolerance_defined: Boolean,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: Boolean,
    stop_time: f64,
) -> Status {
    const F: &str = "fmi2SetupExperiment";
    with_instance(c, F, mask::SETUP_EXPERIMENT, |inst| {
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
        inst.model.time = start_time;
        inst.stop_time = stop;
        inst.invalidate();
        OK
    })
}

/// # Safety
/// See the module's safety contract (`c` may be any value).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Component) -> Status {
    with_instance(
        c,
        "fmi2EnterInitializationMode",
        mask::ENTER_INITIALIZATION_MODE,
        |inst| {
            inst.mode = Mode::InitializationMode;
            OK
        },
    )
}

/// # Safety
/// See the module's safety contract (`c` may be any value).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Component) -> Status {
    with_instance(
        c,
        "fmi2ExitInitializationMode",
        mask::EXIT_INITIALIZATION_MODE,
        |inst| {
            inst.mode = Mode::StepComplete;
            inst.event(&format!(
                "initialized at t = {} with K = {:?}",
                inst.model.time, inst.model.params.k
            ));
            OK
        },
    )
}

/// # Safety
/// See the module's safety contract (`c` may be any value).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: Component) -> Status {
    with_instance(c, "fmi2Terminate", mask::TERMINATE, |inst| {
        inst.mode = Mode::Terminated;
        OK
    })
}

/// # Safety
/// See the module's safety contract (`c` may be any value).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: Component) -> Status {
    with_instance(c, "fmi2Reset", mask::RESET, |inst| {
        inst.reset();
        OK
    })
}

// ---------------------------------------------------------------------------------------------
// Getting and setting variable values
// ---------------------------------------------------------------------------------------------

/// `Err` with the reason (to follow "vr[i] = raw") if `v` is not of type `want`.
fn of_type(v: Vr, want: VarType) -> Result<(), String> {
    let var = v.variable();
    if var.ty == want {
        Ok(())
    } else {
        Err(format!(
            "is the {} variable `{}`, not of type {} (use fmi2Get{}/fmi2Set{})",
            var.ty.name(),
            var.name,
            want.name(),
            var.ty.name(),
            var.ty.name()
        ))
    }
}

/// # Safety
/// See the module's safety contract: `vr` points to `nvr` value references, `value` to `nvr`
/// writable reals.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut f64,
) -> Status {
    const F: &str = "fmi2GetReal";
    with_instance(c, F, mask::GET, |inst| {
        // SAFETY: vr points to nvr value references (this function's contract).
        let Some(vrs) = (unsafe { slice(vr, nvr) }) else {
            return null(inst, F, "vr[]");
        };
        // SAFETY: value points to nvr writable reals (this function's contract).
        let Some(values) = (unsafe { slice_mut(value, nvr) }) else {
            return null(inst, F, "value[]");
        };
        let mut outputs = None;
        for (i, (&raw, slot)) in vrs.iter().zip(values.iter_mut()).enumerate() {
            let Some(v) = Vr::from_raw(raw) else {
                return inst.error(&format!(
                    "{F}: vr[{i}] = {raw} is not a value reference of this FMU"
                ));
            };
            if let Err(e) = of_type(v, VarType::Real) {
                return inst.error(&format!("{F}: vr[{i}] = {raw} {e}"));
            }
            *slot = match inst.model.get(v) {
                Some(x) => x,
                None => {
                    let out = *outputs.get_or_insert_with(|| inst.outputs());
                    model::output(&out, v).unwrap_or(f64::NAN)
                }
            };
            if !slot.is_finite() {
                // Every stored value is finite, but the law can overflow (e.g. K and e near
                // 1e300): report it instead of handing the importer a NaN.
                return inst.error(&format!(
                    "{F}: vr[{i}] = {raw}: output `{}` = {} is not finite at the current \
                     parameters and inputs (the law overflowed)",
                    v.variable().name,
                    *slot
                ));
            }
        }
        OK
    })
}

/// # Safety
/// See the module's safety contract: `vr` and `value` point to `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const f64,
) -> Status {
    const F: &str = "fmi2SetReal";
    with_instance(c, F, mask::SET_REAL, |inst| {
        // SAFETY: vr points to nvr value references (this function's contract).
        let Some(vrs) = (unsafe { slice(vr, nvr) }) else {
            return null(inst, F, "vr[]");
        };
        // SAFETY: value points to nvr reals (this function's contract).
        let Some(values) = (unsafe { slice(value, nvr) }) else {
            return null(inst, F, "value[]");
        };
        // Check everything first: a rejected call stores nothing.
        let mut checked = Vec::with_capacity(nvr);
        for (i, (&raw, &x)) in vrs.iter().zip(values).enumerate() {
            let Some(v) = Vr::from_raw(raw) else {
                return inst.error(&format!(
                    "{F}: vr[{i}] = {raw} is not a value reference of this FMU"
                ));
            };
            if let Err(e) = of_type(v, VarType::Real) {
                return inst.error(&format!("{F}: vr[{i}] = {raw} {e}"));
            }
            let var = v.variable();
            match var.causality {
                Causality::Output => {
                    return inst.error(&format!(
                        "{F}: `{}` (vr {raw}) is an output and cannot be set",
                        var.name
                    ));
                }
                Causality::Parameter if inst.mode == Mode::StepComplete => {
                    return inst.error(&format!(
                        "{F}: `{}` (vr {raw}) is a fixed parameter: set it before \
                         fmi2ExitInitializationMode",
                        var.name
                    ));
                }
                _ => {}
            }
            if let Err(e) = Model::check(v, x) {
                return inst.error(&format!("{F}: value[{i}]: {e}"));
            }
            checked.push((v, x));
        }
        for (v, x) in checked {
            // Checked above, cannot fail.
            let _ = inst.model.set(v, x);
        }
        if nvr > 0 {
            inst.invalidate();
        }
        OK
    })
}

/// Get/set of a type this FMU has no variables of: fine for nvr = 0, an error naming the first
/// value reference otherwise. Only the pointers' nullness is looked at.
fn no_variables_of_type<T>(
    c: Component,
    function: &str,
    allowed: u32,
    type_name: &str,
    vr: *const ValueReference,
    nvr: usize,
    value: *const T,
) -> Status {
    with_instance(c, function, allowed, |inst| {
        if nvr == 0 {
            return OK;
        }
        if vr.is_null() {
            return null(inst, function, "vr[]");
        }
        if value.is_null() {
            return null(inst, function, "value[]");
        }
        // SAFETY: vr is non-null and points to nvr >= 1 value references (the exported
        // function's contract).
        let raw = unsafe { *vr };
        inst.error(&format!(
            "{function}: vr[0] = {raw}: this FMU has no {type_name} variables \
             (its variables are Real, except the Integer output `limited`)"
        ))
    })
}

/// # Safety
/// See the module's safety contract: `vr` points to `nvr` value references, `value` to `nvr`
/// writable integers.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut c_int,
) -> Status {
    const F: &str = "fmi2GetInteger";
    with_instance(c, F, mask::GET, |inst| {
        // SAFETY: vr points to nvr value references (this function's contract).
        let Some(vrs) = (unsafe { slice(vr, nvr) }) else {
            return null(inst, F, "vr[]");
        };
        // SAFETY: value points to nvr writable integers (this function's contract).
        let Some(values) = (unsafe { slice_mut(value, nvr) }) else {
            return null(inst, F, "value[]");
        };
        // Check every value reference first: a rejected call writes nothing.
        let mut checked = Vec::with_capacity(nvr);
        for (i, &raw) in vrs.iter().enumerate() {
            let Some(v) = Vr::from_raw(raw) else {
                return inst.error(&format!(
                    "{F}: vr[{i}] = {raw} is not a value reference of this FMU"
                ));
            };
            if let Err(e) = of_type(v, VarType::Integer) {
                return inst.error(&format!("{F}: vr[{i}] = {raw} {e}"));
            }
            checked.push(v);
        }
        if checked.is_empty() {
            return OK;
        }
        let out = inst.outputs();
        for (slot, v) in values.iter_mut().zip(checked) {
            // Every Integer variable is an output (checked by the table's tests).
            *slot = model::output_integer(&out, v).unwrap_or(0);
        }
        OK
    })
}

/// # Safety
/// See the module's safety contract: `vr` and `value` point to `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut Boolean,
) -> Status {
    no_variables_of_type(c, "fmi2GetBoolean", mask::GET, "Boolean", vr, nvr, value)
}

/// # Safety
/// See the module's safety contract: `vr` and `value` point to `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut *const c_char,
) -> Status {
    no_variables_of_type(c, "fmi2GetString", mask::GET, "String", vr, nvr, value)
}

/// # Safety
/// See the module's safety contract: `vr` and `value` point to `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const c_int,
) -> Status {
    const F: &str = "fmi2SetInteger";
    with_instance(c, F, mask::SET_OTHER, |inst| {
        // SAFETY: vr points to nvr value references (this function's contract).
        let Some(vrs) = (unsafe { slice(vr, nvr) }) else {
            return null(inst, F, "vr[]");
        };
        if nvr > 0 && value.is_null() {
            return null(inst, F, "value[]");
        }
        // The only Integer variable is the output `limited`, so any value reference is
        // rejected; the first one is named.
        let Some(&raw) = vrs.first() else {
            return OK;
        };
        let Some(v) = Vr::from_raw(raw) else {
            return inst.error(&format!(
                "{F}: vr[0] = {raw} is not a value reference of this FMU"
            ));
        };
        if let Err(e) = of_type(v, VarType::Integer) {
            return inst.error(&format!("{F}: vr[0] = {raw} {e}"));
        }
        inst.error(&format!(
            "{F}: `{}` (vr {raw}) is an output and cannot be set",
            v.variable().name
        ))
    })
}

/// # Safety
/// See the module's safety contract: `vr` and `value` point to `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const Boolean,
) -> Status {
    no_variables_of_type(
        c,
        "fmi2SetBoolean",
        mask::SET_OTHER,
        "Boolean",
        vr,
        nvr,
        value,
    )
}

/// # Safety
/// See the module's safety contract: `vr` and `value` point to `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const *const c_char,
) -> Status {
    no_variables_of_type(
        c,
        "fmi2SetString",
        mask::SET_OTHER,
        "String",
        vr,
        nvr,
        value,
    )
}

// ---------------------------------------------------------------------------------------------
// FMU state
// ---------------------------------------------------------------------------------------------

/// # Safety
/// See the module's safety contract: `state` points to a readable and writable `fmi2FMUstate`
/// (null, or a state this instance returned, which is then overwritten in place).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Component, state: *mut FmuState) -> Status {
    const F: &str = "fmi2GetFMUstate";
    with_instance(c, F, mask::FMU_STATE, |inst| {
        if state.is_null() {
            return null(inst, F, "FMUstate");
        }
        let snap = inst.snapshot();
        // SAFETY: state is non-null and points to the importer's fmi2FMUstate variable (this
        // function's contract); its value is only compared with this instance's handles.
        unsafe { *state = inst.put_state(*state, snap) };
        OK
    })
}

/// # Safety
/// See the module's safety contract (`state` may be any value).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Component, state: FmuState) -> Status {
    const F: &str = "fmi2SetFMUstate";
    with_instance(c, F, mask::FMU_STATE, |inst| {
        if state.is_null() {
            return null(inst, F, "FMUstate");
        }
        match inst.state(state).copied() {
            Some(snap) => {
                inst.restore(&snap);
                OK
            }
            None => inst.error(&foreign_state(F, "FMUstate")),
        }
    })
}

/// # Safety
/// See the module's safety contract: `state` points to a readable and writable `fmi2FMUstate`
/// (whose value may be anything; null is a no-op).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Component, state: *mut FmuState) -> Status {
    const F: &str = "fmi2FreeFMUstate";
    with_instance(c, F, mask::FMU_STATE, |inst| {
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
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Component,
    state: FmuState,
    size: *mut usize,
) -> Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    with_instance(c, F, mask::FMU_STATE, |inst| {
        if size.is_null() {
            return null(inst, F, "size");
        }
        if inst.state(state).is_none() {
            return inst.error(&foreign_state(F, "FMUstate"));
        }
        // SAFETY: non-null and writable (this function's contract).
        unsafe { *size = snapshot::serialized_size() };
        OK
    })
}

/// # Safety
/// See the module's safety contract: `serialized` points to `size` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Component,
    state: FmuState,
    serialized: *mut u8,
    size: usize,
) -> Status {
    const F: &str = "fmi2SerializeFMUstate";
    with_instance(c, F, mask::FMU_STATE, |inst| {
        let Some(snap) = inst.state(state) else {
            return inst.error(&foreign_state(F, "FMUstate"));
        };
        let bytes = snap.encode();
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
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Component,
    serialized: *const u8,
    size: usize,
    state: *mut FmuState,
) -> Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    with_instance(c, F, mask::FMU_STATE, |inst| {
        if state.is_null() {
            return null(inst, F, "FMUstate");
        }
        // SAFETY: serialized points to size bytes (this function's contract).
        let Some(bytes) = (unsafe { slice(serialized, size) }) else {
            return null(inst, F, "serializedState[]");
        };
        match Snapshot::decode(bytes) {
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
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Component,
    v_unknown_ref: *const ValueReference,
    n_unknown: usize,
    v_known_ref: *const ValueReference,
    n_known: usize,
    dv_known: *const f64,
    dv_unknown: *mut f64,
) -> Status {
    const F: &str = "fmi2GetDirectionalDerivative";
    with_instance(c, F, mask::DIRECTIONAL_DERIVATIVE, |inst| {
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
        let mut columns = Vec::with_capacity(n_known);
        for (j, (&raw, &dv)) in known.iter().zip(seed).enumerate() {
            let col = Vr::from_raw(raw).and_then(|v| INPUTS.iter().position(|&i| i == v));
            let Some(col) = col else {
                return inst.error(&format!(
                    "{F}: vKnown_ref[{j}] = {raw} is not an input of this FMU"
                ));
            };
            if !dv.is_finite() {
                return inst.error(&format!("{F}: dvKnown[{j}] = {dv} is not finite"));
            }
            columns.push((col, dv));
        }
        let jac = inst.model.jacobian();
        let mut rows = Vec::with_capacity(n_unknown);
        for (i, &raw) in unknown.iter().enumerate() {
            let v = Vr::from_raw(raw);
            if let Some(v) = v.filter(|v| v.variable().ty != VarType::Real) {
                return inst.error(&format!(
                    "{F}: vUnknown_ref[{i}] = {raw} is the {} output `{}`, which has no \
                     derivative",
                    v.variable().ty.name(),
                    v.variable().name
                ));
            }
            let row = v.and_then(|v| model::jacobian_row(&jac, v));
            let Some(row) = row else {
                return inst.error(&format!(
                    "{F}: vUnknown_ref[{i}] = {raw} is not an output of this FMU"
                ));
            };
            rows.push(row);
        }
        for (i, (out, row)) in result.iter_mut().zip(rows).enumerate() {
            *out = columns.iter().map(|&(col, dv)| row[col] * dv).sum();
            if !out.is_finite() {
                return inst.error(&format!(
                    "{F}: dvUnknown[{i}] = {} is not finite at the current parameters and \
                     inputs (the law's Jacobian overflowed)",
                    *out
                ));
            }
        }
        OK
    })
}

// ---------------------------------------------------------------------------------------------
// Co-simulation
// ---------------------------------------------------------------------------------------------

/// # Safety
/// See the module's safety contract (no array is read: the call is always rejected).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Component,
    _vr: *const ValueReference,
    _nvr: usize,
    _order: *const c_int,
    _value: *const f64,
) -> Status {
    const F: &str = "fmi2SetRealInputDerivatives";
    with_instance(c, F, mask::SET_REAL_INPUT_DERIVATIVES, |inst| {
        inst.error(&format!(
            "{F}: not supported: this FMU declares canInterpolateInputs=\"false\""
        ))
    })
}

/// # Safety
/// See the module's safety contract (no array is written: the call is always rejected).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Component,
    _vr: *const ValueReference,
    _nvr: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> Status {
    const F: &str = "fmi2GetRealOutputDerivatives";
    with_instance(c, F, mask::GET_REAL_OUTPUT_DERIVATIVES, |inst| {
        inst.error(&format!(
            "{F}: not supported: this FMU declares maxOutputDerivativeOrder=\"0\""
        ))
    })
}

/// The tolerance for "the communication point equals the FMU's time": 1e-9 relative (at least
/// 1e-9 s), far above the rounding of summing the step sizes (about 1e-16 per step) and far
/// below any step an importer would take.
fn time_tolerance(t: f64) -> f64 {
    1e-9 * t.abs().max(1.0)
}

/// # Safety
/// See the module's safety contract (`c` may be any value).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: Component,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior: Boolean,
) -> Status {
    const F: &str = "fmi2DoStep";
    let (t, h) = (current_communication_point, communication_step_size);
    with_instance(c, F, mask::DO_STEP, |inst| {
        let now = inst.model.time;
        if !t.is_finite() || !h.is_finite() {
            return inst.fail(&format!(
                "{F}: currentCommunicationPoint = {t} and communicationStepSize = {h} \
                 must be finite"
            ));
        }
        if h <= 0.0 {
            return inst.fail(&format!("{F}: communicationStepSize = {h} must be > 0"));
        }
        if (t - now).abs() > time_tolerance(now) {
            return inst.fail(&format!(
                "{F}: currentCommunicationPoint = {t} differs from the FMU's time {now} \
                 (the start time plus the completed steps)"
            ));
        }
        if let Some(stop) = inst.stop_time
            && now + h > stop + time_tolerance(stop)
        {
            return inst.fail(&format!(
                "{F}: a step of {h} from {now} passes stopTime = {stop}"
            ));
        }
        let next = now + h;
        if !next.is_finite() {
            // The FMU's time must stay a number: d(t) and every later check are evaluated on it.
            return inst.fail(&format!(
                "{F}: a step of {h} from {now} overflows the FMU's time to {next}"
            ));
        }
        inst.model.time = next;
        inst.invalidate();
        OK
    })
}

/// # Safety
/// See the module's safety contract (`c` may be any value).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: Component) -> Status {
    // Steps are never asynchronous, so mode StepInProgress is never reached and the mask
    // rejects every call with "illegal call sequence".
    with_instance(c, "fmi2CancelStep", mask::CANCEL_STEP, |_| OK)
}

/// Runs `body` with the status out-pointer `value` (null is rejected).
///
/// # Safety
/// A non-null `value` points to a writable `T`.
unsafe fn status_query<T>(
    c: Component,
    function: &str,
    value: *mut T,
    body: impl FnOnce(&mut Instance, &mut T) -> Status,
) -> Status {
    with_instance(c, function, mask::GET_STATUS, |inst| {
        // SAFETY: non-null checked by as_mut; writable by this function's contract.
        match unsafe { value.as_mut() } {
            Some(v) => body(inst, v),
            None => null(inst, function, "value"),
        }
    })
}

fn not_available(inst: &Instance, function: &str, kind: c_int) -> Status {
    inst.log(
        DISCARD,
        LogCategory::Warning,
        &format!("{function}: status kind {kind} is not available (steps complete synchronously)"),
    );
    DISCARD
}

/// # Safety
/// See the module's safety contract: `value` points to a writable `fmi2Status`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: Component, kind: c_int, value: *mut Status) -> Status {
    const F: &str = "fmi2GetStatus";
    // SAFETY: value is as this function's contract says.
    unsafe { status_query(c, F, value, |inst, _| not_available(inst, F, kind)) }
}

/// # Safety
/// See the module's safety contract: `value` points to a writable `fmi2Real`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: Component, kind: c_int, value: *mut f64) -> Status {
    const F: &str = "fmi2GetRealStatus";
    // SAFETY: value is as this function's contract says.
    unsafe {
        status_query(c, F, value, |inst, v| {
            if kind == LAST_SUCCESSFUL_TIME {
                *v = inst.model.time;
                OK
            } else {
                not_available(inst, F, kind)
            }
        })
    }
}

/// # Safety
/// See the module's safety contract: `value` points to a writable `fmi2Integer`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Component,
    kind: c_int,
    value: *mut c_int,
) -> Status {
    const F: &str = "fmi2GetIntegerStatus";
    // SAFETY: value is as this function's contract says.
    unsafe { status_query(c, F, value, |inst, _| not_available(inst, F, kind)) }
}

/// # Safety
/// See the module's safety contract: `value` points to a writable `fmi2Boolean`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Component,
    kind: c_int,
    value: *mut Boolean,
) -> Status {
    const F: &str = "fmi2GetBooleanStatus";
    // SAFETY: value is as this function's contract says.
    unsafe {
        status_query(c, F, value, |inst, v| {
            if kind == TERMINATED {
                // The controller never asks to end the simulation.
                *v = FALSE;
                OK
            } else {
                not_available(inst, F, kind)
            }
        })
    }
}

/// # Safety
/// See the module's safety contract: `value` points to a writable `fmi2String`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Component,
    kind: c_int,
    value: *mut *const c_char,
) -> Status {
    const F: &str = "fmi2GetStringStatus";
    // SAFETY: value is as this function's contract says.
    unsafe { status_query(c, F, value, |inst, _| not_available(inst, F, kind)) }
}
