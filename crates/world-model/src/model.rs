//! `FormationWorld`: the world of a scenario (formation-sim's [`World`]: plant, reference and
//! seeded measurement noise) as an FMI 2.0 co-simulation model hosted by `fmi2cs`. The scenario
//! and the gains files it names are embedded in `resources/` and read at `fmi2Instantiate` with
//! formation-sim's loader; the variable table is [`crate::contract::variables`] of that
//! scenario (docs/world-fmu.md).
//!
//! Outputs at the FMU's time t_k are the world's measurement at step k; `doStep(t_k, H)` holds
//! the inputs `R.a`, `R.omega` over H = m h (m whole, h the control period) and measures again.
//! The FMU state is the parameters and the log of held commands: a restore rebuilds the world
//! and replays the log, which reproduces the same floating-point operations (exact).

use crate::contract::{self, WorldVar};
use fmi2cs::{Log, Variable};
use formation_sim::Scenario;
use formation_sim::plant::Command;
use formation_sim::plant::PlantKind;
use formation_sim::world::World;
use std::path::Path;
use std::sync::Arc;

/// What an instance shares with its copies: the scenario, its table and GUID.
struct Embedded {
    sc: Scenario,
    table: Vec<Variable<String>>,
    guid: String,
}

/// The FMU state: the parameters, the inputs and every held command (periods, commands).
#[derive(Debug, Clone, PartialEq)]
pub struct WorldState {
    pub seed: i32,
    pub plant: i32,
    pub start_time: f64,
    pub inputs: Vec<Command>,
    pub log: Vec<(u64, Vec<Command>)>,
}

/// One world instance.
pub struct WorldModel {
    emb: Arc<Embedded>,
    seed: i32,
    plant: PlantKind,
    start_time: f64,
    /// The control step k the world is at (its outputs are the measurement of step k).
    k: u64,
    inputs: Vec<Command>,
    log: Vec<(u64, Vec<Command>)>,
    world: World,
}

impl WorldModel {
    /// The world of the embedded scenario at step 0 with these parameters.
    fn fresh(emb: Arc<Embedded>, seed: i32, plant: PlantKind, start_time: f64) -> WorldModel {
        let mut world = World::seeded(&emb.sc, plant, seed as u64);
        world.measure(0);
        let n = emb.sc.robots.len();
        WorldModel {
            emb,
            seed,
            plant,
            start_time,
            k: 0,
            inputs: vec![Command::default(); n],
            log: Vec::new(),
            world,
        }
    }

    /// Holds the inputs over `m` control periods, measuring after each.
    fn advance(&mut self, m: u64) {
        let h = self.world.control_period();
        for _ in 0..m {
            self.world.hold(self.k as f64 * h, &self.inputs);
            self.k += 1;
            self.world.measure(self.k as usize);
        }
    }

    /// The number of whole control periods in `h`, if it is one (relative tolerance 1e-9: far
    /// above the rounding of H / h, far below one period).
    fn periods(&self, h: f64) -> Option<u64> {
        let ratio = h / self.world.control_period();
        let m = ratio.round();
        ((ratio - m).abs() <= 1e-9 * m.max(1.0) && m >= 1.0).then_some(m as u64)
    }

    fn n(&self) -> usize {
        self.emb.sc.robots.len()
    }
}

impl Clone for WorldModel {
    /// A copy by rebuild and replay (the plant is not Clone; the replay is exact).
    fn clone(&self) -> WorldModel {
        let mut m = WorldModel::fresh(self.emb.clone(), self.seed, self.plant, self.start_time);
        fmi2cs::Model::restore(&mut m, &fmi2cs::Model::state(self));
        m
    }
}

/// Reads and validates the embedded scenario (its errors name the file and key).
fn load(resources: &Path) -> Result<Scenario, String> {
    let path = resources.join(contract::SCENARIO_FILE);
    let sc = Scenario::from_file(&path).map_err(|e| format!("the embedded scenario: {e}"))?;
    if i32::try_from(sc.seed).is_err() {
        return Err(format!(
            "{}: seed = {} does not fit the FMU's Integer parameter `seed`",
            sc.file, sc.seed
        ));
    }
    Ok(sc)
}

const MAGIC: &[u8; 8] = b"FWSTATE1";

fn put_f64(out: &mut Vec<u8>, x: f64) {
    out.extend_from_slice(&x.to_le_bytes());
}

fn put_commands(out: &mut Vec<u8>, c: &[Command]) {
    for x in c {
        put_f64(out, x.a);
        put_f64(out, x.omega);
    }
}

