//! The robots: each one's leader, initial state, body, gains K of (9) (inline or a gains file),
//! noise and FMU parameters.

use super::Checker;
use super::InitialState;
use super::Robot;
use super::body::robot_body;
use super::certify::certify_noise_source;
use super::certify::certify_specs;
use super::certify::check_noise_certified;
use super::certify::followers_rho;
use super::certify::leader_u_max;
use super::graph::leader_indices;
use super::ranges::MAX_ANGLE;
use super::ranges::MAX_RATE;
use super::ranges::PhysicalRange;
use super::raw::RawRobot;
use super::raw::RawScenario;
use super::tagged::noise_model;
use crate::error::SimError;
use crate::noise::ChannelNoise;
use std::path::Path;

/// The robots of a scenario: the TOML validated ([`leader_indices`], [`robot_gain`], the
/// formation offsets, [`robot_noise`]), the certificate policy ([`certify_specs`],
/// `check_noise_certified`) and the physics policy ([`leader_u_max`]: u_max from the followers'
/// rho; [`robot_body`]: tau_max from accel_limit, a_max, the servo check).
pub(super) fn robots(
    c: &Checker,
    raw: &RawScenario,
    control_period: f64,
    dir: &Path,
) -> Result<Vec<Robot>, SimError> {
    let leaders = leader_indices(c, raw)?;
    // Certify specs first: a leader's u_max is the rho its followers assume.
    let certify = certify_specs(c, raw, &leaders, control_period)?;
    let mut out = Vec::with_capacity(leaders.len());
    let mut stems = output_guard::Slugs::new();
    for (i, r) in raw.robots.iter().enumerate() {
        let key = |k: &str| format!("robots[{i}].{k}");
        let init = InitialState {
            x: c.position(&key("x"), r.x)?,
            y: c.position(&key("y"), r.y)?,
            theta: c.within(&key("theta"), r.theta, -MAX_ANGLE, MAX_ANGLE, "rad")?,
            v: c.speed(&key("v"), r.v)?,
        };
        let k = robot_gain(c, i, r, dir)?;
        let d0 = c.position_pair(&key("d0"), r.d0.unwrap_or([0.0, 0.0]))?;
        let df = c.position_pair(&key("df"), r.df.unwrap_or(d0))?;
        let lambda_d = c.positive(&key("lambda_d"), r.lambda_d.unwrap_or(1.0))?;
        if lambda_d > MAX_RATE {
            return Err(c.err(
                &key("lambda_d"),
                lambda_d,
                &format!("must be <= {MAX_RATE} 1/s"),
            ));
        }
        if leaders[i].is_none() && (r.d0.is_some() || r.df.is_some()) {
            return Err(c.err(
                &key("d0"),
                "(given)",
                "this robot has no `leader`, so it tracks the reference, with d = 0: give \
                 `leader = \"...\"` for a follower, or drop d0 and df",
            ));
        }
        let followers_rho = followers_rho(i, &leaders, &certify);
        let u_max = leader_u_max(c, raw, i, followers_rho, &certify)?;
        let (body, torque) = robot_body(c, raw, i, u_max, followers_rho.is_some())?;
        let noise = robot_noise(c, i, r)?;
        if let Some(spec) = &certify[i] {
            check_noise_certified(c, i, spec, &noise, &certify_noise_source(i, raw, r))?;
        }
        out.push(Robot {
            name: r.name.clone(),
            file_stem: stems.unique(&r.name),
            leader: leaders[i],
            init,
            params: formation_law::Params {
                k,
                d0,
                df,
                lambda_d,
                v_min: body.v_min,
                u_max,
                a_max: torque.accel_limit,
                omega_max: body.omega_max,
            },
            body,
            torque,
            noise,
            certify: certify[i].clone(),
        });
    }
    Ok(out)
}

/// Robot `i`'s K: inline `K` or a designer `gains` file, exactly one of them.
pub(super) fn robot_gain(
    c: &Checker,
    i: usize,
    r: &RawRobot,
    dir: &Path,
) -> Result<[[f64; 4]; 2], SimError> {
    let key = |k: &str| format!("robots[{i}].{k}");
    match (&r.k, &r.gains) {
        (Some(k), None) => c.follower_gain(&key("K"), k),
        (None, Some(path)) => gains_file(c, &key("gains"), &dir.join(path), path),
        (Some(_), Some(_)) => Err(c.err(
            &key("gains"),
            format!("\"{}\"", r.gains.as_deref().unwrap_or_default()),
            "give either K or gains (a designer gains.json), not both",
        )),
        (None, None) => Err(c.err(
            &key("K"),
            "(absent)",
            "every robot needs its gains: K = [[...], [...]] or gains = \"gains.json\"",
        )),
    }
}

/// Robot `i`'s noise: a model per channel, none where not given.
pub(super) fn robot_noise(c: &Checker, i: usize, r: &RawRobot) -> Result<ChannelNoise, SimError> {
    Ok(match &r.noise {
        None => ChannelNoise::default(),
        Some(n) => ChannelNoise {
            pos: noise_model(c, &format!("robots[{i}].noise.pos"), n.pos.as_ref())?,
            vel: noise_model(c, &format!("robots[{i}].noise.vel"), n.vel.as_ref())?,
        },
    })
}

/// K from a designer result file: its top-level `K` (rows of u = K e), read by the designer's
/// one reader (`formation_spec::gains::read_gains`) and checked 2 x 4 here.
pub(super) fn gains_file(
    c: &Checker,
    key: &str,
    path: &Path,
    given: &str,
) -> Result<[[f64; 4]; 2], SimError> {
    let k = formation_spec::gains::read_gains(path)
        .map_err(|e| c.err(key, format!("\"{given}\""), &e.to_string()))?;
    c.follower_gain(&format!("{key} ({given}).K"), &k.rows())
}
