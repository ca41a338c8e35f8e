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
use crate::scenario::{Body, InitialState};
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
    substeps: usize,
    dt: f64,
    time: f64,
}

const SOLIDS: Group = Group::GROUP_1;
const SENSORS: Group = Group::GROUP_2;

impl RapierPlant {
    pub fn new(
        robots: &[(InitialState, Body)],
        physics_step: f64,
        substeps: usize,
        proximity: f64,
    ) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        world.integration_parameters.dt = physics_step;
        let mut handles = Vec::with_capacity(robots.len());
        for (i, (s, b)) in robots.iter().enumerate() {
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
            handles.push(RobotBody {
                body,
                solid,
                params: *b,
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
        let v0: Vec<f64> = self.states.iter().map(|s| s.v).collect();
        for a in self.actuation.iter_mut() {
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
                let w = wheel_torques(
                    &r.params,
                    c.a,
                    c.omega,
                    v0[i] + c.a * elapsed,
                    v,
                    b.angvel(),
                );
                b.reset_forces(false);
                b.reset_torques(false);
                let p = b.translation();
                let half = 0.5 * r.params.track;
                b.add_force_at_point(heading * w.force[0], p + normal * half, false);
                b.add_force_at_point(heading * w.force[1], p - normal * half, false);
                // No side slip: remove the lateral velocity, within the friction limit.
                let m = r.params.mass;
                let j_max = r.params.lateral_friction * m * G * self.dt;
                let j = (-m * vel.dot(normal)).clamp(-j_max, j_max);
                b.apply_impulse(normal * j, false);
                let act = &mut self.actuation[i];
                act.tau[0] += w.tau[0] / self.substeps as f64;
                act.tau[1] += w.tau[1] / self.substeps as f64;
                act.saturated_steps += w.saturated as usize;
            }
            self.world.step_with_events(&(), &self.collector);
            self.time = t + (n + 1) as f64 * self.dt;
            self.drain_events();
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
