//! `summary.json` (the contract for scripts: rename nothing, add freely).
//!
//! `followers[]`: `name`, `e_p_ss`, `e_v_ss`, `bound`, `holds` (the continuous-time bound of
//! Theorem 1 or 2), `sampled_bound`, `sampled_holds`, `sampled` (the sampled-loop bound at the
//! scenario's control period, its parts), `saturated_fraction`,
//! `actuators` (the pre-flight verdict: `certified`, `verdict`, `binding`, `bindings`, the
//! figures), `envelope` (`held`, `left_at`, `flags`, `reasons`, `entered`, `conditions`: the
//! certificate's envelope watched over the run);
//! `leader`: `name`, `max_accel`, `rho` (the first robot tracking the reference); `leaders[]`:
//! the same for every robot tracking the reference; `collisions[]`: `time`, `pair`, `impulse`;
//! `min_distance`; `real_time_factor`.

use crate::bound::CertifiedBound;
use crate::controller::ControllerKind;
use formation_sim::error::{SimError, output_error};
use formation_sim::plant::PlantKind;
use formation_sim::scenario::Scenario;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Which run this is: the scenario's name and file, the plant and the controller. The first
/// keys of `summary.json`, `sweep.json`, `platoon_study.json` and `gains_sweep.json`, each of
/// which flattens it first (serde_json keeps the fields in order, so the keys stay where they
/// were).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunMeta {
    pub scenario: String,
    /// The scenario file as given on the command line.
    pub file: String,
    /// The plant (`"rapier"` or `"unicycle"`).
    pub plant: PlantKind,
    /// `fmi` (the packed FMU through the fmi crate) or `law` (in process).
    pub controller: String,
}

impl RunMeta {
    /// The meta of running `sc` on `plant` (None: the scenario's own) by `controller`.
    pub fn new(sc: &Scenario, plant: Option<PlantKind>, controller: &ControllerKind) -> RunMeta {
        RunMeta {
            scenario: sc.name.clone(),
            file: sc.file.clone(),
            plant: plant.unwrap_or(sc.plant),
            controller: controller.name().to_string(),
        }
    }
}

/// The steady-state window a follower's figures are taken over.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Window {
    pub from: f64,
    pub to: f64,
    pub samples: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FollowerSummary {
    pub name: String,
    pub leader: String,
    /// max ||e_p|| over the steady window (m); null without a window.
    pub e_p_ss: Option<f64>,
    /// max ||e_v|| over the steady window (m/s).
    pub e_v_ss: Option<f64>,
    /// The certified bound on the steady-state ||e_p|| (m).
    pub bound: Option<f64>,
    /// e_p_ss < bound; null when either is missing.
    pub holds: Option<bool>,
    /// The sampled-loop bound on the steady-state ||e_p|| (m): the designer's `e_p_sampled` at
    /// the scenario's control period ([`crate::bound::SampledCertificate`]).
    pub sampled_bound: Option<f64>,
    /// e_p_ss < sampled_bound; null when either is missing.
    pub sampled_holds: Option<bool>,
    /// Fraction of control periods in which any limit engaged (wheel torque or controller).
    pub saturated_fraction: f64,
    pub steady_window: Option<Window>,
    /// Why there is no window, if there is none.
    pub steady_window_note: Option<String>,
    pub certify: CertifiedBound,
    /// The sampled-loop certificate and its parts.
    pub sampled: crate::bound::SampledCertificate,
    /// The rho this follower's certificate assumes for its leader (m/s^2).
    pub rho: f64,
    /// Largest ||e_p|| over the whole run (m), transient included.
    pub e_p_max_run: f64,
    /// The pre-flight actuator verdict ([`crate::bound::Preflight`]): whether the wheels are
    /// expected to deliver the commands, or which limit binds.
    pub actuators: Option<crate::bound::Preflight>,
    /// The certificate's envelope over the run ([`crate::envelope::EnvelopeSummary`]):
    /// `held`, `left_at`, `flags`, `reasons`, `entered` and its `conditions`.
    pub envelope: Option<crate::envelope::EnvelopeSummary>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LeaderSummary {
    pub name: String,
    /// Largest realized Cartesian acceleration over the run, from the plant's velocities
    /// (m/s^2).
    pub max_accel: f64,
    /// The rho its followers are certified for (its FMU's u_max); null without followers.
    pub rho: Option<f64>,
    /// Largest excess of ||s|| over rho allowed by the command hold and the inner loop
    /// ([`crate::metrics::accel_tolerance`]) at the step where ||s|| - rho is largest.
    pub tolerance: f64,
    /// max over steps of (||s_k|| - rho - tolerance_k) <= 0.
    pub within: Option<bool>,
}

/// The parameters the robot's FMU instance was given (docs/fmu.md's names).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FmuParams {
    #[serde(rename = "K")]
    pub k: [[f64; 4]; 2],
    pub d_x0: f64,
    pub d_xf: f64,
    pub d_y0: f64,
    pub d_yf: f64,
    pub lambda_d: f64,
    pub v_min: f64,
    pub u_max: f64,
    pub a_max: f64,
    pub omega_max: f64,
}

