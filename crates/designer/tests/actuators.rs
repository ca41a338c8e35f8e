//! The actuator check (issue 10 part 2): a refusal names the binding limit and a remedy that,
//! put back into the spec, is accepted; the bounds are never below what a simulation of the
//! sampled loop with adversarial noise reaches.

use designer::actuators::check;
use designer::linalg::zoh;
use designer::{DesignError, design};
use formation_spec::Spec;
use formation_spec::body::{Body, RawBody};
use formation_spec::spec::double_integrator;
use nalgebra::DMatrix;
use std::path::Path;

fn model_text(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../models")
        .join(name);
    std::fs::read_to_string(path).unwrap()
}

/// Example 2's spec with a `[body]` table (the built-in robot) and the given extra body keys.
fn example2_with_body(top: &str, body: &str) -> String {
    format!(
        "{top}\n{}\n[body]\nlength = 0.2\nwidth = 0.15\nmass = 1.0\nwheel_radius = 0.03\n\
         track = 0.14\nspeed_max = 0.1\n{body}\n",
        model_text("example2.design.toml")
    )
}

fn refusal(text: &str) -> (String, designer::actuators::ActuatorCheck) {
    let spec = Spec::from_toml_str(text, "t.toml").unwrap();
    match design(&spec) {
        Err(e @ DesignError::ActuatorLimit { .. }) => {
            let text = e.to_string();
            let DesignError::ActuatorLimit { check, .. } = e else {
                unreachable!()
            };
            (text, *check)
        }
        other => panic!("expected an actuator refusal, got {other:?}"),
    }
}

#[test]
fn a_torque_limit_that_binds_is_refused_and_the_suggested_tau_max_is_accepted() {
    // Wheels of 0.01 N m at 0.05 m/s: |a| <= 0.67 m/s^2 is plenty, but the yaw servo's steps
    // under the noise need far more torque.
    let text = example2_with_body("", "tau_max = 0.01\nspeed_min = 0.05");
    let (msg, chk) = refusal(&text);
    assert!(
        msg.contains("tau_max (the larger wheel torque reaches") && msg.contains("t.toml"),
        "{msg}"
    );
    assert!(!msg.contains("a_max ("), "|a| has room: {msg}");
    let r = chk.remedy.clone().expect("a remedy");
    let tau = r
        .tau_max
        .expect("a tau_max remedy: only torque limits bind");
    assert!(msg.contains(&format!("body.tau_max = {tau}")), "{msg}");
    // Put back: accepted, and the torque figure is within the 4-digit rounding of the limit.
    let fixed = text.replace("tau_max = 0.01", &format!("tau_max = {tau}"));
    let res = design(&Spec::from_toml_str(&fixed, "t.toml").unwrap()).unwrap();
    let a = res.actuators.expect("the check is in the result");
    assert!(a.holds);
    let torque = a
        .verdicts
        .iter()
        .find(|v| v.limit_name == "tau_max")
        .unwrap();
    assert!(
        torque.value <= tau && torque.value >= tau * (1.0 - 1e-3),
        "{torque:?}"
    );
    // The other remedies, put back one at a time, are accepted too.
    let speed = r.speed_min.expect("a speed remedy: omega falls as 1 / v");
    let faster = text
        .replace("speed_min = 0.05", &format!("speed_min = {speed}"))
        .replace(
            "speed_max = 0.1",
            &format!("speed_max = {}", speed.max(0.1)),
        );
    assert!(design(&Spec::from_toml_str(&faster, "t.toml").unwrap()).is_ok());
    // Wheels that give only rho = 0.04 m/s^2: ||u|| >= rho already from the leader's share
    // (the DC gain from s to u is 1), so neither the speed nor the noise can help.
    let weak = text.replace("tau_max = 0.01", "accel_limit = 0.04");
    let (msg, chk) = refusal(&weak);
    assert!(
        msg.contains("a_max (") && msg.contains("body.tau_max"),
        "{msg}"
    );
    let r = chk.remedy.unwrap();
    assert_eq!((r.speed_min, r.noise_scale), (None, None), "{r:?}");
}

