//! The physics testbench of the formation controller: robots on a rapier2d rigid-body plant (or
//! the exact unicycle of model (1)), each driven by its own instance of the packed
//! `FormationFollower.fmu` through the `fmi` crate, scenarios from TOML, and per run
//! `trajectory.csv`, `summary.json`, plots and `report.html`.
//!
//! The simulated world (scenario, reference, noise, plants, one control step) is the crate
//! formation-sim, which the world FMU links too; this crate is what stands on it. Module map:
//! [`controller`] (the FMU or the law in process, one per robot), [`run`](mod@run) (the loop),
//! [`observers`] (the outputs of a step), [`metrics`] (acceleration tolerance, steady window),
//! [`bound`] (the designer's certificates of a follower), [`envelope`] (the certificate's
//! conditions watched at every step), [`verdict`] (the pre-flight line), [`trajectory`],
//! [`summary`](mod@summary), [`plots`], [`report`], [`mcap_log`] (`run.mcap`) (a run's outputs), [`staging`] (output
//! folders written all or nothing), [`world_fmu`] (the world FMU's export and SSP),
//! [`master`] (world FMU + controller FMUs through FMI), [`fmu_log`] (the FMUs' own log
//! lines), [`bench`](mod@bench) (platoon timing), [`sweep`] (the studies).

pub mod bench;
pub mod bound;
pub mod controller;
pub mod envelope;
pub mod fmu_log;
pub mod master;
pub mod mcap_log;
pub mod metrics;
pub mod observers;
pub mod offload;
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
