//! The expected outcome of `fmi3GetDirectionalDerivative` and `fmi3GetAdjointDerivative`: the
//! argument checks, and the values against the law's Jacobian.

use super::*;

impl World<'_> {
    pub(super) fn derivative(
        &mut self,
        c: Inst,
        adjoint: bool,
        unknowns: &[u32],
        knowns: &[u32],
        n_seed_delta: isize,
    ) -> Outcome {
        let c = self.comp(c);
        let is = |vr: u32, causality: Causality| {
            vr != TIME
                && var3(vr).is_some()
                && VARIABLES
                    .get(vr as usize)
                    .is_some_and(|v| v.causality == causality && v.ty == VarType::Real)
        };
        let (n_seed, n_sens) = if adjoint {
            (unknowns.len(), knowns.len())
        } else {
            (knowns.len(), unknowns.len())
        };
        let n_seed_given = n_seed.saturating_add_signed(n_seed_delta);
        let seed = vec![0.5; n_seed_given.max(1)];
        let mut sens = vec![f64::NAN; n_sens.max(1)];
        let f = if adjoint {
            fmi3GetAdjointDerivative
        } else {
            fmi3GetDirectionalDerivative
        };
        // SAFETY: every array holds at least its stated number of elements.
        let status = unsafe {
            f(
                c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                n_seed_given,
                sens.as_mut_ptr(),
                n_sens,
            )
        };
        let want = match self.allowed(c, allowed::DERIVATIVES) {
            Err(e) => e,
            Ok(_) if !knowns.iter().all(|&k| is(k, Causality::Input)) => ERROR,
            Ok(_) if !unknowns.iter().all(|&u| is(u, Causality::Output)) => ERROR,
            Ok(_) if n_seed_given != n_seed => ERROR,
            // The sums the FMU forms from the law's Jacobian, finite or refused.
            Ok(m) => {
                let jac = crate_model(&m.now).jacobian();
                let col = |k: u32| {
                    follower_model::vars::INPUTS
                        .iter()
                        .position(|i| i.raw() == k)
                        .unwrap()
                };
                let row = |u: u32| {
                    *follower_model::model::jacobian_row(&jac, Vr::from_raw(u).unwrap()).unwrap()
                };
                let finite = if adjoint {
                    knowns.iter().all(|&k| {
                        let column: Vec<f64> =
                            unknowns.iter().map(|&u| row(u)[col(k)] * 1.0).collect();
                        column.iter().all(|x| x.is_finite())
                            && column.iter().map(|d| d * 0.5).sum::<f64>().is_finite()
                    })
                } else {
                    unknowns.iter().all(|&u| {
                        knowns
                            .iter()
                            .map(|&k| row(u)[col(k)] * 0.5)
                            .sum::<f64>()
                            .is_finite()
                    })
                };
                if finite { OK } else { ERROR }
            }
        };
        let name = if adjoint {
            "fmi3GetAdjointDerivative"
        } else {
            "fmi3GetDirectionalDerivative"
        };
        self.check(name, c, status, want)
    }
}
