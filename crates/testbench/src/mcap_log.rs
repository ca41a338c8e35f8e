//! `run.mcap` (`testbench run --mcap`): the run as timestamped messages for Foxglove and Rerun,
//! written with the `mcap` crate (zstd chunks). Messages are JSON (message encoding `json`) with
//! JSON Schemas (schema encoding `jsonschema`) under Foxglove's schema names and field layouts
//! (`foxglove.PoseInFrame`, `foxglove.FrameTransform`, `foxglove.SceneUpdate`), so a viewer
//! shows the robots without configuration, plus plain numeric channels (`testbench.*`) that
//! hold the same doubles `trajectory.csv` writes (serde_json prints the shortest round-trip
//! decimal, as the CSV does). Log and publish times are the simulation time t_k in ns.
//!
//! Per control step: for every robot `/NAME/pose`, one `/tf` transform world -> NAME,
//! `/NAME/state`, `/NAME/command`, `/NAME/error`; one `/scene` with every robot's footprint (a
//! cube of its body's length x width) and, for each follower with a certified bound, the error
//! tube (a flat cylinder of radius the bound around its desired position, its leader's position
//! plus d(t), that is its own position minus e_p). After the run, `/contacts`: one message per collision of
//! summary.json's `collisions` (time, pair, summed impulse), at its time.

use crate::bound::Certificates;
use crate::controller::Limits;
use crate::observers::{Step, StepObserver};
use formation_sim::error::{SimError, output_error};
use formation_sim::plant::Collision;
use formation_sim::scenario::Scenario;
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The fixed frame every pose, transform and scene entity is given in.
pub const WORLD: &str = "world";

/// Simulation time (s) as MCAP's nanoseconds (the nearest; t >= 0).
pub fn nanos(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

/// foxglove.Time / foxglove.Duration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Time {
    pub sec: u32,
    pub nsec: u32,
}

impl Time {
    pub fn of_nanos(ns: u64) -> Time {
        Time {
            sec: (ns / 1_000_000_000) as u32,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// foxglove.Vector3.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// foxglove.Quaternion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Quaternion {
    /// The rotation by `theta` (rad) about z: (0, 0, sin(theta/2), cos(theta/2)).
    pub fn yaw(theta: f64) -> Quaternion {
        let (s, c) = (0.5 * theta).sin_cos();
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: s,
            w: c,
        }
    }
}

/// foxglove.Pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pose {
    pub position: Vector3,
    pub orientation: Quaternion,
}

impl Pose {
    /// At (x, y) on the ground, heading theta.
    pub fn planar(x: f64, y: f64, theta: f64) -> Pose {
        Pose {
            position: Vector3 { x, y, z: 0.0 },
            orientation: Quaternion::yaw(theta),
        }
    }
}

/// foxglove.PoseInFrame.
#[derive(Serialize)]
struct PoseInFrame<'a> {
    timestamp: Time,
    frame_id: &'a str,
    pose: Pose,
}

/// foxglove.FrameTransform.
#[derive(Serialize)]
struct FrameTransform<'a> {
    timestamp: Time,
    parent_frame_id: &'a str,
    child_frame_id: &'a str,
    translation: Vector3,
    rotation: Quaternion,
}

/// foxglove.Color.
#[derive(Debug, Clone, Copy, Serialize)]
struct Color {
    r: f64,
    g: f64,
    b: f64,
    a: f64,
}

const LEADER: Color = Color {
    r: 0.12,
    g: 0.47,
    b: 0.71,
    a: 0.9,
};
const FOLLOWER: Color = Color {
    r: 1.0,
    g: 0.5,
    b: 0.05,
    a: 0.9,
};
const TUBE: Color = Color {
    r: 0.17,
    g: 0.63,
    b: 0.17,
    a: 0.3,
};
/// The tube's thickness (m): a disc on the ground.
const TUBE_HEIGHT: f64 = 0.002;

