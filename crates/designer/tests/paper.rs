//! The paper's examples through the designer's library, against docs/paper.md's independent figures
//! and closed forms computed here.

use designer::{DesignError, certify, design, sweep_b};
use formation_spec::Spec;
use nalgebra::DMatrix;

fn spec(text: &str) -> Spec {
    Spec::from_toml_str(text, "test.toml").unwrap_or_else(|e| panic!("spec: {e}"))
}

/// K = [[kp, 0, kv, 0], [0, kp, 0, kv]].
fn per_axis_gain(kp: f64, kv: f64) -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 4, &[kp, 0.0, kv, 0.0, 0.0, kp, 0.0, kv])
}

fn rel(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs()
}

fn theorem2_spec(eps0: f64, b: &str) -> String {
    format!(
        "method = \"theorem2\"\nalpha = 0.8\nrho = 0.04\neps0 = {eps0:e}\n\
         [theorem2]\n{b}\nomega = [-1.0, -1.0, 5.0, -5.0]\n\
         [noise]\npos_bound = 8e-4\nvel_bound = 1e-3\nconvention = \"norm2\"\n"
    )
}

const THEOREM1_K1: &str = "method = \"theorem1\"\nalpha = 0.8\nrho = 0.04\neps0 = 1e-6\n";

#[test]
fn theorem2_example2_gain_is_independent_of_eps0() {
    // Apart from the cap 1/eps0_cap, Theorem 2's program is homogeneous (docs/paper.md, "One
    // eps0, two roles"): K and the bound (38) do not depend on eps0_cap, and delta, beta1, beta2,
    // gamma1 scale with 1/eps0_cap (here eps0_cap = eps0). The two solves are the same program up to that scaling, so
    // they agree to the solver's tolerance on the optimum (1e-4 relative: the Omega optimum fixes
    // the scalars only to about 1e-5 relative across margins, docs/paper.md).
    let res: Vec<_> = [1e-2, 1e-4]
        .into_iter()
        .map(|eps0| {
            (
                eps0,
                design(&spec(&theorem2_spec(eps0, "b = 20.0"))).unwrap(),
            )
        })
        .collect();
    for (eps0, r) in &res {
        let (kp, kv) = (r.k[(0, 0)], r.k[(0, 2)]);
        // kv = -b exactly (docs/paper.md, "Why kv is minus b"): the objective sees kv only
        // through 2 kv + alpha + kv^2 / b, stationary at kv = -b, so a solve stopped at relative
        // gap 1e-8 (Clarabel's tol_gap_rel) leaves kv off by up to sqrt(1e-8) b = 1e-4 b.
        assert!(
            (kv + 20.0).abs() <= 1e-4 * 20.0,
            "eps0 {eps0}: kv = {kv}, b = 20"
        );
        // kp has no closed form: the paper's figure, which the cvxpy reference reproduces to 3e-5
        // relative (the optimum fixes K to about that, docs/paper.md).
        assert!(rel(kp, -19.7207) < 1e-4, "eps0 {eps0}: kp = {kp}");
        assert_eq!(
            (r.k[(0, 1)], r.k[(0, 3)], r.k[(1, 0)], r.k[(1, 2)]),
            (0.0, 0.0, 0.0, 0.0)
        );
        assert!(r.certified);
        assert!(r.certificate.lmis.iter().all(|l| l.max_eigenvalue < 0.0));
    }
    let ((e1, a), (e2, b)) = (&res[0], &res[1]);
    for (name, x, y) in [
        ("kp", a.k[(0, 0)], b.k[(0, 0)]),
        ("kv", a.k[(0, 2)], b.k[(0, 2)]),
        ("delta eps0", a.delta * e1, b.delta * e2),
        (
            "gamma1 eps0",
            a.gamma1.unwrap() * e1,
            b.gamma1.unwrap() * e2,
        ),
        ("beta2 eps0", a.beta2.unwrap() * e1, b.beta2.unwrap() * e2),
        // (38) is sqrt(scale-free / xi), and xi = alpha - eps0 differs between the two specs.
        (
            "e_p_bar sqrt(xi)",
            a.bounds.e_p_bar.unwrap() * a.xi.sqrt(),
            b.bounds.e_p_bar.unwrap() * b.xi.sqrt(),
        ),
    ] {
        assert!(
            rel(x, y) < 1e-4,
            "{name}: {x} at eps0 = {e1}, {y} at eps0 = {e2}"
        );
    }
}

