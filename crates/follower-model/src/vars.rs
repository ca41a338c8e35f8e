//! The one table of the FMU's variables (the contract of docs/fmu.md). `modelDescription.xml`, the
//! documentation, the start-value resource and the ABI's value-reference dispatch are all derived
//! from [`VARIABLES`]; a value reference is always written as a [`Vr`], never as a number.

/// Value references. The discriminant is the value reference and the index into [`VARIABLES`].
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Vr {
    K11,
    K12,
    K13,
    K14,
    K21,
    K22,
    K23,
    K24,
    DX0,
    DXF,
    DY0,
    DYF,
    LambdaD,
    VMin,
    UMax,
    AMax,
    OmegaMax,
    RelX,
    RelY,
    RelVx,
    RelVy,
    Theta,
    V,
    A,
    Omega,
    EPx,
    EPy,
    EVx,
    EVy,
    U1,
    U2,
    /// The Integer output `limited`: the bit set [`crate::law::Active::bits`].
    Limited,
    // The envelope (`formation_law::envelope`), appended so the value references above stay.
    H,
    SpeedMin,
    SpeedMax,
    EPBound,
    NoiseP,
    /// The Boolean output `in_envelope`.
    InEnvelope,
    /// The Integer output `envelope_flags`.
    EnvelopeFlags,
}

/// The outputs, one variant each (the Real outputs in value-reference order, then the Integer
/// `limited`, then the envelope's); [`Vr::out`] maps a value reference to one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Out {
    A,
    Omega,
    EPx,
    EPy,
    EVx,
    EVy,
    U1,
    U2,
    Limited,
    InEnvelope,
    EnvelopeFlags,
}

/// The gain K of (9) row by row: `K[i][j]` is the value reference of `K[i+1,j+1]`.
pub const K: [[Vr; 4]; 2] = [
    [Vr::K11, Vr::K12, Vr::K13, Vr::K14],
    [Vr::K21, Vr::K22, Vr::K23, Vr::K24],
];

/// The gain's value references in row-major order.
pub const K_FLAT: [Vr; 8] = [
    K[0][0], K[0][1], K[0][2], K[0][3], K[1][0], K[1][1], K[1][2], K[1][3],
];

/// The gain's value references in row-major order, as the raw numbers of the ABI: the elements of
/// the FMI 3.0 array variable `K` (FMI 3.0 stores arrays row-major, "the last index varies
/// fastest").
pub const K_ELEMENTS: [u32; 8] = {
    let mut out = [0; 8];
    let mut i = 0;
    while i < 8 {
        out[i] = K_FLAT[i].raw();
        i += 1;
    }
    out
};

/// The FMI 3.0 name of the gain array: the element names `K[i,j]` of `formation_law::names::K`
/// without their index (pinned by a test).
pub const K_ARRAY_NAME: &str = "K";

/// The arrays of the FMI 3.0 variant ([`fmi2cs::Model::arrays`]): the gain K as one 2 x 4
/// `Float64` array (FMI 2.0 declares its eight elements as scalars). Its elements' units
/// differ by column (1/s2 for the position errors, 1/s for the velocity errors), so the array
/// carries none and its description says them.
pub static ARRAYS: [fmi2cs::Array; 1] = [fmi2cs::Array {
    name: K_ARRAY_NAME,
    dimensions: &[2, 4],
    elements: &K_ELEMENTS,
    description: "Gain of u = K e (9), 2 x 4 row-major: K[i,j] is u_i per e_j, e = (e_px, e_py, \
                  e_vx, e_vy); columns 1-2 in 1/s2, columns 3-4 in 1/s (start value = this FMU's \
                  gain; `make fmu` packs K1 of Example 1)",
}];

/// FMI 2.0 causality and type, shared with the FMI layer (the variability and initial of each
/// follow from them, see [`Variable::scalar`]).
pub use fmi2cs::{Causality, VarType};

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

/// [`VARIABLES`] as the FMI layer's table (same order, same value references).
pub static SCALARS: [fmi2cs::Variable; N_VARIABLES] = {
    let mut out = [VARIABLES[0].scalar(); N_VARIABLES];
    let mut i = 0;
    while i < N_VARIABLES {
        out[i] = VARIABLES[i].scalar();
        i += 1;
    }
    out
};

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