/// foxglove.CubePrimitive.
#[derive(Serialize)]
struct Cube {
    pose: Pose,
    size: Vector3,
    color: Color,
}

/// foxglove.CylinderPrimitive.
#[derive(Serialize)]
struct Cylinder {
    pose: Pose,
    size: Vector3,
    bottom_scale: f64,
    top_scale: f64,
    color: Color,
}

/// foxglove.KeyValuePair.
#[derive(Serialize)]
struct KeyValue<'a> {
    key: &'a str,
    value: &'a str,
}

/// foxglove.SceneEntity, with the primitive arrays it does not use empty.
#[derive(Serialize)]
struct Entity<'a> {
    timestamp: Time,
    frame_id: &'a str,
    id: String,
    lifetime: Time,
    frame_locked: bool,
    metadata: [KeyValue<'a>; 2],
    arrows: [Value; 0],
    cubes: Vec<Cube>,
    spheres: [Value; 0],
    cylinders: Vec<Cylinder>,
    lines: [Value; 0],
    triangles: [Value; 0],
    texts: [Value; 0],
    models: [Value; 0],
}

impl<'a> Entity<'a> {
    /// An entity of `robot` (its `kind`: footprint or tube) in the world frame, kept until the
    /// next update of the same id (lifetime 0).
    fn new(timestamp: Time, robot: &'a str, kind: &'a str) -> Entity<'a> {
        Entity {
            timestamp,
            frame_id: WORLD,
            id: format!("{robot}/{kind}"),
            lifetime: Time { sec: 0, nsec: 0 },
            frame_locked: false,
            metadata: [
                KeyValue {
                    key: "robot",
                    value: robot,
                },
                KeyValue {
                    key: "kind",
                    value: kind,
                },
            ],
            arrows: [],
            cubes: Vec::new(),
            spheres: [],
            cylinders: Vec::new(),
            lines: [],
            triangles: [],
            texts: [],
            models: [],
        }
    }
}

/// foxglove.SceneUpdate.
#[derive(Serialize)]
struct SceneUpdate<'a> {
    deletions: [Value; 0],
    entities: Vec<Entity<'a>>,
}

/// `/NAME/state`: trajectory.csv's state columns at t_k.
#[derive(Serialize)]
struct State {
    t: f64,
    x: f64,
    y: f64,
    theta: f64,
    v: f64,
    vx: f64,
    vy: f64,
    omega: f64,
}

/// `/NAME/command`: the controller's outputs at t_k (trajectory.csv's names and values).
#[derive(Serialize)]
struct Command {
    t: f64,
    a: f64,
    omega_cmd: f64,
    u1: f64,
    u2: f64,
    limited: u8,
    v_guard: u8,
    wheel_sat: usize,
}

/// `/NAME/error`: the true error of (2)-(4), the controller's view, ||e_p||, the desired
/// position and the certified bound (followers with one).
#[derive(Serialize)]
struct Error {
    t: f64,
    e_px: f64,
    e_py: f64,
    e_vx: f64,
    e_vy: f64,
    m_e_px: f64,
    m_e_py: f64,
    m_e_vx: f64,
    m_e_vy: f64,
    norm_e_p: f64,
    desired_x: f64,
    desired_y: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    bound: Option<f64>,
}

/// `/contacts`: one collision as summary.json's `collisions[]` has it.
#[derive(Serialize)]
struct Contact<'a> {
    time: f64,
    pair: [&'a str; 2],
    impulse: f64,
}

pub mod schema;

/// One robot's channels and what its scene entities need.
struct RobotTopics {
    name: String,
    pose: u16,
    state: u16,
    command: u16,
    error: u16,
    /// The footprint, length x width (m).
    size: [f64; 2],
    follows: bool,
    /// The error tube's radius: the certified bound (sampled, else continuous), as the replay
    /// draws it and summary.json's envelope states it.
    bound: Option<f64>,
}

