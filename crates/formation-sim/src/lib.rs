//! The simulated world of a formation scenario, without a solver, plots or a command line: what
//! the testbench's run loop and the world FMU (crate world-model) both step.
//!
//! Module map: [`scenario`] (the TOML, validated), [`reference`](mod@reference) (the leader's
//! virtual reference), [`noise`] (delta_e of (25), seeded or replayed), [`plant`] (the exact
//! unicycle of model (1), rapier2d bodies and the inner wheel loop), [`world`] (one control step:
//! measure, hold), [`csvio`] (every CSV read and written), [`error`] (what was wrong and where).

pub mod csvio;
pub mod error;
pub mod noise;
pub mod plant;
pub mod reference;
pub mod scenario;
pub mod world;

pub use error::SimError;
pub use scenario::Scenario;
