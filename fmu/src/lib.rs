//! The follower controller of the leader-follower formation (the paper's control law (9) with the
//! inversion of (6)), shipped as an FMI 2.0 co-simulation FMU.
//!
//! - [`law`]: the pure control law and its exact Jacobian (no FMI types), the crate
//!   `formation-law` re-exported;
//! - [`vars`]: the one variable table (names, value references, causality, units);
//! - [`model`]: parameters, inputs and time of one instance, set and read by value reference;
//! - [`follower`]: the model as the FMI layer `fmi2cs` hosts it (the v_min guard report, the
//!   output cache, the FMU state);
//! - [`description`], [`docs`], [`startfile`]: the files generated from the table;
//! - [`snapshot`]: the versioned, position-independent serialized FMU state;
//! - [`abi`]: the `fmi2*` exports of this cdylib (one `fmi2cs::export_fmi2!` call) and the
//!   layer's `types` and `registry`;
//! - [`pack`]: writes the `.fmu` archive, and re-exports it with designed gains.
// Every unsafe block states why it is sound (checked by clippy with -D warnings).
#![warn(clippy::undocumented_unsafe_blocks)]

pub mod description;
pub mod docs;
pub mod follower;
pub use formation_law as law;
pub mod model;
pub mod pack;
pub mod snapshot;
pub mod startfile;
pub mod vars;

pub use fmi2cs::uri;
pub use follower::FollowerModel;

/// The FMI 2.0 co-simulation C ABI of this FMU: everything model-independent comes from the layer
/// `fmi2cs` (state machine, allowed-call masks, registry, logging, FMU states); this crate only
/// names the model.
pub mod abi {
    pub use fmi2cs::{instance, registry, types};

    /// The exported `fmi2*` functions (their safety contract: `fmi2cs::exports`).
    #[allow(non_snake_case)]
    pub mod exports {
        fmi2cs::export_fmi2!(crate::FollowerModel);
    }
}
