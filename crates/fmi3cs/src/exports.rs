//! The FMI 3.0 functions of `fmi3Functions.h`, generic over the hosted [`Model`];
//! [`crate::export_fmi3!`] exports them under their `fmi3*` names for one model. Each one goes
//! through `fmi2cs`'s C boundary ([`fmi2cs::boundary::with_instance`]: the instance is looked up
//! in the registry of live instances, so a freed, foreign or random pointer, an instance of
//! another model or an `fmi2Component` is rejected without being read; the allowed-call mask is
//! checked; the body runs inside `catch_unwind`), checks value references against the FMI 3.0
//! table ([`crate::table`]) and its pointer and length arguments, and reports every rejection
//! through the logger with a message naming the function and the offending argument. The
//! functions of interface types and features this layer does not provide (Model Exchange,
//! Scheduled Execution, clocks, event mode, configuration mode, output derivatives, per-element
//! dependencies) return fmi3Error with a message saying so ([`unsupported`]).
//!
//! # Safety of the exported functions
//!
//! Every `fmi3*` function with pointer arguments is `unsafe` for the one reason FMI 3.0 gives:
//! its array and out-pointer arguments are read and written as the standard describes them,
//! which the function cannot check beyond null. So, for each function:
//! - the instance may be any value: it is looked up, never trusted;
//! - FMU states (`fmi3FMUState`) may be any value: they are looked up among the instance's own;
//! - a non-null array argument points to as many valid elements as its length argument says
//!   (`valueReferences` to `nValueReferences`, `values` to `nValues`, `seed` to `nSeed`, ...), a
//!   non-null out-pointer points to writable memory of its type, a non-null C string is
//!   NUL-terminated;
//! - one instance is not called from two threads at once (FMI 3.0, section 2.2.3).
//!
//! The arguments of an unsupported function are never read.

use crate::instance::{Instance3, Mode, mask};
use crate::table::{Causality3, Variable3, type_name};
use crate::types::*;
use fmi2cs::Model;
use fmi2cs::boundary::{self, c_str, null_message, slice, slice_mut};
use fmi2cs::log::{Log, LogCategory, log_to3};
use fmi2cs::model::{Causality, VarType, check_settable};
use fmi2cs::registry;
use fmi2cs::states::foreign_state;
use fmi2cs::step::{StepRefused, take_step};
use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

static VERSION: &CStr = c"3.0";

/// Runs `body` on the FMI 3.0 instance behind `c` ([`boundary::with_instance`]).
fn with_instance<M: Model>(
    c: Instance,
    function: &str,
    allowed: u32,
    body: impl FnOnce(&mut Instance3<M>) -> Status,
) -> Status {
    boundary::with_instance::<Instance3<M>>(c, function, allowed, body)
}

fn null<M: Model>(inst: &Instance3<M>, function: &str, argument: &str) -> Status {
    inst.error(&null_message(function, argument))
}

/// A function of a feature this FMU does not provide: fmi3Error with `{function}: not supported:
/// {why}` for a live instance (no argument is read), fmi3Error without a message otherwise.
pub fn unsupported<M: Model>(c: Instance, function: &str, why: &str) -> Status {
    with_instance::<M>(c, function, mask::UNSUPPORTED, |inst| {
        inst.error(&format!("{function}: not supported: {why}"))
    })
}

// ---------------------------------------------------------------------------------------------
// Inquire version, logging
// ---------------------------------------------------------------------------------------------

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

// ---------------------------------------------------------------------------------------------
// Creation and destruction
// ---------------------------------------------------------------------------------------------

/// What `fmi3InstantiateCoSimulation` reads besides the strings.
pub struct InstantiateArgs {
    pub logging_on: bool,
    pub event_mode_used: bool,
    pub n_required_intermediate: usize,
    pub env: InstanceEnvironment,
    pub log_message: LogMessageCallback,
}

