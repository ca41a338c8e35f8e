//! The validated inputs of the formation tools, without a solver: what the designer, the
//! simulator and the follower FMU read and check in the same way.
//!
//! - [`spec`]: the design spec, typed by method ([`Spec`]: the [`spec::Problem`] of the paper's
//!   (8), (14), (16), (29) and Assumptions 1-2, the design with its options
//!   [`spec::MethodSpec`], the solver settings, the body), parsed from TOML with every key
//!   checked once, and the typed setters of the sweeps;
//! - [`check`]: the one rule set of value checks ([`check::Checker`], [`check::Invalid`]) and
//!   [`ranges`], the documented range of every key;
//! - [`body`]: the robot ([`body::Body`]) and the torque rule of its wheels;
//! - [`gain`]: the gain K of u = K e (9) ([`Gain`]); [`gains`]: the gains files that hold it;
//! - [`noise`]: Theorem 2's noise bounds and the box of measurement errors ([`noise::NoiseBox`]);
//! - [`input`]: reading an input file (regular files only, size-limited).
//!
//! No conic solver, BLAS or thread pool: this crate is for the callers that must not link them.

#![warn(missing_docs)]

pub mod body;
pub mod check;
pub mod error;
pub mod gain;
pub mod gains;
pub mod input;
pub mod noise;
pub mod ranges;
pub mod spec;

pub use error::SpecError;
pub use gain::Gain;
pub use spec::{Method, MethodSpec, Problem, Spec};