#[test]
fn a_binding_u_max_is_named_and_its_remedies_are_computed() {
    let text = example2_with_body("u_max = 0.1", "tau_max = 10.0\nspeed_min = 0.05");
    let (msg, chk) = refusal(&text);
    assert!(
        msg.contains("limit u_max (") && !msg.contains("tau_max ("),
        "{msg}"
    );
    let r = chk.remedy.unwrap();
    assert_eq!(r.tau_max, None, "a torque cannot lower ||u||");
    let u = r.u_max.unwrap();
    let s = r.noise_scale.unwrap();
    assert!(s > 0.0 && s < 1.0, "{s}");
    let ok = |t: &str| design(&Spec::from_toml_str(t, "t.toml").unwrap()).is_ok();
    assert!(ok(&text.replace("u_max = 0.1", &format!("u_max = {u}"))));
    // Scaling the noise bounds by s (pos_bound, vel_bound) makes it hold; 1 % more does not
    // (s is rounded down to 3 digits: the next step up must fail, or s was not the largest).
    let scaled = |f: f64| {
        text.replace("pos_bound = 8e-4", &format!("pos_bound = {}", 8e-4 * f))
            .replace("vel_bound = 1e-3", &format!("vel_bound = {}", 1e-3 * f))
    };
    // The gains are designed again at the smaller noise, so only the certify of the same K is
    // the exact counterpart; with the design, the figure at s still holds for these gains.
    let spec = Spec::from_toml_str(&scaled(s), "t.toml").unwrap();
    let k = chk_gains(&text);
    let body = spec.body.unwrap();
    assert!(check(&spec, &k, &body, spec.u_limit).unwrap().holds);
    let spec_up = Spec::from_toml_str(&scaled(s + 0.01), "t.toml").unwrap();
    assert!(!check(&spec_up, &k, &body, spec_up.u_limit).unwrap().holds);
}

/// The gains the design of `text` returns without the body (the ones the refusal was about).
fn chk_gains(text: &str) -> formation_spec::Gain {
    let cut = text.find("\n[body]").unwrap();
    let no_body = text[..cut].replace("u_max = 0.1", "");
    design(&Spec::from_toml_str(&no_body, "t.toml").unwrap())
        .unwrap()
        .k
}

#[test]
fn body_keys_are_the_scenarios_and_bad_values_name_the_key() {
    let spec = Spec::from_toml_str(&example2_with_body("", "tau_max = 1.0"), "t.toml").unwrap();
    let b = spec.body.unwrap();
    assert!((b.inertia() - (0.04 + 0.0225) / 12.0).abs() < 1e-15);
    assert_eq!(b.speed_min, 0.01, "speed_min defaults to the guard v_min");
    for (bad, key) in [
        ("tau_max = -1.0", "`body.tau_max`"),
        ("tau_max = 1.0\naccel_limit = 1.0", "`body.tau_max`"),
        ("tau_max = 1.0\nspeed_min = 0.5", "`body.speed_max`"),
    ] {
        let e = Spec::from_toml_str(&example2_with_body("", bad), "t.toml").unwrap_err();
        assert!(e.to_string().contains(key), "{bad}: {e}");
    }
    let e = Spec::from_toml_str(&example2_with_body("", "wheels = 2"), "t.toml").unwrap_err();
    assert!(e.to_string().contains("wheels"), "{e}");
    // A scenario's table parses as it is.
    let t: toml::Table = toml::from_str(
        "length = 0.2\nwidth = 0.15\nmass = 1.0\nwheel_radius = 0.03\ntrack = 0.14\n\
         lateral_friction = 0.8\naccel_limit = 5.0\nomega_max = 3.0\nk_v = 100.0\n\
         k_omega = 100.0\nv_min = 0.01",
    )
    .unwrap();
    let b = Body::from_table(&t, "scenario.toml").unwrap();
    assert!((b.accel_limit().unwrap() - 5.0).abs() < 1e-12);
    let _ = RawBody::default();
}

/// Simulates the sampled loop of Example 2 (x' = A x + B (u - s), u = K (x_k + delta_k) held) with
/// the follower moving at speed v0 along x plus its error velocity, the inversion of (6) and the
/// inner loop's yaw servo at `sub` physics steps a period; returns the peaks after `settle`
/// periods of (||u||, |omega|, |omega_(k+1) - omega_k|, larger wheel torque).
/// The sampled run of [`simulate`]: the control period h, the speed v0 of the follower along x,
/// the run's length and the periods it settles before the peaks count.
struct Run {
    h: f64,
    v0: f64,
    periods: usize,
    settle: usize,
}