/// # Safety
/// See the module's safety contract: the three strings are NUL-terminated (or null, which is
/// rejected), `log_message`, if any, is a function of the standard's `fmi3LogMessageCallback`
/// type, to be called with `instance_environment`.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: Model>(
    instance_name: FmiString,
    instantiation_token: FmiString,
    resource_path: FmiString,
    _visible: Boolean,
    logging_on: Boolean,
    event_mode_used: Boolean,
    _early_return_allowed: Boolean,
    _required_intermediate_variables: *const ValueReference,
    n_required_intermediate_variables: usize,
    instance_environment: InstanceEnvironment,
    log_message: LogMessageCallback,
    _intermediate_update: IntermediateUpdateCallback,
) -> Instance {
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

/// `fmi3InstantiateModelExchange` and `fmi3InstantiateScheduledExecution`: this FMU implements
/// neither interface type; the refusal is logged through `log_message` (if given).
///
/// # Safety
/// `log_message`, if any, is a function of the standard's `fmi3LogMessageCallback` type, to be
/// called with `instance_environment`.
pub unsafe fn instantiate_unsupported(
    function: &str,
    instance_environment: InstanceEnvironment,
    log_message: LogMessageCallback,
) -> Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: callback and environment are the pair the importer passed together.
        unsafe {
            log_to3(
                log_message,
                instance_environment,
                ERROR,
                LogCategory::Error,
                &format!(
                    "{function}: not supported: this FMU implements Co-Simulation only \
                     (fmi3InstantiateCoSimulation)"
                ),
            )
        }
    }));
    std::ptr::null_mut()
}

/// Frees a live instance and all its FMU states; any other value is ignored.
pub fn free_instance<M: Model>(c: Instance) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        drop(registry::unregister_any::<Instance3<M>>(c))
    }));
}

// ---------------------------------------------------------------------------------------------
// Initialization, termination, reset
// ---------------------------------------------------------------------------------------------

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

// ---------------------------------------------------------------------------------------------
// Getting and setting variable values
// ---------------------------------------------------------------------------------------------

/// The variables named by `vrs` (argument `valueReferences[]` of `function`) if each is one of
/// the FMI 3.0 table of type `want`, and `n_values` is the number of their values; otherwise
/// the logged error.
fn resolve_all<'a, M: Model>(
    inst: &'a Instance3<M>,
    function: &str,
    vrs: &[ValueReference],
    want: VarType,
    n_values: usize,
) -> Result<Vec<&'a Variable3>, Status> {
    let mut out = Vec::with_capacity(vrs.len());
    let mut total = 0;
    for (i, &raw) in vrs.iter().enumerate() {
        let Some(var) = inst.variable(raw) else {
            return Err(inst.error(&format!(
                "{function}: valueReferences[{i}] = {raw} is not a value reference of this FMU"
            )));
        };
        if var.ty != want {
            let have = type_name(var.ty);
            return Err(inst.error(&format!(
                "{function}: valueReferences[{i}] = {raw} is the {have} variable `{}`, not of \
                 type {} (use fmi3Get{have}/fmi3Set{have})",
                var.name,
                type_name(want)
            )));
        }
        total += var.len();
        out.push(var);
    }
    if total != n_values {
        return Err(inst.error(&format!(
            "{function}: nValues = {n_values}, but the {} value references name {total} values \
             (an array counts its elements)",
            vrs.len()
        )));
    }
    Ok(out)
}

/// The value references and values of a get or set.
///
/// # Safety
/// As the module's contract says for `valueReferences` / `nValueReferences`.
unsafe fn value_references<'a, M: Model>(
    inst: &Instance3<M>,
    function: &str,
    vr: *const ValueReference,
    nvr: usize,
) -> Result<&'a [ValueReference], Status> {
    // SAFETY: vr points to nvr value references (this function's contract).
    unsafe { slice(vr, nvr) }.ok_or_else(|| null(inst, function, "valueReferences[]"))
}