const fn var(
    vr: Vr,
    name: &'static str,
    causality: Causality,
    unit: &'static str,
    rule: Rule,
    description: &'static str,
) -> Variable {
    Variable {
        vr,
        name,
        causality,
        ty: VarType::Real,
        unit,
        rule,
        description,
    }
}

use crate::law::names;
use Causality::{Input, Output, Parameter};
use Rule::{Finite, NonNegative, Positive};

/// Number of variables.
pub const N_VARIABLES: usize = 39;

/// The variables, indexed by value reference. Start values are not here: they are the defaults
/// of [`crate::law::Params`] and [`crate::law::Inputs`], read through [`crate::model::Model`].
pub const VARIABLES: [Variable; N_VARIABLES] = [
    var(
        Vr::K11,
        names::K[0][0],
        Parameter,
        "1/s2",
        Finite,
        "Gain of u = K e (9): u1 per e_px (start value = this FMU's gain; `make fmu` packs K1 of Example 1)",
    ),
    var(
        Vr::K12,
        names::K[0][1],
        Parameter,
        "1/s2",
        Finite,
        "Gain of u = K e (9): u1 per e_py (start value = this FMU's gain; `make fmu` packs K1 of Example 1)",
    ),
    var(
        Vr::K13,
        names::K[0][2],
        Parameter,
        "1/s",
        Finite,
        "Gain of u = K e (9): u1 per e_vx (start value = this FMU's gain; `make fmu` packs K1 of Example 1)",
    ),
    var(
        Vr::K14,
        names::K[0][3],
        Parameter,
        "1/s",
        Finite,
        "Gain of u = K e (9): u1 per e_vy (start value = this FMU's gain; `make fmu` packs K1 of Example 1)",
    ),
    var(
        Vr::K21,
        names::K[1][0],
        Parameter,
        "1/s2",
        Finite,
        "Gain of u = K e (9): u2 per e_px (start value = this FMU's gain; `make fmu` packs K1 of Example 1)",
    ),
    var(
        Vr::K22,
        names::K[1][1],
        Parameter,
        "1/s2",
        Finite,
        "Gain of u = K e (9): u2 per e_py (start value = this FMU's gain; `make fmu` packs K1 of Example 1)",
    ),
    var(
        Vr::K23,
        names::K[1][2],
        Parameter,
        "1/s",
        Finite,
        "Gain of u = K e (9): u2 per e_vx (start value = this FMU's gain; `make fmu` packs K1 of Example 1)",
    ),
    var(
        Vr::K24,
        names::K[1][3],
        Parameter,
        "1/s",
        Finite,
        "Gain of u = K e (9): u2 per e_vy (start value = this FMU's gain; `make fmu` packs K1 of Example 1)",
    ),
    var(
        Vr::DX0,
        names::D_X0,
        Parameter,
        "m",
        Finite,
        "Desired offset d_x(t) = d_xf + (d_x0 - d_xf) exp(-lambda_d t) at t = 0 (default Example 1: 0.4)",
    ),
    var(
        Vr::DXF,
        names::D_XF,
        Parameter,
        "m",
        Finite,
        "Final desired offset d_x(inf) (default Example 1: 1.4)",
    ),
    var(
        Vr::DY0,
        names::D_Y0,
        Parameter,
        "m",
        Finite,
        "Desired offset d_y(t) = d_yf + (d_y0 - d_yf) exp(-lambda_d t) at t = 0 (default Example 1: 0.5)",
    ),
    var(
        Vr::DYF,
        names::D_YF,
        Parameter,
        "m",
        Finite,
        "Final desired offset d_y(inf) (default Example 1: 0.4)",
    ),
    var(
        Vr::LambdaD,
        names::LAMBDA_D,
        Parameter,
        "1/s",
        NonNegative,
        "Decay rate of the desired offset, t being the FMU's own time (start time plus the completed steps) (default 1)",
    ),
    var(
        Vr::VMin,
        names::V_MIN,
        Parameter,
        "m/s",
        Positive,
        "Speed guard of the inversion of (6), Remark 2: v_eff = sign(v) max(|v|, v_min), sign(0) = +1; must be > 0 (default 0.01)",
    ),
    var(
        Vr::UMax,
        names::U_MAX,
        Parameter,
        "m/s2",
        NonNegative,
        "Bound on ||u||_2: u = K e is scaled onto this circle if longer; a leader's u_max is the rho its followers assume (default 1e6, never engages)",
    ),
    var(
        Vr::AMax,
        names::A_MAX,
        Parameter,
        "m/s2",
        NonNegative,
        "Saturation |a| <= a_max after the inversion of (6) (default 1e6, never engages)",
    ),
    var(
        Vr::OmegaMax,
        names::OMEGA_MAX,
        Parameter,
        "rad/s",
        NonNegative,
        "Saturation |omega| <= omega_max after the inversion of (6) (default 1e6, never engages)",
    ),
    var(
        Vr::RelX,
        names::REL_X,
        Input,
        "m",
        Finite,
        "Measured follower-minus-leader position x^f - x^l (3)",
    ),
    var(
        Vr::RelY,
        names::REL_Y,
        Input,
        "m",
        Finite,
        "Measured follower-minus-leader position y^f - y^l (3)",
    ),
    var(
        Vr::RelVx,
        names::REL_VX,
        Input,
        "m/s",
        Finite,
        "Measured follower-minus-leader velocity (4), x component",
    ),
    var(
        Vr::RelVy,
        names::REL_VY,
        Input,
        "m/s",
        Finite,
        "Measured follower-minus-leader velocity (4), y component",
    ),
    var(
        Vr::Theta,
        names::THETA,
        Input,
        "rad",
        Finite,
        "Follower heading theta of (1)",
    ),
    var(
        Vr::V,
        names::V,
        Input,
        "m/s",
        Finite,
        "Follower speed v of (1)",
    ),
    var(
        Vr::A,
        names::A,
        Output,
        "m/s2",
        Finite,
        "Commanded acceleration a = cos(theta) u1 + sin(theta) u2, inversion of (6), then |a| <= a_max",
    ),
    var(
        Vr::Omega,
        names::OMEGA,
        Output,
        "rad/s",
        Finite,
        "Commanded turn rate omega = (-sin(theta) u1 + cos(theta) u2) / v_eff, inversion of (6), then |omega| <= omega_max",
    ),
    var(
        Vr::EPx,
        names::E[0],
        Output,
        "m",
        Finite,
        "Position error e_px = rel_x - d_x(t) of (3), as the controller sees it",
    ),
    var(
        Vr::EPy,
        names::E[1],
        Output,
        "m",
        Finite,
        "Position error e_py = rel_y - d_y(t) of (3), as the controller sees it",
    ),
    var(
        Vr::EVx,
        names::E[2],
        Output,
        "m/s",
        Finite,
        "Velocity error e_vx = rel_vx of (4), as the controller sees it",
    ),
    var(
        Vr::EVy,
        names::E[3],
        Output,
        "m/s",
        Finite,
        "Velocity error e_vy = rel_vy of (4), as the controller sees it",
    ),
    var(
        Vr::U1,
        names::U[0],
        Output,
        "m/s2",
        Finite,
        "Cartesian command u1 of u = K e (9) after the u_max bound, before the inversion of (6)",
    ),
    var(
        Vr::U2,
        names::U[1],
        Output,
        "m/s2",
        Finite,
        "Cartesian command u2 of u = K e (9) after the u_max bound, before the inversion of (6)",
    ),
    Variable {
        vr: Vr::Limited,
        name: names::LIMITED,
        causality: Output,
        ty: VarType::Integer,
        unit: "",
        rule: Finite,
        description: "Bit set of the limits active at this evaluation: 1 = u bounded (||K e||_2 > u_max, \
                      u scaled onto the circle), 2 = a clipped to a_max, 4 = omega clipped to omega_max, \
                      8 = v guard (|v| < v_min, Remark 2); 0 = none",
    },
    var(
        Vr::H,
        names::H,
        Parameter,
        "s",
        NonNegative,
        "Envelope: the control period h the sampled-loop certificate holds for; a doStep of another size sets envelope_flags bit 1 (default 0: no certified period, the step is not watched)",
    ),
    var(
        Vr::SpeedMin,
        names::SPEED_MIN,
        Parameter,
        "m/s",
        Finite,
        "Envelope: the lowest speed v the certificate assumed (the actuator check's speed_min; v_min stays the law's own floor); v below it sets bit 2 (default 0)",
    ),
    var(
        Vr::SpeedMax,
        names::SPEED_MAX,
        Parameter,
        "m/s",
        NonNegative,
        "Envelope: the highest speed v the certificate assumed; v above it sets bit 2 (default 0: no speed range is watched; 1.7976931348623157e308, the largest double, leaves the upper side open)",
    ),
    var(
        Vr::EPBound,
        names::E_P_BOUND,
        Parameter,
        "m",
        NonNegative,
        "Envelope: the certified bound on the true steady-state ||e_p|| (the sampled-loop bound at h, else the continuous one); the measured error leaving ||e_p|| <= e_p_bound + noise_p after entering it sets bit 32 (default 0: no bound, the error set is the plane)",
    ),
    var(
        Vr::NoiseP,
        names::NOISE_P,
        Parameter,
        "m",
        NonNegative,
        "Envelope: the largest ||n_p|| of the position-noise box (its corner), widening the error set (default 0)",
    ),
    Variable {
        vr: Vr::InEnvelope,
        name: names::IN_ENVELOPE,
        causality: Output,
        ty: VarType::Boolean,
        unit: "",
        rule: Finite,
        description: "Every condition of the envelope holds at this instant and entry happened: the measured error was inside its set with the offset settled, ||d(t) - d_f|| <= 0.01 e_p_bound (false during the transient); see envelope_flags",
    },
    Variable {
        vr: Vr::EnvelopeFlags,
        name: names::ENVELOPE_FLAGS,
        causality: Output,
        ty: VarType::Integer,
        unit: "",
        rule: Finite,
        description: "Bit set of the envelope's conditions that failed at any step since initialization: 1 = step size != h, 2 = speed outside [speed_min, speed_max], 4 = u bounded by u_max, 8 = a clipped to a_max, 16 = omega clipped to omega_max, 32 = measured error left its set; speed, limits and error are watched from entry (the error inside its set with the offset settled, ||d(t) - d_f|| <= 0.01 e_p_bound), the step from the first step; 0 = none",
    },
];

