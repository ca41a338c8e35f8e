//! The `FormationWorld` FMU's binary: the `fmi2*` symbols of [`world_model::WorldModel`] (one
//! `fmi2cs::export_fmi2!` call) and nothing else, as formation-follower is the follower's. The
//! model and its contract are the crate world-model; docs/world-fmu.md.

fmi2cs::export_fmi2!(world_model::WorldModel);