/// The values of `vars`, written to `out` in their order (arrays row-major).
fn get_values<M: Model, T>(
    inst: &mut Instance3<M>,
    function: &str,
    vars: &[Variable3],
    out: &mut [T],
    get: impl Fn(&mut M, u32, &Log) -> Result<T, String>,
    time: impl Fn(f64) -> T,
) -> Status {
    let mut got = Vec::with_capacity(out.len());
    for var in vars {
        if var.causality == Causality3::Independent {
            got.push(time(inst.model.time()));
            continue;
        }
        for &e in &var.elements {
            match get(&mut inst.model, e, &inst.log) {
                Ok(x) => got.push(x),
                Err(err) => {
                    return inst.error(&format!(
                        "{function}: `{}` (vr {}): {err}",
                        var.name, var.vr
                    ));
                }
            }
        }
    }
    for (slot, x) in out.iter_mut().zip(got) {
        *slot = x;
    }
    OK
}

/// # Safety
/// See the module's safety contract: `vr` points to `nvr` value references, `values` to
/// `n_values` writable doubles.
pub unsafe fn get_float64<M: Model>(
    c: Instance,
    vr: *const ValueReference,
    nvr: usize,
    values: *mut f64,
    n_values: usize,
) -> Status {
    const F: &str = "fmi3GetFloat64";
    with_instance::<M>(c, F, mask::GET, |inst| {
        // SAFETY: as this function's contract says.
        let vrs = match unsafe { value_references(inst, F, vr, nvr) } {
            Ok(v) => v,
            Err(s) => return s,
        };
        // SAFETY: values points to n_values writable doubles (this function's contract).
        let Some(out) = (unsafe { slice_mut(values, n_values) }) else {
            return null(inst, F, "values[]");
        };
        let vars: Vec<Variable3> = match resolve_all(inst, F, vrs, VarType::Real, n_values) {
            Ok(v) => v.into_iter().cloned().collect(),
            Err(s) => return s,
        };
        get_values(inst, F, &vars, out, |m, e, log| m.get_real(e, log), |t| t)
    })
}

/// # Safety
/// See the module's safety contract: `vr` points to `nvr` value references, `values` to
/// `n_values` writable `int32_t`.
pub unsafe fn get_int32<M: Model>(
    c: Instance,
    vr: *const ValueReference,
    nvr: usize,
    values: *mut i32,
    n_values: usize,
) -> Status {
    const F: &str = "fmi3GetInt32";
    with_instance::<M>(c, F, mask::GET, |inst| {
        // SAFETY: as this function's contract says.
        let vrs = match unsafe { value_references(inst, F, vr, nvr) } {
            Ok(v) => v,
            Err(s) => return s,
        };
        // SAFETY: values points to n_values writable integers (this function's contract).
        let Some(out) = (unsafe { slice_mut(values, n_values) }) else {
            return null(inst, F, "values[]");
        };
        let vars: Vec<Variable3> = match resolve_all(inst, F, vrs, VarType::Integer, n_values) {
            Ok(v) => v.into_iter().cloned().collect(),
            Err(s) => return s,
        };
        // `time` is a Float64: resolve_all has refused it here.
        get_values(
            inst,
            F,
            &vars,
            out,
            |m, e, log| m.get_integer(e, log),
            |_| 0,
        )
    })
}

/// Checks that every variable of `vars` may be set now (not `time`, not an output, a fixed
/// parameter only before fmi3ExitInitializationMode).
fn settable_all<M: Model>(
    inst: &Instance3<M>,
    function: &str,
    vars: &[&Variable3],
) -> Result<(), Status> {
    for var in vars {
        if var.causality == Causality3::Independent {
            return Err(inst.error(&format!(
                "{function}: `{}` (vr {}) is the independent variable: it advances with \
                 fmi3DoStep and cannot be set",
                var.name, var.vr
            )));
        }
        for &e in &var.elements {
            let Some(scalar) = inst.model.variable(e) else {
                return Err(inst.error(&format!("{function}: vr {e} is not a model variable")));
            };
            if let Err(m) = check_settable(
                function,
                scalar,
                inst.initialized(),
                "fmi3ExitInitializationMode",
            ) {
                // Name the FMI 3.0 variable (an array's element names are FMI 2.0's).
                let m = if var.elements.len() > 1 {
                    format!("{m} (element of the array `{}`, vr {})", var.name, var.vr)
                } else {
                    m
                };
                return Err(inst.error(&m));
            }
        }
    }
    Ok(())
}

