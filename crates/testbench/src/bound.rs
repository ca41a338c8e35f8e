//! The certified bound of a follower: the designer's certify mode for its gains K and the
//! scenario's assumptions (its `[certify]` spec), Theorem 1's r of (15) or Theorem 2's e_p_bar
//! of (38).

use formation_spec::Method;
use nalgebra::DMatrix;
use serde::Serialize;

/// What the designer certified for one follower.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CertifiedBound {
    /// The bound on the steady-state ||e_p|| (m): r (which bounds ||e|| >= ||e_p||) or e_p_bar.
    pub bound: Option<f64>,
    /// `theorem1-r` or `theorem2-e_p_bar`.
    pub kind: &'static str,
    /// Remark 5's velocity bound when the designer gives one (m/s).
    pub e_v_bound: Option<f64>,
    /// The designer's own verdict on its certificate (LMIs re-checked, discrete loop stable).
    pub certificate_ok: Option<bool>,
    /// False when the designer says the bound is not a certificate (per-component convention).
    pub certified: Option<bool>,
    /// The control period the designer's sampled-loop check used (s), and the spectral radius
    /// of the zero-order-hold closed loop there (< 1: the FMU's sampling keeps it stable).
    pub control_period: Option<f64>,
    pub discrete_spectral_radius: Option<f64>,
    /// Which b Theorem 2's certification used, as the designer says it (`b used: 20, the
    /// spec's fixed b (theorem2.b)` or the best of a b range): `designer certify` of the same
    /// gains under a spec with a b range may report another bound. Null for Theorem 1.
    pub b_used: Option<String>,
    /// Why there is no bound, if there is none.
    pub error: Option<String>,
}

/// The certified bound of every follower of a scenario, computed once when the scenario is
/// prepared (one LMI solve per follower, not one per run: a 10,000-seed sweep solves it twice,
/// not 20,000 times) and handed to its runs through [`crate::RunOptions::certificates`].
/// Each entry keeps the (spec, K) it certified: a run looks its follower up by both, so a
/// certificate is never applied to other gains or another spec.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Certificates {
    per_robot: Vec<Option<Certified>>,
}

/// One follower's certificate with what it was made for.
#[derive(Debug, Clone, PartialEq)]
struct Certified {
    spec: formation_spec::Spec,
    k: [[f64; 4]; 2],
    bound: CertifiedBound,
    sampled: SampledCertificate,
    preflight: Preflight,
}

/// The sampled-loop certificate of one follower (issue 10 part 1): the designer's
/// `designer::sampled` figure, a proven bound on sup_t ||e_p(t)|| in the steady state of the loop
/// the FMU closes (zero-order hold at the scenario's control period h, the noise sampled once a
/// period anywhere in the box the spec's Deltas enclose, ||s^l|| <= rho at every instant, between
/// the samples included) while nothing saturates. The continuous-time bound of Theorems 1 and 2
/// ([`CertifiedBound`]) does not cover the sampling; this one does.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampledCertificate {
    /// `e_p_sampled` (m); null when the designer gives none (see `error`).
    pub bound: Option<f64>,
    /// The designer's figure and its parts (noise, leader, inter-sample peak, tail).
    pub figure: Option<designer::sampled::SampledBound>,
    /// Why there is no figure, if there is none.
    pub error: Option<String>,
}

/// The sampled-loop certificate of gain `k` under `spec` at control period `h` (the scenario's,
/// whatever the spec names), over the noise box the spec's Deltas enclose and its rho.
pub fn sampled(spec: &formation_spec::Spec, k: &[[f64; 4]; 2], h: f64) -> SampledCertificate {
    let km = DMatrix::from_fn(2, 4, |i, j| k[i][j]);
    let bx = spec.noise_box();
    let outcome = std::panic::catch_unwind(|| {
        designer::sampled::sampled_bound(&spec.a, &spec.b, &km, h, &bx, spec.rho)
    });
    let error = |e: String| SampledCertificate {
        bound: None,
        figure: None,
        error: Some(e),
    };
    match outcome {
        Ok(Ok(s)) => SampledCertificate {
            bound: Some(s.e_p_sampled),
            figure: Some(s),
            error: None,
        },
        Ok(Err(e)) => error(format!("the sampled-loop bound at h = {h} s: {e}")),
        Err(_) => error(format!(
            "the sampled-loop bound at h = {h} s failed (a panic in the designer)"
        )),
    }
}

