//! The rapier2d differential-drive plant (top-down, no gravity).
//!
//! Each robot is a dynamic rigid body with a rectangular collider of its footprint (mass m, yaw
//! inertia of the uniform rectangle). Every physics step:
//! - the inner loop ([`super::inner_loop`]) turns the held (a, omega) into two wheel torques,
//!   clipped to tau_max; each becomes a longitudinal force tau / r_w at its wheel's contact point
//!   (+-track/2 across the heading);
//! - a lateral impulse removes the side-slip velocity, limited to mu m g dt (Coulomb friction of
//!   the wheels), which keeps the robot a unicycle unless something pushes harder;
//! - rapier steps; collision and contact-force events are collected.
//!
//! Sleeping is disabled (rapier's default 0.05 m/s threshold is the paper's robot speed). The
//! smallest distance between robots comes from the broad phase: each robot carries a sensor disc
//! of radius (circumradius + proximity) that only meets other robots' footprints, so the
//! narrow phase's intersection pairs are exactly the candidate pairs, and parry's `distance`
//! between the two footprints is evaluated only for them (no all-pairs loop).

use super::inner_loop::wheel_torques;
use super::{Actuation, Collision, Command, MinDistance, Plant, RobotState};
use crate::scenario::InitialState;
use formation_spec::body::{Body, TorqueLimit};
use rapier2d_f64::math::Vector;
use rapier2d_f64::parry::query::distance;
use rapier2d_f64::prelude::*;
use std::collections::HashMap;
use std::sync::mpsc::{Receiver, channel};

/// Standard gravity for the wheels' friction limit (m/s^2).
const G: f64 = 9.81;

struct RobotBody {
    body: RigidBodyHandle,
    solid: ColliderHandle,
    params: Body,
    torque: TorqueLimit,
    theta: f64,
}

/// The rigid-body plant.
pub struct RapierPlant {
    world: PhysicsWorld,
    robots: Vec<RobotBody>,
    states: Vec<RobotState>,
    actuation: Vec<Actuation>,
    collector: ChannelEventCollector,
    collision_rx: Receiver<CollisionEvent>,
    force_rx: Receiver<ContactForceEvent>,
    collisions: Vec<Collision>,
    /// Index into `collisions` of the contact in progress, per pair.
    open: HashMap<(usize, usize), usize>,
    min_distance: Option<MinDistance>,
    /// The speed the unicycle would have under the commands so far (the speed servo's
    /// reference at the start of the period); reset to the measured speed after a period in
    /// which a wheel was clipped (no wind-up).
    v_ref: Vec<f64>,
    substeps: usize,
    dt: f64,
    time: f64,
}

const SOLIDS: Group = Group::GROUP_1;
const SENSORS: Group = Group::GROUP_2;

/// A zero-gravity world stepping at `dt`.
pub fn new_world(dt: f64) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::ZERO;
    world.integration_parameters.dt = dt;
    world
}

/// Robot `i`'s body in `world`: the dynamic body at its initial state, its footprint collider
/// (collision and contact-force events, user data `i`) and its sensor disc of radius
/// (circumradius + `proximity`) that meets only other footprints. Returns the body and the
/// footprint.
pub fn insert_robot(
    world: &mut PhysicsWorld,
    i: usize,
    s: &InitialState,
    b: &Body,
    proximity: f64,
) -> (RigidBodyHandle, ColliderHandle) {
    let (sn, cs) = s.theta.sin_cos();
    let rb = RigidBodyBuilder::dynamic()
        .translation(Vector::new(s.x, s.y))
        .rotation(s.theta)
        .linvel(Vector::new(s.v * cs, s.v * sn))
        .can_sleep(false)
        .linear_damping(0.0)
        .angular_damping(0.0)
        .build();
    let solid = ColliderBuilder::cuboid(0.5 * b.length, 0.5 * b.width)
        .mass(b.mass)
        .friction(0.3)
        .restitution(0.0)
        .active_events(ActiveEvents::COLLISION_EVENTS | ActiveEvents::CONTACT_FORCE_EVENTS)
        .contact_force_event_threshold(0.0)
        .collision_groups(InteractionGroups::new(
            SOLIDS,
            SOLIDS | SENSORS,
            InteractionTestMode::And,
        ))
        .user_data(i as u128)
        .build();
    let circumradius = 0.5 * b.length.hypot(b.width);
    let sensor = ColliderBuilder::ball(circumradius + proximity)
        .sensor(true)
        .density(0.0)
        .collision_groups(InteractionGroups::new(
            SENSORS,
            SOLIDS,
            InteractionTestMode::And,
        ))
        .user_data(i as u128)
        .build();
    let (body, solid) = world.insert(rb, solid);
    world.insert_collider(sensor, Some(body));
    (body, solid)
}

