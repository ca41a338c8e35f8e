//! `trajectory.csv`: one row per control step and robot, full precision (shortest round-trip
//! decimal), so that two runs can be compared byte for byte and two importers to 1e-9.

use crate::error::{SimError, output_error};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The columns, in order. `e_*` is the true error (2)-(4) against the robot's leader (or its
/// reference, with d = 0), `m_e_*` the error as the controller saw it (its outputs), `a`,
/// `omega_cmd`, `u1`, `u2` its commands, `tau_l`, `tau_r` the mean wheel torques over the step
/// (NaN on the unicycle), `wheel_sat` the physics steps with a clipped wheel, `limited` whether a
/// controller limit (u_max, a_max, omega_max) engaged, `v_guard` whether |v| < v_min, and
/// `ax`, `ay` the realized Cartesian acceleration over [t, t + h], from the plant's velocities.
pub const COLUMNS: &[&str] = &[
    "t",
    "robot",
    "x",
    "y",
    "theta",
    "v",
    "vx",
    "vy",
    "omega",
    "e_px",
    "e_py",
    "e_vx",
    "e_vy",
    "m_e_px",
    "m_e_py",
    "m_e_vx",
    "m_e_vy",
    "a",
    "omega_cmd",
    "u1",
    "u2",
    "tau_l",
    "tau_r",
    "wheel_sat",
    "limited",
    "v_guard",
    "ax",
    "ay",
];

/// One row (numeric columns after `robot`, in [`COLUMNS`] order).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Row {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub v: f64,
    pub vx: f64,
    pub vy: f64,
    pub omega: f64,
    pub e: [f64; 4],
    pub e_measured: [f64; 4],
    pub a: f64,
    pub omega_cmd: f64,
    pub u: [f64; 2],
    pub tau: [f64; 2],
    pub wheel_sat: usize,
    pub limited: bool,
    pub v_guard: bool,
    pub accel: [f64; 2],
}

/// Shortest round-trip decimal: plain for 1e-4 <= |v| < 1e15 (and 0), scientific otherwise.
pub fn fmt_f64(out: &mut String, v: f64) {
    use std::fmt::Write as _;
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&a) {
        let _ = write!(out, "{v}");
    } else {
        let _ = write!(out, "{v:e}");
    }
}

/// Streams rows to a CSV file.
pub struct TrajectoryWriter {
    out: std::io::BufWriter<std::fs::File>,
    path: PathBuf,
    line: String,
}

impl TrajectoryWriter {
    pub fn create(path: &Path) -> Result<Self, SimError> {
        let f = std::fs::File::create(path).map_err(|e| output_error(path, e))?;
        let mut w = TrajectoryWriter {
            out: std::io::BufWriter::with_capacity(1 << 20, f),
            path: path.to_path_buf(),
            line: String::with_capacity(512),
        };
        let header = COLUMNS.join(",") + "\n";
        w.out
            .write_all(header.as_bytes())
            .map_err(|e| output_error(path, e))?;
        Ok(w)
    }

    pub fn write(&mut self, robot: &str, r: &Row) -> Result<(), SimError> {
        use std::fmt::Write as _;
        self.line.clear();
        let l = &mut self.line;
        fmt_f64(l, r.t);
        let _ = write!(l, ",{robot}");
        let nums = [r.x, r.y, r.theta, r.v, r.vx, r.vy, r.omega];
        let cmds = [r.a, r.omega_cmd, r.u[0], r.u[1], r.tau[0], r.tau[1]];
        for v in nums.iter().chain(&r.e).chain(&r.e_measured).chain(&cmds) {
            l.push(',');
            fmt_f64(l, *v);
        }
        let _ = write!(
            l,
            ",{},{},{},",
            r.wheel_sat, r.limited as u8, r.v_guard as u8
        );
        fmt_f64(l, r.accel[0]);
        l.push(',');
        fmt_f64(l, r.accel[1]);
        l.push('\n');
        self.out
            .write_all(self.line.as_bytes())
            .map_err(|e| output_error(&self.path, e))
    }

    pub fn finish(mut self) -> Result<(), SimError> {
        self.out.flush().map_err(|e| output_error(&self.path, e))
    }
}
