//! The certificate policy: which design spec certifies each follower (the scenario's or a robot's
//! `certify`, a table or the path of a `*.design.toml`), the rho each leader must respect
//! (Assumption 2), and the check that the spec's noise bounds cover the scenario's delta_e (25).

use super::Checker;
use super::ranges::PhysicalRange;
use super::raw::RawRobot;
use super::raw::RawScenario;
use crate::error::SimError;
use crate::noise::ChannelNoise;
use std::path::Path;

/// A design spec a `certify` names by path: the path as written and the file's text.
pub(super) struct SpecFile {
    pub(super) given: String,
    pub(super) text: String,
}

/// Every `certify` that is a path (the scenario's, then each robot's) read into its table, so
/// that the certificate policy sees tables only. A path is relative to the scenario; the file is
/// a design spec ([`formation_spec::input::read_input`]: a regular file of bounded size) whose
/// `control_period`, when it names one, must be the scenario's (the certificate holds at one
/// period). A value that is neither a table nor a string is refused.
pub(super) fn resolve_certify(
    c: &Checker,
    raw: &mut RawScenario,
    control_period: f64,
    dir: &Path,
) -> Result<Vec<SpecFile>, SimError> {
    let mut files = Vec::new();
    let mut one = |key: &str, given: Option<toml::Value>| -> Result<_, SimError> {
        let Some(given) = given else {
            return Ok((None, None));
        };
        let path = match given {
            toml::Value::Table(t) => return Ok((Some(t), None)),
            toml::Value::String(path) => path,
            other => {
                return Err(c.err(
                    key,
                    other,
                    "must be a table of designer keys or the path of a *.design.toml",
                ));
            }
        };
        let file = dir.join(&path);
        let shown = format!("\"{path}\"");
        let text = formation_spec::input::read_input(&file, "design spec")
            .map_err(|e| c.err(key, &shown, &e.to_string()))?;
        let table: toml::Table = text
            .parse()
            .map_err(|e| SimError::parse(file.display().to_string(), "", e))?;
        let spec_period = table.get("control_period").and_then(|v| match v {
            toml::Value::Float(x) => Some(*x),
            toml::Value::Integer(n) => Some(*n as f64),
            _ => None,
        });
        if let Some(h) = spec_period
            && (h - control_period).abs() > 1e-9 * control_period
        {
            return Err(c.err(
                key,
                &shown,
                &format!(
                    "the spec's control_period = {h} s differs from the scenario's \
                     control_period = {control_period} s: the certificate holds at the spec's \
                     period only, so run at it (or design for this one)"
                ),
            ));
        }
        files.push(SpecFile { given: path, text });
        Ok((Some(table), Some(file.display().to_string())))
    };
    (raw.certify, raw.certify_file) = one("certify", raw.certify_given.take())?;
    for (i, r) in raw.robots.iter_mut().enumerate() {
        (r.certify, r.certify_file) = one(&format!("robots[{i}].certify"), r.certify_given.take())?;
    }
    Ok(files)
}

/// The certificate policy: every follower's certify spec (its own table over the scenario's,
/// [`certify_spec`]); a robot that tracks the reference has none and may not give one.
pub(super) fn certify_specs(
    c: &Checker,
    raw: &RawScenario,
    leaders: &[Option<usize>],
    control_period: f64,
) -> Result<Vec<Option<formation_spec::Spec>>, SimError> {
    let mut certify = Vec::with_capacity(leaders.len());
    for (i, r) in raw.robots.iter().enumerate() {
        certify.push(match leaders[i] {
            None => {
                if r.certify.is_some() {
                    return Err(c.err(
                        &format!("robots[{i}].certify"),
                        "(given)",
                        "only followers have a certified bound; this robot has no `leader`, \
                         so it tracks the reference",
                    ));
                }
                None
            }
            Some(_) => Some(certify_spec(c, i, raw, r, control_period)?),
        });
    }
    Ok(certify)
}

