//! A robot's body as the plant sees it: geometry, mass, wheels, the torque limit from
//! `accel_limit` or `tau_max` by the wheel rule a_long,max = 2 tau_max / (m r_w), and the inner loop.

use super::Checker;
use super::ranges::PhysicalRange;
use super::raw::RawScenario;
use crate::error::SimError;
use formation_spec::body::RawBody;

/// Where a robot's wheel-torque limit came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitSource {
    /// `tau_max` derived so that the largest longitudinal acceleration is `accel_limit`.
    FromAccel,
    /// `tau_max` given; `accel_limit` is the one it implies.
    FromTorque,
}

/// Geometry, mass, wheels and limits of a differential-drive robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Footprint (a rectangle) length along the heading and width (m).
    pub length: f64,
    pub width: f64,
    pub mass: f64,
    pub wheel_radius: f64,
    /// Distance between the wheels (m); wheels at +-track/2 from the centre.
    pub track: f64,
    /// Lateral friction coefficient mu: the no-side-slip impulse is at most mu m g dt a step.
    pub lateral_friction: f64,
    /// Wheel torque limit |tau| <= tau_max (N m), per wheel.
    pub tau_max: f64,
    /// Largest longitudinal acceleration, 2 tau_max / (m r_w) (m/s^2).
    pub accel_limit: f64,
    pub limit_source: LimitSource,
    /// Inner loop: speed-error gain k_v and yaw-rate bandwidth k_omega (1/s).
    pub k_v: f64,
    pub k_omega: f64,
    /// The operating speed range the pre-flight actuator check assumes (m/s; the designer's
    /// `body.speed_min`, default v_min, and `body.speed_max`); the plant does not use them.
    pub speed_min: Option<f64>,
    pub speed_max: Option<f64>,
}

impl Body {
    /// Largest longitudinal force of one wheel (N).
    pub fn wheel_force_max(&self) -> f64 {
        self.tau_max / self.wheel_radius
    }
    /// Yaw inertia of the uniform rectangular footprint, m (L^2 + W^2) / 12.
    pub fn inertia(&self) -> f64 {
        self.mass * (self.length * self.length + self.width * self.width) / 12.0
    }
}

/// Built-in robot and the wheel rule a_long,max = 2 tau_max / (m r_w): the designer's (one
/// home, so the actuator check and the plant agree).
use formation_spec::body::{DEFAULT_BODY, accel_for_tau_max, tau_max_for_accel};

pub(super) fn default_of(key: &str) -> f64 {
    DEFAULT_BODY
        .iter()
        .find(|(k, _)| *k == key)
        .map(|(_, v)| *v)
        .expect("every body key with a default is listed")
}

/// Merges the robot's body table over the scenario's `[body]` defaults.
pub(super) fn merged(robot: &Option<RawBody>, defaults: &Option<RawBody>) -> RawBody {
    let r = robot.clone().unwrap_or_default();
    let d = defaults.clone().unwrap_or_default();
    RawBody {
        length: r.length.or(d.length),
        width: r.width.or(d.width),
        mass: r.mass.or(d.mass),
        wheel_radius: r.wheel_radius.or(d.wheel_radius),
        track: r.track.or(d.track),
        lateral_friction: r.lateral_friction.or(d.lateral_friction),
        accel_limit: r.accel_limit.or(d.accel_limit),
        tau_max: r.tau_max.or(d.tau_max),
        omega_max: r.omega_max.or(d.omega_max),
        k_v: r.k_v.or(d.k_v),
        k_omega: r.k_omega.or(d.k_omega),
        v_min: r.v_min.or(d.v_min),
        speed_min: r.speed_min.or(d.speed_min),
        speed_max: r.speed_max.or(d.speed_max),
    }
}

/// A robot's body with the law parameters that come from the `body` table.
pub(super) struct BodyParams {
    pub(super) body: Body,
    pub(super) v_min: f64,
    pub(super) omega_max: f64,
}