/// The inputs in the order of [`crate::law::Jacobian`]'s rows.
pub const INPUTS: [Vr; 6] = [Vr::RelX, Vr::RelY, Vr::RelVx, Vr::RelVy, Vr::Theta, Vr::V];

/// The envelope's parameters, in the order of [`crate::law::envelope::Envelope`]'s fields.
pub const ENVELOPE_PARAMETERS: [Vr; 5] =
    [Vr::H, Vr::SpeedMin, Vr::SpeedMax, Vr::EPBound, Vr::NoiseP];

/// Every output (Real, Integer and Boolean) in the order of [`VARIABLES`].
pub const OUTPUTS: [Vr; 11] = [
    Vr::A,
    Vr::Omega,
    Vr::EPx,
    Vr::EPy,
    Vr::EVx,
    Vr::EVy,
    Vr::U1,
    Vr::U2,
    Vr::Limited,
    Vr::InEnvelope,
    Vr::EnvelopeFlags,
];

/// The Real outputs (read with `fmi2GetReal`) in the order of [`VARIABLES`].
pub const REAL_OUTPUTS: [Vr; 8] = [
    Vr::A,
    Vr::Omega,
    Vr::EPx,
    Vr::EPy,
    Vr::EVx,
    Vr::EVy,
    Vr::U1,
    Vr::U2,
];

