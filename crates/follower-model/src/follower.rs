//! The FormationFollower as a model of the FMI layers ([`fmi2cs::Model`], hosted by `fmi2cs`
//! for FMI 2.0 and by `fmi3cs` for FMI 3.0): the instance's
//! [`Model`] (parameters, inputs, time), the once-per-instance report of the v_min guard
//! (Remark 2), and the outputs of the law (9), (6) evaluated once per change of the inputs.

use crate::law::envelope::{self, Monitor, Verdict};
use crate::law::{self, Outputs};
use crate::model::{self, Model};
use crate::snapshot::Snapshot;
use crate::vars::{INPUTS, SCALARS, Vr};
use fmi2cs::Log;
use std::path::Path;

/// One FormationFollower instance as the FMI layer hosts it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FollowerModel {
    pub model: Model,
    /// Whether the first engagement of the v_min guard was logged (kept in the FMU state).
    pub guard_reported: bool,
    /// The envelope's monitor since initialization (kept in the FMU state).
    pub monitor: Monitor,
    /// The outputs at the current inputs and time, and the envelope's verdict there once asked
    /// for; `None` after any change of the inputs, parameters, time or monitor.
    cache: Option<(Outputs, Option<Verdict>)>,
}

impl FollowerModel {
    /// An instance with the start values `model`.
    pub fn new(model: Model) -> FollowerModel {
        FollowerModel {
            model,
            guard_reported: false,
            monitor: Monitor::new(),
            cache: None,
        }
    }

    /// The envelope's answer at the current inputs and time (`in_envelope`, `envelope_flags`,
    /// and what `fmi2DoStep` records), evaluated once per change.
    pub fn verdict(&mut self, log: &Log) -> Verdict {
        let out = self.outputs(log);
        if let Some((_, Some(v))) = self.cache {
            return v;
        }
        let m = &self.model;
        let v = self
            .monitor
            .verdict(&m.envelope, &m.params, m.time, &m.inputs, &out);
        self.cache = Some((out, Some(v)));
        v
    }

    /// The outputs at the current inputs and time, evaluated once per change. Reports the first
    /// engagement of the v_min guard (Remark 2) in category logEvents.
    pub fn outputs(&mut self, log: &Log) -> Outputs {
        if let Some((out, _)) = self.cache {
            return out;
        }
        let out = self.model.outputs();
        if out.active.v_guard && !self.guard_reported {
            self.guard_reported = true;
            log.event(&format!(
                "v_min guard engaged at t = {}: |v| = {} < v_min = {}, omega uses v_eff = {} \
                 (Remark 2; reported once per instance)",
                self.model.time,
                self.model.inputs.v.abs(),
                self.model.params.v_min,
                law::v_eff(self.model.inputs.v, self.model.params.v_min).0
            ));
        }
        self.cache = Some((out, None));
        out
    }
}

/// `vr` as a [`Vr`]; the layer passes only value references of the table.
fn vr_of(vr: u32) -> Result<Vr, String> {
    Vr::from_raw(vr).ok_or_else(|| format!("{vr} is not a value reference of this FMU"))
}

impl fmi2cs::Model for FollowerModel {
    type State = Snapshot;

    const PROVIDES_DIRECTIONAL_DERIVATIVE: bool = true;

    type Name = &'static str;

    fn guid(&self) -> String {
        crate::description::guid()
    }

    fn instantiation_token(&self) -> String {
        crate::description::instantiation_token()
    }

    fn arrays(&self) -> &[fmi2cs::Array] {
        &crate::vars::ARRAYS
    }

    fn variables(&self) -> &[fmi2cs::Variable] {
        &SCALARS
    }

    fn variable(&self, vr: u32) -> Option<&fmi2cs::Variable> {
        // The value reference is the index (checked by the table's tests).
        SCALARS.get(vr as usize)
    }

    fn instantiate(resources: &Path, log: &Log) -> Result<Self, String> {
        let start = crate::startfile::read(resources).map_err(|e| e.to_string())?;
        log.event(&format!(
            "fmi2Instantiate: resources at {} (start values read from {})",
            resources.display(),
            crate::startfile::FILE_NAME
        ));
        Ok(FollowerModel::new(start))
    }

    fn time(&self) -> f64 {
        self.model.time
    }

    fn set_start_time(&mut self, t: f64) {
        self.model.time = t;
        self.cache = None;
    }

    fn exit_initialization(&mut self, log: &Log) {
        log.event(&format!(
            "initialized at t = {} with K = {:?}",
            self.model.time, self.model.params.k
        ));
    }