/// The pre-flight actuator verdict of one follower (issue 10 part 2): the designer's actuator
/// check (`designer::actuators::check`) of its gains K under its certify spec at the scenario's
/// control period h, for its body and the ||u|| bound its own followers assume. Whether the
/// commands stay inside what the wheels deliver everywhere on the certified set with the worst
/// admissible noise; when not, the bound is not expected to hold on the robot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Preflight {
    /// Every actuator limit holds (false also when the check could not be made).
    pub certified: bool,
    /// One line of at most [`crate::verdict::MAX_LEN`] characters: `certified`, or every
    /// binding limit with value and limit and every remedy ([`crate::verdict::line`]).
    pub verdict: String,
    /// The first binding limit's name (`u_max`, `a_max`, `omega_max`, `delta_omega`,
    /// `tau_max`).
    pub binding: Option<&'static str>,
    /// Every binding limit's name, in the check's order.
    pub bindings: Vec<&'static str>,
    /// The ||u|| limit checked (its followers' rho); null when it leads none.
    pub u_limit: Option<f64>,
    /// The designer's figures; null when the check failed (see `verdict`).
    pub check: Option<designer::actuators::ActuatorCheck>,
}

/// The [`Preflight`] of robot `i` of `sc` (None: it is no follower with a certify spec).
pub fn preflight(sc: &formation_sim::scenario::Scenario, i: usize) -> Option<Preflight> {
    let r = &sc.robots[i];
    r.leader?;
    let mut spec = r.certify.clone()?;
    // The loop the FMU closes is sampled at the scenario's h, whatever the spec names.
    spec.control_period = Some(sc.control_period);
    // The rho its followers are certified for: the smallest, as its FMU's u_max defaults to.
    let u_limit = sc.followers_rho(i);
    // The robot's one body: its `tau_max` the resolved limit's, `speed_min` defaulted to v_min.
    let body = r.body;
    let km = DMatrix::from_fn(2, 4, |a, c| r.params.k[a][c]);
    let outcome =
        std::panic::catch_unwind(|| designer::actuators::check(&spec, &km, &body, u_limit));
    Some(match outcome {
        Ok(Ok(check)) => Preflight {
            certified: check.holds,
            verdict: crate::verdict::line(&check),
            binding: check.binding().map(|v| v.limit_name),
            bindings: check
                .verdicts
                .iter()
                .filter(|v| !v.holds)
                .map(|v| v.limit_name)
                .collect(),
            u_limit,
            check: Some(check),
        },
        Ok(Err(e)) => Preflight {
            certified: false,
            verdict: format!("not checked: the actuator check failed: {e}"),
            binding: None,
            bindings: Vec::new(),
            u_limit,
            check: None,
        },
        Err(_) => Preflight {
            certified: false,
            verdict: "not checked: the actuator check failed (a panic in the designer)".into(),
            binding: None,
            bindings: Vec::new(),
            u_limit,
            check: None,
        },
    })
}

impl Certificates {
    /// Certifies every follower of `sc` that has a certify spec.
    /// Followers with the same spec and K share one solve (a platoon of 1000 solves once); the
    /// pre-flight check is per robot (it depends on the body and the robot's own followers).
    pub fn of(sc: &formation_sim::scenario::Scenario) -> Certificates {
        let mut per_robot: Vec<Option<Certified>> = Vec::with_capacity(sc.robots.len());
        for (i, r) in sc.robots.iter().enumerate() {
            let entry = r
                .certify
                .as_ref()
                .filter(|_| r.leader.is_some())
                .and_then(|spec| {
                    let k = r.params.k;
                    let same = per_robot
                        .iter()
                        .flatten()
                        .find(|c| c.spec == *spec && c.k == k);
                    let (bound, sampled) = match same {
                        Some(c) => (c.bound.clone(), c.sampled.clone()),
                        None => (certify(spec, &k), sampled(spec, &k, sc.control_period)),
                    };
                    Some(Certified {
                        spec: spec.clone(),
                        k,
                        bound,
                        sampled,
                        preflight: preflight(sc, i)?,
                    })
                });
            per_robot.push(entry);
        }
        Certificates { per_robot }
    }

    /// Robot `i`'s entry if it was made for this `spec` and `k` (else the caller computes anew).
    fn made_for(
        &self,
        i: usize,
        spec: &formation_spec::Spec,
        k: &[[f64; 4]; 2],
    ) -> Option<&Certified> {
        self.per_robot
            .get(i)?
            .as_ref()
            .filter(|c| c.spec == *spec && c.k == *k)
    }

    /// Robot `i`'s certificate if it was made for this `spec` and `k`.
    pub fn get(
        &self,
        i: usize,
        spec: &formation_spec::Spec,
        k: &[[f64; 4]; 2],
    ) -> Option<&CertifiedBound> {
        self.made_for(i, spec, k).map(|c| &c.bound)
    }

