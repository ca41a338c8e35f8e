//! `trajectory.csv`: one row per control step and robot, full precision (shortest round-trip
//! decimal), so that two runs can be compared byte for byte and two importers to 1e-9.

use crate::offload::{Offload, Sink};
use formation_sim::csvio;
use formation_sim::error::{SimError, output_error};
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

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

#[cfg(test)] // The reference layout of the rows in the tests; the writer lays them out itself.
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

/// A robot's name as a CSV field (quoted and escaped by the csv crate if it must be), made once
/// per robot rather than once per row; shared, so that handing a row to the writer thread
/// costs a reference count, not a copy of the name.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotField(Arc<[u8]>);

impl RobotField {
    pub fn new(name: &str) -> Self {
        let raw = || RobotField(Arc::from(name.as_bytes()));
        // The record [name, ""] is "<field>,\n" with the field exactly as it sits mid-row.
        let mut w = csv::Writer::from_writer(Vec::new());
        // Writing to a Vec cannot fail; fall back to the raw name if it ever did.
        if w.write_record([name, ""]).is_err() {
            return raw();
        }
        let Ok(bytes) = w.into_inner() else {
            return raw();
        };
        RobotField(Arc::from(&bytes[..bytes.len().saturating_sub(2)]))
    }
}

/// Rows handed to the writer thread at once: about 1 MB, so the channel is used once every few
/// control steps even for 1000 robots.
const BATCH: usize = 4096;

/// Batches in flight between the run and the writer thread (bounds the memory to a few MB;
/// when the disk is slower than the run, the run waits).
const IN_FLIGHT: usize = 4;

/// Streams rows to a CSV file. The header goes through the csv crate (`Line`'s field
/// names); each row is laid out into one reused buffer, field by field as the csv crate would
/// write a `Line` (the numbers with [`csvio::push_short`]; tested byte for byte against
/// `Line`'s serialization), since a row per robot and control step through serde and `fmt`
/// was the testbench's largest cost after rapier itself. The layout and the writes happen on a
/// writer thread ([`crate::offload`]), so the run's loop only copies the rows; the bytes are
/// those of writing them in the loop. A write error ends the thread and is reported by the next
/// [`TrajectoryWriter::write_field`] or by [`TrajectoryWriter::finish`].
pub struct TrajectoryWriter(Offload<(RobotField, Row), Rows>);

/// The writer thread's end: lays each batch out into one buffer and writes it.
struct Rows {
    out: Box<dyn Write + Send>,
    line: Vec<u8>,
    path: PathBuf,
}

impl Sink<(RobotField, Row)> for Rows {
    fn take(&mut self, batch: &[(RobotField, Row)]) -> Result<(), SimError> {
        self.line.clear();
        for (field, r) in batch {
            push_row(&mut self.line, field, r);
        }
        self.out
            .write_all(&self.line)
            .map_err(|e| output_error(&self.path, e))
    }
}

impl TrajectoryWriter {
    pub fn create(path: &Path) -> Result<Self, SimError> {
        let f = std::fs::File::create(path).map_err(|e| output_error(path, e))?;
        let table =
            csvio::Table::<Line, _>::new(std::io::BufWriter::with_capacity(1 << 20, f), path)?;
        Self::over(table.finish()?, path)
    }

    /// The writer of the rows that follow the header already in `out`, `path` naming it in
    /// errors: starts the writer thread.
    fn over(out: impl Write + Send + 'static, path: &Path) -> Result<Self, SimError> {
        let rows = Rows {
            out: Box::new(out),
            line: Vec::with_capacity(1 << 20),
            path: path.to_path_buf(),
        };
        Offload::start("trajectory.csv", path, BATCH, IN_FLIGHT, rows).map(TrajectoryWriter)
    }

    /// Writes robot `robot`'s row (see [`TrajectoryWriter::write_field`] to escape the name once).
    pub fn write(&mut self, robot: &str, r: &Row) -> Result<(), SimError> {
        self.write_field(&RobotField::new(robot), r)
    }

    /// Writes one row for the robot whose name field is `robot`.
    pub fn write_field(&mut self, robot: &RobotField, r: &Row) -> Result<(), SimError> {
        self.0.push((robot.clone(), *r))
    }

    /// Writes the rows still held and waits until every row is on disk.
    pub fn finish(self) -> Result<(), SimError> {
        let mut rows = self.0.finish()?;
        rows.out.flush().map_err(|e| output_error(&rows.path, e))
    }
}

