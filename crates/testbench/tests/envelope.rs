//! The certificate's envelope over a run and the readable pre-flight verdict (issue 20
//! section 3): summary.json's `followers[].envelope`, the after-run console line, and the
//! verdict line's format.

mod common;

use testbench::bound::Certificates;
use testbench::controller::ControllerKind;
use testbench::report::envelope_lines;
use testbench::verdict::{MAX_LEN, line, remedies};

/// The verdict line names every binding limit and every remedy, in at most 120 characters,
/// with values in plain decimals and units, and shows no Rust path and no exponent.
#[test]
fn the_verdict_line_is_short_readable_and_complete() {
    let sc = common::scenario("example2");
    let certs = Certificates::of(&sc);
    let r = &sc.robots[1];
    let p = certs
        .preflight(1, r.certify.as_ref().unwrap(), &r.params.k)
        .expect("follower1 has a verdict");
    let check = p.check.clone().expect("the check ran");
    let binding: Vec<_> = check.verdicts.iter().filter(|v| !v.holds).collect();
    assert!(
        binding.len() >= 2,
        "example2 binds several limits: {check:?}"
    );
    let fixes = remedies(check.remedy.as_ref().expect("a remedy"));
    assert!(!fixes.is_empty());
    let readable = |s: &str| {
        assert!(
            s.chars().count() <= MAX_LEN,
            "{} chars: {s}",
            s.chars().count()
        );
        assert!(!s.contains("::"), "a Rust path: {s}");
        // No float in exponent notation (`9.221495e0`, `1e-3`).
        let exp = s.as_bytes().windows(3).any(|w| {
            w[0].is_ascii_digit() && w[1] == b'e' && (w[2].is_ascii_digit() || w[2] == b'-')
        });
        assert!(!exp, "an exponent: {s}");
    };
    // The scenario's line: every binding limit and every remedy named.
    readable(&p.verdict);
    assert!(p.verdict.starts_with("not certified: "), "{}", p.verdict);
    for v in &binding {
        assert!(
            p.verdict.contains(v.limit_name),
            "{} missing: {}",
            v.limit_name,
            p.verdict
        );
    }
    assert!(
        p.verdict
            .contains(&format!("any one of: {}", fixes.join(", "))),
        "{}",
        p.verdict
    );
    assert_eq!(
        p.bindings,
        binding.iter().map(|v| v.limit_name).collect::<Vec<_>>()
    );
    // With one binding limit the line gives its value and limit with units: the issue's
    // `|omega| 9.22 rad/s > 3 rad/s` (Example 2 at the law's floor v_min = 0.01 m/s).
    let mut one = check.clone();
    for v in one.verdicts.iter_mut() {
        v.holds = v.limit_name != "omega_max";
        if v.limit_name == "omega_max" {
            (v.value, v.limit) = (9.221495e0, Some(3.0));
        }
    }
    let l = line(&one);
    readable(&l);
    assert!(
        l.starts_with("not certified: |omega| 9.221 rad/s > 3 rad/s; any one of: "),
        "{l}"
    );
    // Every figure holding: certified.
    for v in one.verdicts.iter_mut() {
        v.holds = true;
    }
    assert_eq!(line(&one), "certified");
}

/// Example 2 with `speed_min = 0.1098` (the pre-flight remedy): certified before the run, yet
/// the followers drive at about 0.057 m/s, so the run leaves the envelope on the speed condition
/// at its first step, in summary.json and on the console line.
#[test]
fn example2_with_the_speed_remedy_is_certified_and_leaves_on_speed() {
    let sc = common::scenario_with("example2", &[("speed_min = 0.05", "speed_min = 0.1098")]);
    let out = common::run_with(&sc, ControllerKind::Law, None, None);
    let lines = envelope_lines(&out.summary);
    assert_eq!(out.summary.followers.len(), 2);
    for f in &out.summary.followers {
        let p = f.actuators.as_ref().unwrap();
        assert!(p.certified, "{}: {}", f.name, p.verdict);
        let e = f.envelope.as_ref().expect("an envelope");
        assert!(!e.held);
        assert_eq!(
            e.flags & formation_law::envelope::flag::SPEED,
            formation_law::envelope::flag::SPEED
        );
        assert_eq!(e.conditions.speed_min, Some(0.1098));
        let t = e.left_at.expect("left");
        assert!(e.reasons[0].starts_with("speed at t = "), "{:?}", e.reasons);
        assert!(
            e.reasons[0].contains("< speed_min 0.1098 m/s"),
            "{:?}",
            e.reasons
        );
        let console = format!(
            "{}: certified; left the envelope at t = {t:.2} s (speed ",
            f.name
        );
        assert!(
            lines.lines().any(|l| l.starts_with(&format!(
                "{}: certified; left the envelope at t = {t:.2} s (speed ",
                f.name
            ))),
            "{lines}\n{console}"
        );
    }
}