    /// Robot `i`'s sampled-loop certificate if it was made for this `spec` and `k`.
    pub fn sampled(
        &self,
        i: usize,
        spec: &formation_spec::Spec,
        k: &[[f64; 4]; 2],
    ) -> Option<&SampledCertificate> {
        self.made_for(i, spec, k).map(|c| &c.sampled)
    }

    /// Robot `i`'s pre-flight verdict if it was made for this `spec` and `k`.
    pub fn preflight(
        &self,
        i: usize,
        spec: &formation_spec::Spec,
        k: &[[f64; 4]; 2],
    ) -> Option<&Preflight> {
        self.made_for(i, spec, k).map(|c| &c.preflight)
    }

    /// Robot `i`'s certificate: the prepared one, else certified now (a run without a
    /// prepared scenario, or with one prepared for other gains).
    pub fn get_or_certify(
        &self,
        i: usize,
        spec: &formation_spec::Spec,
        k: &[[f64; 4]; 2],
    ) -> CertifiedBound {
        self.get(i, spec, k)
            .cloned()
            .unwrap_or_else(|| certify(spec, k))
    }
}

/// Robot `i`'s sampled-loop certificate at control period `h`: the prepared one (made at the
/// scenario's h), else computed now.
pub fn sampled_or_compute(
    certs: Option<&Certificates>,
    i: usize,
    spec: &formation_spec::Spec,
    k: &[[f64; 4]; 2],
    h: f64,
) -> SampledCertificate {
    certs
        .and_then(|c| c.sampled(i, spec, k))
        .filter(|s| s.figure.as_ref().is_none_or(|f| f.control_period == h))
        .cloned()
        .unwrap_or_else(|| sampled(spec, k, h))
}

/// Runs the designer's certify mode for gain `k` under `spec`.
pub fn certify(spec: &formation_spec::Spec, k: &[[f64; 4]; 2]) -> CertifiedBound {
    let kind = match spec.method() {
        Method::Theorem1 => "theorem1-r",
        Method::Theorem2 | Method::MinBound => "theorem2-e_p_bar",
    };
    let km = DMatrix::from_fn(2, 4, |i, j| k[i][j]);
    // The designer reports errors as values; a panic there must not take the run down with it.
    let outcome = std::panic::catch_unwind(|| designer::certify(spec, &km));
    let empty = |error: String| CertifiedBound {
        bound: None,
        kind,
        e_v_bound: None,
        certificate_ok: None,
        certified: None,
        control_period: spec.control_period,
        discrete_spectral_radius: None,
        b_used: None,
        error: Some(error),
    };
    match outcome {
        Err(p) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "panic".into());
            empty(format!("the designer's certify failed (a panic: {msg})"))
        }
        Ok(Err(e)) => empty(format!("the designer's certify: {e}")),
        Ok(Ok(r)) => {
            let bound = match spec.method() {
                Method::Theorem1 => r.bounds.r,
                Method::Theorem2 | Method::MinBound => r.bounds.e_p_bar,
            };
            CertifiedBound {
                bound,
                kind,
                e_v_bound: r.bounds.e_v_bar,
                // A returned certificate passed every check (designer::Passed); the key stays
                // for the summary's contract: true when certified, null when not.
                certificate_ok: Some(true),
                certified: Some(r.certified),
                control_period: r.certificate.control_period,
                discrete_spectral_radius: r.certificate.discrete_spectral_radius,
                b_used: r
                    .assumptions
                    .iter()
                    .find(|a| a.starts_with(designer::B_USED))
                    .cloned(),
                error: if bound.is_none() {
                    Some(format!("the designer's result has no {kind}"))
                } else {
                    None
                },
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_prepared_certificate_is_used_only_for_its_own_spec_and_gains() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/example2.toml");
        let sc = formation_sim::scenario::Scenario::from_file(&path).unwrap();
        let certs = Certificates::of(&sc);
        let (i, r) = (1, &sc.robots[1]);
        let spec = r
            .certify
            .as_ref()
            .expect("example2's followers have a spec");
        let b = certs.get(i, spec, &r.params.k).expect("prepared");
        // Exactly what a run that certifies itself gets (the same solve, deterministic).
        assert_eq!(*b, certify(spec, &r.params.k));
        assert!(b.bound.is_some_and(|x| x > 0.0), "{b:?}");
        let mut k = r.params.k;
        k[0][0] *= 1.5;
        assert!(
            certs.get(i, spec, &k).is_none(),
            "other gains are certified anew"
        );
        assert!(
            certs.get(0, spec, &r.params.k).is_none(),
            "the leader has none"
        );
        assert_ne!(certs.get_or_certify(i, spec, &k), *b);
    }
}
