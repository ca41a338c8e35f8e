//! The typed system: components (FMUs) with their connectors and parameter values, the
//! connections between them, and the experiment.

/// The SSP connector type (`ssc:Real`, `ssc:Integer`); libcosim requires the type child.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
}

impl VarType {
    pub(crate) fn tag(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
        }
    }
}

/// The connector's `kind`: an input is the end of a connection, an output its start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Input,
    Output,
    Parameter,
}

impl Kind {
    pub(crate) fn as_str(self) -> &'static str {
        match self {
            Kind::Input => "input",
            Kind::Output => "output",
            Kind::Parameter => "parameter",
        }
    }
}

/// A variable of a component's FMU made visible to the system (`ssd:Connector`), named as in the
/// FMU's modelDescription.xml (e.g. `rel_x`, `r1.a`).
#[derive(Debug, Clone, PartialEq)]
pub struct Connector {
    pub name: String,
    pub kind: Kind,
    pub ty: VarType,
}

impl Connector {
    pub fn new(name: impl Into<String>, kind: Kind, ty: VarType) -> Self {
        Self {
            name: name.into(),
            kind,
            ty,
        }
    }
    /// A Real input.
    pub fn input(name: impl Into<String>) -> Self {
        Self::new(name, Kind::Input, VarType::Real)
    }
    /// A Real output.
    pub fn output(name: impl Into<String>) -> Self {
        Self::new(name, Kind::Output, VarType::Real)
    }
}

/// A parameter value of an SSV file: `ssv:Real` (xs:double) or `ssv:Integer` (xs:int).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
}

/// One named value of a parameter set; the name is the FMU variable's (e.g. `K[1,1]`), with no
/// component prefix.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    pub name: String,
    pub value: Value,
}

impl Parameter {
    pub fn real(name: impl Into<String>, value: f64) -> Self {
        Self {
            name: name.into(),
            value: Value::Real(value),
        }
    }
    pub fn integer(name: impl Into<String>, value: i32) -> Self {
        Self {
            name: name.into(),
            value: Value::Integer(value),
        }
    }
}

/// An SSV `ParameterSet`, written as its own file `resources/COMPONENT.ssv`.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterSet {
    pub name: String,
    pub parameters: Vec<Parameter>,
}

/// A component: one FMU instance. `source` is the FMU's path inside the package (e.g.
/// `resources/FormationFollower.fmu`); several components may share one source. At most one
/// parameter binding, since libcosim applies only a component's first one.
#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    pub name: String,
    pub source: String,
    pub connectors: Vec<Connector>,
    pub parameters: Option<ParameterSet>,
}

/// One end of a connection: a component (`element`) and one of its connectors.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Endpoint {
    pub element: String,
    pub connector: String,
}

impl Endpoint {
    pub fn new(element: impl Into<String>, connector: impl Into<String>) -> Self {
        Self {
            element: element.into(),
            connector: connector.into(),
        }
    }
}

impl std::fmt::Display for Endpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}.{}", self.element, self.connector)
    }
}

/// A connection from an output (`start`) to an input (`end`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Connection {
    pub start: Endpoint,
    pub end: Endpoint,
}

impl Connection {
    pub fn new(start: Endpoint, end: Endpoint) -> Self {
        Self { start, end }
    }
}

/// `ssd:DefaultExperiment` (start, stop in s) and the OSP `FixedStepAlgorithm baseStepSize` (s),
/// the communication step every importer should use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    pub start: f64,
    pub stop: f64,
    pub base_step: f64,
}

/// The system: its name (the SSD's and the `ssd:System`'s), its components in order, the
/// connections and the experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    pub name: String,
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    pub experiment: DefaultExperiment,
}

impl System {
    pub(crate) fn component(&self, name: &str) -> Option<&Component> {
        self.components.iter().find(|c| c.name == name)
    }
}