/// Reads little-endian fields in order; `None` when the bytes end early.
struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        let (head, rest) = self.0.split_first_chunk::<N>()?;
        self.0 = rest;
        Some(*head)
    }
    fn u64(&mut self) -> Option<u64> {
        self.take().map(u64::from_le_bytes)
    }
    fn i32(&mut self) -> Option<i32> {
        self.take().map(i32::from_le_bytes)
    }
    fn f64(&mut self) -> Option<f64> {
        self.take().map(f64::from_le_bytes)
    }
    fn commands(&mut self, n: usize) -> Option<Vec<Command>> {
        (0..n)
            .map(|_| {
                Some(Command {
                    a: self.f64()?,
                    omega: self.f64()?,
                })
            })
            .collect()
    }
}

impl fmi2cs::Model for WorldModel {
    type State = WorldState;
    type Name = String;

    fn guid(&self) -> String {
        self.emb.guid.clone()
    }

    fn variables(&self) -> &[Variable<String>] {
        &self.emb.table
    }

    fn variable(&self, vr: u32) -> Option<&Variable<String>> {
        // The table is in value-reference order from 0 (contract::variables).
        self.emb.table.get(vr as usize)
    }

    fn instantiate(resources: &Path, log: &Log) -> Result<Self, String> {
        let sc = load(resources)?;
        let (seed, plant) = (sc.seed as i32, sc.plant);
        log.event(&format!(
            "scenario `{}` ({}): {} robots, control period {} s, duration {} s, plant {}, seed {}",
            sc.name,
            sc.file,
            sc.robots.len(),
            sc.control_period,
            sc.duration,
            plant.as_str(),
            seed
        ));
        let emb = Embedded {
            table: contract::variables(&sc),
            guid: contract::guid(&sc),
            sc,
        };
        Ok(WorldModel::fresh(Arc::new(emb), seed, plant, 0.0))
    }

    fn time(&self) -> f64 {
        self.start_time + self.k as f64 * self.world.control_period()
    }

    fn set_start_time(&mut self, t: f64) {
        self.start_time = t;
    }

    fn exit_initialization(&mut self, log: &Log) {
        log.event(&format!(
            "parameters in force: seed = {}, plant = {}",
            self.seed,
            self.plant.as_str()
        ));
    }

    fn get_real(&mut self, vr: u32, _log: &Log) -> Result<f64, String> {
        let n = self.n();
        let m = self.world.measurement();
        let s = self.world.states();
        Ok(
            match WorldVar::of(vr, n).ok_or(format!("{vr} is not a Real of this FMU"))? {
                WorldVar::MinDistance => self
                    .world
                    .min_distance()
                    .map_or(self.emb.sc.proximity, |d| d.distance),
                WorldVar::A(i) => self.inputs[i].a,
                WorldVar::Omega(i) => self.inputs[i].omega,
                WorldVar::Out(i, q) => {
                    let (m, s) = (&m[i], &s[i]);
                    let i = &m.inputs;
                    [
                        i.rel_x, i.rel_y, i.rel_vx, i.rel_vy, i.theta, i.v, s.x, s.y, s.vx, s.vy,
                        m.e[0], m.e[1], m.e[2], m.e[3],
                    ][q]
                }
                other => return Err(format!("{other:?} is not a Real")),
            },
        )
    }

    fn check_real(&self, vr: u32, value: f64) -> Result<(), String> {
        if value.is_finite() {
            Ok(())
        } else {
            Err(format!("{value} for vr {vr} is not a finite number"))
        }
    }

    fn set_real(&mut self, vr: u32, value: f64) {
        match WorldVar::of(vr, self.n()) {
            Some(WorldVar::A(i)) => self.inputs[i].a = value,
            Some(WorldVar::Omega(i)) => self.inputs[i].omega = value,
            _ => {}
        }
    }

    fn get_integer(&mut self, vr: u32, _log: &Log) -> Result<i32, String> {
        match WorldVar::of(vr, self.n()) {
            Some(WorldVar::Seed) => Ok(self.seed),
            Some(WorldVar::Plant) => Ok(self.plant.code()),
            Some(WorldVar::Collisions) => {
                Ok(i32::try_from(self.world.collisions().len()).unwrap_or(i32::MAX))
            }
            _ => Err(format!("{vr} is not an Integer of this FMU")),
        }
    }

    fn check_integer(&self, vr: u32, value: i32) -> Result<(), String> {
        match WorldVar::of(vr, self.n()) {
            Some(WorldVar::Seed) if value < 0 => {
                Err(format!("seed = {value}: the noise seed must be >= 0"))
            }
            Some(WorldVar::Plant) if PlantKind::from_code(value).is_none() => {
                Err(format!("plant = {value}: 0 (unicycle) or 1 (rapier)"))
            }
            _ => Ok(()),
        }
    }

