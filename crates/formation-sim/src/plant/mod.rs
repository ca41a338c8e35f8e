//! Plants: what moves the robots between two control instants.
//!
//! A plant takes one command per robot, holds it over a control period (several physics steps)
//! and reports the robots' states, the wheel torques it applied, collisions and the smallest
//! distance between robots. [`unicycle::UnicyclePlant`] integrates model (1) exactly (RK4);
//! [`rapier::RapierPlant`] is the rigid-body differential-drive testbench.

pub mod inner_loop;
pub mod kind;
pub mod rapier;
pub mod unicycle;

pub use kind::PlantKind;

/// A robot's state as the sensors and the log see it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RobotState {
    pub x: f64,
    pub y: f64,
    /// Heading (rad), continuous (not wrapped).
    pub theta: f64,
    /// Signed speed along the heading (m/s).
    pub v: f64,
    /// Cartesian velocity (m/s): (v cos theta, v sin theta) on the unicycle; the body's velocity
    /// (with any lateral slip) on rapier.
    pub vx: f64,
    pub vy: f64,
    /// Yaw rate (rad/s).
    pub omega: f64,
}

/// The held command of model (1): acceleration a and turn rate omega.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Command {
    pub a: f64,
    pub omega: f64,
}

/// What the actuators did over the last control period.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Actuation {
    /// Mean wheel torques (left, right) over the period (N m); NaN on the unicycle (no wheels).
    pub tau: [f64; 2],
    /// Physics steps of the period in which a wheel torque was clipped to tau_max.
    pub saturated_steps: usize,
    /// Physics steps of the period in which the no-slip impulse hit its friction limit (the
    /// robot slid sideways: pushed, or turning faster than mu g allows).
    pub slip_steps: usize,
}

/// One contact between two robots, from its start to its end.
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    /// When the contact started (s).
    pub time: f64,
    /// Robot indices, lower first.
    pub pair: (usize, usize),
    /// Total normal impulse exchanged over the contact (N s).
    pub impulse: f64,
}

/// The smallest distance between two robots seen so far.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinDistance {
    pub distance: f64,
    pub time: f64,
    pub pair: (usize, usize),
}

/// A plant of the testbench.
pub trait Plant {
    /// The robots' states now.
    fn states(&self) -> &[RobotState];
    /// Holds `commands` (one per robot) from time `t` over one control period.
    fn advance(&mut self, t: f64, commands: &[Command]);
    /// The actuation of each robot over the last `advance`.
    fn actuation(&self) -> &[Actuation];
    /// Every collision so far.
    fn collisions(&self) -> &[Collision];
    /// The smallest distance between robot footprints so far, among pairs closer than the
    /// scenario's `proximity` (None: no two robots came that close).
    fn min_distance(&self) -> Option<MinDistance>;
}

/// The unit tests' robot: 0.2 x 0.15 m, 1 kg, wheels of 3 cm at a 14 cm track, tau_max derived
/// from `accel_limit` (both wheels at the limit give exactly that acceleration), yaw servo
/// bandwidth `k_omega`.
#[cfg(test)]
pub(crate) fn test_body(
    accel_limit: f64,
    k_omega: f64,
) -> (
    formation_spec::body::Body,
    formation_spec::body::TorqueLimit,
) {
    let mut body = formation_spec::body::Body {
        length: 0.2,
        width: 0.15,
        mass: 1.0,
        wheel_radius: 0.03,
        track: 0.14,
        lateral_friction: 0.8,
        tau_max: None,
        omega_max: formation_law::Params::default().omega_max,
        k_v: 100.0,
        k_omega,
        v_min: 0.01,
        speed_min: 0.01,
        speed_max: None,
    };
    let torque = formation_spec::body::TorqueLimit::from_accel(accel_limit, &body);
    body.tau_max = Some(torque.tau_max);
    (body, torque)
}
