//! What a hosted model has: its variable table and the behaviour the layer calls into. The layer
//! resolves value references, checks types, causalities and the call sequence, and hands the
//! model only calls that FMI 2.0 allows, with value references of its own table.

use crate::log::Log;
use std::path::Path;

/// FMI 2.0 causality of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// `causality="parameter"` (`initial="exact"`): set before initialization when fixed.
    Parameter,
    /// `causality="input"` (with a start value).
    Input,
    /// `causality="output"` (`initial="calculated"`).
    Output,
}

impl Causality {
    /// The attribute value in the model description.
    pub const fn name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }
}

/// FMI 2.0 variability of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Set before `fmi2ExitInitializationMode`, constant after.
    Fixed,
    /// Changes only at communication points (the only choice for a non-Real).
    Discrete,
    /// A Real that may change at any time.
    Continuous,
}

impl Variability {
    /// The attribute value in the model description.
    pub const fn name(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// The FMI 2.0 type of a variable (its element in `ModelVariables`, its `fmi2Get*` function).
/// The layer hosts Real, Integer and Boolean variables; `fmi2Get/SetString` reject every value
/// reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
}

impl VarType {
    /// The type's name in the model description and in `fmi2GetReal` / `fmi2GetInteger`.
    pub const fn name(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
        }
    }
}

/// One scalar variable as the layer and the packer see it. Start values are not here: they are
/// the model's, so the same table serves an FMU re-exported with other start values. `N` is the
/// name's type: `&'static str` for a table fixed at build time, `String` for one built from the
/// resources at `fmi2Instantiate` (e.g. one variable per robot of a scenario).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable<N = &'static str> {
    pub vr: u32,
    pub name: N,
    pub causality: Causality,
    pub variability: Variability,
    pub ty: VarType,
    /// The unit of a Real (a `UnitDefinitions` name); empty for other types.
    pub unit: &'static str,
    /// The `min` attribute of a Real, if any.
    pub min: Option<f64>,
    pub description: &'static str,
}

/// Whether `var` may be set (by `function`) now; the message says why not. Outputs are never
/// settable; a fixed parameter only before `exit_init` (`fmi2ExitInitializationMode`,
/// `fmi3ExitInitializationMode`), i.e. not once `initialized`.
pub fn check_settable<N: AsRef<str>>(
    function: &str,
    var: &Variable<N>,
    initialized: bool,
    exit_init: &str,
) -> Result<(), String> {
    let raw = var.vr;
    if var.causality == Causality::Output {
        return Err(format!(
            "{function}: `{}` (vr {raw}) is an output and cannot be set",
            var.name.as_ref()
        ));
    }
    if var.variability == Variability::Fixed && initialized {
        return Err(format!(
            "{function}: `{}` (vr {raw}) is a fixed parameter: set it before {exit_init}",
            var.name.as_ref()
        ));
    }
    Ok(())
}

/// An array variable of FMI 3.0 made of scalar variables of the table: FMI 2.0 has no arrays and
/// declares each element as its own `ScalarVariable`; FMI 3.0 declares one variable with
/// `<Dimension>`s whose value reference is that of its first element, and whose values are the
/// elements in row-major order (FMI 3.0, section 2.4.7.6: "the last index varies fastest").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Array {
    /// The array's name (e.g. `K`), without the element's index.
    pub name: &'static str,
    /// The extent of each dimension (e.g. `[2, 4]`).
    pub dimensions: &'static [usize],
    /// The scalar value references of the elements, row-major; their product is the
    /// dimensions' product, and every element is a variable of the same type, causality and
    /// unit in the table.
    pub elements: &'static [u32],
    pub description: &'static str,
}

