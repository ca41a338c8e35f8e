//! `fmi3GetDirectionalDerivative` and `fmi3GetAdjointDerivative` (FMI 3.0, section 2.3.7): the
//! model's directional derivative of outputs along inputs, and its transpose times the seed,
//! on the FMI 3.0 variables expanded to the model's scalars.

use super::guard::{null, with_instance};
use crate::instance::{Instance3, mask};
use crate::table::{Causality3, type_name};
use crate::types::*;
use fmi2cs::Model;
use fmi2cs::boundary::{slice, slice_mut};
use fmi2cs::model::{Causality, VarType};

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

/// The arrays of `fmi3GetDirectionalDerivative` and `fmi3GetAdjointDerivative` as the C
/// signature passes them, each a pointer and its length: the export ([`crate::export_fmi3!`])
/// packs its eight arguments after the instance into one.
#[derive(Debug, Clone, Copy)]
pub struct DerivativeArrays {
    pub unknowns: *const ValueReference,
    pub n_unknowns: usize,
    pub knowns: *const ValueReference,
    pub n_knowns: usize,
    pub seed: *const f64,
    pub n_seed: usize,
    pub sensitivity: *mut f64,
    pub n_sensitivity: usize,
}

/// # Safety
/// As the module's contract says for the four arrays and their lengths.
unsafe fn derivative_args<'a, M: Model>(
    inst: &Instance3<M>,
    function: &str,
    arrays: DerivativeArrays,
    adjoint: bool,
) -> Result<DerivativeArgs<'a>, Status> {
    let DerivativeArrays {
        unknowns,
        n_unknowns,
        knowns,
        n_knowns,
        seed,
        n_seed,
        sensitivity,
        n_sensitivity,
    } = arrays;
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
/// See the module's safety contract: in `arrays`, `unknowns` points to `n_unknowns` value references,
/// `knowns` to `n_knowns`, `seed` to `n_seed` doubles, `sensitivity` to `n_sensitivity`
/// writable doubles.
pub unsafe fn get_directional_derivative<M: Model>(
    c: Instance,
    arrays: DerivativeArrays,
) -> Status {
    const F: &str = "fmi3GetDirectionalDerivative";
    with_instance::<M>(c, F, mask::DERIVATIVES, |inst| {
        // SAFETY: the arrays are as this function's contract says.
        let args = unsafe { derivative_args(inst, F, arrays, false) };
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
/// See the module's safety contract: in `arrays`, `unknowns` points to `n_unknowns` value references,
/// `knowns` to `n_knowns`, `seed` to `n_seed` doubles, `sensitivity` to `n_sensitivity`
/// writable doubles.
pub unsafe fn get_adjoint_derivative<M: Model>(c: Instance, arrays: DerivativeArrays) -> Status {
    const F: &str = "fmi3GetAdjointDerivative";
    with_instance::<M>(c, F, mask::DERIVATIVES, |inst| {
        // SAFETY: the arrays are as this function's contract says.
        let args = unsafe { derivative_args(inst, F, arrays, true) };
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
