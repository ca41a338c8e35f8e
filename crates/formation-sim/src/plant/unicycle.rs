//! Model (1) integrated with the classical RK4 at the physics step, commands held over each
//! control period: x' = v cos(theta), y' = v sin(theta), theta' = omega, v' = a.
//!
//! The unicycle has no body: no collisions, no wheels (torques are NaN), no saturation beyond
//! what the controller itself applies.

use super::{Actuation, Collision, Command, MinDistance, Plant, RobotState};
use crate::scenario::InitialState;

/// The state of (1): [x, y, theta, v].
type X = [f64; 4];

fn f(s: &X, c: &Command) -> X {
    [s[3] * s[2].cos(), s[3] * s[2].sin(), c.omega, c.a]
}

fn axpy(s: &X, h: f64, k: &X) -> X {
    [
        s[0] + h * k[0],
        s[1] + h * k[1],
        s[2] + h * k[2],
        s[3] + h * k[3],
    ]
}

/// One classical RK4 step of (1) with the command held.
pub fn rk4_step(s: &X, c: &Command, dt: f64) -> X {
    let k1 = f(s, c);
    let k2 = f(&axpy(s, 0.5 * dt, &k1), c);
    let k3 = f(&axpy(s, 0.5 * dt, &k2), c);
    let k4 = f(&axpy(s, dt, &k3), c);
    let mut out = *s;
    for i in 0..4 {
        out[i] = s[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

/// The exact-unicycle plant.
pub struct UnicyclePlant {
    x: Vec<X>,
    last: Vec<Command>,
    states: Vec<RobotState>,
    actuation: Vec<Actuation>,
    dt: f64,
    substeps: usize,
}

impl UnicyclePlant {
    pub fn new(init: &[InitialState], physics_step: f64, substeps: usize) -> Self {
        let x: Vec<X> = init.iter().map(|s| [s.x, s.y, s.theta, s.v]).collect();
        let mut p = UnicyclePlant {
            last: vec![Command::default(); x.len()],
            states: vec![RobotState::default(); x.len()],
            actuation: vec![
                Actuation {
                    tau: [f64::NAN; 2],
                    saturated_steps: 0,
                    slip_steps: 0,
                };
                x.len()
            ],
            x,
            dt: physics_step,
            substeps,
        };
        p.refresh();
        p
    }

    fn refresh(&mut self) {
        for (i, s) in self.x.iter().enumerate() {
            let (sn, cs) = s[2].sin_cos();
            self.states[i] = RobotState {
                x: s[0],
                y: s[1],
                theta: s[2],
                v: s[3],
                vx: s[3] * cs,
                vy: s[3] * sn,
                omega: self.last[i].omega,
            };
        }
    }
}

impl Plant for UnicyclePlant {
    fn states(&self) -> &[RobotState] {
        &self.states
    }

    fn advance(&mut self, _t: f64, commands: &[Command]) {
        for ((x, c), last) in self.x.iter_mut().zip(commands).zip(self.last.iter_mut()) {
            for _ in 0..self.substeps {
                *x = rk4_step(x, c, self.dt);
            }
            *last = *c;
        }
        self.refresh();
    }

    fn actuation(&self) -> &[Actuation] {
        &self.actuation
    }

    fn collisions(&self) -> &[Collision] {
        &[]
    }

    fn min_distance(&self) -> Option<MinDistance> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_turn_matches_the_closed_form() {
        // a = 0, omega const: a circle of radius v / omega. RK4's global error is O(dt^4):
        // with dt = 1e-3, omega = 0.5, v = 0.2 over 10 s it is far below 1e-12.
        let c = Command { a: 0.0, omega: 0.5 };
        let (v, w) = (0.2, 0.5);
        let mut s = [0.0, 0.0, 0.0, v];
        for _ in 0..10_000 {
            s = rk4_step(&s, &c, 1e-3);
        }
        let t = 10.0;
        let (x, y) = (v / w * (w * t).sin(), v / w * (1.0 - (w * t).cos()));
        assert!(
            (s[0] - x).abs() < 1e-12 && (s[1] - y).abs() < 1e-12,
            "{s:?}"
        );
        assert!((s[2] - w * t).abs() < 1e-12);
    }

    #[test]
    fn constant_acceleration_is_exact() {
        let c = Command { a: 0.3, omega: 0.0 };
        let mut s = [1.0, 2.0, 0.0, 0.1];
        for _ in 0..1000 {
            s = rk4_step(&s, &c, 1e-3);
        }
        assert!((s[0] - (1.0 + 0.1 + 0.15)).abs() < 1e-13);
        assert!((s[3] - 0.4).abs() < 1e-13);
    }
}