impl Vr {
    /// The value reference as it appears in the ABI and the XML.
    pub const fn raw(self) -> u32 {
        self as u32
    }

    /// The value reference `raw`, if there is a variable with it.
    pub fn from_raw(raw: u32) -> Option<Vr> {
        VARIABLES.get(raw as usize).map(|v| v.vr)
    }

    /// This variable's row of the table.
    pub fn variable(self) -> &'static Variable {
        &VARIABLES[self as usize]
    }

    /// The inputs this output depends on (ModelStructure/Outputs), as a structural fact of the law
    /// for any K: e depends on its own measurement only; u on all four measurements (through K and
    /// the u_max bound); a also on theta; omega on theta and v (through v_eff). `None` for a
    /// variable that is not an output.
    pub fn output_dependencies(self) -> Option<&'static [Vr]> {
        const MEAS: [Vr; 4] = [Vr::RelX, Vr::RelY, Vr::RelVx, Vr::RelVy];
        Some(match self.out()? {
            Out::EPx => &[Vr::RelX],
            Out::EPy => &[Vr::RelY],
            Out::EVx => &[Vr::RelVx],
            Out::EVy => &[Vr::RelVy],
            Out::U1 | Out::U2 => &MEAS,
            Out::A => &[Vr::RelX, Vr::RelY, Vr::RelVx, Vr::RelVy, Vr::Theta],
            // u bounded through the measurements, a clipped also through theta, omega clipped
            // and the v guard through theta and v.
            Out::Omega | Out::Limited => &INPUTS,
            // The envelope's verdict reads v (speed), the limits (all inputs) and e_p.
            Out::InEnvelope | Out::EnvelopeFlags => &INPUTS,
        })
    }

    /// Which output `self` is; `None` for a parameter or an input. The one place that tells the
    /// outputs from the rest, so the dispatches over outputs match [`Out`] exhaustively: a new
    /// output is a compile error in each of them, a new parameter or input only here.
    pub const fn out(self) -> Option<Out> {
        Some(match self {
            Vr::A => Out::A,
            Vr::Omega => Out::Omega,
            Vr::EPx => Out::EPx,
            Vr::EPy => Out::EPy,
            Vr::EVx => Out::EVx,
            Vr::EVy => Out::EVy,
            Vr::U1 => Out::U1,
            Vr::U2 => Out::U2,
            Vr::Limited => Out::Limited,
            Vr::InEnvelope => Out::InEnvelope,
            Vr::EnvelopeFlags => Out::EnvelopeFlags,
            // Parameters and inputs.
            Vr::K11
            | Vr::K12
            | Vr::K13
            | Vr::K14
            | Vr::K21
            | Vr::K22
            | Vr::K23
            | Vr::K24
            | Vr::DX0
            | Vr::DXF
            | Vr::DY0
            | Vr::DYF
            | Vr::LambdaD
            | Vr::VMin
            | Vr::UMax
            | Vr::AMax
            | Vr::OmegaMax
            | Vr::RelX
            | Vr::RelY
            | Vr::RelVx
            | Vr::RelVy
            | Vr::Theta
            | Vr::V
            | Vr::H
            | Vr::SpeedMin
            | Vr::SpeedMax
            | Vr::EPBound
            | Vr::NoiseP => return None,
        })
    }
}

