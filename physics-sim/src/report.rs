//! report (filled in below)
use crate::error::SimError;
use crate::plots::Figure;
use crate::scenario::Scenario;
use crate::summary::Summary;
use std::path::Path;

pub fn write(_sc: &Scenario, _s: &Summary, _f: &[Figure], _p: &Path) -> Result<(), SimError> {
    Ok(())
}

fn opt(v: Option<f64>) -> String {
    v.map_or("-".into(), |x| format!("{x:.4e}"))
}

/// The measured-against-certified table for the terminal.
pub fn text_table(s: &Summary) -> String {
    let mut out = format!(
        "{} ({} plant, {} controller, {} s, RTF {:.1})\n",
        s.scenario, s.plant, s.controller, s.duration, s.real_time_factor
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
    out += &format!(
        "  leader {}: max ||s|| = {:.5} m/s^2 against rho = {} (tolerance {:.2e}, within: {})\n",
        s.leader.name,
        s.leader.max_accel,
        s.leader.rho.map_or("-".into(), |r| r.to_string()),
        s.leader.tolerance,
        s.leader.within.map_or("-".into(), |w| w.to_string())
    );
    out += &format!(
        "  collisions: {}, min distance: {}\n",
        s.collisions.len(),
        s.min_distance.map_or("-".into(), |d| format!("{d:.4} m"))
    );
    out
}
