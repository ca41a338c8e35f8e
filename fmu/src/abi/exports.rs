//! The exported FMI 2.0 co-simulation functions. Each one checks the instance pointer, the
//! allowed-call mask and its pointer arguments, runs inside `catch_unwind` (no panic crosses the
//! C boundary), and reports every rejection through the logger with a message naming the function
//! and the offending argument.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use super::instance::{INSTANCE_TAG, Instance, Mode, STATE_TAG, StateBox, log_to, mask};
use super::types::*;
use crate::model::{self, Model};
use crate::snapshot::{self, Snapshot};
use crate::vars::{Causality, INPUTS, LogCategory, VarType, Vr};
use std::ffi::{CStr, CString, c_char, c_int};
use std::panic::{AssertUnwindSafe, catch_unwind};

static VERSION: &CStr = c"2.0";
static TYPES_PLATFORM: &CStr = c"default";

/// Runs `body` on the instance behind `c` if it is live and `function` is allowed in its mode.
unsafe fn with_instance(
    c: Component,
    function: &str,
    allowed: u32,
    body: impl FnOnce(&mut Instance) -> Status,
) -> Status {
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: a non-null component is one this binary returned from fmi2Instantiate; the tag
    // catches a freed or foreign pointer in the common cases.
    let inst = unsafe { &mut *(c as *mut Instance) };
    if inst.tag != INSTANCE_TAG {
        return ERROR;
    }
    if !inst.allowed(function, allowed) {
        return ERROR;
    }
    let ptr: *mut Instance = inst;
    match catch_unwind(AssertUnwindSafe(|| body(unsafe { &mut *ptr }))) {
        Ok(status) => status,
        Err(_) => {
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
unsafe fn slice<'a, T>(ptr: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if ptr.is_null() {
        None
    } else {
        Some(unsafe { std::slice::from_raw_parts(ptr, n) })
    }
}

unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if ptr.is_null() {
        None
    } else {
        Some(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
    }
}

fn null(inst: &Instance, function: &str, argument: &str) -> Status {
    inst.error(&format!(
        "{function}: argument {argument} is a null pointer"
    ))
}

unsafe fn c_str<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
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

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Component,
    logging_on: Boolean,
    n_categories: usize,
    categories: *const *const c_char,
) -> Status {
    const F: &str = "fmi2SetDebugLogging";
    unsafe {
        with_instance(c, F, mask::SET_DEBUG_LOGGING, |inst| {
            let Some(ptrs) = slice(categories, n_categories) else {
                return null(inst, F, "categories[]");
            };
            let mut names = Vec::with_capacity(ptrs.len());
            for (i, &p) in ptrs.iter().enumerate() {
                match c_str(p) {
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
}

// ---------------------------------------------------------------------------------------------
// Creation, initialization, termination
// ---------------------------------------------------------------------------------------------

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
    // SAFETY: non-null, points to the importer's callback struct; copied here.
    let callbacks = unsafe { *functions };
    let result = catch_unwind(AssertUnwindSafe(|| unsafe {
        instantiate(
            instance_name,
            fmu_type,
            fmu_guid,
            fmu_resource_location,
            &callbacks,
            logging_on != FALSE,
        )
    }));
    match result {
        Ok(Ok(inst)) => Box::into_raw(Box::new(inst)) as Component,
        Ok(Err((name, message))) => unsafe {
            log_to(
                callbacks.logger,
                callbacks.component_environment,
                &name,
                ERROR,
                LogCategory::Error,
                &format!("fmi2Instantiate: {message}"),
            );
            std::ptr::null_mut()
        },
        Err(_) => std::ptr::null_mut(),
    }
}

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
    let name = unsafe { CStr::from_ptr(instance_name) }.to_owned();
    let fail = |m: String| Err((name.clone(), m));
    if fmu_type != CO_SIMULATION {
        return fail(format!(
            "fmuType = {fmu_type}: this FMU supports co-simulation only (fmi2CoSimulation = 1)"
        ));
    }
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

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: see with_instance.
        let inst = unsafe { &mut *(c as *mut Instance) };
        if inst.tag != INSTANCE_TAG {
            return;
        }
        inst.tag = 0;
        drop(unsafe { Box::from_raw(c as *mut Instance) });
    }));
}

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
    unsafe {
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
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Component) -> Status {
    unsafe {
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
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Component) -> Status {
    unsafe {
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
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: Component) -> Status {
    unsafe {
        with_instance(c, "fmi2Terminate", mask::TERMINATE, |inst| {
            inst.mode = Mode::Terminated;
            OK
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: Component) -> Status {
    unsafe {
        with_instance(c, "fmi2Reset", mask::RESET, |inst| {
            inst.reset();
            OK
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Getting and setting variable values
// ---------------------------------------------------------------------------------------------

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut f64,
) -> Status {
    const F: &str = "fmi2GetReal";
    unsafe {
        with_instance(c, F, mask::GET, |inst| {
            let Some(vrs) = slice(vr, nvr) else {
                return null(inst, F, "vr[]");
            };
            let Some(values) = slice_mut(value, nvr) else {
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
            }
            OK
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const f64,
) -> Status {
    const F: &str = "fmi2SetReal";
    unsafe {
        with_instance(c, F, mask::SET_REAL, |inst| {
            let Some(vrs) = slice(vr, nvr) else {
                return null(inst, F, "vr[]");
            };
            let Some(values) = slice(value, nvr) else {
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
}

/// Get/set of a type this FMU has no variables of: fine for nvr = 0, an error naming the first
/// value reference otherwise.
unsafe fn no_variables_of_type<T>(
    c: Component,
    function: &str,
    allowed: u32,
    type_name: &str,
    vr: *const ValueReference,
    nvr: usize,
    value: *const T,
) -> Status {
    unsafe {
        with_instance(c, function, allowed, |inst| {
            let Some(vrs) = slice(vr, nvr) else {
                return null(inst, function, "vr[]");
            };
            if nvr > 0 && value.is_null() {
                return null(inst, function, "value[]");
            }
            match vrs.first() {
                None => OK,
                Some(raw) => inst.error(&format!(
                    "{function}: vr[0] = {raw}: this FMU has no {type_name} variables \
                     (its variables are Real, except the Integer output `limited`)"
                )),
            }
        })
    }
}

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

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut c_int,
) -> Status {
    const F: &str = "fmi2GetInteger";
    unsafe {
        with_instance(c, F, mask::GET, |inst| {
            let Some(vrs) = slice(vr, nvr) else {
                return null(inst, F, "vr[]");
            };
            let Some(values) = slice_mut(value, nvr) else {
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
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut Boolean,
) -> Status {
    unsafe { no_variables_of_type(c, "fmi2GetBoolean", mask::GET, "Boolean", vr, nvr, value) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut *const c_char,
) -> Status {
    unsafe { no_variables_of_type(c, "fmi2GetString", mask::GET, "String", vr, nvr, value) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const c_int,
) -> Status {
    const F: &str = "fmi2SetInteger";
    unsafe {
        with_instance(c, F, mask::SET_OTHER, |inst| {
            let Some(vrs) = slice(vr, nvr) else {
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
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const Boolean,
) -> Status {
    unsafe {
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
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const *const c_char,
) -> Status {
    unsafe {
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
}

// ---------------------------------------------------------------------------------------------
// FMU state
// ---------------------------------------------------------------------------------------------

/// The state behind `s` if it was allocated by this binary.
unsafe fn state_ref<'a>(s: FmuState) -> Option<&'a mut StateBox> {
    if s.is_null() {
        return None;
    }
    let b = unsafe { &mut *(s as *mut StateBox) };
    (b.tag == STATE_TAG).then_some(b)
}

/// Stores `snap` in `*slot`, reusing a state of ours that is already there.
unsafe fn put_state(slot: *mut FmuState, snap: Snapshot) {
    unsafe {
        if let Some(existing) = state_ref(*slot) {
            existing.snapshot = snap;
        } else {
            let b = Box::new(StateBox {
                tag: STATE_TAG,
                snapshot: snap,
            });
            *slot = Box::into_raw(b) as FmuState;
        }
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Component, state: *mut FmuState) -> Status {
    const F: &str = "fmi2GetFMUstate";
    unsafe {
        with_instance(c, F, mask::FMU_STATE, |inst| {
            if state.is_null() {
                return null(inst, F, "FMUstate");
            }
            put_state(state, inst.snapshot());
            OK
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Component, state: FmuState) -> Status {
    const F: &str = "fmi2SetFMUstate";
    unsafe {
        with_instance(c, F, mask::FMU_STATE, |inst| {
            if state.is_null() {
                return null(inst, F, "FMUstate");
            }
            match state_ref(state) {
                Some(b) => {
                    let snap = b.snapshot;
                    inst.restore(&snap);
                    OK
                }
                None => inst.error(&format!("{F}: FMUstate was not created by this FMU")),
            }
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Component, state: *mut FmuState) -> Status {
    const F: &str = "fmi2FreeFMUstate";
    unsafe {
        with_instance(c, F, mask::FMU_STATE, |inst| {
            if state.is_null() {
                return null(inst, F, "FMUstate");
            }
            if (*state).is_null() {
                return OK;
            }
            match state_ref(*state) {
                Some(b) => {
                    b.tag = 0;
                    drop(Box::from_raw(*state as *mut StateBox));
                    *state = std::ptr::null_mut();
                    OK
                }
                None => inst.error(&format!("{F}: *FMUstate was not created by this FMU")),
            }
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Component,
    state: FmuState,
    size: *mut usize,
) -> Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    unsafe {
        with_instance(c, F, mask::FMU_STATE, |inst| {
            if size.is_null() {
                return null(inst, F, "size");
            }
            if state_ref(state).is_none() {
                return inst.error(&format!("{F}: FMUstate is null or not created by this FMU"));
            }
            *size = snapshot::serialized_size();
            OK
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Component,
    state: FmuState,
    serialized: *mut u8,
    size: usize,
) -> Status {
    const F: &str = "fmi2SerializeFMUstate";
    unsafe {
        with_instance(c, F, mask::FMU_STATE, |inst| {
            let Some(b) = state_ref(state) else {
                return inst.error(&format!("{F}: FMUstate is null or not created by this FMU"));
            };
            let need = snapshot::serialized_size();
            if size < need {
                return inst.error(&format!(
                    "{F}: size = {size} is smaller than the {need} bytes of a state"
                ));
            }
            if serialized.is_null() {
                return null(inst, F, "serializedState[]");
            }
            let bytes = b.snapshot.encode();
            std::ptr::copy_nonoverlapping(bytes.as_ptr(), serialized, bytes.len());
            OK
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Component,
    serialized: *const u8,
    size: usize,
    state: *mut FmuState,
) -> Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    unsafe {
        with_instance(c, F, mask::FMU_STATE, |inst| {
            if state.is_null() {
                return null(inst, F, "FMUstate");
            }
            let Some(bytes) = slice(serialized, size) else {
                return null(inst, F, "serializedState[]");
            };
            match Snapshot::decode(bytes) {
                Ok(snap) => {
                    put_state(state, snap);
                    OK
                }
                Err(e) => inst.error(&format!("{F}: {e}")),
            }
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Directional derivatives
// ---------------------------------------------------------------------------------------------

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
    unsafe {
        with_instance(c, F, mask::DIRECTIONAL_DERIVATIVE, |inst| {
            let Some(unknown) = slice(v_unknown_ref, n_unknown) else {
                return null(inst, F, "vUnknown_ref[]");
            };
            let Some(known) = slice(v_known_ref, n_known) else {
                return null(inst, F, "vKnown_ref[]");
            };
            let Some(seed) = slice(dv_known, n_known) else {
                return null(inst, F, "dvKnown[]");
            };
            let Some(result) = slice_mut(dv_unknown, n_unknown) else {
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
            for (out, row) in result.iter_mut().zip(rows) {
                *out = columns.iter().map(|&(col, dv)| row[col] * dv).sum();
            }
            OK
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Co-simulation
// ---------------------------------------------------------------------------------------------

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Component,
    _vr: *const ValueReference,
    _nvr: usize,
    _order: *const c_int,
    _value: *const f64,
) -> Status {
    const F: &str = "fmi2SetRealInputDerivatives";
    unsafe {
        with_instance(c, F, mask::SET_REAL_INPUT_DERIVATIVES, |inst| {
            inst.error(&format!(
                "{F}: not supported: this FMU declares canInterpolateInputs=\"false\""
            ))
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Component,
    _vr: *const ValueReference,
    _nvr: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> Status {
    const F: &str = "fmi2GetRealOutputDerivatives";
    unsafe {
        with_instance(c, F, mask::GET_REAL_OUTPUT_DERIVATIVES, |inst| {
            inst.error(&format!(
                "{F}: not supported: this FMU declares maxOutputDerivativeOrder=\"0\""
            ))
        })
    }
}

/// The tolerance for "the communication point equals the FMU's time": 1e-9 relative (at least
/// 1e-9 s), far above the rounding of summing the step sizes (about 1e-16 per step) and far
/// below any step an importer would take.
fn time_tolerance(t: f64) -> f64 {
    1e-9 * t.abs().max(1.0)
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: Component,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior: Boolean,
) -> Status {
    const F: &str = "fmi2DoStep";
    let (t, h) = (current_communication_point, communication_step_size);
    unsafe {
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
            inst.model.time = now + h;
            inst.invalidate();
            OK
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: Component) -> Status {
    // Steps are never asynchronous, so mode StepInProgress is never reached and the mask
    // rejects every call with "illegal call sequence".
    unsafe { with_instance(c, "fmi2CancelStep", mask::CANCEL_STEP, |_| OK) }
}

unsafe fn status_query<T>(
    c: Component,
    function: &str,
    value: *mut T,
    body: impl FnOnce(&mut Instance, &mut T) -> Status,
) -> Status {
    unsafe {
        with_instance(c, function, mask::GET_STATUS, |inst| {
            if value.is_null() {
                return null(inst, function, "value");
            }
            body(inst, &mut *value)
        })
    }
}

fn not_available(inst: &Instance, function: &str, kind: c_int) -> Status {
    inst.log(
        DISCARD,
        LogCategory::Warning,
        &format!("{function}: status kind {kind} is not available (steps complete synchronously)"),
    );
    DISCARD
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: Component, kind: c_int, value: *mut Status) -> Status {
    const F: &str = "fmi2GetStatus";
    unsafe { status_query(c, F, value, |inst, _| not_available(inst, F, kind)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: Component, kind: c_int, value: *mut f64) -> Status {
    const F: &str = "fmi2GetRealStatus";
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

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Component,
    kind: c_int,
    value: *mut c_int,
) -> Status {
    const F: &str = "fmi2GetIntegerStatus";
    unsafe { status_query(c, F, value, |inst, _| not_available(inst, F, kind)) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Component,
    kind: c_int,
    value: *mut Boolean,
) -> Status {
    const F: &str = "fmi2GetBooleanStatus";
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

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Component,
    kind: c_int,
    value: *mut *const c_char,
) -> Status {
    const F: &str = "fmi2GetStringStatus";
    unsafe { status_query(c, F, value, |inst, _| not_available(inst, F, kind)) }
}