/// The smallest rho assumed by the followers of robot `i` and which follower assumes it (the
/// first of equals): its u_max (docs/fmu.md, u_max).
pub(super) fn followers_rho(
    i: usize,
    leaders: &[Option<usize>],
    certify: &[Option<formation_spec::Spec>],
) -> Option<(usize, f64)> {
    leaders
        .iter()
        .enumerate()
        .filter(|(_, l)| **l == Some(i))
        .filter_map(|(j, _)| certify[j].as_ref().map(|s| (j, s.rho)))
        .fold(None, |acc: Option<(usize, f64)>, (j, rho)| match acc {
            Some((_, best)) if best <= rho => acc,
            _ => Some((j, rho)),
        })
}

/// The physics policy for robot `i`'s u_max: the rho of its followers (the smallest), a given
/// u_max no larger than it (designer's `covers_leader_input`), or the law's default without
/// followers.
pub(super) fn leader_u_max(
    c: &Checker,
    raw: &RawScenario,
    i: usize,
    followers_rho: Option<(usize, f64)>,
    certify: &[Option<formation_spec::Spec>],
) -> Result<f64, SimError> {
    let key = format!("robots[{i}].u_max");
    Ok(match (raw.robots[i].u_max, followers_rho) {
        (Some(u), Some((j, rho))) => {
            let u = c.accel(&key, u)?;
            if !certify[j]
                .as_ref()
                .is_some_and(|spec| spec.covers_leader_input(u))
            {
                return Err(c.err(
                    &key,
                    u,
                    &format!(
                        "exceeds the rho = {rho} that follower \"{}\" is certified for",
                        raw.robots[j].name
                    ),
                ));
            }
            u
        }
        (Some(u), None) => c.accel(&key, u)?,
        // The leader's u_max (and, without a body limit, its wheels) come from this rho.
        (None, Some((j, rho))) => c.accel(&rho_key(raw, j), rho)?,
        (None, None) => formation_law::Params::default().u_max,
    })
}

/// The key a follower's rho is read from: its own `certify.rho`, else the scenario's.
pub(super) fn rho_key(raw: &RawScenario, j: usize) -> String {
    match &raw.robots[j].certify {
        Some(t) if t.contains_key("rho") => format!("robots[{j}].certify.rho"),
        _ => "certify.rho".into(),
    }
}

/// The follower's design spec: the scenario's `[certify]` with the robot's `certify` keys over
/// it, and the scenario's control period when the spec names none (the ZOH check).
pub(super) fn certify_spec(
    c: &Checker,
    i: usize,
    raw: &RawScenario,
    r: &RawRobot,
    control_period: f64,
) -> Result<formation_spec::Spec, SimError> {
    // A robot's own spec file is its whole spec; its keys go over the scenario's otherwise.
    let own_file = r.certify_file.is_some();
    let mut table = match &r.certify {
        Some(own) if own_file => own.clone(),
        _ => raw.certify.clone().ok_or_else(|| {
            c.err(
                "certify",
                "(absent)",
                &format!(
                    "follower \"{}\" needs the designer keys of its bound (a [certify] table, \
                     or certify = \"its.design.toml\")",
                    r.name
                ),
            )
        })?,
    };
    if let (Some(over), false) = (&r.certify, own_file) {
        for (k, v) in over {
            table.insert(k.clone(), v.clone());
        }
    }
    if !table.contains_key("control_period") {
        table.insert("control_period".into(), toml::Value::Float(control_period));
    }
    // The merged table is validated as it is (no round trip through text).
    let origin = match (&r.certify_file, &raw.certify_file) {
        (Some(f), _) => format!(
            "{f} (certify of robots[{i}] (\"{}\") in {})",
            r.name,
            c.origin()
        ),
        (None, Some(f)) => format!(
            "{f} ([certify] of {}, for robots[{i}] (\"{}\"))",
            c.origin(),
            r.name
        ),
        (None, None) => format!("{} [certify] of robots[{i}] (\"{}\")", c.origin(), r.name),
    };
    formation_spec::Spec::from_table(&table, &origin).map_err(|e| SimError::Invalid {
        file: c.origin().to_string(),
        key: if r.certify.is_some() {
            format!("robots[{i}].certify")
        } else {
            "certify".into()
        },
        value: "(table)".into(),
        reason: e.to_string(),
    })
}

