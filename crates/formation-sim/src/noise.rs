//! Measurement error delta_e of (25): per channel (position, velocity) and per component, seeded.
//!
//! Each robot draws from its own `ChaCha8Rng` (seed = the scenario's `seed`, stream = the robot's
//! index), four numbers a control step in a fixed order (d_px, d_py, d_vx, d_vy), whatever its
//! noise models are, so one robot's noise never depends on another's. A run can also replay the
//! noise from a file (`step,robot,d_px,d_py,d_vx,d_vy`), which is how the fmpy cross-check gets
//! the same sequence.

use crate::csvio;
use crate::error::SimError;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;
use std::io::Write;
use std::path::Path;

/// The distribution of one channel's error, the same for both components. Serialized (JSON,
/// TOML) as the scenario writes it: `{ kind = "uniform", lo = 0.0, hi = 8e-4 }`; [`Display`]
/// prints that inline TOML table.
///
/// [`Display`]: std::fmt::Display
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum NoiseModel {
    /// No error.
    None,
    /// Uniform on (lo, hi), as the paper's Example 2 (lo = 0).
    Uniform { lo: f64, hi: f64 },
    /// Uniform on (-bound, bound).
    Symmetric { bound: f64 },
    /// Zero-mean Gaussian with `sigma`, clipped to [-clip, clip].
    Gaussian { sigma: f64, clip: f64 },
    /// The constant worst case `value` per component (x, y).
    Constant { value: [f64; 2] },
}

impl NoiseModel {
    /// Largest |component| the model can produce (for the certificate's Delta).
    pub fn max_abs(&self) -> f64 {
        match *self {
            NoiseModel::None => 0.0,
            NoiseModel::Uniform { lo, hi } => lo.abs().max(hi.abs()),
            NoiseModel::Symmetric { bound } => bound,
            NoiseModel::Gaussian { clip, .. } => clip,
            NoiseModel::Constant { value } => value[0].abs().max(value[1].abs()),
        }
    }

    /// The (lo, hi) that component `component` (0: x, 1: y) can take.
    pub fn range(&self, component: usize) -> (f64, f64) {
        match *self {
            NoiseModel::None => (0.0, 0.0),
            NoiseModel::Uniform { lo, hi } => (lo, hi),
            NoiseModel::Symmetric { bound } => (-bound, bound),
            NoiseModel::Gaussian { clip, .. } => (-clip, clip),
            NoiseModel::Constant { value } => (value[component], value[component]),
        }
    }

    /// One component from two uniform numbers in [0, 1) (the second only for the Gaussian).
    fn sample(&self, u1: f64, u2: f64, component: usize) -> f64 {
        match *self {
            NoiseModel::None => 0.0,
            NoiseModel::Uniform { lo, hi } => lo + (hi - lo) * u1,
            NoiseModel::Symmetric { bound } => bound * (2.0 * u1 - 1.0),
            NoiseModel::Gaussian { sigma, clip } => {
                // Box-Muller on (0, 1]: 1 - u1 avoids ln(0).
                let g = (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
                (sigma * g).clamp(-clip, clip)
            }
            NoiseModel::Constant { value } => value[component],
        }
    }
}

impl std::fmt::Display for NoiseModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NoiseModel::None => write!(f, "{{ kind = \"none\" }}"),
            NoiseModel::Uniform { lo, hi } => {
                write!(f, "{{ kind = \"uniform\", lo = {lo:?}, hi = {hi:?} }}")
            }
            NoiseModel::Symmetric { bound } => {
                write!(f, "{{ kind = \"symmetric\", bound = {bound:?} }}")
            }
            NoiseModel::Gaussian { sigma, clip } => write!(
                f,
                "{{ kind = \"gaussian\", sigma = {sigma:?}, clip = {clip:?} }}"
            ),
            NoiseModel::Constant { value } => write!(
                f,
                "{{ kind = \"constant\", value = [{:?}, {:?}] }}",
                value[0], value[1]
            ),
        }
    }
}

/// A robot's two channels (serialized as `{ pos = ..., vel = ... }`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ChannelNoise {
    pub pos: NoiseModel,
    pub vel: NoiseModel,
}

impl ChannelNoise {
    /// The box these models produce, in channel order (e_px, e_py, e_vx, e_vy): uniform
    /// (lo, hi) -> [lo, hi], symmetric -> [-bound, bound], clipped Gaussian -> [-clip, clip],
    /// constant -> [value, value]. Whether a spec covers it is the designer's rule
    /// (`Spec::covers_noise_box`).
    pub fn noise_box(&self) -> formation_spec::noise::NoiseBox {
        let mut b = formation_spec::noise::NoiseBox {
            lo: [0.0; 4],
            hi: [0.0; 4],
        };
        for (ch, (model, comp)) in [
            (&self.pos, 0),
            (&self.pos, 1),
            (&self.vel, 0),
            (&self.vel, 1),
        ]
        .into_iter()
        .enumerate()
        {
            (b.lo[ch], b.hi[ch]) = model.range(comp);
        }
        b
    }
}