    fn get_real(&mut self, vr: u32, log: &Log) -> Result<f64, String> {
        let v = vr_of(vr)?;
        let x = match self.model.get(v) {
            Some(x) => x,
            None => model::output(&self.outputs(log), v).unwrap_or(f64::NAN),
        };
        if !x.is_finite() {
            // Every stored value is finite, but the law can overflow (e.g. K and e near
            // 1e300): report it instead of handing the importer a NaN.
            return Err(format!(
                "output `{}` = {x} is not finite at the current parameters and inputs (the law \
                 overflowed)",
                v.variable().name
            ));
        }
        Ok(x)
    }

    fn check_real(&self, vr: u32, value: f64) -> Result<(), String> {
        Model::check(vr_of(vr)?, value).map_err(|e| e.to_string())
    }

    fn set_real(&mut self, vr: u32, value: f64) {
        if let Ok(v) = vr_of(vr) {
            // Checked by check_real before, cannot fail.
            let _ = self.model.set(v, value);
            self.cache = None;
        }
    }

    fn get_integer(&mut self, vr: u32, log: &Log) -> Result<i32, String> {
        let v = vr_of(vr)?;
        if v == Vr::EnvelopeFlags {
            return Ok(self.verdict(log).flags);
        }
        // Every Integer variable is an output (checked by the table's tests).
        model::output_integer(&self.outputs(log), v)
            .ok_or_else(|| format!("`{}` is not an Integer output", v.variable().name))
    }

    fn get_boolean(&mut self, vr: u32, log: &Log) -> Result<bool, String> {
        match vr_of(vr)? {
            Vr::InEnvelope => Ok(self.verdict(log).in_envelope),
            v => Err(format!("`{}` is not a Boolean output", v.variable().name)),
        }
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Log) -> Result<(), String> {
        // The commands applied over the step are those of its start: the monitor records that
        // instant and the step's size, and logs each condition's first failure once.
        let out = self.outputs(log);
        let now = self.verdict(log);
        let env = self.model.envelope;
        let new = self.monitor.commit_verdict(&env, &now, h);
        for (bit, _) in envelope::flag::ALL.iter().filter(|(b, _)| new & b != 0) {
            log.envelope(&format!(
                "left the envelope at t = {t} s: {} (first failure of this condition; \
                 envelope_flags = {})",
                envelope::reason(*bit, &env, &self.model.params, &self.model.inputs, &out, h),
                self.monitor.flags
            ));
        }
        // The law is static: a step only advances the time on which d(t) is evaluated.
        self.model.time = t + h;
        self.cache = None;
        Ok(())
    }

    fn state(&self) -> Snapshot {
        Snapshot {
            model: self.model,
            guard_reported: self.guard_reported,
            monitor: self.monitor,
        }
    }

    fn restore(&mut self, s: &Snapshot) {
        self.model = s.model;
        self.guard_reported = s.guard_reported;
        self.monitor = s.monitor;
        self.cache = None;
    }

    fn encode(s: &Snapshot) -> Vec<u8> {
        s.encode()
    }

    fn decode(&self, bytes: &[u8]) -> Result<Snapshot, String> {
        Snapshot::decode(bytes).map_err(|e| e.to_string())
    }

    fn directional_derivative(
        &mut self,
        unknown: &[u32],
        known: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), String> {
        let mut columns = Vec::with_capacity(known.len());
        for (&raw, &dv) in known.iter().zip(seed) {
            let col = Vr::from_raw(raw).and_then(|v| INPUTS.iter().position(|&i| i == v));
            columns.push((col.ok_or_else(|| format!("{raw} is not an input"))?, dv));
        }
        let jac = self.model.jacobian();
        for (i, (&raw, out)) in unknown.iter().zip(out.iter_mut()).enumerate() {
            let row = Vr::from_raw(raw)
                .and_then(|v| model::jacobian_row(&jac, v))
                .ok_or_else(|| format!("vUnknown_ref[{i}] = {raw} is not a Real output"))?;
            *out = columns.iter().map(|&(col, dv)| row[col] * dv).sum();
            if !out.is_finite() {
                return Err(format!(
                    "dvUnknown[{i}] = {} is not finite at the current parameters and inputs \
                     (the law's Jacobian overflowed)",
                    *out
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vars::VARIABLES;

    #[test]
    fn the_layer_table_is_the_variable_table() {
        assert_eq!(SCALARS.len(), VARIABLES.len());
        for (s, v) in SCALARS.iter().zip(VARIABLES) {
            assert_eq!(s.vr, v.vr.raw());
            assert_eq!(
                (s.name, s.causality, s.ty, s.unit),
                (v.name, v.causality, v.ty, v.unit)
            );
            assert_eq!(
                fmi2cs::Model::variable(&FollowerModel::default(), s.vr),
                Some(s)
            );
        }
    }
}
