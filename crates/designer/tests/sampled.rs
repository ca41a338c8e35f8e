//! The sampled-loop certificate (issue 10, part 1): never below the exact worst case, approaching
//! the continuous-time peak-to-peak figure as h -> 0, within 5 % of the worst case on the bundled
//! examples, and never exceeded by a simulation of the sampled loop between the samples.
//! `cargo test --release -p designer --test sampled -- --nocapture` prints the ratios.

use designer::design;
use designer::linalg::zoh;
use designer::sampled::{SampledBound, sampled_bound};
use designer::worst_case::worst_case;
use formation_spec::Spec;
use formation_spec::noise::NoiseBox;
use formation_spec::spec::double_integrator;
use nalgebra::DMatrix;
use std::path::Path;

mod rng;
use rng::Rng;

fn model(name: &str) -> Spec {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../models")
        .join(name);
    Spec::from_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// K = [[kp, 0, kv, 0], [0, kp, 0, kv]].
fn per_axis_gain(kp: f64, kv: f64) -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 4, &[kp, 0.0, kv, 0.0, 0.0, kp, 0.0, kv])
}

fn example2_box() -> NoiseBox {
    // Example 2's noise: uniform on (0, 8e-4) m and (0, 1e-3) m/s per component.
    NoiseBox {
        lo: [0.0; 4],
        hi: [8e-4, 8e-4, 1e-3, 1e-3],
    }
}

const NO_NOISE: NoiseBox = NoiseBox {
    lo: [0.0; 4],
    hi: [0.0; 4],
};

/// The bundled examples: (name, spec, K, noise box).
fn examples() -> Vec<(&'static str, Spec, DMatrix<f64>, NoiseBox)> {
    let ex1 = model("example1.design.toml");
    let ex2 = model("example2.design.toml");
    let k1 = design(&ex1).unwrap().k.to_dmatrix();
    let kt2 = design(&ex2).unwrap().k.to_dmatrix();
    vec![
        ("K1 on Example 1", ex1, k1, NO_NOISE),
        (
            "K2 on Example 2",
            ex2.clone(),
            per_axis_gain(-8.6539, -6.1034),
            example2_box(),
        ),
        ("Theorem 2 gains on Example 2", ex2, kt2, example2_box()),
    ]
}