impl Default for ChannelNoise {
    fn default() -> Self {
        ChannelNoise {
            pos: NoiseModel::None,
            vel: NoiseModel::None,
        }
    }
}

/// One sample: [d_px, d_py, d_vx, d_vy].
pub type Sample = [f64; 4];

/// Where a run's noise comes from.
pub enum NoiseSource {
    /// Seeded generators, one per robot.
    Seeded {
        models: Vec<ChannelNoise>,
        rngs: Vec<ChaCha8Rng>,
    },
    /// Replayed from a file: `samples[step][robot]`.
    Replay { samples: Vec<Vec<Sample>> },
}

impl NoiseSource {
    pub fn seeded(seed: u64, models: Vec<ChannelNoise>) -> Self {
        let rngs = (0..models.len())
            .map(|i| {
                let mut r = ChaCha8Rng::seed_from_u64(seed);
                r.set_stream(i as u64);
                r
            })
            .collect();
        NoiseSource::Seeded { models, rngs }
    }

    /// The error on robot `robot`'s measurement at control step `step`. Robots must be asked in
    /// the same order each step (the run loop asks 0..n).
    pub fn sample(&mut self, step: usize, robot: usize) -> Sample {
        match self {
            NoiseSource::Seeded { models, rngs } => {
                let r = &mut rngs[robot];
                let m = models[robot];
                let mut u = [0.0; 8];
                for x in u.iter_mut() {
                    *x = r.random::<f64>();
                }
                [
                    m.pos.sample(u[0], u[1], 0),
                    m.pos.sample(u[2], u[3], 1),
                    m.vel.sample(u[4], u[5], 0),
                    m.vel.sample(u[6], u[7], 1),
                ]
            }
            NoiseSource::Replay { samples } => samples
                .get(step)
                .and_then(|s| s.get(robot))
                .copied()
                .unwrap_or([0.0; 4]),
        }
    }

    /// Reads a noise file written by [`NoiseWriter`]; `robots` and `steps` are the run's.
    pub fn replay(path: &Path, robots: usize, steps: usize) -> Result<Self, SimError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| SimError::parse(&file, "cannot read the noise file: ", e))?;
        let mut samples = vec![vec![[0.0; 4]; robots]; steps];
        let mut seen = HashSet::new();
        for (line, r) in csvio::from_text::<NoiseRow>(&text, &file)? {
            if r.step >= steps || r.robot >= robots {
                return Err(SimError::Invalid {
                    file: file.clone(),
                    key: format!("line {line}"),
                    value: format!("step {}, robot {}", r.step, r.robot),
                    reason: format!("outside the run ({steps} steps, {robots} robots)"),
                });
            }
            samples[r.step][r.robot] = [r.d_px, r.d_py, r.d_vx, r.d_vy];
            seen.insert((r.step, r.robot));
        }
        if seen.len() != steps * robots {
            return Err(SimError::Invalid {
                file,
                key: "rows".into(),
                value: seen.len().to_string(),
                reason: format!("expected one row per step and robot ({})", steps * robots),
            });
        }
        Ok(NoiseSource::Replay { samples })
    }
}

/// One line of the noise file: the sample robot `robot` (its index in the scenario) saw at
/// control step `step`, full precision ([`csvio::debug`]).
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
struct NoiseRow {
    step: usize,
    robot: usize,
    #[serde(serialize_with = "csvio::debug")]
    d_px: f64,
    #[serde(serialize_with = "csvio::debug")]
    d_py: f64,
    #[serde(serialize_with = "csvio::debug")]
    d_vx: f64,
    #[serde(serialize_with = "csvio::debug")]
    d_vy: f64,
}

/// Writes the samples a run used, full precision (Rust's shortest round-trip form).
pub struct NoiseWriter {
    table: csvio::Table<NoiseRow, std::io::BufWriter<std::fs::File>>,
    path: std::path::PathBuf,
}

impl NoiseWriter {
    pub fn create(path: &Path) -> Result<Self, SimError> {
        let f = std::fs::File::create(path).map_err(|e| crate::error::output_error(path, e))?;
        Ok(NoiseWriter {
            table: csvio::Table::new(std::io::BufWriter::new(f), path)?,
            path: path.to_path_buf(),
        })
    }