/// A model hosted by a layer (the Reference FMUs' `model.c`): the one trait both `fmi2cs` (FMI
/// 2.0) and `fmi3cs` (FMI 3.0) host, so a model written once is served by both. The layer guarantees:
/// every value reference passed in is one of [`Model::variables`] of the right type; `set_*` is
/// never called for an output, nor for a fixed parameter after initialization; `do_step` only
/// after the step passed the layer's checks and [`Model::validate_step`]. Every `Err(String)` is
/// logged by the layer in category `logStatusError`, prefixed with the function and argument.
pub trait Model: Clone + Sized + 'static {
    /// The FMU state of `fmi2GetFMUstate` (a copy of what a restore needs).
    type State: Clone + 'static;

    /// The type of a variable's name (`&'static str` for a static table, `String` for one
    /// built at instantiate).
    type Name: AsRef<str> + 'static;

    /// The GUID of the model description this instance was built for, checked against
    /// `fmi2Instantiate`'s fmuGUID right after [`Model::instantiate`] (a model whose description
    /// is generated from its resources derives it from them; an owned string, so a cdylib needs
    /// no heap-allocated static that would outlive a `dlclose`).
    fn guid(&self) -> String;

    /// The FMI 3.0 `instantiationToken` (checked against `fmi3InstantiateCoSimulation`'s like the
    /// GUID; default: the GUID). A model whose FMI 3.0 table differs from its FMI 2.0 one (e.g.
    /// by [`Model::arrays`]) derives it from that table.
    fn instantiation_token(&self) -> String {
        self.guid()
    }

    /// The groups of scalar variables that FMI 3.0 declares as one array variable (default:
    /// none). FMI 2.0 ignores them: every element stays its own `ScalarVariable`.
    fn arrays(&self) -> &[Array] {
        &[]
    }

    /// This instance's variable table, in model-description order (a static table, or one
    /// built from the resources at instantiate).
    fn variables(&self) -> &[Variable<Self::Name>];

    /// The variable with value reference `vr` (default: a search of [`Model::variables`]).
    fn variable(&self, vr: u32) -> Option<&Variable<Self::Name>> {
        self.variables().iter().find(|v| v.vr == vr)
    }

    /// A new instance from the unpacked `resources/` folder (`fmi2Instantiate`); the layer keeps
    /// a copy to restore at `fmi2Reset`. `log` is the new instance's logger.
    fn instantiate(resources: &Path, log: &Log) -> Result<Self, String>;

    /// The FMU's own time (the start time plus the h of every completed step).
    fn time(&self) -> f64;

    /// Sets the start time (`fmi2SetupExperiment`; finite, checked by the layer).
    fn set_start_time(&mut self, t: f64);

    /// Called at `fmi2ExitInitializationMode`, e.g. to log the parameters in force.
    fn exit_initialization(&mut self, _log: &Log) {}

    /// The value of Real variable `vr` (any causality). An `Err` says why it is not available.
    fn get_real(&mut self, vr: u32, log: &Log) -> Result<f64, String>;

    /// Checks a value for the Real parameter or input `vr` without storing it.
    fn check_real(&self, vr: u32, value: f64) -> Result<(), String>;

    /// Stores a value [`Model::check_real`] accepted.
    fn set_real(&mut self, vr: u32, value: f64);

    /// The value of Integer variable `vr`.
    fn get_integer(&mut self, vr: u32, _log: &Log) -> Result<i32, String> {
        Err(format!("Integer variable {vr} has no value"))
    }

    /// Checks a value for the Integer parameter or input `vr` without storing it.
    fn check_integer(&self, _vr: u32, _value: i32) -> Result<(), String> {
        Ok(())
    }

    /// Stores a value [`Model::check_integer`] accepted.
    fn set_integer(&mut self, _vr: u32, _value: i32) {}

    /// The value of Boolean variable `vr`.
    fn get_boolean(&mut self, vr: u32, _log: &Log) -> Result<bool, String> {
        Err(format!("Boolean variable {vr} has no value"))
    }

    /// Stores a value for the Boolean parameter or input `vr` (default: nothing to store; a
    /// model with settable Booleans overrides it).
    fn set_boolean(&mut self, _vr: u32, _value: bool) {}

    /// Whether a communication step of `h` (finite, > 0) is one this model can take; e.g. a
    /// model with an inner fixed step refuses an `h` that is not a whole multiple of it. A
    /// refused step changes nothing and the instance stays in step mode.
    fn validate_step(&self, _h: f64) -> Result<(), String> {
        Ok(())
    }

    /// Advances from the FMU's time `t` by `h` (both checked by the layer, `t + h` finite); the
    /// model's time is `t + h` afterwards. An `Err` puts the instance in mode Error.
    fn do_step(&mut self, t: f64, h: f64, log: &Log) -> Result<(), String>;

    /// Whether `fmi2GetBooleanStatus(fmi2Terminated)` reports that the simulation must end.
    fn terminated(&self) -> bool {
        false
    }

    /// The FMU state now.
    fn state(&self) -> Self::State;

    /// Restores a state of [`Model::state`].
    fn restore(&mut self, state: &Self::State);

    /// The position-independent serialized form of a state.
    fn encode(state: &Self::State) -> Vec<u8>;

    /// Reads a serialized state for this instance; the `Err` says why the bytes are not a state
    /// of this model (or, for a model built from its resources, not of these resources).
    fn decode(&self, bytes: &[u8]) -> Result<Self::State, String>;

    /// Whether the model provides [`Model::directional_derivative`]
    /// (`providesDirectionalDerivative`).
    const PROVIDES_DIRECTIONAL_DERIVATIVE: bool = false;

    /// `out[i] = sum_j d unknown[i] / d known[j] * seed[j]` at the current point. The layer has
    /// checked that every known is an input, every seed finite and every unknown a Real
    /// output. An `Err` names the offending index (e.g. `dvUnknown[2] = inf is not finite`).
    fn directional_derivative(
        &mut self,
        _unknown: &[u32],
        _known: &[u32],
        _seed: &[f64],
        _out: &mut [f64],
    ) -> Result<(), String> {
        Err("not supported: this FMU declares providesDirectionalDerivative=\"false\"".into())
    }
}