/// Robot `i`'s body: its `body` table over the scenario's `[body]`, checked, with the physics
/// policy: the inner-loop servo check ([`servo_check`]) and the wheel torque limit
/// ([`torque_limit`]).
pub(super) fn robot_body(
    c: &Checker,
    raw: &RawScenario,
    i: usize,
    u_max: f64,
    leads_followers: bool,
) -> Result<BodyParams, SimError> {
    let b = merged(&raw.robots[i].body, &raw.body);
    let bkey = |k: &str| format!("robots[{i}].body.{k}");
    let val = |k: &str, v: Option<f64>| -> Result<f64, SimError> {
        c.positive(&bkey(k), v.unwrap_or_else(|| default_of(k)))
    };
    let length = val("length", b.length)?;
    let width = val("width", b.width)?;
    let mass = val("mass", b.mass)?;
    let wheel_radius = val("wheel_radius", b.wheel_radius)?;
    let track = val("track", b.track)?;
    let lateral_friction = val("lateral_friction", b.lateral_friction)?;
    let k_v = val("k_v", b.k_v)?;
    let k_omega = val("k_omega", b.k_omega)?;
    let v_min = val("v_min", b.v_min)?;
    servo_check(c, raw, i, k_v, k_omega)?;
    let (tau_max, accel_limit, limit_source) =
        torque_limit(c, i, &b, mass, wheel_radius, u_max, leads_followers)?;
    let omega_max = c.positive(
        &bkey("omega_max"),
        b.omega_max
            .unwrap_or(formation_law::Params::default().omega_max),
    )?;
    let speed = |k: &str, v: Option<f64>| {
        v.map(|v| c.speed(&bkey(k), c.positive(&bkey(k), v)?))
            .transpose()
    };
    let body = Body {
        length,
        width,
        mass,
        wheel_radius,
        track,
        lateral_friction,
        tau_max,
        accel_limit,
        limit_source,
        k_v,
        k_omega,
        speed_min: speed("speed_min", b.speed_min)?,
        speed_max: speed("speed_max", b.speed_max)?,
    };
    Ok(BodyParams {
        body,
        v_min,
        omega_max,
    })
}

/// The inner loops are discrete first-order servos at the physics step dt:
/// e_{n+1} = (1 - k dt) e_n, monotone for k dt <= 1 (k = k_v, k_omega).
pub(super) fn servo_check(
    c: &Checker,
    raw: &RawScenario,
    i: usize,
    k_v: f64,
    k_omega: f64,
) -> Result<(), SimError> {
    let dt = raw.physics_step.unwrap_or(1e-3);
    for (name, gain) in [("k_v", k_v), ("k_omega", k_omega)] {
        if gain * dt > 1.0 {
            return Err(c.err(
                &format!("robots[{i}].body.{name}"),
                gain,
                &format!(
                    "k * physics_step must be <= 1 (1 / physics_step = {})",
                    1.0 / dt
                ),
            ));
        }
    }
    Ok(())
}

/// The wheel torque limit and the longitudinal acceleration it allows, 2 wheels:
/// a_long,max = 2 tau_max / (m r_w). One of `tau_max` / `accel_limit` is given, or, for a robot
/// that leads others, the accel limit is its u_max (the rho its followers assume).
pub(super) fn torque_limit(
    c: &Checker,
    i: usize,
    b: &RawBody,
    mass: f64,
    wheel_radius: f64,
    u_max: f64,
    leads_followers: bool,
) -> Result<(f64, f64, LimitSource), SimError> {
    let bkey = |k: &str| format!("robots[{i}].body.{k}");
    Ok(match (b.tau_max, b.accel_limit) {
        (Some(_), Some(_)) => {
            return Err(c.err(
                &bkey("tau_max"),
                "(given with accel_limit)",
                "give either tau_max or accel_limit (the other follows)",
            ));
        }
        (Some(t), None) => {
            let t = c.positive(&bkey("tau_max"), t)?;
            let a = accel_for_tau_max(t, mass, wheel_radius);
            (t, a, LimitSource::FromTorque)
        }
        (None, Some(a)) => {
            let a = c.accel(&bkey("accel_limit"), a)?;
            (
                tau_max_for_accel(a, mass, wheel_radius),
                a,
                LimitSource::FromAccel,
            )
        }
        (None, None) if leads_followers => (
            tau_max_for_accel(u_max, mass, wheel_radius),
            u_max,
            LimitSource::FromAccel,
        ),
        (None, None) => {
            return Err(c.err(
                &bkey("accel_limit"),
                "(absent)",
                "give accel_limit or tau_max (only a leader of others defaults to its rho)",
            ));
        }
    })
}
