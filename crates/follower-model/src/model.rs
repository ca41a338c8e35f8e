//! The state of one controller instance: parameters, inputs and the FMU's own time, read and
//! written by value reference. Every write is validated against the variable's [`Rule`], so an
//! instance never holds a value the law cannot use (NaN, Inf, v_min <= 0, negative bounds).

use crate::law::envelope::Envelope;
use crate::law::{self, Inputs, Outputs, Params};
use crate::vars::{Causality, Out, Rule, Vr};

/// Parameters, inputs and time of one instance.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Model {
    pub params: Params,
    /// The certificate's envelope (parameters `h` ... `noise_p`; default: no certificate).
    pub envelope: Envelope,
    pub inputs: Inputs,
    /// The FMU's own time: the start time plus the h of every completed step (docs/fmu.md).
    pub time: f64,
}

/// A value that a variable's [`Rule`] rejects.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{name} = {value} rejected: {why}")]
pub struct InvalidValue {
    pub name: &'static str,
    pub value: f64,
    pub why: &'static str,
}

impl Model {
    /// The value of a parameter or input; `None` for an output (see [`output`]). Read through
    /// `Model::slot_mut` of a copy, so each variable's storage is named in one place.
    pub fn get(&self, vr: Vr) -> Option<f64> {
        let mut copy = *self;
        copy.slot_mut(vr).map(|slot| *slot)
    }

    /// Where parameter or input `vr` is stored; `None` for an output. The one place that maps a
    /// value reference to its field (adding a parameter or input adds one arm here).
    fn slot_mut(&mut self, vr: Vr) -> Option<&mut f64> {
        let (p, x, env) = (&mut self.params, &mut self.inputs, &mut self.envelope);
        Some(match vr {
            Vr::K11 => &mut p.k[0][0],
            Vr::K12 => &mut p.k[0][1],
            Vr::K13 => &mut p.k[0][2],
            Vr::K14 => &mut p.k[0][3],
            Vr::K21 => &mut p.k[1][0],
            Vr::K22 => &mut p.k[1][1],
            Vr::K23 => &mut p.k[1][2],
            Vr::K24 => &mut p.k[1][3],
            Vr::DX0 => &mut p.d0[0],
            Vr::DXF => &mut p.df[0],
            Vr::DY0 => &mut p.d0[1],
            Vr::DYF => &mut p.df[1],
            Vr::LambdaD => &mut p.lambda_d,
            Vr::VMin => &mut p.v_min,
            Vr::UMax => &mut p.u_max,
            Vr::AMax => &mut p.a_max,
            Vr::OmegaMax => &mut p.omega_max,
            Vr::RelX => &mut x.rel_x,
            Vr::RelY => &mut x.rel_y,
            Vr::RelVx => &mut x.rel_vx,
            Vr::RelVy => &mut x.rel_vy,
            Vr::Theta => &mut x.theta,
            Vr::V => &mut x.v,
            Vr::H => &mut env.h,
            Vr::SpeedMin => &mut env.speed_min,
            Vr::SpeedMax => &mut env.speed_max,
            Vr::EPBound => &mut env.e_p_bound,
            Vr::NoiseP => &mut env.noise_p,
            // Outputs have no slot: they are computed by the law.
            Vr::A
            | Vr::Omega
            | Vr::EPx
            | Vr::EPy
            | Vr::EVx
            | Vr::EVy
            | Vr::U1
            | Vr::U2
            | Vr::Limited
            | Vr::InEnvelope
            | Vr::EnvelopeFlags => return None,
        })
    }

    /// Checks `value` for `vr` without storing it. Outputs are never settable: the caller checks
    /// causality first (the ABI layer reports that with the state it depends on).
    pub fn check(vr: Vr, value: f64) -> Result<(), InvalidValue> {
        let var = vr.variable();
        let rule = if var.causality == Causality::Output {
            Rule::Finite
        } else {
            var.rule
        };
        rule.check(value).map_err(|why| InvalidValue {
            name: var.name,
            value,
            why,
        })
    }

    /// Stores a parameter or input after [`Model::check`]; on error nothing changes. Returns
    /// `Ok(false)` for an output (nothing stored).
    pub fn set(&mut self, vr: Vr, value: f64) -> Result<bool, InvalidValue> {
        Self::check(vr, value)?;
        match self.slot_mut(vr) {
            Some(slot) => {
                *slot = value;
                Ok(true)
            }
            None => Ok(false),
        }
    }

    /// Evaluates the law (9), (6) at the current inputs and time.
    pub fn outputs(&self) -> Outputs {
        law::evaluate(&self.params, self.time, &self.inputs)
    }

    /// The exact Jacobian of the outputs w.r.t. the inputs at the current point.
    pub fn jacobian(&self) -> law::Jacobian {
        law::jacobian(&self.params, self.time, &self.inputs)
    }