/// Sets the values of `vars` from `values`: every value checked first, so a rejected call stores
/// nothing.
fn set_values<M: Model, T: Copy + std::fmt::Display>(
    inst: &mut Instance3<M>,
    function: &str,
    vars: &[Variable3],
    values: &[T],
    check: impl Fn(&M, u32, T) -> Result<(), String>,
    set: impl Fn(&mut M, u32, T),
) -> Status {
    let mut at = 0;
    for var in vars {
        for (k, &e) in var.elements.iter().enumerate() {
            let x = values[at];
            if let Err(err) = check(&inst.model, e, x) {
                let which = if var.elements.len() > 1 {
                    format!("`{}` element {k} (row-major)", var.name)
                } else {
                    format!("`{}`", var.name)
                };
                return inst.error(&format!(
                    "{function}: values[{at}] = {x} for {which}: {err}"
                ));
            }
            at += 1;
        }
    }
    let mut at = 0;
    for var in vars {
        for &e in &var.elements {
            set(&mut inst.model, e, values[at]);
            at += 1;
        }
    }
    OK
}

/// # Safety
/// See the module's safety contract: `vr` points to `nvr` value references, `values` to
/// `n_values` doubles.
pub unsafe fn set_float64<M: Model>(
    c: Instance,
    vr: *const ValueReference,
    nvr: usize,
    values: *const f64,
    n_values: usize,
) -> Status {
    const F: &str = "fmi3SetFloat64";
    with_instance::<M>(c, F, mask::SET, |inst| {
        // SAFETY: as this function's contract says.
        let vrs = match unsafe { value_references(inst, F, vr, nvr) } {
            Ok(v) => v,
            Err(s) => return s,
        };
        let vars = match resolve_all(inst, F, vrs, VarType::Real, n_values) {
            Ok(v) => v,
            Err(s) => return s,
        };
        if let Err(s) = settable_all(inst, F, &vars) {
            return s;
        }
        let vars: Vec<Variable3> = vars.into_iter().cloned().collect();
        // SAFETY: values points to n_values doubles (this function's contract).
        let Some(values) = (unsafe { slice(values, n_values) }) else {
            return null(inst, F, "values[]");
        };
        set_values(
            inst,
            F,
            &vars,
            values,
            |m, e, x| m.check_real(e, x),
            |m, e, x| m.set_real(e, x),
        )
    })
}

/// # Safety
/// See the module's safety contract: `vr` points to `nvr` value references, `values` to
/// `n_values` `int32_t`.
pub unsafe fn set_int32<M: Model>(
    c: Instance,
    vr: *const ValueReference,
    nvr: usize,
    values: *const i32,
    n_values: usize,
) -> Status {
    const F: &str = "fmi3SetInt32";
    with_instance::<M>(c, F, mask::SET, |inst| {
        // SAFETY: as this function's contract says.
        let vrs = match unsafe { value_references(inst, F, vr, nvr) } {
            Ok(v) => v,
            Err(s) => return s,
        };
        let vars = match resolve_all(inst, F, vrs, VarType::Integer, n_values) {
            Ok(v) => v,
            Err(s) => return s,
        };
        if let Err(s) = settable_all(inst, F, &vars) {
            return s;
        }
        let vars: Vec<Variable3> = vars.into_iter().cloned().collect();
        // SAFETY: values points to n_values integers (this function's contract).
        let Some(values) = (unsafe { slice(values, n_values) }) else {
            return null(inst, F, "values[]");
        };
        set_values(
            inst,
            F,
            &vars,
            values,
            |m, e, x| m.check_integer(e, x),
            |m, e, x| m.set_integer(e, x),
        )
    })
}