/// One row of `trajectory.csv` in [`Line`]'s column order, '\n'-terminated (the csv crate's
/// default terminator), appended to `out`.
fn push_row(out: &mut Vec<u8>, robot: &RobotField, r: &Row) {
    let num = |out: &mut Vec<u8>, v: f64| {
        csvio::push_short(out, v);
        out.push(b',');
    };
    num(out, r.t);
    out.extend_from_slice(&robot.0);
    out.push(b',');
    for v in [r.x, r.y, r.theta, r.v, r.vx, r.vy, r.omega] {
        num(out, v);
    }
    for v in r.e.iter().chain(&r.e_measured) {
        num(out, *v);
    }
    for v in [r.a, r.omega_cmd, r.u[0], r.u[1], r.tau[0], r.tau[1]] {
        num(out, v);
    }
    let _ = write!(
        out,
        "{},{},{},",
        r.wheel_sat, r.limited as u8, r.v_guard as u8
    );
    num(out, r.accel[0]);
    csvio::push_short(out, r.accel[1]);
    out.push(b'\n');
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The rows as the csv crate writes [`Line`] (the format's definition) and as
    /// [`TrajectoryWriter`] lays them out: the same bytes, names that need quoting included.
    #[test]
    fn fast_rows_are_the_csv_crates_rows() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(6);
        let names = ["leader", "follower1", "r,7", "say \"hi\"", "two\nlines", ""];
        let mut reference =
            csvio::Table::<Line, _>::new(Vec::new(), Path::new("(memory)")).unwrap();
        let mut fast = csvio::to_text::<Line>(&[]).unwrap().into_bytes();
        let mut f = || -> f64 {
            match rng.random_range(0..6) {
                0 => 0.0,
                1 => -0.0,
                2 => f64::NAN,
                3 => rng.random_range(-1e-6..1e-6),
                4 => f64::from_bits(rng.random()),
                _ => rng.random_range(-10.0..10.0),
            }
        };
        for k in 0..20_000 {
            let row = Row {
                t: k as f64 * 0.01,
                x: f(),
                y: f(),
                theta: f(),
                v: f(),
                vx: f(),
                vy: f(),
                omega: f(),
                e: [f(), f(), f(), f()],
                e_measured: [f(), f(), f(), f()],
                a: f(),
                omega_cmd: f(),
                u: [f(), f()],
                tau: [f(), f()],
                wheel_sat: k % 11,
                limited: k % 3 == 0,
                v_guard: k % 5 == 0,
                accel: [f(), f()],
            };
            let name = names[k % names.len()];
            reference.row(&Line::new(name, &row)).unwrap();
            push_row(&mut fast, &RobotField::new(name), &row);
        }
        let reference = reference.finish().unwrap();
        assert_eq!(
            String::from_utf8_lossy(&reference),
            String::from_utf8_lossy(&fast)
        );
    }

    /// A sink that takes `room` bytes, then fails like a full disk.
    struct FullAfter {
        room: usize,
        rows: Arc<std::sync::Mutex<Vec<u8>>>,
    }

    impl Write for FullAfter {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            if buf.len() > self.room {
                return Err(std::io::Error::from_raw_os_error(28)); // ENOSPC
            }
            self.room -= buf.len();
            self.rows.lock().unwrap().extend_from_slice(buf);
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    fn rows(n: usize) -> impl Iterator<Item = Row> {
        (0..n).map(|k| Row {
            t: k as f64 * 0.01,
            x: k as f64,
            ..Row::default()
        })
    }

    /// The rows the writer thread writes are the rows handed to it, in order, batch boundaries
    /// and the last partial batch included.
    #[test]
    fn the_writer_thread_writes_every_row_in_order() {
        let n = 2 * BATCH + 17;
        let sink = Arc::new(std::sync::Mutex::new(Vec::new()));
        let out = FullAfter {
            room: usize::MAX,
            rows: sink.clone(),
        };
        let mut w = TrajectoryWriter::over(out, Path::new("(memory)")).unwrap();
        let field = RobotField::new("r,1");
        let mut want = Vec::new();
        for r in rows(n) {
            w.write_field(&field, &r).unwrap();
            push_row(&mut want, &field, &r);
        }
        w.finish().unwrap();
        assert_eq!(*sink.lock().unwrap(), want);
    }

    /// A disk that fills up: the writer thread's error reaches the run, naming the file, from
    /// the write that finds the thread stopped or from `finish`; it is never swallowed.
    #[test]
    fn a_write_error_on_the_writer_thread_is_reported() {
        for room in [0, 100, 1 << 20] {
            let out = FullAfter {
                room,
                rows: Default::default(),
            };
            let mut w = TrajectoryWriter::over(out, Path::new("out/trajectory.csv")).unwrap();
            let field = RobotField::new("r");
            let failed =
                rows(BATCH * (IN_FLIGHT + 8)).find_map(|r| w.write_field(&field, &r).err());
            let err = match failed {
                Some(e) => e,
                None => w
                    .finish()
                    .expect_err("rows written to a full disk must fail"),
            };
            let text = err.to_string();
            assert!(text.contains("out/trajectory.csv"), "{text}");
            assert!(text.contains("No space left"), "room {room}: {text}");
        }
    }
}