/// The MCAP writer of a run, an observer of its steps.
pub struct McapLog {
    path: PathBuf,
    writer: ::mcap::Writer<BufWriter<File>>,
    robots: Vec<RobotTopics>,
    tf: u16,
    scene: u16,
    contacts: u16,
    sequence: u32,
    buf: Vec<u8>,
}

impl McapLog {
    /// Creates `path` with every schema and channel of `sc`'s run (the bounds from `certs`).
    pub fn create(path: &Path, sc: &Scenario, certs: &Certificates) -> Result<McapLog, SimError> {
        let fail = |e: ::mcap::McapError| output_error(path, e);
        let file = File::create(path).map_err(|e| output_error(path, e))?;
        let options = ::mcap::WriteOptions::new()
            .compression(Some(::mcap::Compression::Zstd))
            // No compression threads of its own: the run's machine may be busy.
            .compression_threads(0)
            .profile("");
        let mut writer = options.create(BufWriter::new(file)).map_err(fail)?;
        let mut ids = BTreeMap::new();
        for (name, s) in schema::all() {
            let data = serde_json::to_vec(&s).map_err(|e| output_error(path, e))?;
            let id = writer.add_schema(name, "jsonschema", &data).map_err(fail)?;
            ids.insert(name, id);
        }
        let none = BTreeMap::new();
        let mut channel = |topic: &str, schema: &str| {
            writer
                .add_channel(ids[schema], topic, "json", &none)
                .map_err(fail)
        };
        let mut robots = Vec::with_capacity(sc.robots.len());
        for (i, r) in sc.robots.iter().enumerate() {
            let n = &r.name;
            robots.push(RobotTopics {
                name: n.clone(),
                pose: channel(&format!("/{n}/pose"), "foxglove.PoseInFrame")?,
                state: channel(&format!("/{n}/state"), "testbench.State")?,
                command: channel(&format!("/{n}/command"), "testbench.Command")?,
                error: channel(&format!("/{n}/error"), "testbench.Error")?,
                size: [r.body.length, r.body.width],
                follows: r.leader.is_some(),
                bound: crate::envelope::of(sc, certs, i).and_then(|c| c.e_p_bound),
            });
        }
        let tf = channel("/tf", "foxglove.FrameTransform")?;
        let scene = channel("/scene", "foxglove.SceneUpdate")?;
        let contacts = channel("/contacts", "testbench.Contact")?;
        let mut meta = BTreeMap::new();
        meta.insert("scenario".to_string(), sc.name.clone());
        meta.insert("file".to_string(), sc.file.clone());
        meta.insert("seed".to_string(), sc.seed.to_string());
        meta.insert("control_period".to_string(), sc.control_period.to_string());
        meta.insert("steps".to_string(), sc.steps().to_string());
        writer
            .write_metadata(&::mcap::records::Metadata {
                name: "testbench".to_string(),
                metadata: meta,
            })
            .map_err(fail)?;
        Ok(McapLog {
            path: path.to_path_buf(),
            writer,
            robots,
            tf,
            scene,
            contacts,
            sequence: 0,
            buf: Vec::with_capacity(4096),
        })
    }

    /// One message on `channel` at `ns`.
    fn put<T: Serialize>(&mut self, channel: u16, ns: u64, msg: &T) -> Result<(), SimError> {
        encode(&mut self.buf, &self.path, msg)?;
        self.write_buffered(channel, ns)
    }