    /// Checks every stored value against its rule (for a state that arrives from outside, e.g. a
    /// deserialized snapshot).
    pub fn validate(&self) -> Result<(), InvalidValue> {
        for var in crate::vars::VARIABLES {
            if let Some(value) = self.get(var.vr) {
                Self::check(var.vr, value)?;
            }
        }
        if !self.time.is_finite() {
            return Err(InvalidValue {
                name: "time",
                value: self.time,
                why: "must be a finite number",
            });
        }
        Ok(())
    }
}

/// The value of Real output `vr` in `out`; `None` if `vr` is not a Real output.
pub fn output(out: &Outputs, vr: Vr) -> Option<f64> {
    Some(match vr.out()? {
        Out::A => out.a,
        Out::Omega => out.omega,
        Out::EPx => out.e[0],
        Out::EPy => out.e[1],
        Out::EVx => out.e[2],
        Out::EVy => out.e[3],
        Out::U1 => out.u[0],
        Out::U2 => out.u[1],
        Out::Limited | Out::InEnvelope | Out::EnvelopeFlags => return None,
    })
}

/// The value of Integer output `vr` in `out` (`limited`: the law's [`law::Active::bits`]);
/// `None` if `vr` is not an Integer output of the law (`envelope_flags` is the monitor's:
/// [`crate::follower::FollowerModel::verdict`]).
pub fn output_integer(out: &Outputs, vr: Vr) -> Option<i32> {
    match vr.out()? {
        Out::Limited => Some(out.active.bits()),
        Out::A
        | Out::Omega
        | Out::EPx
        | Out::EPy
        | Out::EVx
        | Out::EVy
        | Out::U1
        | Out::U2
        | Out::InEnvelope
        | Out::EnvelopeFlags => None,
    }
}

/// The row of `jac` for output `vr` (inputs in the order of [`crate::vars::INPUTS`]).
pub fn jacobian_row(jac: &law::Jacobian, vr: Vr) -> Option<&[f64; law::N_INPUTS]> {
    Some(match vr.out()? {
        Out::A => &jac.a,
        Out::Omega => &jac.omega,
        Out::EPx => &jac.e[0],
        Out::EPy => &jac.e[1],
        Out::EVx => &jac.e[2],
        Out::EVy => &jac.e[3],
        Out::U1 => &jac.u[0],
        Out::U2 => &jac.u[1],
        // `limited` is piecewise constant: it has no row (no directional derivative).
        Out::Limited | Out::InEnvelope | Out::EnvelopeFlags => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vars::VARIABLES;

    #[test]
    fn every_parameter_and_input_round_trips_through_its_own_slot() {
        let mut m = Model::default();
        for (i, var) in VARIABLES.iter().enumerate() {
            let value = 0.5 + i as f64;
            assert_eq!(m.set(var.vr, value), Ok(var.causality != Causality::Output));
            if var.causality != Causality::Output {
                assert_eq!(m.get(var.vr), Some(value), "{}", var.name);
            }
        }
        // Distinct values prove no two variables share a slot.
        for (i, var) in VARIABLES.iter().enumerate() {
            if let Some(v) = m.get(var.vr) {
                assert_eq!(v, 0.5 + i as f64, "{} was overwritten", var.name);
            }
        }
    }

    #[test]
    fn bad_values_are_rejected_and_leave_the_state_unchanged() {
        let mut m = Model::default();
        let before = m;
        let err = m.set(Vr::VMin, -0.01).unwrap_err();
        assert_eq!(err.name, "v_min");
        assert!(
            err.to_string()
                .contains("v_min = -0.01 rejected: must be > 0")
        );
        assert!(m.set(Vr::VMin, 0.0).is_err());
        assert!(m.set(Vr::RelX, f64::NAN).is_err());
        assert!(m.set(Vr::K11, f64::INFINITY).is_err());
        assert!(m.set(Vr::UMax, -1.0).is_err());
        assert_eq!(m, before);
    }

    #[test]
    fn outputs_map_to_the_law() {
        let m = Model {
            time: 0.3,
            inputs: Inputs {
                rel_x: 1.0,
                rel_y: 0.4,
                rel_vx: 0.1,
                rel_vy: 0.2,
                theta: 0.5,
                v: 0.2,
            },
            ..Model::default()
        };
        let y = m.outputs();
        let got: Vec<f64> = crate::vars::REAL_OUTPUTS
            .iter()
            .map(|&vr| output(&y, vr).unwrap())
            .collect();
        assert_eq!(
            got,
            vec![y.a, y.omega, y.e[0], y.e[1], y.e[2], y.e[3], y.u[0], y.u[1]]
        );
        assert_eq!(output_integer(&y, Vr::Limited), Some(y.active.bits()));
        // Each output of the law has exactly one getter of its type (the envelope's are the
        // monitor's).
        for vr in crate::vars::OUTPUTS
            .into_iter()
            .filter(|v| !matches!(v.out(), Some(Out::InEnvelope | Out::EnvelopeFlags)))
        {
            assert!(
                output(&y, vr).is_some() != output_integer(&y, vr).is_some(),
                "{vr:?}"
            );
        }
    }
}
