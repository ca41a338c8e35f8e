//! The generic FMI 2.0 co-simulation C ABI: the C types ([`types`]), the registry of live
//! instances ([`registry`]), one instance with its state machine, allowed-call masks, logging and
//! FMU states ([`instance`]), and the exported `fmi2*` functions ([`exports`]). It knows the model
//! only through [`crate::model::Model`] and the variable table; the split follows the Reference
//! FMUs (`fmi2Functions.c` beside `model.c`).
pub mod exports;
pub mod instance;
pub mod registry;
pub mod types;