/// The envelope's conditions come from the scenario and the certificate: h is the control
/// period, e_p_bound the sampled-loop bound, noise_p the corner of the noise box.
#[test]
fn the_envelope_is_the_certificates_conditions() {
    let sc = common::scenario("example2");
    let out = common::run_with(&sc, ControllerKind::Law, None, None);
    for f in &out.summary.followers {
        let e = f.envelope.as_ref().unwrap();
        assert_eq!(e.conditions.h, sc.control_period);
        assert_eq!(e.conditions.e_p_bound, f.sampled_bound);
        let noise = sc.robots.iter().find(|r| r.name == f.name).unwrap();
        let bx = noise.certify.as_ref().unwrap().noise_box();
        let corner = |c: usize| bx.lo[c].abs().max(bx.hi[c].abs());
        assert!((e.conditions.noise_p - corner(0).hypot(corner(1))).abs() < 1e-15);
        assert!(e.conditions.noise_p > 0.0, "example2 certifies noise");
        assert_eq!(e.held, e.flags == 0);
        assert_eq!(e.held, e.left_at.is_none());
        assert_eq!(
            e.reasons.len(),
            e.flags.count_ones() as usize,
            "{:?}",
            e.reasons
        );
    }
}

/// Every bundled scenario's pre-flight verdict agrees with its run: a follower certified before
/// the run stays inside its envelope (every condition held), and one that is not certified
/// names its binding limits. The bundled `[body]` tables state the speed range the runs use.
#[test]
fn on_every_bundled_scenario_certified_implies_the_envelope_held() {
    let mut certified = 0;
    for name in [
        "example1",
        "example1_designed",
        "example2",
        "example2_theorem2",
        "crossing",
        "platoon",
        "platoon_designed",
    ] {
        let sc = common::scenario(name);
        let out = common::run_with(&sc, ControllerKind::Law, None, None);
        for f in &out.summary.followers {
            let p = f.actuators.as_ref().expect("a verdict");
            let e = f.envelope.as_ref().expect("an envelope");
            if p.certified {
                certified += 1;
                assert!(e.held, "{name} {}: certified but {:?}", f.name, e.reasons);
                assert!(e.entered, "{name} {}: never entered", f.name);
            } else {
                assert!(!p.bindings.is_empty(), "{name} {}: {}", f.name, p.verdict);
            }
        }
    }
    assert!(certified > 0, "some bundled follower is certified");
}

/// The FMU watches the same envelope: the testbench gives each instance its follower's envelope
/// as parameters, reads `in_envelope` and `envelope_flags` at every step (after setting its
/// inputs) and refuses the run where they differ
/// from its own monitor (so a run that ends is a step-by-step equality); the summaries of the
/// FMU's run and of the in-process law's are the same. Example 2 as bundled and with the speed
/// remedy (bit 2 set at a later step than t = 0, once the offset has settled).
#[test]
fn the_fmu_reports_the_envelope_the_testbench_computes() {
    for sc in [
        common::scenario("example2"),
        common::scenario_with("example2", &[("speed_min = 0.05", "speed_min = 0.1098")]),
    ] {
        let law = common::run_with(&sc, ControllerKind::Law, None, None);
        let fmi = common::run_with(
            &sc,
            ControllerKind::Fmi(common::fmu().to_path_buf()),
            None,
            None,
        );
        for (a, b) in law.summary.followers.iter().zip(&fmi.summary.followers) {
            assert_eq!(a.envelope, b.envelope, "{}", a.name);
        }
    }
    // A disagreement is an error that names both values.
    let sc = common::scenario("example2");
    let certs = Certificates::of(&sc);
    let w = testbench::envelope::Watcher::new(&sc, &certs);
    let e = w.check_fmu(1, 0.5, (false, 2)).unwrap_err();
    assert!(
        e.contains("(in_envelope, envelope_flags) = (false, 2) of robot 1 at t = 0.5 s differ")
            && e.contains("monitor (false, 0)"),
        "{e}"
    );
    assert_eq!(w.check_fmu(1, 0.5, (false, 0)), Ok(()));
    assert_eq!(
        w.check_fmu(0, 0.5, (true, 2)),
        Ok(()),
        "the leader has no envelope"
    );
}

/// Entry waits for the offset: Example 2's followers start on d_0 with a tiny error, but the
/// offset travels 0.1 m (side 0.5 -> 0.4 m, lambda_d = 1 /s), so entry is no earlier than
/// ||d(t) - d_f|| <= 0.01 e_p_bound, t = ln(0.1 / (0.01 e_p_bound)) = 7.3 s; the run then holds
/// its envelope (under an error-only entry rule the ramp's transient was flagged at t = 0.09 s).
#[test]
fn entry_waits_for_the_offset_to_settle() {
    let sc = common::scenario("example2");
    let out = common::run_with(&sc, ControllerKind::Law, None, None);
    for f in &out.summary.followers {
        let e = f.envelope.as_ref().unwrap();
        let r = sc.robots.iter().find(|r| r.name == f.name).unwrap();
        let travel = (r.params.d0[0] - r.params.df[0]).hypot(r.params.d0[1] - r.params.df[1]);
        let bound = e.conditions.e_p_bound.unwrap();
        let tolerance = formation_law::envelope::Envelope::OFFSET_TOLERANCE;
        let settle = (travel / (tolerance * bound)).ln() / r.params.lambda_d;
        let at = e.entered_at.expect("entered");
        assert!(
            at >= settle - sc.control_period,
            "{}: entry at {at} s, settled at {settle} s",
            f.name
        );
        assert!(
            at < settle + 1.0,
            "{}: entry at {at} s, settled at {settle} s",
            f.name
        );
        assert!(e.held, "{}: {:?}", f.name, e.reasons);
    }
}
