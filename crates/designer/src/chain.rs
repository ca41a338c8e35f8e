//! A platoon designed as a whole (Remark 3): robot i follows robot i - 1, robot 0 tracks the
//! reference. Each robot that leads another is a follower too, so its acceleration bound for its
//! followers must cover its own leader's acceleration plus its own correction and noise response:
//!
//!   rho_1 = the spec's rho (the head's acceleration, the user's assumption);
//!   link i (robot i following i - 1): gains K_i designed at rho_i; the wheels it needs,
//!   tau_i = the torque figure of [`crate::actuators`] (||u||, the yaw servo's steps, the speed
//!   servo); then rho_(i+1) = 2 tau_i / (m r_w), the longitudinal acceleration those wheels give.
//!
//! So the wheels of robot i (tau_max = tau_i) enforce its followers' rho by construction, and
//! they deliver every command of the certified set: ||u_i|| <= rho_(i+1) (the FMU's u_max) because
//! the torque figure covers m r_w ||u|| / 2. A hard torque limit of the spec's `[body] tau_max`
//! or a cap `u_max` on every rho turns a link that needs more into a refusal naming the link.

use crate::actuators::{self, ActuatorCheck};
use crate::error::DesignError;
use crate::result::DesignResult;
use formation_spec::body::Body;
use formation_spec::spec::Spec;
use serde::Serialize;
use std::time::Instant;

/// One link of the chain: the follower `robot` of leader `robot - 1`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChainLink {
    /// Index of the follower (1..N-1); its leader is robot - 1.
    pub robot: usize,
    /// The rho its certificate assumes for its leader (m/s^2): the leader's u_max.
    pub rho: f64,
    /// The ||u|| bound it must respect for its follower (= that follower's rho); None for the
    /// tail, which leads nobody.
    pub u_max: Option<f64>,
    /// The wheel torque limit it needs (N m per wheel) and the accel_limit that gives; for a
    /// robot that leads, accel_limit = u_max (its wheels enforce its follower's rho).
    pub tau_max: f64,
    pub accel_limit: f64,
    /// The certified bound of the continuous-time loop (Theorem 2's e_p_bar, or r of Theorem 1).
    pub bound: Option<f64>,
    /// The sampled-loop bound (zero-order hold at the control period).
    pub e_p_sampled: Option<f64>,
    /// The design (gains, certificate, sampled figure, actuator check at tau_max).
    pub result: DesignResult,
}

/// A designed chain.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChainResult {
    pub robots: usize,
    /// The head's acceleration bound (the spec's rho) and the torque that enforces it.
    pub head_rho: f64,
    pub head_tau_max: f64,
    pub links: Vec<ChainLink>,
    /// rho_(N-1) / rho_1: how much the acceleration bound grows along the chain.
    pub rho_growth: f64,
    pub milliseconds: f64,
}

fn round_up(x: f64) -> f64 {
    let e = 10f64.powi(3 - x.log10().floor() as i32);
    (x * e).ceil() / e
}

fn refusal(spec: &Spec, robot: usize, rho: f64, why: String) -> DesignError {
    DesignError::Infeasible {
        reason: format!(
            "{}: chain link {robot} (robot {robot} following robot {}, rho = {rho:.6e} m/s^2): {why}",
            spec.origin,
            robot - 1
        ),
    }
}

/// The design of one link: the spec's design at its b, or over its b range the point whose
/// ||u|| bound (its follower's rho) is smallest, so that the bound grows least along the chain.
fn link_design(spec: &Spec, body: &Body) -> Result<(DesignResult, ActuatorCheck), DesignError> {
    let at = |res: DesignResult| -> Result<(DesignResult, ActuatorCheck), DesignError> {
        let c = actuators::check(spec, &res.k, body, None)?;
        Ok((res, c))
    };
    match spec.design.b() {
        Some(formation_spec::spec::BChoice::Range { from, to, points }) => {
            let sweep = crate::sweep_b(spec, from, to, points)?;
            let mut best: Option<(f64, f64)> = None; // (u bound, b)
            for p in &sweep.points {
                let Some(k) = &p.k else { continue };
                let radius = spec
                    .noise
                    .map_or([0.0; 2], |n| [n.delta_ep.sqrt(), n.delta_ev.sqrt()]);
                let h = spec.control_period.unwrap_or(f64::NAN);
                let Ok(peaks) = actuators::input_peaks(&spec.a, &spec.b, k, h, radius, spec.rho)
                else {
                    continue;
                };
                if best.is_none_or(|(u, _)| peaks.u() < u) {
                    best = Some((peaks.u(), p.b));
                }
            }
            let (_, b) = best.ok_or_else(|| DesignError::Infeasible {
                reason: "no b of the range has a sampled-loop figure".into(),
            })?;
            let mut one = spec.clone();
            if let Some(slot) = one.design.b_mut() {
                *slot = formation_spec::spec::BChoice::One(b);
            }
            at(crate::design(&one)?)
        }
        _ => at(crate::design(spec)?),
    }
}

/// The spec of one link: the chain's spec at the link's rho, the cap on every rho imposed by the
/// design itself (the input bound of Theorem 2 on its certified set) instead of only refusing a
/// link whose commands exceed it afterwards, and no body (the link's wheels are designed).
fn link_spec(spec: &Spec, rho: f64) -> Spec {
    let mut link_spec = spec.clone();
    link_spec.rho = rho;
    if let Some(u_max) = link_spec.design.input_bound_mut()
        && u_max.is_none()
    {
        *u_max = spec.u_limit;
    }
    link_spec.body = None;
    link_spec.u_limit = None;
    link_spec
}

