//! The pre-flight actuator verdict (issue 10 part 2): `testbench run` checks each follower with
//! the designer's actuator check before it simulates, and the run then shows what it predicted.

mod common;

use formation_sim::plant::PlantKind;
use formation_sim::scenario::Scenario;
use testbench::bound::{Certificates, Preflight};

fn verdicts(sc: &Scenario) -> Vec<(usize, Preflight)> {
    let certs = Certificates::of(sc);
    sc.robots
        .iter()
        .enumerate()
        .filter_map(|(i, r)| {
            let spec = r.certify.as_ref()?;
            Some((i, certs.preflight(i, spec, &r.params.k)?.clone()))
        })
        .collect()
}

/// models/platoon.toml (K1 on every link, rho = 0.04) with Example 2's full noise on every
/// follower (uniform (0, 8e-4) m / (0, 1e-3) m/s) and Example 2's Theorem 2 certify spec (the
/// one that certifies noise), run for `duration` s.
fn noisy_platoon(duration: f64) -> Scenario {
    let path = common::root().join("models/platoon.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("duration = 60.0", &format!("duration = {duration}"))
        .replace(
            "steady_from = 40.0",
            &format!("steady_from = {}", duration / 2.0),
        )
        .replace(
            "method = \"theorem1\"",
            "method = \"theorem2\"\neps0_cap = 1e-2",
        )
        .replace(
            "theorem1 = { s_max = 63.0 }",
            "theorem2 = { b = 20.0, omega = [-1.0, -1.0, 5.0, -5.0] }\n\
             noise = { pos_bound = 8e-4, vel_bound = 1e-3, convention = \"norm2\" }",
        )
        .replace(
            "lambda_d = 0.2",
            "lambda_d = 0.2\nnoise = { pos = { kind = \"uniform\", lo = 0.0, hi = 8e-4 }, \
             vel = { kind = \"uniform\", lo = 0.0, hi = 1e-3 } }",
        );
    assert_eq!(text.matches("hi = 8e-4").count(), 9, "noise on r1..r9");
    Scenario::from_toml_str(
        &text,
        "platoon.toml (Example 2's noise)",
        &common::root().join("models"),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_noisy_platoon_is_not_certified_at_the_wheels_and_then_clips() {
    let sc = noisy_platoon(10.0);
    let v = verdicts(&sc);
    assert_eq!(v.len(), 9, "r1..r9 are followers with a certify spec");
    for (i, p) in &v {
        let r = &sc.robots[*i];
        assert!(!p.certified, "{}: {}", r.name, p.verdict);
        assert!(p.verdict.starts_with("not certified"), "{}", p.verdict);
        let check = p.check.as_ref().expect("the check was made");
        let failed: Vec<&str> = check
            .verdicts
            .iter()
            .filter(|x| !x.holds)
            .map(|x| x.limit_name)
            .collect();
        // Every follower's wheels (tau_max) bind; a robot that leads another also breaks the
        // rho = 0.04 its follower assumes (u_max).
        assert!(failed.contains(&"tau_max"), "{}: {failed:?}", r.name);
        assert!(p.verdict.contains("tau_max"), "{}", p.verdict);
        let leads = sc.followers_of(*i).next().is_some();
        assert_eq!(p.u_limit.is_some(), leads, "{}", r.name);
        if leads {
            assert!(failed.contains(&"u_max"), "{}: {failed:?}", r.name);
        }
    }
    // The run shows the clipping predicted: 10 s on rapier through the FMU. Every robot
    // that leads another (its wheels enforce rho = 0.04) clips its wheels.
    let out = common::run(&sc, Some(PlantKind::Rapier), None);
    for (i, p) in verdicts(&sc) {
        let r = &out.summary.robots[i];
        println!(
            "{}: wheel-saturated {:.3}, FMU-limited {:.3}, predicted {:?}",
            r.name, r.wheel_saturated_fraction, r.limited_fraction, p.binding
        );
        if sc.followers_of(i).next().is_some() {
            assert!(
                r.wheel_saturated_fraction > 0.0,
                "{}: predicted {:?} but no wheel clipped",
                r.name,
                p.binding
            );
        }
        let f = out
            .summary
            .followers
            .iter()
            .find(|f| f.name == r.name)
            .unwrap();
        assert_eq!(
            f.actuators.as_ref(),
            Some(&p),
            "summary.json carries the verdict"
        );
    }
}

#[test]
fn the_example_scenarios_get_a_verdict_per_follower() {
    for name in [
        "example1",
        "example1_designed",
        "example2",
        "example2_theorem2",
    ] {
        let sc = common::scenario(name);
        let v = verdicts(&sc);
        assert!(!v.is_empty(), "{name} has followers");
        for (i, p) in v {
            let check = p
                .check
                .as_ref()
                .unwrap_or_else(|| panic!("{name}: {}", p.verdict));
            assert_eq!(p.certified, check.holds, "{name} {}", sc.robots[i].name);
            assert_eq!(p.verdict == "certified", check.holds, "{}", p.verdict);
            // The check is of the loop the FMU closes: the scenario's h.
            assert_eq!(check.control_period, sc.control_period);
        }
    }
}

/// models/platoon_designed.toml (issue 10 part 3): ten robots at Example 2's full noise, each
/// link as `designer design-chain models/platoon_designed.design.toml --robots 10` designs it.
/// The scenario's gains are the chain's, every link passes the pre-flight check, and a full
/// 60 s rapier run through the FMU keeps every link inside its sampled-loop bound with no
/// period saturated (the check says the limits are never reached on the certified set).
#[test]
fn the_designed_platoon_is_certified_and_holds_its_sampled_bounds_on_rapier() {
    let spec = formation_spec::Spec::from_file(
        &common::root().join("models/platoon_designed.design.toml"),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let chain = designer::design_chain(&spec, 10).unwrap_or_else(|e| panic!("{e}"));
    let sc = common::scenario("platoon_designed");
    assert_eq!(sc.robots.len(), 10);
    for link in &chain.links {
        let r = &sc.robots[link.robot];
        // The file carries the chain's gains to the printed digits (repr of f64: exact).
        let k = formation_spec::Gain::from_follower(r.params.k).unwrap();
        assert_eq!(k, link.result.k, "{}: K is design-chain's", r.name);
    }
    let v = verdicts(&sc);
    assert_eq!(v.len(), 9);
    for (i, p) in &v {
        assert!(p.certified, "{}: {}", sc.robots[*i].name, p.verdict);
    }
    let out = common::run(&sc, Some(PlantKind::Rapier), None);
    for link in &chain.links {
        let name = &sc.robots[link.robot].name;
        let f = out
            .summary
            .followers
            .iter()
            .find(|f| &f.name == name)
            .unwrap();
        let sampled = link.e_p_sampled.expect("the spec has a control period");
        let e = f
            .e_p_ss
            .unwrap_or_else(|| panic!("{name}: no steady window"));
        assert!(
            e <= sampled,
            "{name}: e_p_ss {e:e} above the sampled-loop bound {sampled:e}"
        );
        assert_eq!(f.saturated_fraction, 0.0, "{name}: saturated periods");
        let r = out.summary.robots.iter().find(|r| &r.name == name).unwrap();
        assert_eq!(r.wheel_saturated_fraction, 0.0, "{name}: a wheel clipped");
    }
}