#[test]
fn theorem2_bound_38_matches_notes() {
    // docs/paper.md: (38) with rho = 0.04, xi = 0.8 - 1e-3, Delta = 2 a^2, at b = 20: 1.339e-2.
    let text =
        theorem2_spec(1e-3, "b = 20.0").replace("eps0 = 1e-3", "eps0 = 1e-3\neps0_cap = 1e-2");
    let res = design(&spec(&text)).unwrap();
    let e_p_bar = res.bounds.e_p_bar.unwrap();
    // The figure of docs/paper.md (the cvxpy reference's); (38) depends on the scalars, which
    // trade along the optimum within 1.5e-3 relative at an equal objective: 1e-3.
    assert!(rel(e_p_bar, 1.339e-2) < 1e-3, "e_p_bar = {e_p_bar}");
    // (38) as the paper writes it, from the returned scalars: the result reports that formula.
    let (b1, b2, g1, d) = (
        res.beta1.unwrap(),
        res.beta2.unwrap(),
        res.gamma1.unwrap(),
        res.delta,
    );
    let xi = 0.8 - 1e-3;
    let (dp, dv) = (2.0 * 8e-4f64.powi(2), 2.0 * 1e-3f64.powi(2));
    let want =
        (20.0 * g1 / (xi * b1) * dp + 20.0 * g1 / (xi * b2) * dv + g1 * 0.04f64.powi(2) / (d * xi))
            .sqrt();
    assert!(rel(e_p_bar, want) < 1e-12);
    // The a-posteriori position bound uses lambda_max(R_pp) <= gamma1: never looser than (38).
    assert!(res.bounds.e_p_bar_a_posteriori.unwrap() <= e_p_bar);
    // Independently of (38): the exact worst steady-state ||e_p|| of the loop (peak-to-peak gain
    // of its impulse responses, sampled finely at h = 1e-3 s so it approximates the continuous
    // loop the bound is for) over the box the Deltas enclose and ||s^l|| <= rho stays below it.
    let s = spec(&text);
    let k = res.k.to_dmatrix();
    let bx = s.noise.unwrap().enclosed_box();
    let wc = designer::worst_case::worst_case(&s.a, &s.b, &k, 1e-3, &bx, s.rho).unwrap();
    assert!(
        wc.total < e_p_bar,
        "worst case {} above the certified {e_p_bar}",
        wc.total
    );
}

#[test]
fn theorem2_sweep_finds_the_best_b_and_marks_degenerate_points() {
    // docs/paper.md: the best (38) over b is 1.182e-2 at b near 12; below b of about 2.45 the optimum
    // is degenerate.
    let text =
        theorem2_spec(1e-3, "b = 20.0").replace("eps0 = 1e-3", "eps0 = 1e-3\neps0_cap = 1e-2");
    let sw = sweep_b(&spec(&text), 1.0, 40.0, 79).unwrap();
    assert!(
        rel(sw.e_p_bar_min, 1.182e-2) < 1e-3,
        "e_p_bar_min = {}",
        sw.e_p_bar_min
    );
    assert!((sw.b_min - 12.0).abs() <= 1.0, "b_min = {}", sw.b_min);
    for pt in &sw.points {
        if pt.b < 2.3 {
            assert!(
                pt.e_p_bar.is_none(),
                "b = {} should have no non-trivial optimum",
                pt.b
            );
        }
        if pt.b > 3.0 {
            assert!(pt.e_p_bar.is_some(), "b = {}: {:?}", pt.b, pt.note);
            assert!(pt.e_p_bar.unwrap() >= sw.e_p_bar_min);
        }
    }
    assert!(sw.points.iter().any(|p| {
        p.note
            .as_deref()
            .is_some_and(|n| n.contains("no non-trivial optimum"))
    }));
}

