//! The functions of the interface types and features this layer does not provide (Model
//! Exchange, Scheduled Execution, clocks, event mode, configuration mode, output derivatives,
//! per-element dependencies): fmi3Error, or a null instance, with a message saying so
//! ([`crate::unsupported`] has the reasons).

use super::guard::with_instance;
use crate::instance::mask;
use crate::types::*;
use fmi2cs::Model;
use fmi2cs::log::{LogCategory, log_to3};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// A function of a feature this FMU does not provide: fmi3Error with `{function}: not supported:
/// {why}` for a live instance (no argument is read), fmi3Error without a message otherwise.
pub fn unsupported<M: Model>(c: Instance, function: &str, why: &str) -> Status {
    with_instance::<M>(c, function, mask::UNSUPPORTED, |inst| {
        inst.error(&format!("{function}: not supported: {why}"))
    })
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
