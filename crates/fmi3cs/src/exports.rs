//! The FMI 3.0 functions of `fmi3Functions.h`, generic over the hosted [`Model`](fmi2cs::Model);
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

mod derivatives;
mod guard;
mod lifecycle;
mod not_provided;
mod state;
mod stepping;
mod values;

pub use derivatives::{DerivativeArrays, get_adjoint_derivative, get_directional_derivative};
pub use lifecycle::{
    InstantiateArgs, InstantiateCoSimulationArgs, enter_initialization_mode,
    exit_initialization_mode, free_instance, get_version, instantiate_co_simulation, reset,
    set_debug_logging, terminate,
};
pub use not_provided::{instantiate_unsupported, unsupported};
pub use state::{
    deserialize_fmu_state, free_fmu_state, get_fmu_state, serialize_fmu_state,
    serialized_fmu_state_size, set_fmu_state,
};
pub use stepping::{DoStepArgs, do_step};
pub use values::{
    get_boolean, get_float64, get_int32, no_variables_of_type, set_boolean, set_float64, set_int32,
};