#[test]
fn theorem2_refuses_the_degenerate_optimum() {
    let err = design(&spec(&theorem2_spec(1e-2, "b = 2.0"))).unwrap_err();
    assert!(matches!(err, DesignError::Degenerate { .. }), "{err}");
    assert!(err.to_string().contains("K is meaningless"), "{err}");
}

#[test]
fn per_component_noise_is_not_a_certificate() {
    let text = theorem2_spec(1e-3, "b = 20.0").replace("\"norm2\"", "\"per-component\"");
    let res = design(&spec(&text)).unwrap();
    assert!(!res.certified);
    let norm2 = design(&spec(&theorem2_spec(1e-3, "b = 20.0"))).unwrap();
    assert!(norm2.certified);
    assert!(res.bounds.e_p_bar.unwrap() < norm2.bounds.e_p_bar.unwrap());
}

/// The controllability Gramian W of (F, B): F W + W F^T + B B^T = 0, by vectorisation.
fn gramian(f: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let n = f.nrows();
    let eye = DMatrix::<f64>::identity(n, n);
    let op = eye.kronecker(f) + f.kronecker(&eye);
    let rhs = -(b * b.transpose());
    let vec_rhs = DMatrix::from_column_slice(n * n, 1, rhs.as_slice());
    let w = op.lu().solve(&vec_rhs).unwrap();
    DMatrix::from_column_slice(n, n, w.as_slice())
}

#[test]
fn certify_k1_reaches_the_gramian_infimum() {
    // docs/paper.md: for fixed K the best radius is r* = sqrt(rho^2 lambda_max(W) / xi), W the Gramian of
    // A + BK + (alpha/2) I; r* = 5.647e-3 m for K1. The margin inflates the certified r slightly.
    let s = spec(THEOREM1_K1);
    let k = per_axis_gain(-19.7203, -47.1743);
    let res = certify(&s, &k).unwrap();
    let f = &s.a + &s.b * &k + DMatrix::identity(4, 4) * 0.4;
    let w = gramian(&f, &s.b);
    let r_star = (0.04f64.powi(2) * w.symmetric_eigenvalues().max() / s.xi()).sqrt();
    assert!(rel(r_star, 5.647e-3) < 1e-4, "closed form r* = {r_star}");
    let r = res.bounds.r.unwrap();
    assert!(
        r_star <= r && r <= r_star * (1.0 + 1e-4),
        "r = {r}, r* = {r_star}"
    );
}

#[test]
fn certify_k2_with_norm2_noise() {
    // docs/paper.md: the best bound provable for K2 at b = 20 (Delta = 2 a^2) is 9.11e-3.
    let s = spec(&theorem2_spec(1e-3, "b = 20.0"));
    let res = certify(&s, &per_axis_gain(-8.6539, -6.1034)).unwrap();
    let e_p_bar = res.bounds.e_p_bar.unwrap();
    assert!(rel(e_p_bar, 9.11e-3) < 1e-3, "e_p_bar = {e_p_bar}");
    assert_eq!(res.method, designer::ResultMethod::CertifyTheorem2);
    assert_eq!(res.k[(0, 0)], -8.6539);
}

#[test]
fn theorem1_without_budget_is_unbounded() {
    let err = design(&spec(THEOREM1_K1)).unwrap_err();
    assert!(matches!(err, DesignError::Unbounded { .. }), "{err}");
    assert!(
        err.to_string().contains("s_max"),
        "the error says what to add: {err}"
    );
}

