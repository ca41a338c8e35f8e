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
use crate::observers::{Step, StepObserver};
use crate::offload::Offload;
use formation_sim::error::SimError;
use formation_sim::plant::Collision;
use formation_sim::scenario::Scenario;
use serde::Serialize;
use serde_json::Value;
use std::path::Path;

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

mod encoder;
pub mod schema;

use encoder::{Encoder, Frame};

/// The MCAP writer of a run, an observer of its steps: copies each robot's values at the step (a
/// `Frame`) and hands them to the writer thread ([`crate::offload`]), where the module `encoder`
/// encodes and writes them in order (the bytes are those of encoding in the loop).
pub struct McapLog(Offload<Frame, Encoder>);

/// Frames handed to the writer thread at once (about 100 kB): small, so that the writer starts
/// early in the run (its work per frame is about the run's own).
const BATCH: usize = 256;

/// Batches in flight between the run and the writer thread (a few MB).
const IN_FLIGHT: usize = 32;

impl McapLog {
    /// Creates `path` with every schema and channel of `sc`'s run (the bounds from `certs`) and
    /// starts its writer thread.
    pub fn create(path: &Path, sc: &Scenario, certs: &Certificates) -> Result<McapLog, SimError> {
        let encoder = Encoder::create(path, sc, certs)?;
        Offload::start("run.mcap", path, BATCH, IN_FLIGHT, encoder).map(McapLog)
    }

    /// Waits for the steps' messages, then writes the contacts (summary.json's `collisions`,
    /// robot indices into the scenario's robots) and the summary section, and closes the file.
    pub fn finish(self, collisions: &[Collision]) -> Result<(), SimError> {
        self.0.finish()?.finish(collisions)
    }
}

impl StepObserver for McapLog {
    fn observe(&mut self, st: &Step) -> Result<(), SimError> {
        for i in 0..st.before.len() {
            self.0.push(Frame {
                t: st.t,
                s: st.before[i],
                e: st.measurement[i].e,
                y: st.outputs[i],
                wheel_sat: st.actuation[i].saturated_steps,
            })?;
        }
        Ok(())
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
