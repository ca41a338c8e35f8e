//! The world FMU's model, without its exports: [`contract`] (the variable table as a function of
//! the scenario, value references decoded, start values, the GUID; the one home the runtime and
//! the testbench's export share) and [`model`] (the `fmi2cs::Model` that steps formation-sim's
//! world). The crate formation-world is the cdylib that exports it; docs/world-fmu.md.

pub mod contract;
pub mod model;

pub use model::WorldModel;
