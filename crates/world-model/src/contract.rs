//! The world FMU's contract (docs/world-fmu.md): its variable table as a function of the
//! scenario ([`variables`], the one home the export and the FMU's runtime share), value
//! references decoded to what they mean ([`WorldVar::of`]), the start values and the GUID of an
//! embedded scenario. The export (`testbench export-world`) is the testbench's; the runtime is
//! [`crate::model`].

use fmi2cs::{Causality, VarType, Variability, Variable};
use formation_law::names;
use formation_sim::scenario::Scenario;

/// The FMU's `modelIdentifier` (the binary inside `binaries/linux64/`).
pub const MODEL_IDENTIFIER: &str = "FormationWorld";

/// The version of the world's variable layout and state format (in the GUID).
pub const FORMAT_VERSION: u32 = 1;

/// The embedded scenario's path inside `resources/`; the files it names (gains, design specs)
/// sit beside it at the paths it names.
pub const SCENARIO_FILE: &str = "scenario.toml";

/// A robot's outputs, in value-reference order after its two inputs (the commands of
/// [`names::COMMANDS`]). The first six are the controller's inputs and carry their names; the
/// rest (true state and error) are the world's own.
pub const OUTPUTS: [(&str, &str, &str); 14] = [
    (
        names::REL_X,
        "m",
        "measured x of the robot relative to its leader (or the reference), with the seeded noise",
    ),
    (
        names::REL_Y,
        "m",
        "measured relative y, with the seeded noise",
    ),
    (
        names::REL_VX,
        "m/s",
        "measured relative vx, with the seeded noise",
    ),
    (
        names::REL_VY,
        "m/s",
        "measured relative vy, with the seeded noise",
    ),
    (names::THETA, "rad", "heading (continuous, not wrapped)"),
    (names::V, "m/s", "signed speed along the heading"),
    (names::world::X, "m", "true x position"),
    (names::world::Y, "m", "true y position"),
    (names::world::VX, "m/s", "true Cartesian velocity x"),
    (names::world::VY, "m/s", "true Cartesian velocity y"),
    (
        names::world::E_P[0],
        "m",
        "true position error x: relative x - d_x(t) (2)",
    ),
    (
        names::world::E_P[1],
        "m",
        "true position error y: relative y - d_y(t) (2)",
    ),
    (names::world::E_V[0], "m/s", "true velocity error x (3)"),
    (names::world::E_V[1], "m/s", "true velocity error y (3)"),
];

/// Value references per robot: `a`, `omega`, then [`OUTPUTS`].
pub const PER_ROBOT: u32 = 2 + OUTPUTS.len() as u32;
/// The first robot's first value reference (after seed, plant, collisions, min_distance).
pub const FIRST_ROBOT: u32 = 4;

/// What a value reference of the world FMU means.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WorldVar {
    /// `seed` (Integer parameter).
    Seed,
    /// `plant` (Integer parameter: 0 unicycle, 1 rapier).
    Plant,
    /// `collisions` (Integer output: contacts so far).
    Collisions,
    /// `min_distance` (Real output).
    MinDistance,
    /// `R.a` of robot i (Real input).
    A(usize),
    /// `R.omega` of robot i (Real input).
    Omega(usize),
    /// Output `OUTPUTS[q]` of robot i.
    Out(usize, usize),
}

impl WorldVar {
    /// The meaning of `vr` in a world of `robots` robots.
    pub fn of(vr: u32, robots: usize) -> Option<WorldVar> {
        match vr {
            0 => Some(WorldVar::Seed),
            1 => Some(WorldVar::Plant),
            2 => Some(WorldVar::Collisions),
            3 => Some(WorldVar::MinDistance),
            _ => {
                let i = ((vr - FIRST_ROBOT) / PER_ROBOT) as usize;
                let q = ((vr - FIRST_ROBOT) % PER_ROBOT) as usize;
                (i < robots).then_some(match q {
                    0 => WorldVar::A(i),
                    1 => WorldVar::Omega(i),
                    _ => WorldVar::Out(i, q - 2),
                })
            }
        }
    }