    /// Writes the message [`encode`]d into the buffer on `channel` at `ns`.
    fn write_buffered(&mut self, channel: u16, ns: u64) -> Result<(), SimError> {
        let header = ::mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.sequence,
            log_time: ns,
            publish_time: ns,
        };
        self.sequence = self.sequence.wrapping_add(1);
        self.writer
            .write_to_known_channel(&header, &self.buf)
            .map_err(|e| output_error(&self.path, e))
    }

    /// Writes the contacts (summary.json's `collisions`, robot indices into the scenario's
    /// robots) and the summary section, and closes the file.
    pub fn finish(mut self, collisions: &[Collision]) -> Result<(), SimError> {
        let names: Vec<String> = self.robots.iter().map(|r| r.name.clone()).collect();
        for c in collisions {
            let msg = Contact {
                time: c.time,
                pair: [&names[c.pair.0], &names[c.pair.1]],
                impulse: c.impulse,
            };
            self.put(self.contacts, nanos(c.time), &msg)?;
        }
        self.writer
            .finish()
            .map_err(|e| output_error(&self.path, e))?;
        let path = self.path.clone();
        self.writer
            .into_inner()
            .into_inner()
            .map_err(|e| output_error(&path, e.into_error()))?;
        Ok(())
    }
}

/// Robot i's scene entities at this step: its footprint, and its tube when it has a bound.
fn robot_entities<'a>(
    robots: &'a [RobotTopics],
    st: &Step,
    i: usize,
    stamp: Time,
    out: &mut Vec<Entity<'a>>,
) {
    let (r, s) = (&robots[i], &st.before[i]);
    let mut footprint = Entity::new(stamp, &r.name, "footprint");
    footprint.cubes.push(Cube {
        pose: Pose::planar(s.x, s.y, s.theta),
        size: Vector3 {
            x: r.size[0],
            y: r.size[1],
            z: 0.1 * r.size[0].min(r.size[1]),
        },
        color: if r.follows { FOLLOWER } else { LEADER },
    });
    out.push(footprint);
    if let Some(bound) = r.bound {
        let e = st.measurement[i].e;
        let mut tube = Entity::new(stamp, &r.name, "tube");
        tube.cylinders.push(Cylinder {
            pose: Pose::planar(s.x - e[0], s.y - e[1], 0.0),
            size: Vector3 {
                x: 2.0 * bound,
                y: 2.0 * bound,
                z: TUBE_HEIGHT,
            },
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: TUBE,
        });
        out.push(tube);
    }
}

/// Serializes `msg` into `buf` (its old contents dropped).
fn encode<T: Serialize>(buf: &mut Vec<u8>, path: &Path, msg: &T) -> Result<(), SimError> {
    buf.clear();
    serde_json::to_writer(buf, msg).map_err(|e| output_error(path, e))
}

