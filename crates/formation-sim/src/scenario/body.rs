//! A robot's body as the plant sees it: the one [`Body`] of formation-spec (geometry, mass,
//! wheels, the inner loop, the law's limits, validated by its one rule against the designer's
//! body ranges) with the scenario's physics policy: the inner-loop servo check and the wheel
//! torque limit from `accel_limit` or `tau_max` by the rule a_long,max = 2 tau_max / (m r_w)
//! ([`TorqueLimit`]).

use super::Checker;
use super::raw::RawScenario;
use crate::error::SimError;
use formation_spec::body::{Body, RawBody, TorqueLimit};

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

/// Robot `i`'s body: its `body` table over the scenario's `[body]`, checked by the one rule
/// ([`Body::from_raw`], keys `robots[i].body.*`), with the physics policy: the inner-loop servo
/// check ([`servo_check`]) and the wheel torque limit ([`torque_limit`]), whose `tau_max` the
/// body then carries.
pub(super) fn robot_body(
    c: &Checker,
    raw: &RawScenario,
    i: usize,
    u_max: f64,
    leads_followers: bool,
) -> Result<(Body, TorqueLimit), SimError> {
    let b = merged(&raw.robots[i].body, &raw.body);
    let mut body = Body::from_raw(&b, c.origin(), &format!("robots[{i}].body"))?;
    servo_check(c, raw, i, body.k_v, body.k_omega)?;
    let torque = torque_limit(c, i, &b, &body, u_max, leads_followers)?;
    body.tau_max = Some(torque.tau_max);
    Ok((body, torque))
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
/// a_long,max = 2 tau_max / (m r_w). One of `tau_max` / `accel_limit` is given (checked by
/// [`Body::from_raw`] before), or, for a robot that leads others, the accel limit is its u_max
/// (the rho its followers assume).
pub(super) fn torque_limit(
    c: &Checker,
    i: usize,
    b: &RawBody,
    body: &Body,
    u_max: f64,
    leads_followers: bool,
) -> Result<TorqueLimit, SimError> {
    let bkey = |k: &str| format!("robots[{i}].body.{k}");
    // `body` passed Body::from_raw, which refuses both given and checks each against the body
    // ranges: what is left is which one was given.
    Ok(match (b.tau_max, b.accel_limit) {
        (Some(t), _) => TorqueLimit::from_tau_max(t, body),
        (None, Some(a)) => TorqueLimit::from_accel(a, body),
        (None, None) if leads_followers => TorqueLimit::from_accel(u_max, body),
        (None, None) => {
            return Err(c.err(
                &bkey("accel_limit"),
                "(absent)",
                "give accel_limit or tau_max (only a leader of others defaults to its rho)",
            ));
        }
    })
}
