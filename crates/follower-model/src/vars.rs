//! The one table of the FMU's variables (the contract of docs/fmu.md). `modelDescription.xml`, the
//! documentation, the start-value resource and the ABI's value-reference dispatch are all derived
//! from [`VARIABLES`]; a value reference is always written as a [`Vr`], never as a number.
//!
//! The value references and outputs are in `reference`, one row's type and its rule in
//! `variable`, the table and its lookups in `table`, the groups of value references (K, inputs,
//! outputs) in `groups`, the logging categories in `log_categories`; this module re-exports them.

mod groups;
mod log_categories;
mod reference;
mod table;
#[cfg(test)]
mod tests;
mod variable;

pub use groups::{
    ARRAYS, ENVELOPE_PARAMETERS, INPUTS, K, K_ARRAY_NAME, K_ELEMENTS, K_FLAT, OUTPUTS, REAL_OUTPUTS,
};
pub use log_categories::{LOG_CATEGORIES, LOG_CATEGORIES3};
pub use reference::{Out, Vr};
pub use table::{N_VARIABLES, SCALARS, VARIABLES, by_name};
pub use variable::{Rule, UNITS, Variable};

/// FMI 2.0 causality and type, shared with the FMI layer (the variability and initial of each
/// follow from them, see [`Variable::scalar`]).
pub use fmi2cs::{Causality, VarType};

/// The debug-logging categories of the FMI layer.
pub use fmi2cs::LogCategory;
