//! `report.html`: one page with the figures and a table of the measured values beside the
//! paper's and the certified bounds, the pre-flight verdicts, the interactive replay
//! ([`replay`]); and the same table as text for the terminal.

pub mod replay;

use crate::plots::Figure;
use crate::run::RunOutput;
use crate::summary::Summary;
use formation_sim::error::{SimError, output_error};
use formation_sim::scenario::Scenario;
use std::fmt::Write as _;
use std::path::Path;

/// The one escaper of every generated XML and HTML file (the packer's).
use fmi_pack::escape as esc;

fn sci(v: Option<f64>) -> String {
    v.map_or("&ndash;".into(), |x| format!("{x:.4e}"))
}

/// The law's default limits (`u_max`, `a_max`, `omega_max` of 1e6) mean "no limit".
pub const NO_LIMIT: f64 = 1.0e6;

/// A limit in the tables: `none` for an absent one (at or above [`NO_LIMIT`]).
fn limit(v: f64) -> String {
    if v >= NO_LIMIT {
        "none".into()
    } else {
        format!("{v:.4e}")
    }
}

/// Writes the report page: its parts in page order, each in its own function.
pub fn write(
    sc: &Scenario,
    run: &RunOutput,
    figures: &[Figure],
    path: &Path,
) -> Result<(), SimError> {
    let s = &run.summary;
    let mut h = String::new();
    header(&mut h, sc, s);
    // The replay first: its viewer runs as soon as the parser reaches it, before the tables
    // (a thousand rows each for a 1000-robot run) are laid out.
    replay::section(&mut h, sc, run);
    followers_table(&mut h, sc, s);
    preflight_table(&mut h, s);
    leaders_and_contacts(&mut h, s);
    robots_table(&mut h, s);
    collisions_table(&mut h, s);
    figures_and_data(&mut h, figures);
    std::fs::write(path, h).map_err(|e| output_error(path, e))
}

