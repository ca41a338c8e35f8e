//! Theorem 2's input bound (`theorem2.u_max`, issue 10): the commands u = K e stay within u_max
//! on the certified set {e^T R^-1 e <= c}, checked here independently of the designer's own
//! certificate; a u_max no gain can meet is refused naming the key; without the key nothing changes.

use designer::linalg::from_rows;
use designer::{DesignResult, certify, design};
use formation_spec::Spec;
use nalgebra::DMatrix;
use std::path::Path;

fn example2(extra_theorem2: &str, method: &str) -> Spec {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/example2.design.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let text = text
        .replace("method = \"theorem2\"", &format!("method = \"{method}\""))
        .replace("[theorem2]", &format!("[theorem2]\n{extra_theorem2}"));
    let text = format!("{text}\n[min_bound]\ns_max = 50.0\n");
    Spec::from_toml_str(&text, "example2 with theorem2.u_max").unwrap_or_else(|e| panic!("{e}"))
}

/// max ||K e|| over the certified ellipsoid {e^T P e <= 1}, P = R^-1 / c (c = bounds.level):
/// sqrt(lambda_max(K P^-1 K^T)), from the result's K, R and c alone.
fn max_command_on_ellipsoid(res: &DesignResult) -> f64 {
    let (k, r) = (res.k.to_dmatrix(), from_rows(&res.r));
    let c = res
        .bounds
        .level
        .expect("a Theorem 2 result has its level c");
    let p_inv = r * c; // (R^-1 / c)^-1
    let m = &k * p_inv * k.transpose();
    m.symmetric_eigenvalues().max().sqrt()
}

#[test]
fn the_designed_commands_stay_within_u_max_on_the_certified_set() {
    for (method, u_max) in [
        ("theorem2", 0.2),
        ("theorem2", 0.08),
        ("min-bound", 0.1),
        ("min-bound", 0.07),
    ] {
        // Example 2's designs without the bound need sup ||K e|| = 0.573 (Theorem 2) and
        // 0.17 m/s^2 (min-bound) on their sets.
        let free = design(&example2("", method)).unwrap();
        let free_peak = max_command_on_ellipsoid(&free);
        let spec = example2(&format!("u_max = {u_max}"), method);
        let res = design(&spec).unwrap_or_else(|e| panic!("{method}, u_max = {u_max}: {e}"));
        let peak = max_command_on_ellipsoid(&res);
        println!(
            "{method}, u_max = {u_max}: max ||K e|| = {peak:.6e}, e_p_bar = {:.4e} (free {:.4e})",
            res.bounds.e_p_bar.unwrap(),
            free.bounds.e_p_bar.unwrap()
        );
        // The LMI is imposed with the relative margin 1e-7 (u_max^2 (1 - margin)), so the
        // independent figure may not exceed u_max beyond the f64 rounding of a 2 x 2 eigenvalue.
        assert!(peak <= u_max * (1.0 + 1e-12), "{method}: {peak} > {u_max}");
        // The bound binds: far below the free design's figure, so the constraint did the work.
        assert!(peak < free_peak && peak >= 0.5 * u_max, "{method}: {peak}");
        let reported = res.bounds.u_bar.expect("u_bar with theorem2.u_max");
        assert!(
            (reported - peak).abs() <= 1e-9 * peak,
            "{reported} vs {peak}"
        );
        // A smaller command costs a larger bound: the bound is no better than the free one.
        assert!(res.bounds.e_p_bar.unwrap() >= free.bounds.e_p_bar.unwrap() * (1.0 - 1e-6));
        // The certificate re-checks it in f64 among its LMIs.
        assert!(
            res.certificate
                .lmis
                .iter()
                .any(|l| l.name.contains("theorem2.u_max") && l.max_eigenvalue < 0.0)
        );
    }
}

#[test]
fn certify_imposes_the_bound_on_a_given_k() {
    // The gains designed at u_max = 0.08 certify with the bound at u_max = 0.1.
    let k = design(&example2("u_max = 0.08", "theorem2"))
        .unwrap()
        .k
        .to_dmatrix();
    let res = certify(&example2("u_max = 0.1", "theorem2"), &k).unwrap();
    assert!(max_command_on_ellipsoid(&res) <= 0.1 * (1.0 + 1e-12));
}

#[test]
fn a_u_max_below_rho_is_refused_naming_the_key() {
    // In the steady state with a constant leader acceleration s the follower's command must be
    // s itself (the error settles where K e = s), a point of the certified set: sup ||K e|| >=
    // rho = 0.04 for every gain, so u_max = 0.02 cannot be met.
    for method in ["theorem2", "min-bound"] {
        let err = design(&example2("u_max = 0.02", method))
            .unwrap_err()
            .to_string();
        assert!(err.contains("`theorem2.u_max` = 0.02"), "{method}: {err}");
        assert!(err.contains("cannot be met"), "{method}: {err}");
    }
    let err = Spec::from_toml_str(
        "method = \"theorem2\"\nalpha = 0.8\nrho = 0.04\neps0 = 1e-3\n[theorem2]\nb = 20.0\nu_max = -1.0\n\
         [noise]\ndelta_ep = 1e-6\ndelta_ev = 1e-6\n",
        "neg.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("`theorem2.u_max` = -1"), "{err}");
}

#[test]
fn without_the_key_or_when_it_does_not_bind_the_design_is_unchanged() {
    let free = design(&example2("", "theorem2")).unwrap();
    assert!(free.bounds.u_bar.is_none());
    let json = serde_json::to_string(&free).unwrap();
    assert!(!json.contains("u_bar") && !json.contains("theorem2.u_max"));
    // u_max above the free design's figure: the same point (one solve), the bound reported.
    let loose = design(&example2("u_max = 10.0", "theorem2")).unwrap();
    assert_eq!(loose.k, free.k);
    assert_eq!(loose.bounds.e_p_bar, free.bounds.e_p_bar);
    let k: DMatrix<f64> = loose.k.to_dmatrix();
    assert_eq!(k.nrows(), 2);
}
