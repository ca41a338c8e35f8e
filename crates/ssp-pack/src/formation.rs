//! The standard layout of a formation's package (docs/ssp.md): one `world` component (the world
//! FMU, `FormationWorld`) and one controller `ROBOT_ctrl` (FormationFollower) per robot, the
//! world's measurement of robot R wired to R's controller inputs and its commands back.

use crate::model::{
    Component, Connection, Connector, DefaultExperiment, Endpoint, Kind, Parameter, ParameterSet,
    System, VarType,
};
use crate::validate::SspError;
use formation_law::names;

/// The world component's name.
pub const WORLD: &str = "world";
/// The controller's inputs (the FMU's names, `formation_law::names::INPUTS`); the world exposes
/// them per robot R as `R.NAME`.
pub const CONTROLLER_INPUTS: [&str; 6] = names::INPUTS;
/// The controller's commands (`formation_law::names::COMMANDS`); the world takes them per robot
/// R as `R.NAME`.
pub const COMMANDS: [&str; 2] = names::COMMANDS;
/// The world's other Real outputs per robot R (`R.x`, ...), declared for observation: the true
/// state and the true error e of (3)-(4), named as the controller names its e.
pub const WORLD_OBSERVED: [&str; 8] = [
    "x",
    "y",
    "vx",
    "vy",
    names::E[0],
    names::E[1],
    names::E[2],
    names::E[3],
];

/// The controller component of robot `robot`: `ROBOT_ctrl` (a suffix, so that robots `r1` and
/// `r10` give no prefix pair for fmpy).
pub fn controller_name(robot: &str) -> String {
    format!("{robot}_ctrl")
}

/// What a formation's package is made of.
#[derive(Debug, Clone, PartialEq)]
pub struct FormationSpec {
    /// The system's name.
    pub name: String,
    /// The world FMU's path inside the package, e.g. `resources/example2.world.fmu`.
    pub world_source: String,
    /// The controller FMU's path inside the package, e.g. `resources/FormationFollower.fmu`.
    pub controller_source: String,
    /// The world's parameter values (`seed`, `plant`), written as `resources/world.ssv`.
    pub world_parameters: Vec<Parameter>,
    /// Per robot, in order: its name in the world (`R` of `R.rel_x`) and its controller's
    /// parameter values (gains `K[i,j]`, offsets, limits), written as `resources/R_ctrl.ssv`.
    pub robots: Vec<(String, Vec<Parameter>)>,
    /// Declare each robot's [`WORLD_OBSERVED`] outputs as world connectors (importers record
    /// connectors only).
    pub observe_per_robot: bool,
    /// Further world connectors to declare, e.g. the scalars `collisions` and `min_distance`
    /// with the types the world FMU gives them.
    pub world_extra: Vec<Connector>,
    pub experiment: DefaultExperiment,
}

/// The validated [`System`] of a formation.
pub fn formation_system(spec: &FormationSpec) -> Result<System, SspError> {
    let mut world = Vec::new();
    let mut components = Vec::new();
    let mut connections = Vec::new();
    for (robot, params) in &spec.robots {
        let ctrl = controller_name(robot);
        for v in CONTROLLER_INPUTS {
            world.push(Connector::output(format!("{robot}.{v}")));
            connections.push(Connection::new(
                Endpoint::new(WORLD, format!("{robot}.{v}")),
                Endpoint::new(&ctrl, v),
            ));
        }
        for c in COMMANDS {
            world.push(Connector::input(format!("{robot}.{c}")));
            connections.push(Connection::new(
                Endpoint::new(&ctrl, c),
                Endpoint::new(WORLD, format!("{robot}.{c}")),
            ));
        }
        if spec.observe_per_robot {
            world.extend(
                WORLD_OBSERVED
                    .iter()
                    .map(|v| Connector::new(format!("{robot}.{v}"), Kind::Output, VarType::Real)),
            );
        }
        let mut connectors: Vec<Connector> = CONTROLLER_INPUTS
            .iter()
            .map(|v| Connector::input(*v))
            .collect();
        connectors.extend(COMMANDS.iter().map(|c| Connector::output(*c)));
        components.push(Component {
            parameters: (!params.is_empty()).then(|| ParameterSet {
                name: ctrl.clone(),
                parameters: params.clone(),
            }),
            name: ctrl,
            source: spec.controller_source.clone(),
            connectors,
        });
    }
    world.extend(spec.world_extra.iter().cloned());
    components.insert(
        0,
        Component {
            name: WORLD.into(),
            source: spec.world_source.clone(),
            connectors: world,
            parameters: (!spec.world_parameters.is_empty()).then(|| ParameterSet {
                name: WORLD.into(),
                parameters: spec.world_parameters.clone(),
            }),
        },
    );
    let sys = System {
        name: spec.name.clone(),
        components,
        connections,
        experiment: spec.experiment,
    };
    sys.validate()?;
    Ok(sys)
}
