//! Getting and setting variable values (FMI 2.0, section 2.1.7): `fmi2Get/SetReal`,
//! `fmi2Get/SetInteger`, `fmi2Get/SetBoolean` and `fmi2Get/SetString`, each value reference
//! checked against the model's table (type, and whether it may be set in the current mode)
//! before anything is read or stored.

use super::guard::{null, with_instance};
use crate::boundary::{slice, slice_mut};
use crate::instance::{Instance, Mode, mask};
use crate::model::{Model, VarType, Variable};
use crate::types::*;
use std::ffi::{c_char, c_int};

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