fn bound(spec: &Spec, k: &DMatrix<f64>, h: f64, bx: &NoiseBox) -> SampledBound {
    sampled_bound(&spec.a, &spec.b, k, h, bx, spec.rho).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_sampled_figure_is_within_5_percent_of_the_worst_case_on_the_examples() {
    for (name, spec, k, bx) in examples() {
        let h = spec.control_period.unwrap();
        let wc = worst_case(&spec.a, &spec.b, &k, h, &bx, spec.rho).unwrap();
        let start = std::time::Instant::now();
        let s = bound(&spec, &k, h, &bx);
        let ms = start.elapsed().as_secs_f64() * 1e3;
        let ratio = s.e_p_sampled / wc.total;
        println!(
            "{name}: e_p_sampled = {:.6e} m (noise {:.3e}, leader {:.3e}, inter-sample {:.3e}, \
             tail {:.1e}), exact worst case {:.6e} m, ratio {ratio:.4} ({ms:.2} ms)",
            s.e_p_sampled, s.noise, s.leader, s.inter_sample, s.tail, wc.total
        );
        // (a) A bound on sup_t is at least the worst case at the samples (piecewise-constant s).
        assert!(ratio >= 1.0, "{name}: {ratio}");
        // (c) The goal for tightness.
        assert!(ratio <= 1.05, "{name}: {ratio}");
        // The tail is proven, positive, and negligible (the horizon stops at 1e-9 of the sum).
        assert!(
            s.tail > 0.0 && s.tail <= 1e-8 * s.e_p_sampled,
            "{name}: {s:?}"
        );
        let parts = s.noise + s.leader + s.inter_sample + s.tail;
        assert!((parts - s.e_p_sampled).abs() <= 1e-15 * s.e_p_sampled.max(1e-300) * 4.0);
        assert!(
            s.inter_sample > 0.0,
            "{name}: the current period's leader adds something"
        );
        // The noise at the samples is the exact figure of worst_case over the same box (the
        // horizons differ: worst_case sums to 1e-13, this one to a tail of 1e-9).
        assert!(
            (s.noise - wc.noise_only).abs() <= 1e-8 * wc.total,
            "{name}: {} vs {}",
            s.noise,
            wc.noise_only
        );
    }
}

#[test]
fn the_sampled_figure_is_never_below_the_worst_case_on_random_loops() {
    let (a, b) = double_integrator();
    let mut rng = Rng(10);
    for case in 0..40 {
        // Random K in the stable region (kp, kv < 0), h within the sampled loop's stability.
        let kp = -rng.range(0.5, 60.0);
        let kv = -rng.range(0.5, 60.0);
        let k = per_axis_gain(kp, kv);
        let h = rng.range(1e-3, 2e-2);
        let rad =
            designer::linalg::spectral_radius(&designer::linalg::zoh_closed_loop(&a, &b, &k, h));
        if rad >= 0.999 {
            continue;
        }
        let mut lo = [0.0; 4];
        let mut hi = [0.0; 4];
        for ch in 0..4 {
            let (x, y) = (rng.range(-2e-3, 2e-3), rng.range(-2e-3, 2e-3));
            (lo[ch], hi[ch]) = (x.min(y), x.max(y));
        }
        let bx = NoiseBox { lo, hi };
        let rho = rng.range(0.0, 0.1);
        let wc = worst_case(&a, &b, &k, h, &bx, rho).unwrap();
        let s = sampled_bound(&a, &b, &k, h, &bx, rho).unwrap();
        assert!(
            s.e_p_sampled >= wc.total && s.tail > 0.0,
            "case {case}: K = ({kp}, {kv}), h = {h}: {} < {}",
            s.e_p_sampled,
            wc.total
        );
    }
}

/// Simulates the sampled loop of one axis pair with `sub` steps per period (the exact
/// transition over each sub-step, s constant on it) and returns the largest ||e_p|| seen after
/// `settle` periods.
fn simulate(
    k: &DMatrix<f64>,
    h: f64,
    periods: usize,
    settle: usize,
    sub: usize,
    noise: &mut dyn FnMut(usize) -> [f64; 4],
    leader: &mut dyn FnMut(usize, usize) -> [f64; 2],
) -> f64 {
    let (a, b) = double_integrator();
    let (phi, gam) = zoh(&a, &b, h / sub as f64);
    let mut x = DMatrix::<f64>::zeros(4, 1);
    let mut worst: f64 = 0.0;
    for step in 0..periods {
        let d = noise(step);
        let meas = &x + DMatrix::from_column_slice(4, 1, &d);
        let u = k * meas;
        for j in 0..sub {
            let s = leader(step, j);
            let input = &u - DMatrix::from_column_slice(2, 1, &s);
            x = &phi * &x + &gam * input;
            if step >= settle {
                worst = worst.max(x[0].hypot(x[1]));
            }
        }
    }
    worst
}

#[test]
fn a_simulation_between_the_samples_stays_below_the_bound() {
    // K2 and an underdamped gain (whose kernels change sign, so the worst noise switches), with
    // Example 2's box and rho: random admissible inputs, then the worst case's own inputs.
    let h = 0.01;
    let rho = 0.04;
    let bx = example2_box();
    let (a, b) = double_integrator();
    let mut rng = Rng(12);
    for k in [per_axis_gain(-8.6539, -6.1034), per_axis_gain(-30.0, -3.0)] {
        let s = sampled_bound(&a, &b, &k, h, &bx, rho).unwrap();
        let wc = worst_case(&a, &b, &k, h, &bx, rho).unwrap();
        let mut random_noise =
            |_: usize| -> [f64; 4] { std::array::from_fn(|ch| rng.range(bx.lo[ch], bx.hi[ch])) };
        let mut angle = 0.0f64;
        let mut random_leader = |_: usize, _: usize| -> [f64; 2] {
            angle += 0.3;
            [rho * angle.cos(), rho * angle.sin()]
        };
        let seen = simulate(&k, h, 3000, 1500, 8, &mut random_noise, &mut random_leader);
        assert!(
            seen <= s.e_p_sampled,
            "random inputs: {seen} > {}",
            s.e_p_sampled
        );
        // The attaining inputs of worst_case at step `at`: the noise sequence, and the leader at
        // rho along the noise peak's direction d with the sign of the leader's kernel
        // g(t) = -C M^(t-1) Gamma, so that the two add: ||e_p|| = noise_only + leader_only.
        let at = wc.horizon + 50;
        let seq = wc.worst_noise(&bx, at);
        let (phi, gam) = zoh(&a, &b, h);
        let m = &phi + &gam * &k;
        let mut pw = DMatrix::<f64>::identity(4, 4);
        let mut g = Vec::new();
        for _ in 0..at {
            g.push(-(&pw * &gam)[(0, 0)]);
            pw = &m * &pw;
        }
        let d = [0, 1].map(|i| wc.axes[i].sign * wc.axes[i].noise_peak / wc.noise_only);
        let mut worst_noise = |step: usize| seq[step.min(at)];
        let mut worst_leader = |step: usize, _: usize| -> [f64; 2] {
            // The leader's acceleration over period `step` reaches `at` through lag at - step.
            let lag = at.saturating_sub(step);
            let sign = if lag >= 1 && g[lag - 1] < 0.0 {
                -1.0
            } else {
                1.0
            };
            [sign * rho * d[0], sign * rho * d[1]]
        };
        let seen = simulate(&k, h, at + 1, 0, 8, &mut worst_noise, &mut worst_leader);
        // The simulation is exact (ZOH transitions), so it reaches the worst case at `at` up to
        // rounding (1e-9 relative) and stays below the bound between the samples too.
        assert!(
            seen <= s.e_p_sampled,
            "worst inputs: {seen} > {}",
            s.e_p_sampled
        );
        assert!(
            seen >= wc.total * (1.0 - 1e-9),
            "worst inputs reach only {seen} < {}",
            wc.total
        );
        println!(
            "simulated worst {seen:.6e} m, exact worst case {:.6e} m, bound {:.6e} m",
            wc.total, s.e_p_sampled
        );
    }
}

/// The continuous-time peak-to-peak figure of the loop e' = (A + BK) e + BK delta - B s (no
/// sampling), per axis: sup over delta(t) in the box and ||s(t)|| <= rho of ||e_p||, computed by a
/// midpoint sum of the kernels C e^(A_cl t) B K1 and C e^(A_cl t) B with step dt over [0, T].
/// Returns the figure and a bound on the midpoint rule's remainder, (dt / 4) int |f'| (the
/// midpoint error of |f| over a cell is at most dt^2 / 4 sup |f'| on the cell).
fn continuous_figure(kp: f64, kv: f64, bx: &NoiseBox, rho: f64, dt: f64, t_end: f64) -> (f64, f64) {
    let acl = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, kp, kv]);
    let b1 = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let step = (&acl * dt).exp();
    let mut x = (&acl * (dt / 2.0)).exp(); // e^(A_cl t) at the first midpoint
    let (mut pos, mut neg, mut lead, mut deriv) = ([0.0; 2], [0.0; 2], 0.0, 0.0);
    let n = (t_end / dt).ceil() as usize;
    for _ in 0..n {
        let xb = &x * &b1; // e^(A_cl t) B
        let (f_p, f_v, g) = (xb[0] * kp, xb[0] * kv, xb[0]);
        let xab = &x * &acl * &b1; // d/dt e^(A_cl t) B
        let m = |ch: usize| bx.lo[ch].abs().max(bx.hi[ch].abs());
        // |d/dt| of the figure's integrand: both axes' noise channels and the leader.
        let noise_d: f64 = (0..2)
            .map(|axis| xab[0].abs() * (kp.abs() * m(axis) + kv.abs() * m(axis + 2)))
            .sum();
        deriv += (noise_d + rho * xab[0].abs()) * dt;
        for axis in 0..2 {
            for (f, ch) in [(f_p, axis), (f_v, axis + 2)] {
                let (a, b) = (f * bx.lo[ch], f * bx.hi[ch]);
                pos[axis] += a.max(b) * dt;
                neg[axis] += (-a).max(-b) * dt;
            }
        }
        lead += g.abs() * dt;
        x = &step * &x;
    }
    let peak = |a: usize| f64::max(pos[a], neg[a]);
    (peak(0).hypot(peak(1)) + rho * lead, dt / 4.0 * deriv)
}

