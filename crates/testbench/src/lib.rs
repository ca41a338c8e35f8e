//! The physics testbench of the formation controller: robots on a rapier2d rigid-body plant (or
//! the exact unicycle of model (1)), each driven by its own instance of the packed
//! `FormationFollower.fmu` through the `fmi` crate, scenarios from TOML, and per run
//! `trajectory.csv`, `summary.json`, plots and `report.html`.
//!
//! Module map: [`scenario`] (the TOML, validated), [`reference`](mod@reference) (the leader's virtual
//! reference), [`noise`] (delta_e of (25), seeded), [`controller`] (FMU or in-process law),
//! [`plant`] (unicycle, rapier and the inner wheel loop), [`world`] (one step: measure, hold), [`world_fmu`] (the world FMU's variables and export), [`run`](mod@run) (the loop), [`observers`] (the outputs of a step), [`metrics`]
//! (acceleration tolerance, steady window), [`bound`] (the designer's certified bound),
//! [`trajectory`], [`csvio`] (every CSV), [`summary`](mod@summary), [`plots`], [`report`] (outputs), [`staging`] (output folders written all or nothing), [`bench`](mod@bench)
//! (platoon timing).

pub mod bench;
pub mod bound;
pub mod controller;
pub mod envelope;
pub mod fmu_log;
pub mod master;
pub mod metrics;
pub mod observers;
pub mod plots;
pub mod report;
pub mod run;
pub mod staging;
pub mod summary;
pub mod sweep;
pub mod trajectory;
pub mod verdict;
pub mod world_fmu;

pub use controller::ControllerKind;
pub use run::{RunOptions, RunOutput, run};