    pub fn write(&mut self, step: usize, robot: usize, s: &Sample) -> Result<(), SimError> {
        self.table.row(&NoiseRow {
            step,
            robot,
            d_px: s[0],
            d_py: s[1],
            d_vx: s[2],
            d_vy: s[3],
        })
    }

    pub fn finish(self) -> Result<(), SimError> {
        let mut out = self.table.finish()?;
        out.flush()
            .map_err(|e| crate::error::output_error(&self.path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_sequence_and_robots_independent() {
        let m = ChannelNoise {
            pos: NoiseModel::Uniform { lo: 0.0, hi: 8e-4 },
            vel: NoiseModel::Uniform { lo: 0.0, hi: 1e-3 },
        };
        let mut a = NoiseSource::seeded(7, vec![m, m]);
        let mut b = NoiseSource::seeded(7, vec![m, ChannelNoise::default()]);
        for step in 0..100 {
            let (a0, a1) = (a.sample(step, 0), a.sample(step, 1));
            let (b0, b1) = (b.sample(step, 0), b.sample(step, 1));
            assert_eq!(a0, b0, "robot 0 must not depend on robot 1's model");
            assert_eq!(b1, [0.0; 4]);
            assert_ne!(a0, a1, "robots draw from different streams");
            for (k, hi) in [8e-4, 8e-4, 1e-3, 1e-3].iter().enumerate() {
                assert!(a0[k] >= 0.0 && a0[k] < *hi);
            }
        }
    }

    #[test]
    fn uniform_has_the_papers_mean() {
        // Mean of U(0, 8e-4) is 4e-4; over n = 20000 draws the standard error is
        // 8e-4 / sqrt(12 n) = 1.6e-6, so 5 standard errors is 8e-6.
        let m = ChannelNoise {
            pos: NoiseModel::Uniform { lo: 0.0, hi: 8e-4 },
            vel: NoiseModel::None,
        };
        let mut s = NoiseSource::seeded(1, vec![m]);
        let n = 20000;
        let mean: f64 = (0..n).map(|k| s.sample(k, 0)[0]).sum::<f64>() / n as f64;
        assert!((mean - 4e-4).abs() < 8e-6, "mean {mean}");
    }

    #[test]
    fn models_serialize_as_the_scenario_writes_them() {
        let m = NoiseModel::Uniform { lo: 0.0, hi: 8e-5 };
        assert_eq!(
            serde_json::to_value(m).unwrap(),
            serde_json::json!({"kind": "uniform", "lo": 0.0, "hi": 8e-5})
        );
        assert_eq!(
            m.to_string(),
            r#"{ kind = "uniform", lo = 0.0, hi = 8e-5 }"#
        );
        for m in [
            NoiseModel::None,
            m,
            NoiseModel::Symmetric { bound: 1e-3 },
            NoiseModel::Gaussian {
                sigma: 1e-3,
                clip: 3e-3,
            },
            NoiseModel::Constant {
                value: [1e-4, -2e-4],
            },
        ] {
            // The printed form is the scenario's TOML: it reads back to the same model.
            let back: NoiseModel = toml::from_str::<toml::Table>(&format!("m = {m}")).unwrap()["m"]
                .clone()
                .try_into()
                .unwrap();
            assert_eq!(back, m);
        }
    }

    #[test]
    fn gaussian_is_clipped() {
        let m = NoiseModel::Gaussian {
            sigma: 1.0,
            clip: 0.5,
        };
        assert_eq!(m.sample(0.999_999, 0.0, 0), 0.5);
        assert_eq!(m.max_abs(), 0.5);
    }

    #[test]
    fn file_round_trip_is_exact() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let path = dir.join("noise.csv");
        let m = ChannelNoise {
            pos: NoiseModel::Symmetric { bound: 1e-3 },
            vel: NoiseModel::Gaussian {
                sigma: 1e-3,
                clip: 3e-3,
            },
        };
        let mut src = NoiseSource::seeded(3, vec![m, m]);
        let mut w = NoiseWriter::create(&path).unwrap();
        let mut drawn = Vec::new();
        for step in 0..10 {
            for robot in 0..2 {
                let s = src.sample(step, robot);
                w.write(step, robot, &s).unwrap();
                drawn.push(s);
            }
        }
        w.finish().unwrap();
        let mut back = NoiseSource::replay(&path, 2, 10).unwrap();
        for step in 0..10 {
            for robot in 0..2 {
                assert_eq!(back.sample(step, robot), drawn[step * 2 + robot]);
            }
        }
        let err = NoiseSource::replay(&path, 2, 11).err().unwrap().to_string();
        assert!(err.contains("noise.csv") && err.contains("22"), "{err}");
    }
}
