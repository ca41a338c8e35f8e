//! The writer thread's end of `run.mcap`: encodes each robot's [`Frame`] as its messages and,
//! once a step's last robot is in, the step's `/scene`; after the run, `/contacts` and the
//! summary section.

use super::{
    Command, Contact, Cube, Cylinder, Entity, Error, FOLLOWER, FrameTransform, LEADER, Pose,
    PoseInFrame, SceneUpdate, State, TUBE, TUBE_HEIGHT, Time, Vector3, WORLD, nanos, schema,
};
use crate::bound::Certificates;
use crate::controller::Limits;
use crate::offload::Sink;
use formation_law::Outputs;
use formation_sim::error::{SimError, output_error};
use formation_sim::plant::{Collision, RobotState};
use formation_sim::scenario::Scenario;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// What run.mcap needs of one robot at one control step, copied by the run's loop.
#[derive(Debug, Clone, Copy)]
pub struct Frame {
    /// t_k (s).
    pub t: f64,
    /// The state at t_k (measured).
    pub s: RobotState,
    /// The true error (e_p, e_v) at t_k.
    pub e: [f64; 4],
    /// The controller's outputs at t_k.
    pub y: Outputs,
    /// Control steps with a wheel torque at its limit, so far.
    pub wheel_sat: usize,
}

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

/// The file's writer and the next message's sequence number.
struct Out {
    path: PathBuf,
    writer: ::mcap::Writer<BufWriter<File>>,
    sequence: u32,
    buf: Vec<u8>,
}

impl Out {
    /// One message on `channel` at `ns`.
    fn put<T: Serialize>(&mut self, channel: u16, ns: u64, msg: &T) -> Result<(), SimError> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, msg).map_err(|e| output_error(&self.path, e))?;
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
}

/// The MCAP file being written: its channels, and the frames of the step under way.
pub struct Encoder {
    out: Out,
    robots: Vec<RobotTopics>,
    tf: u16,
    scene: u16,
    contacts: u16,
    /// The frames of the current step so far (robot i's is the i-th).
    step: Vec<Frame>,
}

impl Encoder {
    /// Creates `path` with every schema and channel of `sc`'s run (the bounds from `certs`).
    pub fn create(path: &Path, sc: &Scenario, certs: &Certificates) -> Result<Encoder, SimError> {
        let fail = |e: ::mcap::McapError| output_error(path, e);
        let file = File::create(path).map_err(|e| output_error(path, e))?;
        let options = ::mcap::WriteOptions::new()
            .compression(Some(::mcap::Compression::Zstd))
            // No compression threads of its own: the writer already has a thread to itself.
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
        let step = Vec::with_capacity(robots.len());
        Ok(Encoder {
            out: Out {
                path: path.to_path_buf(),
                writer,
                sequence: 0,
                buf: Vec::with_capacity(4096),
            },
            robots,
            tf,
            scene,
            contacts,
            step,
        })
    }

    /// Robot `i`'s messages at its frame's step: pose, transform, state, command, error.
    fn robot(&mut self, i: usize, f: &Frame) -> Result<(), SimError> {
        let ns = nanos(f.t);
        let stamp = Time::of_nanos(ns);
        let (s, e, y) = (&f.s, f.e, &f.y);
        let (r, out) = (&self.robots[i], &mut self.out);
        let pose = Pose::planar(s.x, s.y, s.theta);
        let in_frame = PoseInFrame {
            timestamp: stamp,
            frame_id: WORLD,
            pose,
        };
        out.put(r.pose, ns, &in_frame)?;
        let tf = FrameTransform {
            timestamp: stamp,
            parent_frame_id: WORLD,
            child_frame_id: &r.name,
            translation: pose.position,
            rotation: pose.orientation,
        };
        out.put(self.tf, ns, &tf)?;
        let state = State {
            t: f.t,
            x: s.x,
            y: s.y,
            theta: s.theta,
            v: s.v,
            vx: s.vx,
            vy: s.vy,
            omega: s.omega,
        };
        out.put(r.state, ns, &state)?;
        let command = Command {
            t: f.t,
            a: y.a,
            omega_cmd: y.omega,
            u1: y.u[0],
            u2: y.u[1],
            limited: y.active.any_limit() as u8,
            v_guard: y.active.v_guard as u8,
            wheel_sat: f.wheel_sat,
        };
        out.put(r.command, ns, &command)?;
        let error = Error {
            t: f.t,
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
            bound: r.bound,
        };
        out.put(r.error, ns, &error)
    }

    /// The step's `/scene`: every robot's footprint, and the tubes (from the held frames).
    fn scene(&mut self) -> Result<(), SimError> {
        let ns = nanos(self.step[0].t);
        let stamp = Time::of_nanos(ns);
        let mut entities = Vec::with_capacity(2 * self.robots.len());
        for (r, f) in self.robots.iter().zip(&self.step) {
            robot_entities(r, f, stamp, &mut entities);
        }
        let update = SceneUpdate {
            deletions: [],
            entities,
        };
        self.out.put(self.scene, ns, &update)
    }

    /// Writes the contacts (summary.json's `collisions`, robot indices into the scenario's
    /// robots) and the summary section, and closes the file.
    pub fn finish(mut self, collisions: &[Collision]) -> Result<(), SimError> {
        if !self.step.is_empty() {
            return Err(output_error(
                &self.out.path,
                format!(
                    "the last step has {} of its {} robots",
                    self.step.len(),
                    self.robots.len()
                ),
            ));
        }
        let names = &self.robots;
        for c in collisions {
            let msg = Contact {
                time: c.time,
                pair: [&names[c.pair.0].name, &names[c.pair.1].name],
                impulse: c.impulse,
            };
            self.out.put(self.contacts, nanos(c.time), &msg)?;
        }
        let mut out = self.out;
        out.writer
            .finish()
            .map_err(|e| output_error(&out.path, e))?;
        let path = out.path;
        out.writer
            .into_inner()
            .into_inner()
            .map_err(|e| output_error(&path, e.into_error()))?;
        Ok(())
    }
}

impl Sink<Frame> for Encoder {
    /// The frames come robot by robot, step by step; a step's `/scene` follows its last robot.
    fn take(&mut self, batch: &[Frame]) -> Result<(), SimError> {
        for f in batch {
            let i = self.step.len();
            self.robot(i, f)?;
            self.step.push(*f);
            if self.step.len() == self.robots.len() {
                self.scene()?;
                self.step.clear();
            }
        }
        Ok(())
    }
}

/// A robot's scene entities at a step: its footprint, and its tube when it has a bound.
fn robot_entities<'a>(r: &'a RobotTopics, f: &Frame, stamp: Time, out: &mut Vec<Entity<'a>>) {
    let s = &f.s;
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
        let e = f.e;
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
