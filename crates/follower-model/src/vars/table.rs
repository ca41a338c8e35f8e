//! The table itself, [`VARIABLES`] (indexed by value reference), as the FMI layer sees it
//! ([`SCALARS`]), and the lookups into it: by value reference ([`Vr::from_raw`],
//! [`Vr::variable`]) and by name ([`by_name`]).

use super::reference::Vr;
use super::variable::{Rule, Variable};
use crate::law::names;
use Causality::{Input, Output, Parameter};
use Rule::{Finite, NonNegative, Positive};
use fmi2cs::{Causality, VarType};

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

impl Vr {
    /// The value reference `raw`, if there is a variable with it.
    pub fn from_raw(raw: u32) -> Option<Vr> {
        VARIABLES.get(raw as usize).map(|v| v.vr)
    }

    /// This variable's row of the table.
    pub fn variable(self) -> &'static Variable {
        &VARIABLES[self as usize]
    }
}

/// The variable called `name` (exactly as in the model description), if any.
pub fn by_name(name: &str) -> Option<&'static Variable> {
    VARIABLES.iter().find(|v| v.name == name)
}