/// The per-axis closed loop A_cl = [[0, 1], [kp, kv]] of (8)-(9).
fn closed_loop(kp: f64, kv: f64) -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 2, &[0.0, 1.0, kp, kv])
}

/// [`continuous_figure`] at a 1e-5 s quadrature over 40 time constants of the slowest pole of
/// e'' = kv e' + kp e: e^(-40) of the kernel is left beyond T, far below every tolerance here.
fn continuous_figure_settled(kp: f64, kv: f64, bx: &NoiseBox, rho: f64) -> (f64, f64) {
    let slowest = designer::linalg::eigenvalues(&closed_loop(kp, kv))
        .iter()
        .map(|z| -z[0])
        .fold(f64::INFINITY, f64::min);
    continuous_figure(kp, kv, bx, rho, 1e-5, 40.0 / slowest)
}

#[test]
fn at_small_periods_the_sampled_figure_approaches_the_continuous_one() {
    let bx = NoiseBox {
        lo: [-8e-4, -8e-4, -1e-3, -1e-3],
        hi: [8e-4, 8e-4, 1e-3, 1e-3],
    };
    let (a, b) = double_integrator();
    let rho = 0.04;
    // K2 (poles -2.25, -3.85) and an underdamped gain (poles -1.5 +- 5.3 i).
    for (kp, kv) in [(-8.6539, -6.1034), (-30.0, -3.0)] {
        let (cont, remainder) = continuous_figure_settled(kp, kv, &bx, rho);
        let mut last_gap = f64::INFINITY;
        for h in [1e-2, 1e-3, 1e-4] {
            let s = sampled_bound(&a, &b, &per_axis_gain(kp, kv), h, &bx, rho).unwrap();
            let gap = (s.e_p_sampled - cont).abs();
            // The zero-order hold delays the feedback by h / 2 on average and the inter-sample
            // peak moves the figure by the change of the kernels over one period: both change
            // the kernels by at most h ||A_cl|| relative to first order, so the figures differ
            // by at most h ||A_cl||_F times the figure, plus the continuous figure's remainder.
            let tol = h * closed_loop(kp, kv).norm() * cont + remainder;
            println!(
                "K = ({kp}, {kv}), h = {h:e}: sampled {:.8e}, continuous {cont:.8e}, gap {gap:.3e} \
                 (tolerance {tol:.3e})",
                s.e_p_sampled
            );
            assert!(gap <= tol, "h = {h}: gap {gap:e} > {tol:e}");
            assert!(gap < last_gap, "the gap shrinks with h");
            last_gap = gap;
        }
    }
}

