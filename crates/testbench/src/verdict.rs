//! The pre-flight verdict as one readable line (issue 20 section 3): the binding actuator
//! limits of the designer's check (`designer::actuators::check`) with their values and units,
//! and every remedy it computed, in at most [`MAX_LEN`] characters; the figures themselves stay
//! in summary.json (`followers[].actuators.check`).

use designer::actuators::{ActuatorCheck, Remedy, Verdict};

/// The longest verdict line (characters).
pub const MAX_LEN: usize = 120;

/// `x` with 4 significant digits in plain decimal notation, trailing zeros dropped
/// (`9.221495` -> `9.221`, `0.10980` -> `0.1098`, `2.5e6` -> `2500000`): never an exponent.
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        return if x.is_nan() {
            "NaN".into()
        } else {
            "inf".into()
        };
    }
    if x == 0.0 {
        return "0".into();
    }
    let decimals = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The figure a limit bounds and its unit, by the check's limit name.
fn figure(limit_name: &str) -> (&'static str, &'static str) {
    match limit_name {
        "u_max" => ("||u||", "m/s^2"),
        "a_max" => ("|a|", "m/s^2"),
        "omega_max" => ("|omega|", "rad/s"),
        "delta_omega" => ("|d omega|", "rad/s"),
        "tau_max" => ("tau", "N m"),
        _ => ("value", ""),
    }
}

/// One binding limit: `|omega| 9.221 rad/s > 3 rad/s`.
pub fn binding_text(v: &Verdict) -> String {
    let (what, unit) = figure(v.limit_name);
    let limit = v
        .limit
        .map_or("its limit".into(), |l| format!("{} {unit}", num(l)));
    format!("{what} {} {unit} > {limit}", num(v.value))
}

/// Every remedy the check computed, each a change of one input: `speed_min 0.1098 m/s`.
pub fn remedies(r: &Remedy) -> Vec<String> {
    let mut v = Vec::new();
    if let Some(u) = r.u_max {
        v.push(format!("u_max {} m/s^2", num(u)));
    }
    if let Some(t) = r.tau_max {
        v.push(format!("tau_max {} N m", num(t)));
    }
    if let Some(n) = r.noise_scale {
        v.push(format!("noise x{}", num(n)));
    }
    if let Some(s) = r.speed_min {
        v.push(format!("speed_min {} m/s", num(s)));
    }
    v
}

/// The verdict line of a check: `certified`, or `not certified: <every binding limit>; any one
/// of: <every remedy>`. When the values do not fit in [`MAX_LEN`] characters the limits are
/// named without them (the values are in summary.json).
pub fn line(check: &ActuatorCheck) -> String {
    let binding: Vec<&Verdict> = check.verdicts.iter().filter(|v| !v.holds).collect();
    if binding.is_empty() {
        return "certified".into();
    }
    let fixes = check.remedy.as_ref().map(remedies).unwrap_or_default();
    let tail = if fixes.is_empty() {
        "; no single change fixes it".to_string()
    } else {
        format!("; any one of: {}", fixes.join(", "))
    };
    let full: Vec<String> = binding.iter().map(|v| binding_text(v)).collect();
    let long = format!("not certified: {}{tail}", full.join(", "));
    if long.chars().count() <= MAX_LEN {
        return long;
    }
    let names: Vec<&str> = binding.iter().map(|v| v.limit_name).collect();
    format!("not certified: {} bind{tail}", names.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_plain_with_four_significant_digits() {
        assert_eq!(num(9.221495e0), "9.221");
        assert_eq!(num(3.0), "3");
        assert_eq!(num(0.10980), "0.1098");
        assert_eq!(num(1.28e-3), "0.00128");
        assert_eq!(num(2.5e6), "2500000");
        assert_eq!(num(-0.056), "-0.056");
    }
}