/// The link's design with wheels left free (no tau_max), and the check that says what torque
/// they need; a failed design is the link's refusal.
fn design_free(
    spec: &Spec,
    link_spec: &Spec,
    body: &Body,
    robot: usize,
    rho: f64,
) -> Result<(DesignResult, ActuatorCheck), DesignError> {
    let free = Body {
        tau_max: None,
        ..*body
    };
    let capped = spec.design.input_bound().is_none() && spec.u_limit.is_some();
    link_design(link_spec, &free).map_err(|e| {
        let why = match (&e, spec.u_limit) {
            (DesignError::InputBound { .. }, Some(cap)) if capped => format!(
                "no design within the cap u_max = {cap} (imposed on its certified set as \
                 theorem2.u_max): {e}"
            ),
            _ => format!("no design: {e}"),
        };
        refusal(spec, robot, rho, why)
    })
}

/// The refusals of the limits the spec sets: the body's hard tau_max below the torque the link
/// needs, or the cap u_max below its follower's rho.
fn within_limits(
    spec: &Spec,
    link_spec: &Spec,
    k: &nalgebra::DMatrix<f64>,
    body: &Body,
    (robot, rho): (usize, f64),
    tau_max: f64,
    u_max: Option<f64>,
) -> Result<(), DesignError> {
    if let Some(hard) = body.tau_max.filter(|t| tau_max > *t) {
        let at_hard = actuators::check(link_spec, k, body, None)?;
        return Err(refusal(
            spec,
            robot,
            rho,
            format!(
                "its wheels need tau_max = {tau_max} N m, above the body's tau_max = {hard}: {}",
                at_hard.refusal().unwrap_or_default()
            ),
        ));
    }
    if let (Some(cap), Some(u)) = (spec.u_limit, u_max.filter(|u| Some(*u) > spec.u_limit)) {
        return Err(refusal(
            spec,
            robot,
            rho,
            format!(
                "its follower would need rho = {u:.6e} m/s^2 (the acceleration its wheels \
                 must give to deliver its commands), above the cap u_max = {cap}"
            ),
        ));
    }
    Ok(())
}

/// One link: robot `robot` following robot - 1 at `rho`; `leads` when it has a follower.
fn design_link(
    spec: &Spec,
    body: &Body,
    robot: usize,
    rho: f64,
    leads: bool,
) -> Result<ChainLink, DesignError> {
    let link_spec = link_spec(spec, rho);
    let (mut res, need) = design_free(spec, &link_spec, body, robot, rho)?;
    let k = res.k.to_dmatrix();
    let torque = need
        .verdicts
        .iter()
        .find(|v| v.limit_name == "tau_max")
        .map(|v| v.value)
        .expect("the check has a torque verdict");
    // The follower's rho is this robot's ||u|| bound, enforced by the law's u_max (never
    // active on the certified set); the wheels get the torque that delivers every command.
    let tau_max = round_up(torque);
    let u_max = leads.then(|| round_up(need.peaks.u()));
    within_limits(spec, &link_spec, &k, body, (robot, rho), tau_max, u_max)?;
    let at = Body {
        tau_max: Some(tau_max),
        ..*body
    };
    let check: ActuatorCheck = actuators::check(&link_spec, &k, &at, u_max)?;
    if let Some(why) = check.refusal() {
        return Err(refusal(spec, robot, rho, why));
    }
    res.actuators = Some(check);
    Ok(ChainLink {
        robot,
        rho,
        u_max,
        tau_max,
        accel_limit: formation_spec::body::accel_for_tau_max(tau_max, body.mass, body.wheel_radius),
        bound: res.bounds.e_p_bar.or(res.bounds.r),
        e_p_sampled: res.sampled.as_ref().map(|s| s.e_p_sampled),
        result: res,
    })
}

/// Designs the chain of `robots` robots (>= 2) from one spec with a `[body]` and a control period.
pub fn design_chain(spec: &Spec, robots: usize) -> Result<ChainResult, DesignError> {
    spec.validate()?;
    let start = Instant::now();
    let invalid = |key: &str, value: String, reason: &str| DesignError::InvalidValue {
        origin: spec.origin.clone(),
        key: key.to_string(),
        value,
        reason: reason.to_string(),
    };
    if robots < 2 {
        return Err(invalid(
            "robots",
            robots.to_string(),
            "a chain needs at least 2 robots",
        ));
    }
    let body = spec.body.ok_or_else(|| {
        invalid(
            "body",
            "(absent)".into(),
            "design-chain needs the robot's [body]",
        )
    })?;
    let tau_of =
        |accel: f64| formation_spec::body::tau_max_for_accel(accel, body.mass, body.wheel_radius);
    let mut links = Vec::with_capacity(robots - 1);
    let mut rho = spec.rho;
    for robot in 1..robots {
        let link = design_link(spec, &body, robot, rho, robot + 1 < robots)?;
        if let Some(u) = link.u_max {
            rho = u;
        }
        links.push(link);
    }
    Ok(ChainResult {
        robots,
        head_rho: spec.rho,
        head_tau_max: tau_of(spec.rho),
        rho_growth: links.last().map_or(1.0, |l| l.rho / spec.rho),
        links,
        milliseconds: start.elapsed().as_secs_f64() * 1e3,
    })
}
