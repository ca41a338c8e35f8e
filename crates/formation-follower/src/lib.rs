//! The binary of the FormationFollower FMUs: the `fmi2*` symbols of the FMI 2.0 co-simulation C
//! ABI and the `fmi3*` symbols of FMI 3.0 (every function of `fmi3Functions.h`) for the model
//! `follower_model::FollowerModel`, and nothing else: one binary per platform serves both FMUs. Cargo builds
//! it as `libformation_follower.so`; `make fmu` strips its debug information and packs it as
//! `binaries/linux64/FormationFollower.so` (FMI 2.0) and
//! `binaries/x86_64-linux/FormationFollower.so` (FMI 3.0; the modelIdentifier).
//!
//! The model, its variable table and the packer live in the rlib `follower-model`; the model-independent FMI
//! layers (state machines, allowed-call masks, registry of live instances, logging, FMU states,
//! `catch_unwind` at every export) live in `fmi2cs` and `fmi3cs`. Keeping the exports in their own cdylib means
//! a crate that links `follower-model` (the designer) gets no `fmi2*` or
//! `fmi3*` symbol.
//!
//! `crates/follower-model/tests` compile this same file into their test binaries (`#[path]`) to call the exported
//! functions in process.
//!
//! # Safety
//!
//! The exported functions are `unsafe extern "C"`; their contract is the one of
//! `fmi2cs::exports` and `fmi3cs::exports`, FMI's own: the component and FMU-state arguments may be any value (they
//! are looked up in the registry, never dereferenced unless live), a non-null array argument
//! points to as many elements as its length argument says, a non-null out-pointer to writable
//! memory of its type, a non-null C string is NUL-terminated, and one instance is not called from
//! two threads at once.
// Every unsafe block states why it is sound (checked by clippy with -D warnings).
#![warn(clippy::undocumented_unsafe_blocks)]

/// The exported `fmi2*` functions of FormationFollower (the standard names them, hence
/// `non_snake_case`; their safety contract: the crate docs above and `fmi2cs::exports`).
#[allow(non_snake_case)]
pub mod exports {
    fmi2cs::export_fmi2!(follower_model::FollowerModel);
}

/// The exported `fmi3*` functions of FormationFollower (their safety contract: the crate docs
/// above and `fmi3cs::exports`). A module of its own: the two macros' type aliases would clash.
#[allow(non_snake_case)]
pub mod exports3 {
    fmi3cs::export_fmi3!(follower_model::FollowerModel);
}
