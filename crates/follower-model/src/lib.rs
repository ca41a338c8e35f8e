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
//! - [`abi`]: the layer's `types`, `registry` and `instance` (the `fmi2*` exports, one
//!   `fmi2cs::export_fmi2!` call, are the cdylib crate `formation-follower` in `crates/formation-follower`);
//! - [`pack`]: writes the `.fmu` archive, and re-exports it with designed gains.
//!
//! `pack` and `docs` (and the binary `pack-fmu`) are the default feature `pack`, which brings
//! `clap`, `output-guard` (Unix-only) and `fmi_pack`'s zip writing; the FMU's cdylib
//! `formation-follower` depends on this crate with `default-features = false` and gets the
//! model, the table, the start-value file, the FMU state and the GUID only.
// Every unsafe block states why it is sound (checked by clippy with -D warnings).
#![warn(clippy::undocumented_unsafe_blocks)]

pub mod description;
#[cfg(feature = "pack")]
pub mod docs;
#[cfg(feature = "pack")]
mod fmi_version;
pub mod follower;
pub use formation_law as law;
pub mod locate;
pub mod model;
#[cfg(feature = "pack")]
pub mod pack;
pub mod snapshot;
pub mod startfile;
pub mod vars;

pub use fmi2cs::uri;
pub use follower::FollowerModel;

/// The FMI 2.0 co-simulation layer's types as this FMU uses them (everything model-independent
/// comes from `fmi2cs`: state machine, allowed-call masks, registry, logging, FMU states). The
/// `fmi2*` symbols are not here: they are the cdylib `formation-follower` (`crates/formation-follower`), so this
/// rlib links into other crates' binaries without them.
pub mod abi {
    pub use fmi2cs::{instance, registry, types};
}