impl StepObserver for McapLog {
    fn observe(&mut self, st: &Step) -> Result<(), SimError> {
        let ns = nanos(st.t);
        let stamp = Time::of_nanos(ns);
        for i in 0..self.robots.len() {
            let (s, m, y) = (&st.before[i], &st.measurement[i], &st.outputs[i]);
            let r = &self.robots[i];
            let (pose_ch, state_ch, command_ch, error_ch, bound) =
                (r.pose, r.state, r.command, r.error, r.bound);
            let pose = Pose::planar(s.x, s.y, s.theta);
            self.put(
                pose_ch,
                ns,
                &PoseInFrame {
                    timestamp: stamp,
                    frame_id: WORLD,
                    pose,
                },
            )?;
            let tf = FrameTransform {
                timestamp: stamp,
                parent_frame_id: WORLD,
                child_frame_id: &self.robots[i].name,
                translation: pose.position,
                rotation: pose.orientation,
            };
            encode(&mut self.buf, &self.path, &tf)?;
            self.write_buffered(self.tf, ns)?;
            let state = State {
                t: st.t,
                x: s.x,
                y: s.y,
                theta: s.theta,
                v: s.v,
                vx: s.vx,
                vy: s.vy,
                omega: s.omega,
            };
            self.put(state_ch, ns, &state)?;
            let command = Command {
                t: st.t,
                a: y.a,
                omega_cmd: y.omega,
                u1: y.u[0],
                u2: y.u[1],
                limited: y.active.any_limit() as u8,
                v_guard: y.active.v_guard as u8,
                wheel_sat: st.actuation[i].saturated_steps,
            };
            self.put(command_ch, ns, &command)?;
            let e = m.e;
            let error = Error {
                t: st.t,
                e_px: e[0],
                e_py: e[1],
                e_vx: e[2],
                e_vy: e[3],
                m_e_px: y.e[0],
                m_e_py: y.e[1],
                m_e_vx: y.e[2],
                m_e_vy: y.e[3],
                norm_e_p: e[0].hypot(e[1]),
                desired_x: s.x - e[0],
                desired_y: s.y - e[1],
                bound,
            };
            self.put(error_ch, ns, &error)?;
        }
        let mut entities = Vec::with_capacity(2 * self.robots.len());
        for i in 0..self.robots.len() {
            robot_entities(&self.robots, st, i, stamp, &mut entities);
        }
        let update = SceneUpdate {
            deletions: [],
            entities,
        };
        encode(&mut self.buf, &self.path, &update)?;
        self.write_buffered(self.scene, ns)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn every_schema_is_json_named_as_foxglove_names_it() {
        for (name, s) in schema::all() {
            let text = serde_json::to_string(&s).unwrap();
            let back: Value = serde_json::from_str(&text).unwrap();
            assert_eq!(back["title"], json!(name));
            assert_eq!(back["type"], json!("object"));
        }
        let scene = schema::scene_update();
        let entity = &scene["properties"]["entities"]["items"]["properties"];
        for f in [
            "timestamp",
            "frame_id",
            "id",
            "lifetime",
            "frame_locked",
            "metadata",
            "arrows",
            "cubes",
            "spheres",
            "cylinders",
            "lines",
            "triangles",
            "texts",
            "models",
        ] {
            assert!(entity.get(f).is_some(), "{f}");
        }
    }

    #[test]
    fn heading_is_a_unit_quaternion_about_z() {
        for theta in [0.0, 0.3, -1.2, std::f64::consts::PI, 7.0] {
            let q = Quaternion::yaw(theta);
            assert_eq!((q.x, q.y), (0.0, 0.0));
            assert!((q.z.hypot(q.w) - 1.0).abs() < 1e-15);
            // Back to the heading (mod 2 pi).
            let back = 2.0 * q.z.atan2(q.w);
            assert!((back.sin() - theta.sin()).abs() < 1e-12);
            assert!((back.cos() - theta.cos()).abs() < 1e-12);
        }
        assert_eq!(Quaternion::yaw(0.0).w, 1.0);
    }

    #[test]
    fn the_time_splits_into_seconds_and_nanoseconds() {
        assert_eq!(nanos(0.01 * 123.0), 1_230_000_000);
        assert_eq!(
            Time::of_nanos(nanos(59.99)),
            Time {
                sec: 59,
                nsec: 990_000_000
            }
        );
    }

    #[test]
    fn messages_serialize_as_foxglove_lays_them_out() {
        let pose = PoseInFrame {
            timestamp: Time { sec: 1, nsec: 2 },
            frame_id: WORLD,
            pose: Pose::planar(1.0, 2.0, 0.0),
        };
        let v = serde_json::to_value(&pose).unwrap();
        assert_eq!(
            v,
            json!({"timestamp": {"sec": 1, "nsec": 2}, "frame_id": "world",
                   "pose": {"position": {"x": 1.0, "y": 2.0, "z": 0.0},
                            "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}})
        );
        let e = Entity::new(Time { sec: 0, nsec: 0 }, "bot", "tube");
        let v = serde_json::to_value(&e).unwrap();
        assert_eq!(v["id"], json!("bot/tube"));
        assert_eq!(v["arrows"], json!([]));
        assert_eq!(v["metadata"][1], json!({"key": "kind", "value": "tube"}));
        // The CSV's shortest round-trip decimal reads back to the same double from the JSON.
        let x = 0.1 + 0.2;
        let text = serde_json::to_string(&x).unwrap();
        assert_eq!(text.parse::<f64>().unwrap(), x);
    }
}