    fn set_integer(&mut self, vr: u32, value: i32) {
        let (mut seed, mut plant) = (self.seed, self.plant);
        match WorldVar::of(vr, self.n()) {
            Some(WorldVar::Seed) => seed = value,
            Some(WorldVar::Plant) => plant = PlantKind::from_code(value).unwrap_or(plant),
            _ => return,
        }
        // Parameters are set before initialization only (the layer refuses them after): the
        // world is rebuilt at step 0 with them, keeping the inputs.
        let inputs = std::mem::take(&mut self.inputs);
        *self = WorldModel::fresh(self.emb.clone(), seed, plant, self.start_time);
        self.inputs = inputs;
    }

    fn validate_step(&self, h: f64) -> Result<(), String> {
        match self.periods(h) {
            Some(_) => Ok(()),
            None => Err(format!(
                "communicationStepSize = {h} is not a whole multiple of the scenario's control \
                 period h = {} (the noise is drawn once per period)",
                self.world.control_period()
            )),
        }
    }

    fn do_step(&mut self, _t: f64, h: f64, _log: &Log) -> Result<(), String> {
        let m = self
            .periods(h)
            .ok_or_else(|| format!("communicationStepSize = {h} is not a whole multiple of h"))?;
        self.log.push((m, self.inputs.clone()));
        self.advance(m);
        Ok(())
    }

    fn state(&self) -> WorldState {
        WorldState {
            seed: self.seed,
            plant: self.plant.code(),
            start_time: self.start_time,
            inputs: self.inputs.clone(),
            log: self.log.clone(),
        }
    }

    fn restore(&mut self, st: &WorldState) {
        let plant = PlantKind::from_code(st.plant).unwrap_or(self.plant);
        let mut m = WorldModel::fresh(self.emb.clone(), st.seed, plant, st.start_time);
        for (periods, commands) in &st.log {
            m.inputs.clone_from(commands);
            m.log.push((*periods, commands.clone()));
            m.advance(*periods);
        }
        m.inputs.clone_from(&st.inputs);
        *self = m;
    }

    fn encode(st: &WorldState) -> Vec<u8> {
        let mut out = MAGIC.to_vec();
        out.extend_from_slice(&st.seed.to_le_bytes());
        out.extend_from_slice(&st.plant.to_le_bytes());
        put_f64(&mut out, st.start_time);
        out.extend_from_slice(&(st.inputs.len() as u64).to_le_bytes());
        out.extend_from_slice(&(st.log.len() as u64).to_le_bytes());
        put_commands(&mut out, &st.inputs);
        for (_, c) in &st.log {
            put_commands(&mut out, c);
        }
        for (m, _) in &st.log {
            out.extend_from_slice(&m.to_le_bytes());
        }
        out
    }

    fn decode(&self, bytes: &[u8]) -> Result<WorldState, String> {
        let short = || format!("{} bytes end before the state does", bytes.len());
        let Some(rest) = bytes.strip_prefix(MAGIC) else {
            return Err("not a FormationWorld state (no FWSTATE1 header)".into());
        };
        let mut r = Reader(rest);
        let seed = r.i32().ok_or_else(short)?;
        let plant = r.i32().ok_or_else(short)?;
        let start_time = r.f64().ok_or_else(short)?;
        let n = r.u64().ok_or_else(short)? as usize;
        let entries = r.u64().ok_or_else(short)? as usize;
        if n != self.n() {
            return Err(format!(
                "a state of {n} robots, this world has {} (another scenario)",
                self.n()
            ));
        }
        if seed < 0 || PlantKind::from_code(plant).is_none() {
            return Err(format!(
                "seed = {seed}, plant = {plant}: not this FMU's values"
            ));
        }
        if entries.saturating_mul(n * 16 + 8) > r.0.len() {
            return Err(short());
        }
        let inputs = r.commands(n).ok_or_else(short)?;
        let mut cmds = Vec::with_capacity(entries);
        for _ in 0..entries {
            cmds.push(r.commands(n).ok_or_else(short)?);
        }
        let mut log = Vec::with_capacity(entries);
        for c in cmds {
            log.push((r.u64().ok_or_else(short)?, c));
        }
        if !r.0.is_empty() {
            return Err(format!("{} bytes left after the state", r.0.len()));
        }
        Ok(WorldState {
            seed,
            plant,
            start_time,
            inputs,
            log,
        })
    }
}