#[test]
fn theorem1_with_budget_63() {
    // docs/paper.md's figures, which the cvxpy reference reproduces: delta = 124.67 (the objective,
    // unique: 1e-3), r = 6.557e-3 m (r moves by <= 8e-4 on the optimal face: 1e-3), K =
    // (-19.78, -48.25) (the optimum is flat in K, about 0.5 %: 1 %).
    let s = spec(&format!("{THEOREM1_K1}[theorem1]\ns_max = 63.0\n"));
    let res = design(&s).unwrap();
    assert!(rel(res.delta, 124.67) < 1e-3, "delta = {}", res.delta);
    assert!(
        rel(res.bounds.r.unwrap(), 6.557e-3) < 1e-3,
        "r = {}",
        res.bounds.r.unwrap()
    );
    assert!(
        rel(res.k[(0, 0)], -19.78) < 1e-2 && rel(res.k[(0, 2)], -48.25) < 1e-2,
        "K = {:?}",
        res.k[0]
    );
    // (15) recomputed from the returned R and delta.
    let r_mat = designer::linalg::from_rows(&res.r);
    let want =
        (0.04f64.powi(2) * r_mat.symmetric_eigenvalues().max() / (res.delta * s.xi())).sqrt();
    assert!(rel(res.bounds.r.unwrap(), want) < 1e-12);
    // The gain budget holds and is active (the max-delta optimum spends it): ||S||_2 = 63 to the
    // solver's feasibility tolerance (1e-8 relative, with room for the margin).
    let s_mat = designer::linalg::from_rows(&res.s);
    let s_norm = s_mat.singular_values().max();
    assert!(
        (63.0 * (1.0 - 1e-4)..=63.0 * (1.0 + 1e-6)).contains(&s_norm),
        "||S|| = {s_norm}"
    );
    // Independently: for the returned K no (R, delta) gives a radius below the Gramian infimum
    // r*(K) = sqrt(rho^2 lambda_max(W) / xi) (docs/paper.md, "The best radius for a fixed K"),
    // and the design's own R, delta do not fall below it.
    let k = res.k.to_dmatrix();
    let f = &s.a + &s.b * &k + DMatrix::identity(4, 4) * (s.alpha / 2.0);
    let w = gramian(&f, &s.b);
    let r_star = (0.04f64.powi(2) * w.symmetric_eigenvalues().max() / s.xi()).sqrt();
    let r = res.bounds.r.unwrap();
    assert!(
        r >= r_star * (1.0 - 1e-9),
        "r = {r} below the infimum {r_star}"
    );
}

#[test]
fn per_axis_reduction_gives_the_full_problem_solution() {
    for text in [
        format!("{THEOREM1_K1}[theorem1]\ns_max = 30.0\n"),
        theorem2_spec(1e-2, "b = 15.0"),
        theorem2_spec(1e-2, "b = 15.0").replace("theorem2\"", "min-bound\"")
            + "[min_bound]\ns_max = 20.0\n",
    ] {
        let reduced = design(&spec(&text)).unwrap();
        let full = design(&spec(&format!("reduce_axes = false\n{text}"))).unwrap();
        assert!(reduced.assumptions.iter().any(|a| a.contains("per axis")));
        assert!(full.assumptions.iter().any(|a| a.contains("full (A, B)")));
        // Theorem 1's objective delta is unique, but its optimal face is flat in R and K (docs/paper.md),
        // so r = f(lambda_max(R)) moves with where the solver lands on it (about 1e-4 seen).
        let (key, tol): (fn(&designer::DesignResult) -> f64, f64) =
            if reduced.method == designer::ResultMethod::Theorem1 {
                assert!(rel(reduced.bounds.r.unwrap(), full.bounds.r.unwrap()) < 1e-3);
                (|r| r.delta, 1e-6)
            } else {
                // Theorem 2's objective is unique; the scalars along its optimum trade off within the
                // solver's tolerance (beta1 moved by 1.5e-3 relative at an equal objective), so the
                // bound derived from them agrees to 1e-3, the objective to 1e-6 and K to 1e-4.
                assert!(
                    rel(
                        reduced.bounds.e_p_bar.unwrap(),
                        full.bounds.e_p_bar.unwrap()
                    ) < 1e-3
                );
                // The minimum-bound program is ill-conditioned (docs/paper.md): its optimum agrees to 1e-4.
                match reduced.method.as_str() {
                    "theorem2" => (
                        |r| {
                            -r.beta1.unwrap() - r.beta2.unwrap() + 5.0 * r.gamma1.unwrap()
                                - 5.0 * r.delta
                        },
                        1e-6,
                    ),
                    _ => (|r| r.bounds.e_p_bar.unwrap(), 1e-4),
                }
            };
        assert!(
            rel(key(&reduced), key(&full)) < tol,
            "{}: {} vs {}",
            reduced.method,
            key(&reduced),
            key(&full)
        );
        if text.contains("theorem2\"") {
            for (a, b) in reduced.k.iter().zip(full.k.iter()) {
                assert!(
                    (a - b).abs() <= 1e-4 * (1.0 + b.abs()),
                    "K {:?} vs {:?}",
                    reduced.k,
                    full.k
                );
            }
        } else {
            // The max-delta optimum is flat in K (docs/paper.md): compare loosely.
            for (a, b) in reduced.k.iter().zip(full.k.iter()) {
                assert!(
                    (a - b).abs() <= 1e-2 * (1.0 + b.abs()),
                    "K {:?} vs {:?}",
                    reduced.k,
                    full.k
                );
            }
        }
    }
}

