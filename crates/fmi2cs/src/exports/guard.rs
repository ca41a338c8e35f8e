//! The entry every `fmi2*` function shares: the FMI 2.0 instance behind a component, looked up in
//! the registry with the allowed-call mask checked and the body inside `catch_unwind`
//! ([`crate::boundary::with_instance`]), and the error for a null pointer argument.

use crate::boundary::{self, null_message};
use crate::instance::Instance;
use crate::model::Model;
use crate::types::{Component, Status};

/// Runs `body` on the FMI 2.0 instance behind `c` ([`boundary::with_instance`]: looked up,
/// mask checked, inside `catch_unwind`).
pub(super) fn with_instance<M: Model>(
    c: Component,
    function: &str,
    allowed: u32,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> Status {
    boundary::with_instance::<Instance<M>>(c, function, allowed, body)
}

pub(super) fn null<M: Model>(inst: &Instance<M>, function: &str, argument: &str) -> Status {
    inst.error(&null_message(function, argument))
}
