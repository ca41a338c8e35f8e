//! The leader's virtual reference: position, velocity and acceleration at time t.
//!
//! The leader tracks it with its own instance of the follower controller (the error (2)-(4)
//! taken against the reference with d = 0), so Example 1's circle and Example 2's ramp are
//! reproduced as the paper states them.

/// Kinematic state of the reference at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RefState {
    pub p: [f64; 2],
    pub v: [f64; 2],
    pub a: [f64; 2],
}

/// A reference trajectory (the scenario's `[reference]` table, `kind = ...`).
#[derive(Debug, Clone, PartialEq)]
pub enum Reference {
    /// `p = center + radius (cos(rate t + phase), sin(rate t + phase))` (Example 1: radius 2,
    /// rate 0.025 rad/s).
    Circle {
        center: [f64; 2],
        radius: f64,
        rate: f64,
        phase: f64,
    },
    /// `p = start + velocity t` (Example 2: velocity (0.04, 0.04)).
    Ramp { start: [f64; 2], velocity: [f64; 2] },
    /// Lissajous figure eight `p = center + (a sin(w t), b sin(2 w t) / 2)`.
    FigureEight {
        center: [f64; 2],
        a: f64,
        b: f64,
        rate: f64,
    },
    /// Straight segments between points at constant `speed`; it stays at the last point.
    Waypoints { points: Vec<[f64; 2]>, speed: f64 },
}

impl Reference {
    /// The reference's position, velocity and acceleration at time `t` (s).
    pub fn eval(&self, t: f64) -> RefState {
        match self {
            Reference::Circle {
                center,
                radius,
                rate,
                phase,
            } => {
                let (s, c) = (rate * t + phase).sin_cos();
                RefState {
                    p: [center[0] + radius * c, center[1] + radius * s],
                    v: [-radius * rate * s, radius * rate * c],
                    a: [-radius * rate * rate * c, -radius * rate * rate * s],
                }
            }
            Reference::Ramp { start, velocity } => RefState {
                p: [start[0] + velocity[0] * t, start[1] + velocity[1] * t],
                v: *velocity,
                a: [0.0, 0.0],
            },
            Reference::FigureEight { center, a, b, rate } => {
                let (s1, c1) = (rate * t).sin_cos();
                let (s2, c2) = (2.0 * rate * t).sin_cos();
                RefState {
                    p: [center[0] + a * s1, center[1] + 0.5 * b * s2],
                    v: [a * rate * c1, b * rate * c2],
                    a: [-a * rate * rate * s1, -2.0 * b * rate * rate * s2],
                }
            }
            Reference::Waypoints { points, speed } => waypoint_state(points, *speed, t),
        }
    }
}

fn waypoint_state(points: &[[f64; 2]], speed: f64, t: f64) -> RefState {
    let mut remaining = speed * t.max(0.0);
    for w in points.windows(2) {
        let (p0, p1) = (w[0], w[1]);
        let len = (p1[0] - p0[0]).hypot(p1[1] - p0[1]);
        if len == 0.0 {
            continue;
        }
        if remaining <= len {
            let dir = [(p1[0] - p0[0]) / len, (p1[1] - p0[1]) / len];
            return RefState {
                p: [p0[0] + dir[0] * remaining, p0[1] + dir[1] * remaining],
                v: [dir[0] * speed, dir[1] * speed],
                a: [0.0, 0.0],
            };
        }
        remaining -= len;
    }
    RefState {
        p: *points.last().expect("validated: at least two waypoints"),
        ..RefState::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Central differences of p and v must match v and a to the truncation error O(h^2).
    fn check_derivatives(r: &Reference, t: f64) {
        let h = 1e-5;
        let (m, c, p) = (r.eval(t - h), r.eval(t), r.eval(t + h));
        for i in 0..2 {
            let dv = (p.p[i] - m.p[i]) / (2.0 * h);
            let da = (p.v[i] - m.v[i]) / (2.0 * h);
            // truncation h^2/6 |p'''| is below 1e-9 for these smooth references; rounding
            // eps |p| / h is about 1e-10.
            assert!((dv - c.v[i]).abs() < 1e-8, "{r:?} v[{i}] at {t}");
            assert!((da - c.a[i]).abs() < 1e-8, "{r:?} a[{i}] at {t}");
        }
    }

    #[test]
    fn derivatives_are_consistent() {
        let refs = [
            Reference::Circle {
                center: [0.0, 0.0],
                radius: 2.0,
                rate: 0.025,
                phase: 0.3,
            },
            Reference::Ramp {
                start: [0.1, 0.2],
                velocity: [0.04, 0.04],
            },
            Reference::FigureEight {
                center: [1.0, -1.0],
                a: 2.0,
                b: 1.0,
                rate: 0.05,
            },
        ];
        for r in &refs {
            for t in [0.0, 3.7, 41.0] {
                check_derivatives(r, t);
            }
        }
    }

    #[test]
    fn waypoints_walk_the_segments_at_constant_speed() {
        let r = Reference::Waypoints {
            points: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]],
            speed: 0.5,
        };
        let s = r.eval(3.0); // 1.5 m along: 0.5 m up the second segment
        assert!((s.p[0] - 1.0).abs() < 1e-15 && (s.p[1] - 0.5).abs() < 1e-15);
        assert_eq!(s.v, [0.0, 0.5]);
        assert_eq!(r.eval(100.0).p, [1.0, 2.0]);
        assert_eq!(r.eval(100.0).v, [0.0, 0.0]);
    }
}
