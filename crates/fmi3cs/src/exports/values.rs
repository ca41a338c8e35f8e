//! Getting and setting variable values (FMI 3.0, section 2.3.5): `fmi3Get/SetFloat64`,
//! `fmi3Get/SetInt32`, `fmi3Get/SetBoolean`, and the getters and setters of the types without
//! variables; value references and `nValues` checked against the FMI 3.0 table
//! ([`crate::table`], arrays element by element) before anything is read or stored.

use super::guard::{null, with_instance};
use crate::instance::{Instance3, mask};
use crate::table::{Causality3, Variable3, type_name};
use crate::types::*;
use fmi2cs::Model;
use fmi2cs::boundary::{slice, slice_mut};
use fmi2cs::log::Log;
use fmi2cs::model::{VarType, check_settable};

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