/// One physics step's actuation of a body heading along `heading` (`normal` to its left,
/// velocity `vel`): the two wheel forces at their contact points (+-track/2 across the heading)
/// and the lateral impulse that removes the side slip within the friction limit mu m g dt.
/// Returns whether the impulse hit that limit (the robot slid).
pub fn drive(
    rb: &mut RigidBody,
    params: &Body,
    (heading, normal, vel): (Vector, Vector, Vector),
    force: [f64; 2],
    dt: f64,
) -> bool {
    rb.reset_forces(false);
    rb.reset_torques(false);
    let p = rb.translation();
    let half = 0.5 * params.track;
    rb.add_force_at_point(heading * force[0], p + normal * half, false);
    rb.add_force_at_point(heading * force[1], p - normal * half, false);
    let m = params.mass;
    let j_max = params.lateral_friction * m * G * dt;
    let j_free = -m * vel.dot(normal);
    let j = j_free.clamp(-j_max, j_max);
    rb.apply_impulse(normal * j, false);
    j != j_free
}

impl RapierPlant {
    pub fn new(
        robots: &[(InitialState, Body, TorqueLimit)],
        physics_step: f64,
        substeps: usize,
        proximity: f64,
    ) -> Self {
        let mut world = new_world(physics_step);
        let mut handles = Vec::with_capacity(robots.len());
        for (i, (s, b, torque)) in robots.iter().enumerate() {
            let (body, solid) = insert_robot(&mut world, i, s, b, proximity);
            handles.push(RobotBody {
                body,
                solid,
                params: *b,
                torque: *torque,
                theta: s.theta,
            });
        }
        let (ctx, collision_rx) = channel();
        let (ftx, force_rx) = channel();
        let (stx, _soft_rx) = channel();
        let n = robots.len();
        let mut plant = RapierPlant {
            world,
            robots: handles,
            states: vec![RobotState::default(); n],
            actuation: vec![Actuation::default(); n],
            collector: ChannelEventCollector::new(ctx, ftx, stx),
            collision_rx,
            force_rx,
            collisions: Vec::new(),
            open: HashMap::new(),
            min_distance: None,
            v_ref: robots.iter().map(|(s, _, _)| s.v).collect(),
            substeps,
            dt: physics_step,
            time: 0.0,
        };
        plant.refresh();
        plant
    }

