//! Co-simulation (FMI 2.0, section 4.2): `fmi2DoStep` through the checks of a communication
//! step ([`crate::step`]), `fmi2CancelStep`, the refused input and output derivatives, and the
//! `fmi2Get*Status` queries.

use super::guard::{null, with_instance};
use crate::instance::{Instance, mask};
use crate::log::LogCategory;
use crate::model::Model;
use crate::step::{StepRefused, take_step};
use crate::types::*;
use std::ffi::{c_char, c_int};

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