/// 20 random specs through the designer's own path (issue 10's test list): a random spec (rho,
/// noise bounds, control period), a random K in the stable region of its sampled loop, and
/// `designer::certify` at b = 2 b_K (where Theorem 2 certifies K), whose result carries the
/// sampled-loop figure of `sampled.rs` for the box the Deltas enclose. That figure is never below
/// the exact worst case of `worst_case.rs` for the same ZOH loop and box, and at small h both
/// approach the continuous-time figure. `-- --nocapture` prints the ratio range.
// (Over 80 lines: one loop over the random specs with the checks of each; the spec generator
// and the checks read best together.)
#[test]
fn on_20_random_specs_the_designers_sampled_figure_is_never_below_the_exact_worst_case() {
    let mut rng = Rng(2026);
    let (mut accepted, mut tried) = (0, 0);
    let (mut lo_ratio, mut hi_ratio) = (f64::INFINITY, 0.0f64);
    while accepted < 20 {
        tried += 1;
        assert!(tried < 400, "too few stable random loops");
        let kp = -rng.range(0.5, 60.0);
        let kv = -rng.range(0.5, 60.0);
        let h = rng.range(1e-3, 2e-2);
        let (pos, vel, rho) = (
            rng.range(0.0, 2e-3),
            rng.range(0.0, 2e-3),
            rng.range(0.0, 0.1),
        );
        let k = per_axis_gain(kp, kv);
        let (a, b) = double_integrator();
        let rad =
            designer::linalg::spectral_radius(&designer::linalg::zoh_closed_loop(&a, &b, &k, h));
        // alpha = 0.1: K certifies where A + BK + alpha/2 I is Hurwitz, i.e. kv < -0.1 with kp < 0.
        let Some(b_k) = designer::theorem2::certify_threshold(&a, &b, &k, 0.1) else {
            continue;
        };
        if rad >= 0.999 {
            continue;
        }
        let text = format!(
            "method = \"theorem2\"\nalpha = 0.1\nrho = {rho}\neps0 = 1e-3\ncontrol_period = {h}\n\
             [theorem2]\nb = {}\n[noise]\npos_bound = {pos}\nvel_bound = {vel}\nconvention = \"norm2\"\n",
            2.0 * b_k
        );
        let spec = Spec::from_toml_str(&text, "random spec").unwrap();
        let res = designer::certify(&spec, &k).unwrap_or_else(|e| panic!("{text}: {e}"));
        let s = res
            .sampled
            .expect("a control period gives the sampled figure");
        let bx = spec.noise_box();
        let wc = worst_case(&spec.a, &spec.b, &k, h, &bx, rho).unwrap();
        let ratio = s.e_p_sampled / wc.total;
        // worst_case sums lags until ||M^t|| < 1e-13 of the first term, and its per-lag terms
        // have either sign (a box need not contain 0), so its truncation may move it by 1e-12
        // relative at most; the sampled figure adds a positive proven tail and the inter-sample
        // peak on top of the same lags, so it must be at least wc.total (1 - 1e-12).
        assert!(
            s.e_p_sampled >= wc.total * (1.0 - 1e-12),
            "case {accepted}: K = ({kp}, {kv}), h = {h}, box {bx:?}, rho = {rho}: \
             {} < {}",
            s.e_p_sampled,
            wc.total
        );
        lo_ratio = lo_ratio.min(ratio);
        hi_ratio = hi_ratio.max(ratio);
        // As h -> 0 (five of the cases): the sampled figure and the worst case approach the
        // continuous-time figure, within the tolerance of
        // at_small_periods_the_sampled_figure_approaches_the_continuous_one (h ||A_cl||_F of the
        // figure, plus the continuous figure's quadrature remainder).
        if accepted < 5 {
            let (cont, remainder) = continuous_figure_settled(kp, kv, &bx, rho);
            let h_small = 1e-4;
            let s_small = sampled_bound(&a, &b, &k, h_small, &bx, rho).unwrap();
            let wc_small = worst_case(&a, &b, &k, h_small, &bx, rho).unwrap();
            let tol = h_small * closed_loop(kp, kv).norm() * cont + remainder;
            for (name, v) in [
                ("sampled", s_small.e_p_sampled),
                ("worst case", wc_small.total),
            ] {
                assert!(
                    (v - cont).abs() <= tol,
                    "case {accepted}, h = {h_small}: {name} {v:e} vs continuous {cont:e} (tol {tol:e})"
                );
            }
            println!(
                "case {accepted}: h -> 1e-4: sampled {:.6e}, worst {:.6e}, continuous {cont:.6e}",
                s_small.e_p_sampled, wc_small.total
            );
        }
        println!(
            "case {accepted}: K = ({kp:.3}, {kv:.3}), h = {h:.4}, rho = {rho:.4}: sampled {:.6e}, \
             worst {:.6e}, ratio {ratio:.5}",
            s.e_p_sampled, wc.total
        );
        accepted += 1;
    }
    println!(
        "20 random specs ({tried} drawn): ratio sampled / worst in [{lo_ratio:.5}, {hi_ratio:.5}]"
    );
    assert!(lo_ratio >= 1.0 - 1e-12);
}