/// # Safety
/// See the module's safety contract: `vr` points to `nvr` value references, `values` to
/// `n_values` writable `bool`s.
pub unsafe fn get_boolean<M: Model>(
    c: Instance,
    vr: *const ValueReference,
    nvr: usize,
    values: *mut Boolean,
    n_values: usize,
) -> Status {
    const F: &str = "fmi3GetBoolean";
    with_instance::<M>(c, F, mask::GET, |inst| {
        // SAFETY: as this function's contract says.
        let vrs = match unsafe { value_references(inst, F, vr, nvr) } {
            Ok(v) => v,
            Err(s) => return s,
        };
        // SAFETY: values points to n_values writable booleans (this function's contract).
        let Some(out) = (unsafe { slice_mut(values, n_values) }) else {
            return null(inst, F, "values[]");
        };
        let vars: Vec<Variable3> = match resolve_all(inst, F, vrs, VarType::Boolean, n_values) {
            Ok(v) => v.into_iter().cloned().collect(),
            Err(s) => return s,
        };
        // `time` is a Float64: resolve_all has refused it here.
        get_values(
            inst,
            F,
            &vars,
            out,
            |m, e, log| m.get_boolean(e, log),
            |_| false,
        )
    })
}

/// # Safety
/// See the module's safety contract: `vr` points to `nvr` value references, `values` to
/// `n_values` `bool`s.
pub unsafe fn set_boolean<M: Model>(
    c: Instance,
    vr: *const ValueReference,
    nvr: usize,
    values: *const Boolean,
    n_values: usize,
) -> Status {
    const F: &str = "fmi3SetBoolean";
    with_instance::<M>(c, F, mask::SET, |inst| {
        // SAFETY: as this function's contract says.
        let vrs = match unsafe { value_references(inst, F, vr, nvr) } {
            Ok(v) => v,
            Err(s) => return s,
        };
        let vars = match resolve_all(inst, F, vrs, VarType::Boolean, n_values) {
            Ok(v) => v,
            Err(s) => return s,
        };
        if let Err(s) = settable_all(inst, F, &vars) {
            return s;
        }
        let vars: Vec<Variable3> = vars.into_iter().cloned().collect();
        // SAFETY: values points to n_values booleans (this function's contract).
        let Some(values) = (unsafe { slice(values, n_values) }) else {
            return null(inst, F, "values[]");
        };
        set_values(
            inst,
            F,
            &vars,
            values,
            |_, _, _| Ok(()),
            |m, e, x| m.set_boolean(e, x),
        )
    })
}

/// Get/set of a type the layer hosts no variables of (Float32, the other integer types,
/// String, Binary): fine for `nvr = 0` and `n_values = 0`, an error naming the first
/// value reference otherwise. Only the pointers' nullness is looked at.
///
/// # Safety
/// A non-null `vr` points to `nvr` value references.
pub unsafe fn no_variables_of_type<M: Model>(
    c: Instance,
    function: &str,
    allowed: u32,
    type_name: &str,
    vr: *const ValueReference,
    nvr: usize,
    n_values: usize,
) -> Status {
    with_instance::<M>(c, function, allowed, |inst| {
        if nvr == 0 {
            if n_values != 0 {
                return inst.error(&format!(
                    "{function}: nValues = {n_values} for nValueReferences = 0"
                ));
            }
            return OK;
        }
        if vr.is_null() {
            return null(inst, function, "valueReferences[]");
        }
        // SAFETY: vr is non-null and points to nvr >= 1 value references (this function's
        // contract).
        let raw = unsafe { *vr };
        let mut types: Vec<&str> = Vec::new();
        for v in &inst.table {
            if !types.contains(&type_name_of(v)) {
                types.push(type_name_of(v));
            }
        }
        inst.error(&format!(
            "{function}: valueReferences[0] = {raw}: this FMU has no {type_name} variables \
             (its variables are of type {})",
            types.join(", ")
        ))
    })
}

fn type_name_of(v: &Variable3) -> &'static str {
    type_name(v.ty)
}

// ---------------------------------------------------------------------------------------------
// FMU state
// ---------------------------------------------------------------------------------------------

/// # Safety
/// See the module's safety contract: `state` points to a readable and writable `fmi3FMUState`
/// (null, or a state this instance returned, which is then overwritten in place).
pub unsafe fn get_fmu_state<M: Model>(c: Instance, state: *mut FmuState) -> Status {
    const F: &str = "fmi3GetFMUState";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        if state.is_null() {
            return null(inst, F, "FMUState");
        }
        let snap = inst.model.state();
        // SAFETY: state is non-null and points to the importer's fmi3FMUState variable (this
        // function's contract); its value is only compared with this instance's handles.
        unsafe { *state = inst.states().put(*state, snap) };
        OK
    })
}

