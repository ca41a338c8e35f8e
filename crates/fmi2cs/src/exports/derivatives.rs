//! `fmi2GetDirectionalDerivative` (FMI 2.0, section 2.1.9): the model's directional derivative
//! of outputs along inputs, its arguments checked first.

use super::guard::{null, with_instance};
use crate::boundary::{slice, slice_mut};
use crate::instance::mask;
use crate::model::{Causality, Model, VarType};
use crate::types::*;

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
