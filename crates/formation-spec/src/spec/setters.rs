//! The typed setters of the sweeps: one key of a valid spec changed and re-validated exactly as
//! parsing the edited file would (the same checks, the same `file: key = value: reason` errors),
//! so a grid over alpha, b or s_max needs no edit of the TOML by key path.

use super::parse::{Checker, optional, parse_eps0};
use super::{BChoice, MethodSpec, Spec};
use crate::error::SpecError;
use crate::ranges;

impl Spec {
    /// The spec with alpha of (14) and (29) = `alpha` (key `alpha`), eps0 re-checked against the
    /// new alpha (eps0 < min(alpha, 2 lambda), so that xi of (16) is > 0).
    pub fn with_alpha(&self, alpha: f64) -> Result<Spec, SpecError> {
        let c = Checker::new(&self.origin);
        let alpha = c.in_range("alpha", alpha, &ranges::ALPHA)?;
        parse_eps0(&c, self.eps0, alpha, self.lambda)?;
        let mut spec = self.clone();
        spec.problem.alpha = alpha;
        Ok(spec)
    }

    /// The spec with Theorem 2's b of (29) fixed at `b` (key `theorem2.b`, in place of a b range):
    /// methods `theorem2` and `min-bound` only; for Theorem 1 an error naming `method`.
    pub fn with_b(&self, b: f64) -> Result<Spec, SpecError> {
        let c = Checker::new(&self.origin);
        let mut spec = self.clone();
        let Some(slot) = spec.design.b_mut() else {
            return Err(
                self.wrong_method("a b grid needs Theorem 2's b: method theorem2 or min-bound")
            );
        };
        *slot = BChoice::One(c.in_range("theorem2.b", b, &ranges::B)?);
        Ok(spec)
    }

    /// The spec with the gain budget ||S||_2 <= `s_max` (key `theorem1.s_max` or
    /// `min_bound.s_max`): methods `theorem1` and `min-bound` only; for Theorem 2 an error naming
    /// `method`.
    pub fn with_s_max(&self, s_max: f64) -> Result<Spec, SpecError> {
        let c = Checker::new(&self.origin);
        let mut spec = self.clone();
        match &mut spec.design {
            MethodSpec::Theorem1(o) => {
                o.s_max = optional(&c, "theorem1.s_max", Some(s_max), &ranges::S_MAX)?;
            }
            MethodSpec::MinBound(o) => {
                o.s_max = optional(&c, "min_bound.s_max", Some(s_max), &ranges::S_MAX)?;
            }
            MethodSpec::Theorem2(_) => {
                return Err(self.wrong_method(
                    "an s_max grid needs a gain budget: method theorem1 or min-bound",
                ));
            }
        }
        Ok(spec)
    }

    /// The spec with the control period `h` (key `control_period`) when it names none (a
    /// scenario's period for the zero-order-hold check); a spec that names one is kept as is.
    pub fn with_control_period_default(&self, h: f64) -> Result<Spec, SpecError> {
        let mut spec = self.clone();
        if spec.control_period.is_none() {
            let c = Checker::new(&self.origin);
            spec.problem.control_period =
                optional(&c, "control_period", Some(h), &ranges::CONTROL_PERIOD)?;
        }
        Ok(spec)
    }

    /// The refusal of a setter the spec's method has no key for: names `method` and its value.
    fn wrong_method(&self, why: &str) -> SpecError {
        Checker::new(&self.origin).err("method", format!("\"{}\"", self.method().as_str()), why)
    }
}
