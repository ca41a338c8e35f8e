//! The expected outcome of the FMI 3.0 getters and setters (`fmi3Get/SetFloat64`,
//! `fmi3GetInt32`): the real call beside the reference model's prediction, array elements and
//! `nValues` included.

use super::*;

impl World<'_> {
    /// What `vrs` read in `m` (Float64), or `None` if a read is refused (an output that
    /// overflows).
    pub(super) fn read(m: &Model, vrs: &[u32]) -> Option<Vec<f64>> {
        let model = crate_model(&m.now);
        let out = model.outputs();
        let mut values = Vec::new();
        for &vr in vrs {
            let (_, elements) = var3(vr)?;
            if vr == TIME {
                values.push(m.now.time);
            }
            for e in elements {
                let v = Vr::from_raw(e)?;
                let x = match model.get(v) {
                    Some(x) => x,
                    None => follower_model::model::output(&out, v)?,
                };
                if !x.is_finite() {
                    return None;
                }
                values.push(x);
            }
        }
        Some(values)
    }

    pub(super) fn get_float64(
        &mut self,
        c: Inst,
        vrs: &[u32],
        n_delta: isize,
        null_vr: bool,
        null_value: bool,
    ) -> Outcome {
        let c = self.comp(c);
        let total: usize = vrs.iter().map(|&v| n_values(v)).sum();
        let n = total.saturating_add_signed(n_delta);
        let mut buf = vec![f64::NAN; n.max(1)];
        let vr_ptr = if null_vr {
            std::ptr::null()
        } else {
            vrs.as_ptr()
        };
        let val_ptr = if null_value {
            std::ptr::null_mut()
        } else {
            buf.as_mut_ptr()
        };
        // SAFETY: vrs and buf hold at least vrs.len() and n elements (or are null).
        let status = unsafe { fmi3GetFloat64(c, vr_ptr, vrs.len(), val_ptr, n) };
        let mut expected = None;
        let want = match self.allowed(c, allowed::GET) {
            Err(e) => e,
            Ok(_) if null_vr && !vrs.is_empty() => ERROR,
            Ok(_) if null_value && n > 0 => ERROR,
            Ok(_)
                if vrs
                    .iter()
                    .any(|&v| var3(v).is_none_or(|(t, _)| t != VarType::Real)) =>
            {
                ERROR
            }
            Ok(_) if n != total => ERROR,
            Ok(m) => match Self::read(m, vrs) {
                Some(v) => {
                    expected = Some(v);
                    OK
                }
                None => ERROR,
            },
        };
        self.check("fmi3GetFloat64", c, status, want)?;
        if let Some(v) = expected {
            expect!(
                buf[..n] == v[..],
                "fmi3GetFloat64({vrs:?}) = {:?}, want {v:?}",
                &buf[..n]
            );
        }
        Ok(())
    }

    pub(super) fn set_float64(
        &mut self,
        c: Inst,
        vrs: &[u32],
        values: &[f64],
        n_delta: isize,
        null_value: bool,
    ) -> Outcome {
        let c = self.comp(c);
        let total: usize = vrs.iter().map(|&v| n_values(v)).sum();
        let n = total.saturating_add_signed(n_delta).min(values.len());
        let val_ptr = if null_value {
            std::ptr::null()
        } else {
            values.as_ptr()
        };
        // SAFETY: vrs and values hold vrs.len() and at least n elements (or are null).
        let status = unsafe { fmi3SetFloat64(c, vrs.as_ptr(), vrs.len(), val_ptr, n) };
        let mut store = Vec::new();
        let want = match self.allowed(c, allowed::SET) {
            Err(e) => e,
            Ok(_)
                if vrs
                    .iter()
                    .any(|&v| var3(v).is_none_or(|(t, _)| t != VarType::Real)) =>
            {
                ERROR
            }
            Ok(_) if n != total => ERROR,
            Ok(m) => {
                let mut at = 0;
                let mut ok = true;
                for &v in vrs {
                    let (_, elements) = var3(v).unwrap();
                    if v == TIME {
                        ok = false;
                        break;
                    }
                    for e in elements {
                        let var = &VARIABLES[e as usize];
                        let fixed_after_init =
                            var.causality == Causality::Parameter && m.mode == Step;
                        if var.causality == Causality::Output || fixed_after_init {
                            ok = false;
                        }
                        let null = null_value && n > 0;
                        if null || (ok && !rule_ok(var.rule, values[at])) {
                            ok = false;
                        }
                        store.push((e, values.get(at).copied().unwrap_or(0.0)));
                        at += 1;
                    }
                }
                if ok { OK } else { ERROR }
            }
        };
        self.check("fmi3SetFloat64", c, status, want)?;
        if want == OK {
            let m = self.live.get_mut(&c.addr()).unwrap();
            for (e, x) in store {
                m.now.values[e as usize] = x;
            }
        }
        Ok(())
    }

    pub(super) fn get_int32(&mut self, c: Inst, vrs: &[u32], n_delta: isize) -> Outcome {
        let c = self.comp(c);
        let total: usize = vrs.iter().map(|&v| n_values(v)).sum();
        let n = total.saturating_add_signed(n_delta);
        let mut buf = vec![-1i32; n.max(1)];
        // SAFETY: vrs and buf hold vrs.len() and at least n elements.
        let status = unsafe { fmi3GetInt32(c, vrs.as_ptr(), vrs.len(), buf.as_mut_ptr(), n) };
        let mut expected = None;
        let want = match self.allowed(c, allowed::GET) {
            Err(e) => e,
            Ok(_)
                if vrs
                    .iter()
                    .any(|&v| var3(v).is_none_or(|(t, _)| t != VarType::Integer)) =>
            {
                ERROR
            }
            Ok(_) if n != total => ERROR,
            Ok(m) => {
                // `limited` is the law's; `envelope_flags` the monitor's (not modelled here:
                // only its range is checked; tests/fmi3 checks its bits).
                let bits = crate_model(&m.now).outputs().active.bits();
                let want = |&v: &u32| (v == Vr::Limited.raw()).then_some(bits);
                expected = Some(vrs.iter().map(want).collect::<Vec<_>>());
                OK
            }
        };
        self.check("fmi3GetInt32", c, status, want)?;
        if let Some(v) = expected {
            for (got, want) in buf[..n].iter().zip(&v) {
                match want {
                    Some(w) => expect!(got == w, "fmi3GetInt32 = {:?}, want {v:?}", &buf[..n]),
                    None => expect!(
                        (0..64).contains(got),
                        "envelope_flags = {got} is not a 6-bit set"
                    ),
                }
            }
        }
        Ok(())
    }
}
