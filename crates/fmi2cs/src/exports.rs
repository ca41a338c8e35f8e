//! The FMI 2.0 co-simulation functions, generic over the hosted [`Model`](crate::Model);
//! [`crate::export_fmi2!`] exports them under their `fmi2*` names for one model. Each one looks
//! the instance up in the registry of live instances (a freed, foreign or random pointer, or an
//! instance of another model, is rejected without being read), checks the allowed-call mask, the
//! value references against the model's table and its pointer arguments, runs inside `catch_unwind` (no panic crosses
//! the C boundary), and reports every rejection through the logger with a message naming the
//! function and the offending argument.
//!
//! # Safety of the exported functions
//!
//! Every `fmi2*` function with pointer arguments (and the function here it forwards to) is
//! `unsafe` for the one reason FMI 2.0 gives: its array and out-pointer arguments are read and
//! written as the standard describes them, which the function cannot check beyond null. So, for each function:
//! - the component `c` may be any value: it is looked up, never trusted;
//! - FMU states (`fmi2FMUstate`) may be any value: they are looked up among the instance's own;
//! - a non-null array argument points to as many valid elements as its length argument says
//!   (`vr`/`value` to `nvr`, `serializedState` to `size` bytes, ...), a non-null out-pointer
//!   points to writable memory of its type, a non-null C string is NUL-terminated;
//! - one instance is not called from two threads at once (FMI 2.0, section 2.1.5).

mod derivatives;
mod guard;
mod lifecycle;
mod state;
mod stepping;
mod values;

pub use derivatives::get_directional_derivative;
pub use lifecycle::{
    enter_initialization_mode, exit_initialization_mode, free_instance, get_types_platform,
    get_version, instantiate, reset, set_debug_logging, setup_experiment, terminate,
};
pub use state::{
    deserialize_fmu_state, free_fmu_state, get_fmu_state, serialize_fmu_state,
    serialized_fmu_state_size, set_fmu_state,
};
pub use stepping::{
    cancel_step, do_step, get_boolean_status, get_integer_status, get_real_output_derivatives,
    get_real_status, get_status, get_string_status, set_real_input_derivatives,
};
pub use values::{
    get_boolean, get_integer, get_real, get_string, set_boolean, set_integer, set_real, set_string,
};