    /// The value reference of this variable.
    pub fn vr(self) -> u32 {
        let robot = |i: usize, q: u32| FIRST_ROBOT + i as u32 * PER_ROBOT + q;
        match self {
            WorldVar::Seed => 0,
            WorldVar::Plant => 1,
            WorldVar::Collisions => 2,
            WorldVar::MinDistance => 3,
            WorldVar::A(i) => robot(i, 0),
            WorldVar::Omega(i) => robot(i, 1),
            WorldVar::Out(i, q) => robot(i, 2 + q as u32),
        }
    }
}

fn var(
    vr: u32,
    name: String,
    causality: Causality,
    ty: VarType,
    unit: &'static str,
    description: &'static str,
) -> Variable<String> {
    let variability = match (causality, ty) {
        (Causality::Parameter, _) => Variability::Fixed,
        (_, VarType::Integer | VarType::Boolean) => Variability::Discrete,
        (_, VarType::Real) => Variability::Continuous,
    };
    Variable {
        vr,
        name,
        causality,
        variability,
        ty,
        unit,
        min: None,
        description,
    }
}

/// The world FMU's variable table for `sc`, in value-reference order: `seed`, `plant`,
/// `collisions`, `min_distance`, then per robot `R.a`, `R.omega` and the outputs of
/// [`OUTPUTS`] as `R.rel_x` ... `R.e_vy`.
pub fn variables(sc: &Scenario) -> Vec<Variable<String>> {
    use Causality::*;
    use VarType::*;
    let mut v = vec![
        var(
            0,
            names::world::SEED.into(),
            Parameter,
            Integer,
            "",
            "seed of the measurement noise (25)",
        ),
        var(
            1,
            names::world::PLANT.into(),
            Parameter,
            Integer,
            "",
            "plant: 0 unicycle (1), 1 rapier",
        ),
        var(
            2,
            names::world::COLLISIONS.into(),
            Output,
            Integer,
            "",
            "number of contacts between robots so far",
        ),
        var(
            3,
            names::world::MIN_DISTANCE.into(),
            Output,
            Real,
            "m",
            "smallest distance between robot footprints so far among pairs closer than the \
             scenario's proximity; the proximity itself while no pair came that close",
        ),
    ];
    for (i, r) in sc.robots.iter().enumerate() {
        let at = |q| WorldVar::Out(i, q).vr();
        v.push(var(
            WorldVar::A(i).vr(),
            format!("{}.{}", r.name, names::A),
            Input,
            Real,
            "m/s2",
            "commanded acceleration a, held over the communication step",
        ));
        v.push(var(
            WorldVar::Omega(i).vr(),
            format!("{}.{}", r.name, names::OMEGA),
            Input,
            Real,
            "rad/s",
            "commanded turn rate omega, held over the communication step",
        ));
        for (q, (name, unit, description)) in OUTPUTS.iter().enumerate() {
            v.push(var(
                at(q),
                format!("{}.{name}", r.name),
                Output,
                Real,
                unit,
                description,
            ));
        }
    }
    v
}

/// The start values of the parameters and inputs of `sc`'s table.
pub fn start_value(sc: &Scenario, vr: u32) -> Option<f64> {
    match WorldVar::of(vr, sc.robots.len())? {
        WorldVar::Seed => Some(sc.seed as f64),
        WorldVar::Plant => Some(sc.plant.code() as f64),
        WorldVar::A(_) | WorldVar::Omega(_) => Some(0.0),
        _ => None,
    }
}

/// The GUID of a world FMU embedding `sc` (a hash of the embedded scenario bytes, i.e. its
/// [`Scenario::content_sha256`], and the [`FORMAT_VERSION`]), in the 8-4-4-4-12 form.
pub fn guid(sc: &Scenario) -> String {
    use sha2::Digest;
    let mut h = sha2::Sha256::new();
    h.update(format!("FormationWorld v{FORMAT_VERSION} {}", sc.content_sha256).as_bytes());
    let d = h.finalize();
    let hex: String = d[..16].iter().map(|b| format!("{b:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}