/// `c` and `state` may be any values: they are looked up, never trusted.
pub fn set_fmu_state<M: Model>(c: Instance, state: FmuState) -> Status {
    const F: &str = "fmi3SetFMUState";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        if state.is_null() {
            return null(inst, F, "FMUState");
        }
        match inst.state(state).cloned() {
            Some(snap) => {
                inst.model.restore(&snap);
                OK
            }
            None => inst.error(&foreign_state(F, "FMUState")),
        }
    })
}

/// # Safety
/// See the module's safety contract: `state` points to a readable and writable `fmi3FMUState`
/// (whose value may be anything; null is a no-op).
pub unsafe fn free_fmu_state<M: Model>(c: Instance, state: *mut FmuState) -> Status {
    const F: &str = "fmi3FreeFMUState";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        if state.is_null() {
            return null(inst, F, "FMUState");
        }
        // SAFETY: non-null, points to the importer's fmi3FMUState variable (this function's
        // contract).
        let handle = unsafe { *state };
        if handle.is_null() {
            return OK;
        }
        if !inst.states().free(handle) {
            return inst.error(&foreign_state(F, "*FMUState"));
        }
        // SAFETY: as above.
        unsafe { *state = std::ptr::null_mut() };
        OK
    })
}

/// # Safety
/// See the module's safety contract: `size` points to a writable `size_t`.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: Instance,
    state: FmuState,
    size: *mut usize,
) -> Status {
    const F: &str = "fmi3SerializedFMUStateSize";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        if size.is_null() {
            return null(inst, F, "size");
        }
        let Some(snap) = inst.state(state) else {
            return inst.error(&foreign_state(F, "FMUState"));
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
    c: Instance,
    state: FmuState,
    serialized: *mut Byte,
    size: usize,
) -> Status {
    const F: &str = "fmi3SerializeFMUState";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        let Some(snap) = inst.state(state) else {
            return inst.error(&foreign_state(F, "FMUState"));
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
/// readable and writable `fmi3FMUState`.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: Instance,
    serialized: *const Byte,
    size: usize,
    state: *mut FmuState,
) -> Status {
    const F: &str = "fmi3DeserializeFMUState";
    with_instance::<M>(c, F, mask::FMU_STATE, |inst| {
        if state.is_null() {
            return null(inst, F, "FMUState");
        }
        // SAFETY: serialized points to size bytes (this function's contract).
        let Some(bytes) = (unsafe { slice(serialized, size) }) else {
            return null(inst, F, "serializedState[]");
        };
        match inst.model.decode(bytes) {
            Ok(snap) => {
                // SAFETY: state is non-null and points to the importer's fmi3FMUState variable
                // (this function's contract); its value is only compared with our handles.
                unsafe { *state = inst.states().put(*state, snap) };
                OK
            }
            Err(e) => inst.error(&format!("{F}: {e}")),
        }
    })
}

// ---------------------------------------------------------------------------------------------
// Directional and adjoint derivatives
// ---------------------------------------------------------------------------------------------

/// The model's scalar value references of `vrs` (argument `argument[]` of `function`), each an
/// FMI 3.0 variable of causality `want` and type Float64, expanded element by element.
fn scalars_of<M: Model>(
    inst: &Instance3<M>,
    function: &str,
    argument: &str,
    vrs: &[ValueReference],
    want: Causality,
) -> Result<Vec<u32>, Status> {
    let mut out = Vec::new();
    for (i, &raw) in vrs.iter().enumerate() {
        let var = inst.variable(raw);
        match var {
            Some(v) if v.causality == Causality3::Model(want) && v.ty == VarType::Real => {
                out.extend_from_slice(&v.elements);
            }
            Some(v) if v.causality == Causality3::Model(want) => {
                return Err(inst.error(&format!(
                    "{function}: {argument}[{i}] = {raw} is the {} {} `{}`, which has no \
                     derivative",
                    type_name(v.ty),
                    want.name(),
                    v.name
                )));
            }
            _ => {
                return Err(inst.error(&format!(
                    "{function}: {argument}[{i}] = {raw} is not {} of this FMU",
                    match want {
                        Causality::Input => "an input",
                        Causality::Output => "an output",
                        Causality::Parameter => "a parameter",
                    }
                )));
            }
        }
    }
    Ok(out)
}

/// The arrays of a derivative call, checked: unknowns (outputs) and knowns (inputs) expanded to
/// the model's scalars, `seed` of `n_seed` finite values, `sensitivity` of `n_sensitivity`.
struct DerivativeArgs<'a> {
    unknown: Vec<u32>,
    known: Vec<u32>,
    seed: &'a [f64],
    sensitivity: &'a mut [f64],
}

/// # Safety
/// As the module's contract says for the six arrays and their lengths.
#[allow(clippy::too_many_arguments)]
unsafe fn derivative_args<'a, M: Model>(
    inst: &Instance3<M>,
    function: &str,
    unknowns: *const ValueReference,
    n_unknowns: usize,
    knowns: *const ValueReference,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
    adjoint: bool,
) -> Result<DerivativeArgs<'a>, Status> {
    // SAFETY: the arrays have the lengths this function's contract says.
    let Some(unknown_vrs) = (unsafe { slice(unknowns, n_unknowns) }) else {
        return Err(null(inst, function, "unknowns[]"));
    };
    // SAFETY: as above.
    let Some(known_vrs) = (unsafe { slice(knowns, n_knowns) }) else {
        return Err(null(inst, function, "knowns[]"));
    };
    // SAFETY: as above.
    let Some(seed) = (unsafe { slice(seed, n_seed) }) else {
        return Err(null(inst, function, "seed[]"));
    };
    // SAFETY: as above.
    let Some(sensitivity) = (unsafe { slice_mut(sensitivity, n_sensitivity) }) else {
        return Err(null(inst, function, "sensitivity[]"));
    };
    if !M::PROVIDES_DIRECTIONAL_DERIVATIVE {
        return Err(inst.error(&format!(
            "{function}: not supported: this FMU declares providesDirectionalDerivatives=\"false\" \
             and providesAdjointDerivatives=\"false\""
        )));
    }
    let known = scalars_of(inst, function, "knowns", known_vrs, Causality::Input)?;
    let unknown = scalars_of(inst, function, "unknowns", unknown_vrs, Causality::Output)?;
    // Directional: seed per known value, sensitivity per unknown value; adjoint: the reverse.
    let (n_seed_want, n_sens_want) = if adjoint {
        (unknown.len(), known.len())
    } else {
        (known.len(), unknown.len())
    };
    if n_seed != n_seed_want || n_sensitivity != n_sens_want {
        return Err(inst.error(&format!(
            "{function}: nSeed = {n_seed} and nSensitivity = {n_sensitivity}, but the {} \
             name {n_seed_want} and {n_sens_want} values",
            if adjoint {
                "unknowns and knowns"
            } else {
                "knowns and unknowns"
            }
        )));
    }
    for (j, &dv) in seed.iter().enumerate() {
        if !dv.is_finite() {
            return Err(inst.error(&format!("{function}: seed[{j}] = {dv} is not finite")));
        }
    }
    Ok(DerivativeArgs {
        unknown,
        known,
        seed,
        sensitivity,
    })
}