/// The page head, title and the run's settings.
fn header(h: &mut String, sc: &Scenario, s: &Summary) {
    let _ = write!(
        *h,
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{name}</title>\n<style>\
         body{{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}}\
         table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #bbb;padding:4px 8px;\
         text-align:right}}th{{background:#eee}}td:first-child{{text-align:left}}\
         .ok{{color:#070}}.bad{{color:#b00}}figure{{margin:1.5em 0}}img{{max-width:100%}}\
         canvas{{border:1px solid #bbb;max-width:100%;display:block;margin:0.5em 0}}\
         #replay-info{{font-family:monospace;font-size:90%;min-height:2.5em}}\
         </style></head><body>\n<h1>{name}</h1>\n<p>{desc}</p>\n<p>Scenario <code>{file}</code>, \
         {plant} plant, controller: {controller}{fmu}; {dur} s, physics step {dt} s, control \
         period {h} s, seed {seed}; real-time factor {rtf:.1}.</p>\n",
        name = esc(&s.meta.scenario),
        desc = esc(&sc.description),
        file = esc(&s.meta.file),
        plant = s.meta.plant,
        controller = s.meta.controller,
        fmu = s
            .fmu
            .as_deref()
            .map_or(String::new(), |f| format!(" (<code>{}</code>)", esc(f))),
        dur = s.duration,
        dt = s.physics_step,
        h = s.control_period,
        seed = s.seed,
        rtf = s.real_time_factor,
    );
}

/// Measured against certified, per follower, with the paper's figures.
fn followers_table(h: &mut String, sc: &Scenario, s: &Summary) {
    let paper = sc.paper.as_ref();
    *h += "<h2>Measured against certified</h2>\n<table><tr><th>follower</th>\
          <th>steady ||e_p|| [m]</th><th>certified bound [m]</th><th>holds</th>\
          <th>sampled bound [m]</th><th>holds (sampled)</th><th>paper's ||e_p|| [m]</th><th>paper's bound [m]</th><th>steady ||e_v|| [m/s]</th>\
          <th>window [s]</th><th>saturated</th></tr>\n";
    for f in &s.followers {
        let yes_no = |h: Option<bool>| match h {
            Some(true) => "<span class=\"ok\">yes</span>".to_string(),
            Some(false) => "<span class=\"bad\">NO</span>".to_string(),
            None => "&ndash;".to_string(),
        };
        let holds = yes_no(f.holds);
        let _ = writeln!(
            h,
            "<tr><td>{} (follows {})</td><td>{}</td><td>{} <small>({})</small></td><td>{}</td>\
             <td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.1}%</td></tr>",
            esc(&f.name),
            esc(&f.leader),
            sci(f.e_p_ss),
            sci(f.bound),
            f.certify.kind,
            holds,
            sci(f.sampled_bound),
            yes_no(f.sampled_holds),
            sci(paper.and_then(|p| p.e_p_ss)),
            sci(paper.and_then(|p| p.bound)),
            sci(f.e_v_ss),
            f.steady_window.map_or("none".into(), |w| format!(
                "{:.2} &ndash; {:.2}",
                w.from, w.to
            )),
            100.0 * f.saturated_fraction
        );
        if let Some(e) = &f.certify.error {
            let _ = writeln!(
                h,
                "<tr><td colspan=\"11\" style=\"text-align:left\">no bound: {}</td></tr>",
                esc(e)
            );
        }
    }
    *h += "</table>\n";
    if let Some(note) = paper.and_then(|p| p.note.as_deref()) {
        let _ = writeln!(h, "<p><small>{}</small></p>", esc(note));
    }
}

/// Per follower: the pre-flight actuator verdict (before the run) and the certificate's
/// envelope as watched over the run (summary.json `followers[].actuators`, `.envelope`).
fn preflight_table(h: &mut String, s: &Summary) {
    if s.followers
        .iter()
        .all(|f| f.actuators.is_none() && f.envelope.is_none())
    {
        return;
    }
    *h += "<h2>Pre-flight and envelope</h2>\n<table><tr><th>follower</th>\
          <th>pre-flight verdict</th><th>envelope over the run</th></tr>\n";
    for f in &s.followers {
        let verdict = f.actuators.as_ref().map_or("&ndash;".into(), |p| {
            let class = if p.certified { "ok" } else { "bad" };
            format!("<span class=\"{class}\">{}</span>", esc(&p.verdict))
        });
        let envelope = f.envelope.as_ref().map_or("&ndash;".into(), |e| {
            let class = if e.held { "ok" } else { "bad" };
            format!("<span class=\"{class}\">{}</span>", esc(&e.clause()))
        });
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td style=\"text-align:left\">{verdict}</td>\
             <td style=\"text-align:left\">{envelope}</td></tr>",
            esc(&f.name)
        );
    }
    *h += "</table>\n";
}

/// The leaders' realized acceleration against rho; collisions and the smallest distance.
fn leaders_and_contacts(h: &mut String, s: &Summary) {
    for l in &s.leaders {
        let _ = writeln!(
            h,
            "<p>Leader <b>{}</b>: largest realized Cartesian acceleration {:.5} \
             m/s<sup>2</sup> against rho = {} (within, with the hold/inner-loop tolerance: \
             {}).</p>",
            esc(&l.name),
            l.max_accel,
            l.rho.map_or("&ndash;".into(), |r| r.to_string()),
            l.within.map_or("&ndash;".into(), |w| w.to_string()),
        );
    }
    let _ = writeln!(
        h,
        "<p>Collisions: {}. Smallest distance between robots: {}.</p>",
        s.collisions.len(),
        s.min_distance
            .map_or(format!("none closer than {} m", s.proximity), |d| format!(
                "{d:.4} m"
            ))
    );
}

/// Every robot's limits and saturation.
fn robots_table(h: &mut String, s: &Summary) {
    *h += "<h2>Robots</h2>\n<table><tr><th>robot</th><th>tau_max [N m]</th><th>accel limit \
          [m/s<sup>2</sup>]</th><th>u_max [m/s<sup>2</sup>]</th><th>a_max [m/s<sup>2</sup>]</th>\
          <th>omega_max [rad/s]</th><th>max ||s|| [m/s<sup>2</sup>]</th>\
          <th>saturated</th><th>wheels clipped</th></tr>\n";
    for r in &s.robots {
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{:.4e}</td><td>{} <small>({})</small></td><td>{}</td>\
             <td>{}</td><td>{}</td><td>{:.5}</td><td>{:.1}%</td><td>{:.1}%</td></tr>",
            esc(&r.name),
            r.tau_max,
            r.accel_limit,
            r.limit_source,
            limit(r.params.u_max),
            limit(r.params.a_max),
            limit(r.params.omega_max),
            r.max_accel,
            100.0 * r.saturated_fraction,
            100.0 * r.wheel_saturated_fraction
        );
    }
    *h += "</table>\n";
}

/// The contacts, if any.
fn collisions_table(h: &mut String, s: &Summary) {
    if !s.collisions.is_empty() {
        *h += "<h2>Collisions</h2>\n<table><tr><th>time [s]</th><th>pair</th>\
              <th>impulse [N s]</th></tr>\n";
        for c in &s.collisions {
            let _ = writeln!(
                h,
                "<tr><td>{:.3}</td><td>{} &ndash; {}</td><td>{:.4e}</td></tr>",
                c.time,
                esc(&c.pair[0]),
                esc(&c.pair[1]),
                c.impulse
            );
        }
        *h += "</table>\n";
    }
}

/// The figures and the links to the data files.
fn figures_and_data(h: &mut String, figures: &[Figure]) {
    *h += "<h2>Figures</h2>\n";
    for f in figures {
        let _ = writeln!(
            h,
            "<figure><img loading=\"lazy\" src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>",
            esc(&url_path(&f.file)),
            esc(&f.caption),
            esc(&f.caption)
        );
    }
    *h += "<p><small>Data: <a href=\"trajectory.csv\">trajectory.csv</a>, \
          <a href=\"summary.json\">summary.json</a>.</small></p>\n</body></html>\n";
}

/// `path` as a relative URL: every byte outside RFC 3986's unreserved set (`A-Z a-z 0-9 - . _
/// ~`) and `/` percent-encoded, so a `#`, `?`, space or `%` in a file name is part of the name,
/// not of the URL's syntax.
pub fn url_path(path: &str) -> String {
    path.bytes()
        .map(|b| match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'.' | b'_' | b'~' | b'/' => {
                (b as char).to_string()
            }
            _ => format!("%{b:02X}"),
        })
        .collect()
}

fn opt(v: Option<f64>) -> String {
    v.map_or("-".into(), |x| format!("{x:.4e}"))
}

/// The measured-against-certified table for the terminal.
pub fn text_table(s: &Summary) -> String {
    let mut out = format!(
        "{} ({} plant, {} controller, {} s, RTF {:.1})\n",
        s.meta.scenario, s.meta.plant, s.meta.controller, s.duration, s.real_time_factor
    );
    out += &format!(
        "  {:<12} {:>11} {:>11} {:>11} {:>6} {:>8} {:>15}\n",
        "follower", "e_p_ss [m]", "bound [m]", "e_v_ss", "holds", "sat", "window [s]"
    );
    for f in &s.followers {
        out += &format!(
            "  {:<12} {:>11} {:>11} {:>11} {:>6} {:>7.1}% {:>15}\n",
            f.name,
            opt(f.e_p_ss),
            opt(f.bound),
            opt(f.e_v_ss),
            f.holds.map_or("-".into(), |h| h.to_string()),
            100.0 * f.saturated_fraction,
            f.steady_window
                .map_or("none".into(), |w| format!("{:.2}-{:.2}", w.from, w.to)),
        );
    }
    for l in &s.leaders {
        out += &format!(
            "  leader {}: max ||s|| = {:.5} m/s^2 against rho = {} (within: {})\n",
            l.name,
            l.max_accel,
            l.rho.map_or("-".into(), |r| r.to_string()),
            l.within.map_or("-".into(), |w| w.to_string())
        );
    }
    out += &format!(
        "  collisions: {}, min distance: {}\n",
        s.collisions.len(),
        s.min_distance.map_or("-".into(), |d| format!("{d:.4} m"))
    );
    out
}

/// One line per follower after the run: the pre-flight verdict (its binding limits named) and
/// whether the run stayed inside the certificate's envelope, or the first condition it left and
/// when (`follower1: certified; left the envelope at t = 12.34 s (speed 0.056 m/s < speed_min
/// 0.1098 m/s)`).
pub fn envelope_lines(s: &Summary) -> String {
    let mut out = String::new();
    for f in &s.followers {
        let (Some(p), Some(e)) = (&f.actuators, &f.envelope) else {
            continue;
        };
        let verdict = if p.certified {
            "certified".to_string()
        } else if p.bindings.is_empty() {
            "not checked".to_string()
        } else {
            let verb = if p.bindings.len() == 1 {
                "binds"
            } else {
                "bind"
            };
            format!("not certified ({} {verb})", p.bindings.join(", "))
        };
        out += &format!("{}: {verdict}; {}\n", f.name, e.clause());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn absent_limits_read_none() {
        assert_eq!(limit(NO_LIMIT), "none");
        assert_eq!(limit(2.0 * NO_LIMIT), "none");
        assert_eq!(limit(0.04), "4.0000e-2");
    }
}