fn simulate(
    k: &DMatrix<f64>,
    body: &Body,
    run: Run,
    noise: &mut dyn FnMut(usize) -> [f64; 4],
    leader: &mut dyn FnMut(usize) -> [f64; 2],
) -> [f64; 4] {
    let Run {
        h,
        v0,
        periods,
        settle,
    } = run;
    let sub = 10;
    let dt = h / sub as f64;
    let (a, b) = double_integrator();
    let (phi, gam) = zoh(&a, &b, dt);
    let mut x = DMatrix::<f64>::zeros(4, 1);
    let (mut omega_act, mut omega_prev) = (0.0f64, None::<f64>);
    let mut peaks = [0.0f64; 4];
    let r = (1.0 - body.k_omega * dt).max(0.0);
    for step in 0..periods {
        let d = noise(step);
        let u = k * (&x + DMatrix::from_column_slice(4, 1, &d));
        // The follower's velocity: the leader's (v0, 0) plus e_v (constant offset d).
        let (vx, vy) = (v0 + x[2], x[3]);
        let (v, th) = (vx.hypot(vy), vy.atan2(vx));
        let omega = (-th.sin() * u[0] + th.cos() * u[1]) / v.max(body.v_min);
        let a_cmd = th.cos() * u[0] + th.sin() * u[1];
        let s = leader(step);
        for _ in 0..sub {
            let moment = body.inertia() * body.k_omega * (omega - omega_act);
            let force = body.mass * a_cmd;
            let tau = body.wheel_radius * (0.5 * force.abs() + moment.abs() / body.track);
            omega_act = omega - r * (omega - omega_act);
            let input = &u - DMatrix::from_column_slice(2, 1, &s);
            x = &phi * &x + &gam * input;
            if step >= settle {
                peaks[3] = peaks[3].max(tau);
            }
        }
        if step >= settle {
            peaks[0] = peaks[0].max(u.norm());
            peaks[1] = peaks[1].max(omega.abs());
            if let Some(p) = omega_prev {
                peaks[2] = peaks[2].max((omega - p).abs());
            }
        }
        omega_prev = Some(omega);
    }
    peaks
}

// (Over 80 lines: one simulation whose every step is compared with every figure; split, the
// parts would have to hand the trajectory around.)
#[test]
fn a_simulation_with_adversarial_noise_stays_below_every_actuator_bound() {
    let text = example2_with_body("", "tau_max = 10.0\nspeed_min = 0.3\nspeed_max = 0.4");
    let spec = Spec::from_toml_str(&text.replace("speed_max = 0.1\n", ""), "t.toml").unwrap();
    let res = design(&spec).unwrap();
    let k = res.k.to_dmatrix();
    let body = spec.body.unwrap();
    let chk = check(&spec, &k, &body, None).unwrap();
    let bound = |name: &str| {
        chk.verdicts
            .iter()
            .find(|v| v.limit_name == name)
            .unwrap()
            .value
    };
    let (u_b, om_b, dom_b, tau_b) = (
        bound("u_max"),
        bound("omega_max"),
        bound("delta_omega"),
        bound("tau_max"),
    );
    // Noise at the corners of the box the Deltas enclose (|delta_i| = sqrt(Delta / 2)): the sign
    // flipping every period (the largest change of u) or by a seeded generator; the leader at rho
    // turning, or flipping with the noise. v0 = 0.35 keeps the speed above speed_min = 0.3 (the
    // error velocity stays below 0.05 m/s here).
    let n = spec.noise.unwrap();
    let (p, v) = ((n.delta_ep / 2.0).sqrt(), (n.delta_ev / 2.0).sqrt());
    let mut seed = 7u64;
    let mut coin = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        if seed & 1 == 0 { 1.0 } else { -1.0 }
    };
    let rho = spec.rho;
    let mut cases: Vec<[f64; 4]> = Vec::new();
    // 100 Hz at 0.35 m/s for 30 s, the first 10 s settling.
    let run = || Run {
        h: 0.01,
        v0: 0.35,
        periods: 3000,
        settle: 1000,
    };
    let mut flip = |s: usize| {
        let g = if s.is_multiple_of(2) { 1.0 } else { -1.0 };
        [g * p, g * p, g * v, g * v]
    };
    let mut flip_leader = |s: usize| {
        let g = if s.is_multiple_of(2) { 1.0 } else { -1.0 };
        [g * rho / 2f64.sqrt(), g * rho / 2f64.sqrt()]
    };
    cases.push(simulate(&k, &body, run(), &mut flip, &mut flip_leader));
    let mut random = |_: usize| [coin() * p, coin() * p, coin() * v, coin() * v];
    let mut angle = 0.0f64;
    let mut turning = |_: usize| {
        angle += 0.05;
        [rho * angle.cos(), rho * angle.sin()]
    };
    cases.push(simulate(&k, &body, run(), &mut random, &mut turning));
    for seen in &cases {
        println!(
            "simulated / bound: ||u|| {:.3}, |omega| {:.3}, d omega {:.3}, torque {:.3}",
            seen[0] / u_b,
            seen[1] / om_b,
            seen[2] / dom_b,
            seen[3] / tau_b
        );
        assert!(seen[0] <= u_b, "||u|| {} > {u_b}", seen[0]);
        assert!(seen[1] <= om_b, "|omega| {} > {om_b}", seen[1]);
        assert!(seen[2] <= dom_b, "d omega {} > {dom_b}", seen[2]);
        assert!(seen[3] <= tau_b, "torque {} > {tau_b}", seen[3]);
    }
    // Not vacuous: the flipping noise reaches a good part of the ||u|| bound (the worst case
    // would need the kernel's own signs; alternating signs match the high-gain part of K).
    assert!(
        cases[0][0] >= 0.3 * u_b,
        "flipping noise reached only {}",
        cases[0][0] / u_b
    );
}