    /// Reads the bodies into `states`, keeping the heading continuous.
    fn refresh(&mut self) {
        for (i, r) in self.robots.iter_mut().enumerate() {
            let b = &self.world.bodies[r.body];
            let wrapped = b.rotation().angle();
            let mut d = wrapped - r.theta.rem_euclid(std::f64::consts::TAU);
            d = (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
            r.theta += d;
            let p = b.translation();
            let vel = b.linvel();
            let (sn, cs) = r.theta.sin_cos();
            self.states[i] = RobotState {
                x: p.x,
                y: p.y,
                theta: r.theta,
                v: vel.x * cs + vel.y * sn,
                vx: vel.x,
                vy: vel.y,
                omega: b.angvel(),
            };
        }
    }

    fn robot_of(&self, c: ColliderHandle) -> Option<usize> {
        self.world.colliders.get(c).map(|c| c.user_data as usize)
    }

    fn drain_events(&mut self) {
        while let Ok(ev) = self.collision_rx.try_recv() {
            let (c1, c2, started, flags) = match ev {
                CollisionEvent::Started(a, b, f) => (a, b, true, f),
                CollisionEvent::Stopped(a, b, f) => (a, b, false, f),
            };
            if flags.contains(CollisionEventFlags::SENSOR) {
                // A proximity disc meeting a footprint: not a contact.
                continue;
            }
            let (Some(i), Some(j)) = (self.robot_of(c1), self.robot_of(c2)) else {
                continue;
            };
            let pair = (i.min(j), i.max(j));
            if started {
                self.collisions.push(Collision {
                    time: self.time,
                    pair,
                    impulse: 0.0,
                });
                self.open.insert(pair, self.collisions.len() - 1);
            } else {
                self.open.remove(&pair);
            }
        }
        while let Ok(ev) = self.force_rx.try_recv() {
            let (Some(i), Some(j)) = (self.robot_of(ev.collider1), self.robot_of(ev.collider2))
            else {
                continue;
            };
            let pair = (i.min(j), i.max(j));
            let k = match self.open.get(&pair) {
                Some(&k) => k,
                None => {
                    // A contact force without a Started event this run: open it now.
                    self.collisions.push(Collision {
                        time: self.time,
                        pair,
                        impulse: 0.0,
                    });
                    self.open.insert(pair, self.collisions.len() - 1);
                    self.collisions.len() - 1
                }
            };
            self.collisions[k].impulse += ev.total_force_magnitude * self.dt;
        }
    }

    /// parry distance between the footprints of the broad phase's candidate pairs.
    fn update_min_distance(&mut self) {
        let np = &self.world.narrow_phase;
        for (c1, c2, _) in np.intersection_pairs() {
            let (Some(i), Some(j)) = (self.robot_of(c1), self.robot_of(c2)) else {
                continue;
            };
            if i == j {
                continue;
            }
            let (a, b) = (self.robots[i].solid, self.robots[j].solid);
            let (ca, cb) = (&self.world.colliders[a], &self.world.colliders[b]);
            let Ok(d) =
                distance(ca.position(), ca.shape(), cb.position(), cb.shape()).map(|d| d.distance)
            else {
                continue;
            };
            if self.min_distance.is_none_or(|m| d < m.distance) {
                self.min_distance = Some(MinDistance {
                    distance: d,
                    time: self.time,
                    pair: (i.min(j), i.max(j)),
                });
            }
        }
    }
}

impl Plant for RapierPlant {
    fn states(&self) -> &[RobotState] {
        &self.states
    }

    fn advance(&mut self, t: f64, commands: &[Command]) {
        for (i, a) in self.actuation.iter_mut().enumerate() {
            if a.saturated_steps > 0 {
                self.v_ref[i] = self.states[i].v;
            }
            *a = Actuation::default();
        }
        for n in 0..self.substeps {
            let elapsed = n as f64 * self.dt;
            for (i, r) in self.robots.iter().enumerate() {
                let c = commands[i];
                let b = &mut self.world.bodies[r.body];
                let theta = b.rotation().angle();
                let (sn, cs) = theta.sin_cos();
                let heading = Vector::new(cs, sn);
                let normal = Vector::new(-sn, cs);
                let vel = b.linvel();
                let v = vel.dot(heading);
                let v_ref = self.v_ref[i] + c.a * elapsed;
                let w = wheel_torques((&r.params, &r.torque), c.a, c.omega, v_ref, v, b.angvel());
                let slipped = drive(b, &r.params, (heading, normal, vel), w.force, self.dt);
                let act = &mut self.actuation[i];
                act.tau[0] += w.tau[0] / self.substeps as f64;
                act.tau[1] += w.tau[1] / self.substeps as f64;
                act.saturated_steps += w.saturated as usize;
                act.slip_steps += slipped as usize;
            }
            self.world.step_with_events(&(), &self.collector);
            self.time = t + (n + 1) as f64 * self.dt;
            self.drain_events();
        }
        let h = self.substeps as f64 * self.dt;
        for (v_ref, c) in self.v_ref.iter_mut().zip(commands) {
            *v_ref += c.a * h;
        }
        self.refresh();
        self.update_min_distance();
    }

    fn actuation(&self) -> &[Actuation] {
        &self.actuation
    }

    fn collisions(&self) -> &[Collision] {
        &self.collisions
    }

