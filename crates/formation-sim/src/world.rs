//! The world of a scenario: the plant, the reference and the measurement noise, without the
//! controllers. One home for one step of the loop (the run loop and the world FMU share it):
//! [`World::measure`] gives every robot's controller inputs at t_k = k h (relative state to its
//! leader, or to the reference for a robot that tracks it, plus delta_e of (25)), the true error
//! e and the offset d(t_k); [`World::hold`] holds the commands over [t_k, t_k + h].

use crate::noise::{NoiseSource, Sample};
use crate::plant::PlantKind;
use crate::plant::rapier::RapierPlant;
use crate::plant::unicycle::UnicyclePlant;
use crate::plant::{Actuation, Collision, Command, MinDistance, Plant, RobotState};
use crate::reference::{RefState, Reference};
use crate::scenario::Scenario;
use formation_law::Inputs;

/// One robot's measurement at t_k.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement {
    /// The controller's inputs: the measured relative state (true + noise), theta and v.
    pub inputs: Inputs,
    /// The true relative position to the leader (or the reference).
    pub rel: [f64; 2],
    /// The desired offset d(t_k) (zero for a robot that tracks the reference).
    pub d: [f64; 2],
    /// The true errors [e_px, e_py, e_vx, e_vy]: rel - d and the relative velocity.
    pub e: [f64; 4],
    /// The noise sample delta_e of (25) drawn for (step k, this robot).
    pub delta: Sample,
}

/// What the world needs of a robot: whom it follows and its offset d(t).
#[derive(Debug, Clone, Copy)]
struct Link {
    leader: Option<usize>,
    params: formation_law::Params,
}

/// A scenario's plant, reference and noise.
pub struct World {
    plant: Box<dyn Plant + Send>,
    kind: PlantKind,
    noise: NoiseSource,
    reference: Reference,
    links: Vec<Link>,
    h: f64,
    measurement: Vec<Measurement>,
    /// The reference at the last measured step.
    reference_now: RefState,
}

impl World {
    /// The world of `sc` on plant `kind` with noise from `noise` (seeded or replayed), robots at
    /// their initial states.
    pub fn new(sc: &Scenario, kind: PlantKind, noise: NoiseSource) -> World {
        let plant: Box<dyn Plant + Send> = match kind {
            PlantKind::Unicycle => Box::new(UnicyclePlant::new(
                &sc.robots.iter().map(|r| r.init).collect::<Vec<_>>(),
                sc.physics_step,
                sc.substeps(),
            )),
            PlantKind::Rapier => Box::new(RapierPlant::new(
                &sc.robots
                    .iter()
                    .map(|r| (r.init, r.body, r.torque))
                    .collect::<Vec<_>>(),
                sc.physics_step,
                sc.substeps(),
                sc.proximity,
            )),
        };
        World {
            plant,
            kind,
            noise,
            reference: sc.reference.clone(),
            links: sc
                .robots
                .iter()
                .map(|r| Link {
                    leader: r.leader,
                    params: r.params,
                })
                .collect(),
            h: sc.control_period,
            measurement: vec![Measurement::default(); sc.robots.len()],
            reference_now: RefState::default(),
        }
    }

    /// The world of `sc` with its own seeded noise (the samples `testbench run` draws for `seed`).
    pub fn seeded(sc: &Scenario, kind: PlantKind, seed: u64) -> World {
        let noise = NoiseSource::seeded(seed, sc.robots.iter().map(|r| r.noise).collect());
        World::new(sc, kind, noise)
    }

    /// Measures every robot at t_k = k h, drawing the noise of step k for robots 0..n in order
    /// (each step must be measured once, in order, for the seeded samples to be `testbench
    /// run`'s).
    pub fn measure(&mut self, k: usize) -> &[Measurement] {
        let t = k as f64 * self.h;
        let reference = self.reference.eval(t);
        self.reference_now = reference;
        let states = self.plant.states();
        for (i, link) in self.links.iter().enumerate() {
            let s = &states[i];
            let (p, v) = match link.leader {
                Some(j) => ([states[j].x, states[j].y], [states[j].vx, states[j].vy]),
                None => (reference.p, reference.v),
            };
            let rel = [s.x - p[0], s.y - p[1]];
            let rel_v = [s.vx - v[0], s.vy - v[1]];
            let d = match link.leader {
                Some(_) => formation_law::offset(&link.params, t),
                None => [0.0, 0.0],
            };
            let delta = self.noise.sample(k, i);
            self.measurement[i] = Measurement {
                inputs: Inputs {
                    rel_x: rel[0] + delta[0],
                    rel_y: rel[1] + delta[1],
                    rel_vx: rel_v[0] + delta[2],
                    rel_vy: rel_v[1] + delta[3],
                    theta: s.theta,
                    v: s.v,
                },
                rel,
                d,
                e: [rel[0] - d[0], rel[1] - d[1], rel_v[0], rel_v[1]],
                delta,
            };
        }
        &self.measurement
    }

    /// The last measurement ([`World::measure`]).
    pub fn measurement(&self) -> &[Measurement] {
        &self.measurement
    }

    /// The reference at the last measured step.
    pub fn reference_now(&self) -> RefState {
        self.reference_now
    }

    /// Holds `commands` (one per robot) over one control period from t.
    pub fn hold(&mut self, t: f64, commands: &[Command]) {
        self.plant.advance(t, commands);
    }

    /// The plant kind.
    pub fn kind(&self) -> PlantKind {
        self.kind
    }

    /// The control period h.
    pub fn control_period(&self) -> f64 {
        self.h
    }

    /// The number of robots.
    pub fn len(&self) -> usize {
        self.links.len()
    }

    /// Whether the world has no robot (never, for a validated scenario).
    pub fn is_empty(&self) -> bool {
        self.links.is_empty()
    }

    /// The robots' true states now.
    pub fn states(&self) -> &[RobotState] {
        self.plant.states()
    }

    /// What the actuators did over the last period.
    pub fn actuation(&self) -> &[Actuation] {
        self.plant.actuation()
    }

    /// Every collision so far.
    pub fn collisions(&self) -> &[Collision] {
        self.plant.collisions()
    }

    /// The smallest distance among pairs closer than the scenario's `proximity` so far.
    pub fn min_distance(&self) -> Option<MinDistance> {
        self.plant.min_distance()
    }

    /// The plant, for the summary.
    pub fn plant(&self) -> &dyn Plant {
        self.plant.as_ref()
    }
}
