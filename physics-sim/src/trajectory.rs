//! `trajectory.csv`: one row per control step and robot, full precision (shortest round-trip
//! decimal), so that two runs can be compared byte for byte and two importers to 1e-9.

use crate::csvio;
use crate::error::{SimError, output_error};
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};

/// One step of one robot (the robot's name is given beside it to [`TrajectoryWriter::write`]).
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

/// One line of `trajectory.csv`; the header is these field names, in this order. `e_*` is the
/// true error (2)-(4) against the robot's leader (or its reference, with d = 0), `m_e_*` the
/// error as the controller saw it (its outputs), `a`, `omega_cmd`, `u1`, `u2` its commands,
/// `tau_l`, `tau_r` the mean wheel torques over the step (NaN on the unicycle), `wheel_sat` the
/// physics steps with a clipped wheel, `limited` whether a controller limit (u_max, a_max,
/// omega_max) engaged, `v_guard` whether |v| < v_min, and `ax`, `ay` the realized Cartesian
/// acceleration over [t, t + h], from the plant's velocities. Numbers in [`csvio::short`] form.
#[derive(Serialize, Default)]
struct Line<'a> {
    #[serde(serialize_with = "csvio::short")]
    t: f64,
    robot: &'a str,
    #[serde(serialize_with = "csvio::short")]
    x: f64,
    #[serde(serialize_with = "csvio::short")]
    y: f64,
    #[serde(serialize_with = "csvio::short")]
    theta: f64,
    #[serde(serialize_with = "csvio::short")]
    v: f64,
    #[serde(serialize_with = "csvio::short")]
    vx: f64,
    #[serde(serialize_with = "csvio::short")]
    vy: f64,
    #[serde(serialize_with = "csvio::short")]
    omega: f64,
    #[serde(serialize_with = "csvio::short")]
    e_px: f64,
    #[serde(serialize_with = "csvio::short")]
    e_py: f64,
    #[serde(serialize_with = "csvio::short")]
    e_vx: f64,
    #[serde(serialize_with = "csvio::short")]
    e_vy: f64,
    #[serde(serialize_with = "csvio::short")]
    m_e_px: f64,
    #[serde(serialize_with = "csvio::short")]
    m_e_py: f64,
    #[serde(serialize_with = "csvio::short")]
    m_e_vx: f64,
    #[serde(serialize_with = "csvio::short")]
    m_e_vy: f64,
    #[serde(serialize_with = "csvio::short")]
    a: f64,
    #[serde(serialize_with = "csvio::short")]
    omega_cmd: f64,
    #[serde(serialize_with = "csvio::short")]
    u1: f64,
    #[serde(serialize_with = "csvio::short")]
    u2: f64,
    #[serde(serialize_with = "csvio::short")]
    tau_l: f64,
    #[serde(serialize_with = "csvio::short")]
    tau_r: f64,
    wheel_sat: usize,
    #[serde(serialize_with = "csvio::bit")]
    limited: bool,
    #[serde(serialize_with = "csvio::bit")]
    v_guard: bool,
    #[serde(serialize_with = "csvio::short")]
    ax: f64,
    #[serde(serialize_with = "csvio::short")]
    ay: f64,
}

impl<'a> Line<'a> {
    fn new(robot: &'a str, r: &Row) -> Self {
        Line {
            t: r.t,
            robot,
            x: r.x,
            y: r.y,
            theta: r.theta,
            v: r.v,
            vx: r.vx,
            vy: r.vy,
            omega: r.omega,
            e_px: r.e[0],
            e_py: r.e[1],
            e_vx: r.e[2],
            e_vy: r.e[3],
            m_e_px: r.e_measured[0],
            m_e_py: r.e_measured[1],
            m_e_vx: r.e_measured[2],
            m_e_vy: r.e_measured[3],
            a: r.a,
            omega_cmd: r.omega_cmd,
            u1: r.u[0],
            u2: r.u[1],
            tau_l: r.tau[0],
            tau_r: r.tau[1],
            wheel_sat: r.wheel_sat,
            limited: r.limited,
            v_guard: r.v_guard,
            ax: r.accel[0],
            ay: r.accel[1],
        }
    }
}

/// The columns of `trajectory.csv`, in order.
pub fn columns() -> Vec<String> {
    csvio::header::<Line>()
}

/// Streams rows to a CSV file.
pub struct TrajectoryWriter {
    table: csvio::Table<Line<'static>, std::io::BufWriter<std::fs::File>>,
    path: PathBuf,
}

impl TrajectoryWriter {
    pub fn create(path: &Path) -> Result<Self, SimError> {
        let f = std::fs::File::create(path).map_err(|e| output_error(path, e))?;
        Ok(TrajectoryWriter {
            table: csvio::Table::new(std::io::BufWriter::with_capacity(1 << 20, f), path)?,
            path: path.to_path_buf(),
        })
    }

    pub fn write(&mut self, robot: &str, r: &Row) -> Result<(), SimError> {
        self.table.row(&Line::new(robot, r))
    }

    pub fn finish(self) -> Result<(), SimError> {
        let mut out = self.table.finish()?;
        out.flush().map_err(|e| output_error(&self.path, e))
    }
}