/// Where a follower's certify spec took its noise bounds from: `robots[i].certify.noise` when
/// the robot's own table gives them, else the scenario's `certify.noise` (None: neither).
pub(super) struct DeltaSource {
    pub(super) key: String,
    pub(super) table: Option<toml::Table>,
}

pub(super) fn certify_noise_source(i: usize, raw: &RawScenario, r: &RawRobot) -> DeltaSource {
    let noise = |t: &toml::Table| t.get("noise").and_then(toml::Value::as_table).cloned();
    match r.certify.as_ref().and_then(noise) {
        Some(t) => DeltaSource {
            key: format!("robots[{i}].certify.noise"),
            table: Some(t),
        },
        None => DeltaSource {
            key: "certify.noise".into(),
            table: raw.certify.as_ref().and_then(noise),
        },
    }
}

impl DeltaSource {
    /// ` (from certify.noise.pos_bound = 0)`: the key the channel's Delta was made from.
    fn of(&self, channel: &str) -> String {
        let Some(t) = &self.table else {
            return String::new();
        };
        let keys = match channel {
            "pos" => ["pos_bound", "delta_ep"],
            _ => ["vel_bound", "delta_ev"],
        };
        keys.iter()
            .find_map(|k| t.get(*k).map(|v| format!(" (from {}.{k} = {v})", self.key)))
            .unwrap_or_default()
    }
}

/// A bound is only a certificate when the spec's noise covers the noise the run draws: the
/// designer's rule (`Spec::covers_noise_box`, the box's farthest corner inside the Deltas),
/// checked per channel so that the error names the channel.
pub(super) fn check_noise_certified(
    c: &Checker,
    i: usize,
    spec: &formation_spec::Spec,
    noise: &ChannelNoise,
    source: &DeltaSource,
) -> Result<(), SimError> {
    let bx = noise.noise_box();
    if spec.covers_noise_box(&bx) {
        return Ok(());
    }
    let Some(n) = &spec.noise else {
        return Err(c.err(
            &format!("robots[{i}].noise"),
            format!("box {:?} .. {:?}", bx.lo, bx.hi),
            "the certify spec has no [noise] (Theorem 1 certifies perfect sensing): \
             use method = \"theorem2\" with the noise bounds",
        ));
    };
    // The channel whose part of the box (the other channel zeroed) the Deltas do not cover.
    for (name, ch, delta) in [("pos", 0, n.delta_ep), ("vel", 2, n.delta_ev)] {
        let mut part = formation_spec::noise::NoiseBox {
            lo: [0.0; 4],
            hi: [0.0; 4],
        };
        for j in ch..ch + 2 {
            (part.lo[j], part.hi[j]) = (bx.lo[j], bx.hi[j]);
        }
        if !n.covers_box(&part) {
            let far = |j: usize| part.lo[j].abs().max(part.hi[j].abs());
            return Err(c.err(
                &format!("robots[{i}].noise.{name}"),
                format!(
                    "box [{}, {}] x [{}, {}]",
                    part.lo[ch],
                    part.hi[ch],
                    part.lo[ch + 1],
                    part.hi[ch + 1]
                ),
                &format!(
                    "its farthest corner has ||delta||^2 = {}, over the certify spec's \
                     Delta = {delta}{}: the bound would not cover this noise",
                    far(ch).powi(2) + far(ch + 1).powi(2),
                    source.of(name)
                ),
            ));
        }
    }
    // Covered channel by channel is covered as a whole; kept as an error, never a panic.
    Err(c.err(
        &format!("robots[{i}].noise"),
        format!("box {:?} .. {:?}", bx.lo, bx.hi),
        "the certify spec's Deltas do not cover this noise",
    ))
}