impl From<&formation_law::Params> for FmuParams {
    fn from(p: &formation_law::Params) -> Self {
        FmuParams {
            k: p.k,
            d_x0: p.d0[0],
            d_xf: p.df[0],
            d_y0: p.d0[1],
            d_yf: p.df[1],
            lambda_d: p.lambda_d,
            v_min: p.v_min,
            u_max: p.u_max,
            a_max: p.a_max,
            omega_max: p.omega_max,
        }
    }
}

/// Initial pose and speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Initial {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub v: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotSummary {
    pub name: String,
    pub leader: Option<String>,
    pub init: Initial,
    pub params: FmuParams,
    pub tau_max: f64,
    /// Largest longitudinal acceleration of the wheels, 2 tau_max / (m r_w).
    pub accel_limit: f64,
    /// `from-accel` (tau_max derived) or `from-torque` (accel_limit implied).
    pub limit_source: &'static str,
    pub u_max: f64,
    pub max_accel: f64,
    pub saturated_fraction: f64,
    /// Fraction of physics steps with a clipped wheel torque (rapier).
    pub wheel_saturated_fraction: f64,
    /// Fraction of control periods in which a controller limit engaged.
    pub limited_fraction: f64,
    /// Fraction of control periods with |v| < v_min.
    pub v_guard_fraction: f64,
    /// Fraction of physics steps in which the no-slip impulse hit its friction limit (rapier).
    pub slip_fraction: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CollisionSummary {
    pub time: f64,
    pub pair: [String; 2],
    pub impulse: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MinDistanceSummary {
    pub time: f64,
    pub pair: [String; 2],
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    #[serde(flatten)]
    pub meta: RunMeta,
    pub fmu: Option<String>,
    pub seed: u64,
    pub duration: f64,
    pub physics_step: f64,
    pub control_period: f64,
    pub steps: usize,
    pub followers: Vec<FollowerSummary>,
    /// The first robot that tracks the reference (kept for scripts; see `leaders`).
    pub leader: LeaderSummary,
    /// Every robot that tracks the reference, in scenario order (`leaders[0]` is `leader`).
    pub leaders: Vec<LeaderSummary>,
    pub robots: Vec<RobotSummary>,
    pub collisions: Vec<CollisionSummary>,
    /// Smallest distance between two robot footprints (m), from parry distance queries on the
    /// broad phase's pairs closer than `proximity`; null if no pair came that close (or on the
    /// unicycle plant, which has no bodies).
    pub min_distance: Option<f64>,
    pub min_distance_at: Option<MinDistanceSummary>,
    pub proximity: f64,
    /// Simulated seconds per wall-clock second of the loop (FMU calls and CSV included).
    pub real_time_factor: f64,
    pub wall_seconds: f64,
}

impl Summary {
    pub fn write(&self, path: &Path) -> Result<(), SimError> {
        let text = serde_json::to_string_pretty(self).map_err(|e| output_error(path, e))?;
        std::fs::write(path, text + "\n").map_err(|e| output_error(path, e))
    }
}
