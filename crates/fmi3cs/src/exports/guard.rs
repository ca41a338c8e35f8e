//! The entry every `fmi3*` function shares: the FMI 3.0 instance behind an `fmi3Instance`, looked
//! up in `fmi2cs`'s registry with the allowed-call mask checked and the body inside
//! `catch_unwind` ([`fmi2cs::boundary::with_instance`]), and the error for a null pointer
//! argument.

use crate::instance::Instance3;
use crate::types::{Instance, Status};
use fmi2cs::Model;
use fmi2cs::boundary::{self, null_message};

/// Runs `body` on the FMI 3.0 instance behind `c` ([`boundary::with_instance`]).
pub(super) fn with_instance<M: Model>(
    c: Instance,
    function: &str,
    allowed: u32,
    body: impl FnOnce(&mut Instance3<M>) -> Status,
) -> Status {
    boundary::with_instance::<Instance3<M>>(c, function, allowed, body)
}

pub(super) fn null<M: Model>(inst: &Instance3<M>, function: &str, argument: &str) -> Status {
    inst.error(&null_message(function, argument))
}