    fn min_distance(&self) -> Option<MinDistance> {
        self.min_distance
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(accel_limit: f64) -> (Body, TorqueLimit) {
        crate::plant::test_body(accel_limit, 100.0)
    }

    fn start(theta: f64, v: f64) -> InitialState {
        InitialState {
            x: 0.0,
            y: 0.0,
            theta,
            v,
        }
    }

    #[test]
    fn torque_limit_from_rho_caps_the_longitudinal_acceleration() {
        // Asking for 1 m/s^2 from wheels derived from rho = 0.04: the wheels clip every step and
        // the body gains exactly rho per second (rapier integrates v += dt F / m).
        let mut p = {
            let (b, t) = body(0.04);
            RapierPlant::new(&[(start(0.3, 0.05), b, t)], 1e-3, 10, 1.0)
        };
        let mut clipped = 0;
        for k in 0..100 {
            p.advance(k as f64 * 0.01, &[Command { a: 1.0, omega: 0.0 }]);
            clipped += p.actuation()[0].saturated_steps;
        }
        let s = p.states()[0];
        assert!((s.v - (0.05 + 0.04)).abs() < 1e-12, "v = {}", s.v);
        assert_eq!(clipped, 1000);
        assert!(
            (s.theta - 0.3).abs() < 1e-12,
            "no yaw from symmetric wheels"
        );
    }

    /// Least-squares (Kasa) circle fit: x^2 + y^2 + D x + E y + F = 0, centre (-D/2, -E/2).
    fn fit_circle_centre(pts: &[(f64, f64)]) -> (f64, f64) {
        let mut m = nalgebra::Matrix3::zeros();
        let mut r = nalgebra::Vector3::zeros();
        for &(x, y) in pts {
            let row = nalgebra::Vector3::new(x, y, 1.0);
            m += row * row.transpose();
            r -= row * (x * x + y * y);
        }
        let sol = m.lu().solve(&r).expect("non-degenerate points");
        (-sol[0] / 2.0, -sol[1] / 2.0)
    }

    #[test]
    fn no_slip_impulse_makes_a_unicycle_circle() {
        // v = 0.2 m/s, omega = 0.5 rad/s held: a circle of radius v / omega = 0.4 m. Derived
        // deviations: the yaw servo's lag (the heading trails by omega / k_omega = 5e-3 rad once
        // settled) moves the centre by v / k_omega = 2e-3 m from the ideal (0, 0.4); each step
        // moves the body along the heading before that step's rotation, half a step's turn
        // behind the exact midpoint, another v dt / 2 = 1e-4 m; the radius changes by O(v dt). The lateral demand v omega = 0.1 m/s^2 is far below
        // mu g: the friction limit never binds.
        let (v, w, dt) = (0.2, 0.5, 1e-3);
        // Wheels strong enough for the first yaw-rate step (I k_omega omega = 0.26 N m).
        let mut p = {
            let (b, t) = body(10.0);
            RapierPlant::new(&[(start(0.0, v), b, t)], dt, 10, 1.0)
        };
        let (mut slipped, mut clipped) = (0, 0);
        let mut pts = Vec::new();
        let period = std::f64::consts::TAU / w;
        for k in 0..1400 {
            p.advance(k as f64 * 0.01, &[Command { a: 0.0, omega: w }]);
            slipped += p.actuation()[0].slip_steps;
            clipped += p.actuation()[0].saturated_steps;
            let t = (k + 1) as f64 * 0.01;
            if t >= 1.0 && t < 1.0 + period {
                let s = p.states()[0];
                pts.push((s.x, s.y));
            }
        }
        assert_eq!((slipped, clipped), (0, 0));
        let (cx, cy) = fit_circle_centre(&pts);
        let shift = cx.hypot(cy - v / w);
        // v / k_omega + v dt / 2 = 2.1e-3 m, plus 10% for what is not modelled (the speed
        // servo's transient, rapier's solver); measured: 2.16e-3 m.
        let bound = 1.1 * (v / 100.0 + v * dt / 2.0);
        assert!(shift < bound, "centre moved by {shift} (bound {bound})");
        let worst = pts
            .iter()
            .map(|p| ((p.0 - cx).hypot(p.1 - cy) - v / w).abs())
            .fold(0.0, f64::max);
        // 2e-4 from the velocity lag, 1e-4 for the fit.
        assert!(worst < 2e-4 + 1e-4, "radius off by {worst}");
        let s = p.states()[0];
        assert!((s.v - v).abs() < 1e-4, "speed held: {}", s.v);
    }
}
