//! The chain design (issue 10 part 3): each link's rho covers its leader's ||u|| bound, its
//! wheels deliver its commands, and one figure agrees with an independent computation.

use designer::actuators::input_peaks;
use designer::design_chain;
use designer::linalg::zoh;
use formation_spec::Spec;
use formation_spec::spec::double_integrator;
use nalgebra::DMatrix;

const SPEC: &str = "method = \"theorem2\"\nalpha = 0.8\nrho = 0.04\neps0 = 1e-3\neps0_cap = 1e-2\n\
control_period = 0.01\n[theorem2]\nb_from = 2.0\nb_to = 20.0\nb_points = 10\n[noise]\n\
pos_bound = 8e-4\nvel_bound = 1e-3\nconvention = \"norm2\"\n[body]\nlength = 0.2\nwidth = 0.15\n\
mass = 1.0\nwheel_radius = 0.03\ntrack = 0.14\nspeed_min = 0.4\nspeed_max = 0.6\n";

#[test]
fn every_link_covers_its_leader_and_its_wheels_deliver_its_commands() {
    let spec = Spec::from_toml_str(SPEC, "chain.toml").unwrap();
    let chain = design_chain(&spec, 5).unwrap();
    assert_eq!(chain.links.len(), 4);
    assert_eq!(chain.links[0].rho, 0.04);
    for (i, l) in chain.links.iter().enumerate() {
        let a = l.result.actuators.as_ref().unwrap();
        let value = |n: &str| a.verdicts.iter().find(|v| v.limit_name == n).unwrap().value;
        assert!(a.holds, "link {}: {:?}", l.robot, a.binding());
        // The rho it assumes is its leader's u_max, which covers the leader's ||u|| bound.
        if i > 0 {
            let leader = &chain.links[i - 1];
            let u_lead = leader.result.actuators.as_ref().unwrap().peaks.u();
            assert_eq!(Some(l.rho), leader.u_max);
            assert!(
                l.rho >= u_lead,
                "link {}: rho {} < {u_lead}",
                l.robot,
                l.rho
            );
            // Rounded up to 4 digits, no more.
            assert!(l.rho <= u_lead * (1.0 + 1e-3));
        }
        // Its wheels deliver every command: tau_max >= the torque figure, |a| <= accel_limit.
        assert!(l.tau_max >= value("tau_max") && l.accel_limit >= value("a_max"));
        // The sampled bound is of this link's rho.
        assert_eq!(l.result.sampled.as_ref().unwrap().rho, l.rho);
        assert!(l.e_p_sampled.unwrap() > 0.0);
    }
    assert_eq!(chain.links[3].u_max, None, "the tail leads nobody");
    // The acceleration bound grows along the chain (the DC gain from s to u is 1 and the noise
    // adds to it), never shrinks.
    assert!(chain.links.windows(2).all(|w| w[1].rho > w[0].rho));
}

#[test]
fn a_hard_torque_limit_is_refused_naming_the_link() {
    let text = SPEC.replace("speed_max = 0.6", "speed_max = 0.6\ntau_max = 0.014");
    let spec = Spec::from_toml_str(&text, "chain.toml").unwrap();
    let e = design_chain(&spec, 10).unwrap_err().to_string();
    assert!(
        e.contains("chain link") && e.contains("tau_max = 0.014"),
        "{e}"
    );
    let text = format!("u_max = 0.1\n{SPEC}");
    let spec = Spec::from_toml_str(&text, "chain.toml").unwrap();
    let e = design_chain(&spec, 10).unwrap_err().to_string();
    assert!(
        e.contains("chain link 2") && e.contains("cap u_max = 0.1"),
        "{e}"
    );
}

/// sup ||u_k|| over noise in the Deltas and ||s|| <= rho, from the full 4 x 4 loop with a fine
/// sub-step sum for the leader (an independent computation: no per-axis reduction, no Lyapunov
/// tail, 400 lags of the leader's integral at 200 sub-steps each).
fn u_figure_4x4(k: &DMatrix<f64>, h: f64, sp: f64, sv: f64, rho: f64) -> (f64, f64) {
    let (a, b) = double_integrator();
    let (phi, gam) = zoh(&a, &b, h);
    let m = &phi + &gam * k;
    let unit = |i: usize| DMatrix::from_fn(4, 1, |r, _| if r == i { 1.0 } else { 0.0 });
    // Lag 0: u_k = K delta_k; lags j >= 1: K M^(j-1) Gamma K delta_(k-j).
    let mut noise = (k * unit(0)).norm() * sp + (k * unit(2)).norm() * sv;
    let mut leader = 0.0f64;
    let sub = 200;
    let ds = h / sub as f64;
    let ex = DMatrix::from_column_slice(2, 1, &[1.0, 0.0]);
    let vs: Vec<DMatrix<f64>> = (0..sub)
        .map(|i| zoh(&a, &b, h - (i as f64 + 0.5) * ds).0 * &b * &ex)
        .collect();
    let mut pw = DMatrix::<f64>::identity(4, 4);
    for _ in 0..5000 {
        let y = &pw * &gam * k;
        noise += (k * &y * unit(0)).norm() * sp + (k * &y * unit(2)).norm() * sv;
        // int_0^h |K M^(j-1) e^(A (h - s)) B e_x| ds, midpoint at 200 sub-steps.
        let kp = k * &pw;
        leader += vs.iter().map(|v| (&kp * v).norm() * ds).sum::<f64>();
        pw = &m * &pw;
        if pw.norm() < 1e-14 {
            break;
        }
    }
    (noise, rho * leader)
}

#[test]
fn the_u_bound_of_a_link_agrees_with_an_independent_computation() {
    let spec = Spec::from_toml_str(SPEC, "chain.toml").unwrap();
    let chain = design_chain(&spec, 3).unwrap();
    let l = &chain.links[1];
    let k = l.result.k.to_dmatrix();
    let n = spec.noise.unwrap();
    let (sp, sv) = (n.delta_ep.sqrt(), n.delta_ev.sqrt());
    let peaks = input_peaks(&spec.a, &spec.b, &k, 0.01, [sp, sv], l.rho).unwrap();
    let (noise, leader) = u_figure_4x4(&k, 0.01, sp, sv, l.rho);
    println!(
        "noise {:.9e} vs {noise:.9e}, leader {:.9e} vs {leader:.9e}",
        peaks.u_noise, peaks.u_leader
    );
    // The noise share is an exact sum in both (the library adds a tail <= 1e-9 of the figure).
    assert!(
        (peaks.u_noise - noise).abs() <= 1e-8 * noise,
        "{} vs {noise}",
        peaks.u_noise
    );
    // The leader share: the library's 16-node midpoint rule plus its remainder bound (per lag
    // <= h^2 / 64 ||w||, about h / 64 = 1.6e-4 of the integral) is above the fine sum, by less
    // than that remainder (5e-4 relative leaves room for the fine sum's own 1e-8 error).
    assert!(
        peaks.u_leader >= leader * (1.0 - 1e-8),
        "{} < {leader}",
        peaks.u_leader
    );
    assert!(
        peaks.u_leader <= leader * (1.0 + 5e-4),
        "{} vs {leader}",
        peaks.u_leader
    );
    assert_eq!(l.rho, chain.links[0].u_max.unwrap());
}
