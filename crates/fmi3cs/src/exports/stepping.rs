//! Co-simulation (FMI 3.0, section 4.2): `fmi3DoStep` through the checks of a communication
//! step ([`fmi2cs::step`]), without event mode or early return.

use super::guard::{null, with_instance};
use crate::instance::mask;
use crate::types::*;
use fmi2cs::Model;
use fmi2cs::step::{StepRefused, take_step};

/// The arguments of `fmi3DoStep` after the instance, in the order of `fmi3Functions.h`, packed
/// by the export ([`crate::export_fmi3!`]) into one.
pub struct DoStepArgs {
    pub current_communication_point: f64,
    pub communication_step_size: f64,
    pub no_set_fmu_state_prior_to_current_point: Boolean,
    pub event_handling_needed: *mut Boolean,
    pub terminate_simulation: *mut Boolean,
    pub early_return: *mut Boolean,
    pub last_successful_time: *mut f64,
}

/// # Safety
/// See the module's safety contract: the four out-pointers of `step` point to writable values of their
/// types.
pub unsafe fn do_step<M: Model>(c: Instance, step: DoStepArgs) -> Status {
    let DoStepArgs {
        current_communication_point,
        communication_step_size,
        no_set_fmu_state_prior_to_current_point: _,
        event_handling_needed,
        terminate_simulation,
        early_return,
        last_successful_time,
    } = step;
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