/// # Safety
/// See the module's safety contract: `unknowns` points to `n_unknowns` value references,
/// `knowns` to `n_knowns`, `seed` to `n_seed` doubles, `sensitivity` to `n_sensitivity`
/// writable doubles.
#[allow(clippy::too_many_arguments)]
pub unsafe fn get_directional_derivative<M: Model>(
    c: Instance,
    unknowns: *const ValueReference,
    n_unknowns: usize,
    knowns: *const ValueReference,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> Status {
    const F: &str = "fmi3GetDirectionalDerivative";
    with_instance::<M>(c, F, mask::DERIVATIVES, |inst| {
        // SAFETY: the arrays are as this function's contract says.
        let args = unsafe {
            derivative_args(
                inst,
                F,
                unknowns,
                n_unknowns,
                knowns,
                n_knowns,
                seed,
                n_seed,
                sensitivity,
                n_sensitivity,
                false,
            )
        };
        let a = match args {
            Ok(a) => a,
            Err(s) => return s,
        };
        match inst
            .model
            .directional_derivative(&a.unknown, &a.known, a.seed, a.sensitivity)
        {
            Ok(()) => OK,
            Err(e) => inst.error(&format!("{F}: {e}")),
        }
    })
}

/// `sensitivity[j] = sum_i seed[i] d unknown[i] / d known[j]` (the transposed Jacobian times
/// the seed), from the model's directional derivative along each known (a unit seed gives the
/// Jacobian's column exactly: one product by 1.0).
///
/// # Safety
/// See the module's safety contract: `unknowns` points to `n_unknowns` value references,
/// `knowns` to `n_knowns`, `seed` to `n_seed` doubles, `sensitivity` to `n_sensitivity`
/// writable doubles.
#[allow(clippy::too_many_arguments)]
pub unsafe fn get_adjoint_derivative<M: Model>(
    c: Instance,
    unknowns: *const ValueReference,
    n_unknowns: usize,
    knowns: *const ValueReference,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> Status {
    const F: &str = "fmi3GetAdjointDerivative";
    with_instance::<M>(c, F, mask::DERIVATIVES, |inst| {
        // SAFETY: the arrays are as this function's contract says.
        let args = unsafe {
            derivative_args(
                inst,
                F,
                unknowns,
                n_unknowns,
                knowns,
                n_knowns,
                seed,
                n_seed,
                sensitivity,
                n_sensitivity,
                true,
            )
        };
        let a = match args {
            Ok(a) => a,
            Err(s) => return s,
        };
        let mut column = vec![0.0; a.unknown.len()];
        let mut result = vec![0.0; a.known.len()];
        for (j, &k) in a.known.iter().enumerate() {
            if let Err(e) = inst
                .model
                .directional_derivative(&a.unknown, &[k], &[1.0], &mut column)
            {
                return inst.error(&format!("{F}: {e}"));
            }
            result[j] = column.iter().zip(a.seed).map(|(d, s)| d * s).sum();
            if !result[j].is_finite() {
                return inst.error(&format!(
                    "{F}: sensitivity[{j}] = {} is not finite at the current parameters and \
                     inputs",
                    result[j]
                ));
            }
        }
        a.sensitivity.copy_from_slice(&result);
        OK
    })
}

// ---------------------------------------------------------------------------------------------
// Co-simulation
// ---------------------------------------------------------------------------------------------

/// # Safety
/// See the module's safety contract: the four out-pointers point to writable values of their
/// types.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Model>(
    c: Instance,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior: Boolean,
    event_handling_needed: *mut Boolean,
    terminate_simulation: *mut Boolean,
    early_return: *mut Boolean,
    last_successful_time: *mut f64,
) -> Status {
    const F: &str = "fmi3DoStep";
    let (t, h) = (current_communication_point, communication_step_size);
    with_instance::<M>(c, F, mask::DO_STEP, |inst| {
        for (p, name) in [
            (event_handling_needed.is_null(), "eventHandlingNeeded"),
            (terminate_simulation.is_null(), "terminateSimulation"),
            (early_return.is_null(), "earlyReturn"),
            (last_successful_time.is_null(), "lastSuccessfulTime"),
        ] {
            if p {
                return null(inst, F, name);
            }
        }
        let status = match take_step(&mut inst.model, &inst.log, inst.stop_time, F, t, h) {
            Ok(()) => OK,
            Err(StepRefused::Fail(m)) => inst.fail(&m),
            // Refused before anything changed: the instance stays in Step Mode.
            Err(StepRefused::Refused(m)) => inst.error(&m),
        };
        // SAFETY: the four pointers are non-null (checked above) and writable (this
        // function's contract).
        unsafe {
            *event_handling_needed = false;
            *terminate_simulation = inst.model.terminated();
            *early_return = false;
            *last_successful_time = inst.model.time();
        }
        status
    })
}