/// Example 2 over b in [2, 40] (20 points) with the body of `body`.
fn example2_range(body: &str) -> String {
    example2_with_body("", body).replace("b = 20.0", "b_from = 2.0\nb_to = 40.0\nb_points = 20")
}

#[test]
fn a_b_range_design_returns_the_best_b_whose_actuators_hold() {
    // Without the body: the best b, and every point's torque figure (the check alone).
    let plain = Spec::from_toml_str(
        &example2_range("tau_max = 100.0\nspeed_min = 0.1"),
        "t.toml",
    )
    .unwrap();
    let body = plain.body.unwrap();
    let sweep = designer::sweep_b(&plain, 2.0, 40.0, 20).unwrap();
    let torque = |k: &formation_spec::Gain| {
        let c = check(&plain, k, &body, None).unwrap();
        c.verdicts
            .iter()
            .find(|v| v.limit_name == "tau_max")
            .unwrap()
            .value
    };
    let figures: Vec<(f64, f64, f64)> = sweep
        .points
        .iter()
        .filter_map(|p| Some((p.b, p.e_p_bar?, torque(p.k.as_ref()?))))
        .collect();
    for f in &figures {
        println!("b {:.2} e_p_bar {:.4e} torque {:.4e}", f.0, f.1, f.2);
    }
    let best =
        figures.iter().copied().fold(
            (0.0, f64::INFINITY, 0.0),
            |a, f| if f.1 < a.1 { f } else { a },
        );
    // A limit between the smallest torque figure and the best b's: the design must move to the
    // best b below it, and that b's bound is the smallest among the points that pass.
    let t_min = figures.iter().map(|f| f.2).fold(f64::INFINITY, f64::min);
    assert!(
        t_min < best.2,
        "the best b already has the smallest torque: no test"
    );
    let limit = 0.5 * (t_min + best.2);
    let expect = figures
        .iter()
        .filter(|f| f.2 <= limit)
        .fold(
            (0.0, f64::INFINITY, 0.0),
            |a, f| if f.1 < a.1 { *f } else { a },
        );
    let text = example2_range(&format!("tau_max = {limit}\nspeed_min = 0.1"));
    let res = design(&Spec::from_toml_str(&text, "t.toml").unwrap()).unwrap();
    assert_eq!(res.bounds.b, Some(expect.0));
    assert!((res.bounds.e_p_bar.unwrap() - expect.1).abs() <= 1e-12 * expect.1);
    assert!(res.actuators.unwrap().holds);
    // Below every point's figure: the refusal.
    let text = example2_range(&format!("tau_max = {}\nspeed_min = 0.1", 0.9 * t_min));
    let (msg, _) = refusal(&text);
    assert!(msg.contains("tau_max (the larger wheel torque"), "{msg}");
}