/// The variable called `name` (exactly as in the model description), if any.
pub fn by_name(name: &str) -> Option<&'static Variable> {
    VARIABLES.iter().find(|v| v.name == name)
}

/// The debug-logging categories of the FMI layer.
pub use fmi2cs::LogCategory;

/// Names and descriptions of [`LogCategory`], in its order.
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    (
        "logEvents",
        "Mode changes, the resource location, the first engagement of the v_min guard (Remark 2)",
    ),
    (
        "logStatusWarning",
        "Messages of calls that return fmi2Warning",
    ),
    (
        "logStatusError",
        "Messages of calls that return fmi2Error: illegal call sequences, bad arguments, rejected values",
    ),
    (
        "logEnvelope",
        "The first failure of each condition of the envelope (envelope_flags), once each, with its time and values",
    ),
];

/// [`LOG_CATEGORIES`] as the FMI 3.0 description declares them (the same names; the statuses
/// are FMI 3.0's).
pub const LOG_CATEGORIES3: [(&str, &str); 4] = [
    LOG_CATEGORIES[0],
    (
        "logStatusWarning",
        "Messages of calls that return fmi3Warning",
    ),
    (
        "logStatusError",
        "Messages of calls that return fmi3Error: illegal call sequences, bad arguments, rejected values",
    ),
    LOG_CATEGORIES[3],
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_reference_is_the_index() {
        for (i, v) in VARIABLES.iter().enumerate() {
            assert_eq!(v.vr as usize, i, "{} is out of place", v.name);
            assert_eq!(Vr::from_raw(i as u32), Some(v.vr));
        }
        assert_eq!(Vr::from_raw(N_VARIABLES as u32), None);
    }

    #[test]
    fn names_are_unique_and_units_declared() {
        for (i, v) in VARIABLES.iter().enumerate() {
            assert!(
                VARIABLES[..i].iter().all(|w| w.name != v.name),
                "{}",
                v.name
            );
            match v.ty {
                VarType::Real => assert!(
                    UNITS.iter().any(|(u, _)| *u == v.unit),
                    "{}: {}",
                    v.name,
                    v.unit
                ),
                VarType::Integer | VarType::Boolean => assert_eq!(v.unit, "", "{}", v.name),
            }
            assert_eq!(by_name(v.name).map(|w| w.vr), Some(v.vr));
        }
    }

    /// The table's variables of causality `c`, in value-reference order.
    fn with_causality(c: Causality) -> impl Iterator<Item = &'static Variable> {
        VARIABLES.iter().filter(move |v| v.causality == c)
    }

    #[test]
    fn inputs_and_outputs_lists_match_causality() {
        let of = |c| with_causality(c).map(|v| v.vr);
        assert!(of(Causality::Input).eq(INPUTS));
        assert!(of(Causality::Output).eq(OUTPUTS));
        assert!(
            OUTPUTS
                .into_iter()
                .filter(|v| v.variable().ty == VarType::Real)
                .eq(REAL_OUTPUTS)
        );
        assert!(of(Causality::Parameter).skip(17).eq(ENVELOPE_PARAMETERS));
        // Inputs and parameters are Real: the model stores them as f64.
        for v in VARIABLES {
            if v.causality != Causality::Output {
                assert_eq!(v.ty, VarType::Real, "{}", v.name);
            }
        }
        for v in VARIABLES {
            assert_eq!(
                v.vr.output_dependencies().is_some(),
                v.causality == Causality::Output
            );
            // Vr::out and the table's causality tell the outputs the same way; the Integer
            // outputs are `limited` and `envelope_flags`, the Boolean one `in_envelope`.
            assert_eq!(
                v.vr.out().is_some(),
                v.causality == Causality::Output,
                "{}",
                v.name
            );
            assert_eq!(
                matches!(v.vr.out(), Some(Out::Limited | Out::EnvelopeFlags)),
                v.ty == VarType::Integer,
                "{}",
                v.name
            );
            assert_eq!(
                v.vr.out() == Some(Out::InEnvelope),
                v.ty == VarType::Boolean,
                "{}",
                v.name
            );
        }
    }

    #[test]
    fn names_are_formation_laws_in_value_reference_order() {
        // The table names each variable with a constant of `formation_law::names`; this pins
        // which constant goes with which causality, so the SSP writer and the testbench, which
        // use the arrays, wire the same variables as the model description declares.
        let of = |c| with_causality(c).map(|v| v.name);
        assert!(
            of(Causality::Parameter).eq(names::PARAMETERS
                .into_iter()
                .chain(names::ENVELOPE_PARAMETERS))
        );
        assert!(of(Causality::Input).eq(names::INPUTS));
        assert!(
            of(Causality::Output).eq(names::OUTPUTS.into_iter().chain(names::ENVELOPE_OUTPUTS))
        );
        assert!(
            REAL_OUTPUTS
                .iter()
                .map(|v| v.variable().name)
                .eq(names::REAL_OUTPUTS)
        );
        for (i, row) in K.iter().enumerate() {
            for (j, vr) in row.iter().enumerate() {
                assert_eq!(vr.variable().name, names::K[i][j]);
            }
        }
        let commands = [Vr::A.variable().name, Vr::Omega.variable().name];
        assert_eq!(commands, names::COMMANDS);
        assert_eq!(Vr::Limited.variable().name, names::LIMITED);
    }

    #[test]
    fn the_k_array_is_k_row_major_under_the_element_names_prefix() {
        let [k] = &ARRAYS;
        assert_eq!(k.dimensions, [2, 4]);
        for (i, row) in names::K.iter().enumerate() {
            for (j, name) in row.iter().enumerate() {
                assert_eq!(*name, format!("{K_ARRAY_NAME}[{},{}]", i + 1, j + 1));
                assert_eq!(k.elements[4 * i + j], K[i][j].raw());
            }
        }
    }

    #[test]
    fn log_categories_are_the_layers() {
        let names: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
        let layer: Vec<&str> = LogCategory::ALL.iter().map(|c| c.name()).collect();
        assert_eq!(names, layer);
        let names3: Vec<&str> = LOG_CATEGORIES3.iter().map(|(n, _)| *n).collect();
        assert_eq!(names3, layer);
        for ((_, d2), (_, d3)) in LOG_CATEGORIES.iter().zip(&LOG_CATEGORIES3) {
            assert_eq!(d2.replace("fmi2", "fmi3"), *d3);
        }
    }

    #[test]
    fn rules_reject_what_they_say() {
        assert!(Rule::Finite.check(f64::NAN).is_err());
        assert!(Rule::Finite.check(f64::INFINITY).is_err());
        assert!(Rule::Finite.check(-3.0).is_ok());
        assert!(Rule::NonNegative.check(0.0).is_ok());
        assert!(Rule::NonNegative.check(-1e-300).is_err());
        assert!(Rule::Positive.check(0.0).is_err());
        assert!(Rule::Positive.check(1e-300).is_ok());
    }
}
