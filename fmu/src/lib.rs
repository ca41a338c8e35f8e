//! The follower controller of the leader-follower formation (the paper's control law (9) with the
//! inversion of (6)), shipped as an FMI 2.0 co-simulation FMU.
//!
//! - [`law`]: the pure control law and its exact Jacobian (no FMI types), the crate
//!   `formation-law` re-exported;
//! - [`vars`]: the one variable table (names, value references, causality, units);
//! - [`model`]: parameters, inputs and time of one instance, set and read by value reference;
//! - [`description`], [`docs`], [`startfile`]: the files generated from the table;
//! - [`snapshot`]: the versioned, position-independent serialized FMU state;
//! - [`abi`]: the generic FMI 2.0 co-simulation C ABI (state machine, masks, logging);
//! - [`pack`]: writes the `.fmu` archive, and re-exports it with designed gains.
// Every unsafe block states why it is sound (checked by clippy with -D warnings).
#![warn(clippy::undocumented_unsafe_blocks)]

pub mod abi;
pub mod description;
pub mod docs;
pub use formation_law as law;
pub mod model;
pub mod pack;
pub mod snapshot;
pub mod startfile;
pub mod uri;
pub mod vars;
