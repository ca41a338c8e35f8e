//! The result JSON: gains, the certified bounds and the certificate that backs them.

use crate::lmi::Status;
use formation_spec::Gain;
use formation_spec::spec::Method;
use serde::Serialize;

/// What produced a result (serialised as `theorem1`, `theorem2`, `min-bound`,
/// `certify-theorem1`, `certify-theorem2`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ResultMethod {
    /// Theorem 1's design (max delta with R >= I and the gain budget).
    Theorem1,
    /// Theorem 2's design (the Omega objective).
    Theorem2,
    /// The minimum-bound design (beyond the paper).
    MinBound,
    /// Theorem 1's smallest radius for a K the user brings.
    CertifyTheorem1,
    /// Theorem 2's smallest e_p_bar for a K the user brings.
    CertifyTheorem2,
}

impl ResultMethod {
    pub fn as_str(self) -> &'static str {
        match self {
            ResultMethod::Theorem1 => "theorem1",
            ResultMethod::Theorem2 => "theorem2",
            ResultMethod::MinBound => "min-bound",
            ResultMethod::CertifyTheorem1 => "certify-theorem1",
            ResultMethod::CertifyTheorem2 => "certify-theorem2",
        }
    }
}

impl std::fmt::Display for ResultMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The certified bounds of a design or certification.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Bounds {
    /// Theorem 1's radius r of (15) (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub r: Option<f64>,
    /// Theorem 2's bound e_p_bar of (38) on the steady-state ||e_p|| (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub e_p_bar: Option<f64>,
    /// Remark 5's velocity bound (m/s), with xi (docs/paper.md), for the same R: sqrt(gamma_v c) where
    /// gamma_v = lambda_max(R_vv) (a posteriori; Remark 5's own design is a separate solve).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub e_v_bar: Option<f64>,
    /// The b at which the Theorem 2 bounds hold.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub b: Option<f64>,
    /// A-posteriori position bound of the returned R: sqrt(lambda_max(R_pp) c) (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub e_p_bar_a_posteriori: Option<f64>,
    /// A-posteriori velocity bound of the returned R: sqrt(lambda_max(R_vv) c) (m/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub e_v_bar_a_posteriori: Option<f64>,
    /// c = (b/xi) max(delta_e^T R^-1 delta_e) + rho^2 / (delta xi): the level of V(inf) of (35).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub level: Option<f64>,
    /// With `theorem2.u_max`: sup ||K e|| over the certified set {e^T R^-1 e <= c},
    /// sqrt(c lambda_max(K R K^T)) (m/s^2), at most u_max.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub u_bar: Option<f64>,
}

/// One LMI re-assembled at the returned point in f64.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LmiCheck {
    /// Which inequality, in the paper's numbering (e.g. "(29)", "R > R_l (28a)").
    pub name: String,
    /// Largest eigenvalue of the matrix that must be negative definite (`< 0` form).
    pub max_eigenvalue: f64,
    /// The margin that was imposed on it in the solve.
    pub margin: f64,
    /// A failed check is an error, never a result, so this can only say that it passed
    /// (serialised `"ok": true`, the JSON contract).
    pub ok: Passed,
}

/// A check that passed: the only value a returned result can hold, serialised as `true`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Passed;

impl Serialize for Passed {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_bool(true)
    }
}

/// The certificate of a result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Certificate {
    pub lmis: Vec<LmiCheck>,
    /// Spectral radius of the zero-order-hold discretised closed loop at `control_period`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub discrete_spectral_radius: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub control_period: Option<f64>,
    /// Every check passed (strict LMIs negative, closed loop Hurwitz, discrete radius < 1): a
    /// failed check is an error, never a returned certificate; `true` in the JSON contract.
    pub ok: Passed,
}

/// What the conic solver did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolverInfo {
    /// Solved, or AlmostSolved when any solve behind the result met only Clarabel's reduced
    /// tolerances (the result's assumptions then say so).
    pub status: Status,
    pub iterations: u32,
    pub milliseconds: f64,
    /// Number of conic solves behind this result (a sweep or a per-axis lift may take several).
    pub solves: usize,
}

/// A design or certification result (the JSON contract: rename nothing).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignResult {
    /// `theorem1`, `theorem2`, `min-bound`, or `certify-theorem1` / `certify-theorem2`.
    pub method: ResultMethod,
    /// The gain matrix K (m x n) of u = K e (9) (serialised as rows).
    #[serde(rename = "K")]
    pub k: Gain,
    #[serde(rename = "R")]
    pub r: Vec<Vec<f64>>,
    #[serde(rename = "S")]
    pub s: Vec<Vec<f64>>,
    pub delta: f64,
    pub xi: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub beta1: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub beta2: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamma1: Option<f64>,
    pub bounds: Bounds,
    /// False where the bound is not a certificate (the `per-component` noise convention).
    pub certified: bool,
    pub certificate: Certificate,
    /// Eigenvalues of A + BK as (re, im) pairs.
    pub closed_loop_eigenvalues: Vec<[f64; 2]>,
    pub solver: SolverInfo,
    /// The assumptions behind the bounds, in words (normalisation, noise convention, ...).
    pub assumptions: Vec<String>,
    /// The sampled-loop certificate at `control_period` (zero-order hold, noise sampled once a
    /// period in the box the Deltas enclose, the leader arbitrary within rho, the error between
    /// the samples included); absent without a control period or for a spec that is not two
    /// identical decoupled axes. The bounds above are of the continuous-time loop.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sampled: Option<crate::sampled::SampledBound>,
    /// The actuator check of the spec's `[body]` (a verdict per limit, [`crate::actuators`]);
    /// absent without a body. A returned result's check holds (a binding limit is a refusal).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub actuators: Option<crate::actuators::ActuatorCheck>,
}

/// One point of a b sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    pub b: f64,
    /// None where the solver found no non-trivial optimum at this b.
    pub e_p_bar: Option<f64>,
    pub e_v_bar: Option<f64>,
    #[serde(rename = "K")]
    pub k: Option<Gain>,
    /// Why this b has no result (degenerate, infeasible, ...); null where it has one.
    pub note: Option<String>,
}

/// A b sweep: every point, and the best one (e_p_bar_min of Theorem 2).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepResult {
    pub method: Method,
    pub points: Vec<SweepPoint>,
    pub e_p_bar_min: f64,
    pub b_min: f64,
    /// The full result at the best b.
    pub best: DesignResult,
    pub certified: bool,
    pub milliseconds: f64,
}
