//! One row of the variable table, [`Variable`]: its value reference, name, causality, type, unit
//! (one of [`UNITS`]) and the [`Rule`] a value set to it must satisfy.

use super::reference::Vr;
use fmi2cs::{Causality, VarType};

/// What a value must satisfy to be accepted by `fmi2SetReal` (or the start-value resource).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// Any finite number.
    Finite,
    /// Finite and >= 0.
    NonNegative,
    /// Finite and > 0.
    Positive,
}

impl Rule {
    /// Checks `value`; the error text says what was required.
    pub fn check(self, value: f64) -> Result<(), &'static str> {
        if !value.is_finite() {
            return Err("must be a finite number");
        }
        match self {
            Rule::Finite => Ok(()),
            Rule::NonNegative if value >= 0.0 => Ok(()),
            Rule::NonNegative => Err("must be >= 0"),
            Rule::Positive if value > 0.0 => Ok(()),
            Rule::Positive => Err("must be > 0"),
        }
    }

    /// The `min` attribute that expresses the rule in the model description, if any.
    pub const fn xml_min(self) -> Option<f64> {
        match self {
            Rule::Finite => None,
            Rule::NonNegative | Rule::Positive => Some(0.0),
        }
    }
}

/// One scalar variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable {
    pub vr: Vr,
    pub name: &'static str,
    pub causality: Causality,
    pub ty: VarType,
    /// A unit of [`UNITS`] for a Real; empty for an Integer (FMI 2.0 gives Integers no unit).
    pub unit: &'static str,
    pub rule: Rule,
    pub description: &'static str,
}

impl Variable {
    /// The row as the FMI layer and the packer see it: a parameter is `variability="fixed"`
    /// (with the rule's `min`), an input a continuous Real, an output continuous if Real and
    /// discrete if Integer (FMI 2.0 has no continuous Integer).
    pub const fn scalar(&self) -> fmi2cs::Variable {
        let variability = match (self.causality, self.ty) {
            (Causality::Parameter, _) => fmi2cs::Variability::Fixed,
            (_, VarType::Real) => fmi2cs::Variability::Continuous,
            (_, VarType::Integer | VarType::Boolean) => fmi2cs::Variability::Discrete,
        };
        let min = match self.causality {
            Causality::Parameter => self.rule.xml_min(),
            Causality::Input | Causality::Output => None,
        };
        fmi2cs::Variable {
            vr: self.vr.raw(),
            name: self.name,
            causality: self.causality,
            variability,
            ty: self.ty,
            unit: self.unit,
            min,
            description: self.description,
        }
    }
}

/// The SI units used, with their base-unit exponents (kg, m, s, rad) for `UnitDefinitions`.
pub const UNITS: [(&str, [i32; 4]); 8] = [
    ("s", [0, 0, 1, 0]),
    ("m", [0, 1, 0, 0]),
    ("m/s", [0, 1, -1, 0]),
    ("m/s2", [0, 1, -2, 0]),
    ("rad", [0, 0, 0, 1]),
    ("rad/s", [0, 0, -1, 1]),
    ("1/s", [0, 0, -1, 0]),
    ("1/s2", [0, 0, -2, 0]),
];