#[test]
fn sampled_closed_loop_is_checked() {
    // K1's fast pole at about -47 s^-1 is sampled badly at 50 ms: the ZOH loop is unstable.
    let ok = spec(&format!("control_period = 0.01\n{THEOREM1_K1}"));
    let res = certify(&ok, &per_axis_gain(-19.7203, -47.1743)).unwrap();
    assert!(res.certificate.discrete_spectral_radius.unwrap() < 1.0);
    let bad = spec(&format!("control_period = 0.05\n{THEOREM1_K1}"));
    let err = certify(&bad, &per_axis_gain(-19.7203, -47.1743)).unwrap_err();
    assert!(err.to_string().contains("spectral radius"), "{err}");
}

#[test]
fn min_bound_design_beats_theorem2_and_keeps_its_budget() {
    let t2 = design(&spec(&theorem2_spec(1e-2, "b = 20.0"))).unwrap();
    let text = theorem2_spec(1e-2, "b = 20.0").replace("theorem2\"", "min-bound\"")
        + "[min_bound]\ns_max = 40.0\n";
    let mb = design(&spec(&text)).unwrap();
    assert!(mb.bounds.e_p_bar.unwrap() < t2.bounds.e_p_bar.unwrap());
    // Its bound must be what certifying its own K can prove (or better: certify re-optimises R).
    let cert = certify(&spec(&theorem2_spec(1e-2, "b = 20.0")), &mb.k.to_dmatrix()).unwrap();
    assert!(cert.bounds.e_p_bar.unwrap() <= mb.bounds.e_p_bar.unwrap() * (1.0 + 1e-4));
}

#[test]
fn remark5_velocity_design_is_a_separate_solve() {
    let pos = design(&spec(&theorem2_spec(1e-2, "b = 20.0"))).unwrap();
    let vel = design(&spec(&theorem2_spec(
        1e-2,
        "b = 20.0\ntarget = \"velocity\"",
    )))
    .unwrap();
    // Remark 5's R_r = diag(1/eps0, 1/eps0, gamma1, gamma1): gamma1 caps R_vv, so sqrt(gamma1 c)
    // is the velocity bound, and it is at least the a-posteriori sqrt(lambda_max(R_vv) c).
    let c = vel.bounds.level.unwrap();
    let e_v_bar = vel.bounds.e_v_bar.unwrap();
    assert!(rel(e_v_bar, (vel.gamma1.unwrap() * c).sqrt()) < 1e-12);
    let r = designer::linalg::from_rows(&vel.r);
    let r_vv = r.view((2, 2), (2, 2)).clone_owned();
    assert!(r_vv.symmetric_eigenvalues().max() <= vel.gamma1.unwrap());
    assert!(vel.bounds.e_v_bar_a_posteriori.unwrap() <= e_v_bar * (1.0 + 1e-9));
    // A different R_r gives a different design.
    assert!(
        (vel.k[(0, 0)] - pos.k[(0, 0)]).abs() > 1e-3
            || (vel.k[(0, 2)] - pos.k[(0, 2)]).abs() > 1e-3
    );
}
