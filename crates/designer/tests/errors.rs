//! Bad input gets a clear error that names the key and the value (one test each).

use designer::{DesignError, certify, design};
use formation_spec::Spec;
use nalgebra::DMatrix;

mod common;

use common::{THEOREM2, variant};

fn spec_with(from: &str, to: &str) -> Result<Spec, DesignError> {
    Spec::from_toml_str(&variant(THEOREM2, from, to), "bad.toml").map_err(DesignError::from)
}

fn message(r: Result<Spec, DesignError>) -> String {
    r.expect_err("the spec must be refused").to_string()
}

fn assert_names(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "error `{msg}` should contain `{p}`");
    }
}

#[test]
fn the_good_spec_is_accepted() {
    design(&spec_with("b = 15.0", "b = 15.0").unwrap()).unwrap();
}

#[test]
fn alpha_must_be_positive() {
    assert_names(
        &message(spec_with("alpha = 0.8", "alpha = 0.0")),
        &["bad.toml", "`alpha` = 0", "must lie in [1e-6, 100] 1/s"],
    );
    assert_names(
        &message(spec_with("alpha = 0.8", "alpha = -2.5")),
        &["`alpha` = -2.5"],
    );
}

#[test]
fn b_must_be_positive() {
    assert_names(
        &message(spec_with("b = 15.0", "b = -1.0")),
        &["`theorem2.b` = -1", "must lie in (0, 10000]"],
    );
    assert_names(
        &message(spec_with("b = 15.0", "b = 0.0")),
        &["`theorem2.b` = 0"],
    );
}

#[test]
fn eps0_must_lie_below_min_alpha_two_lambda() {
    assert_names(
        &message(spec_with("eps0 = 1e-2", "eps0 = 0.9")),
        &["`eps0` = 0.9", "[1e-9, 0.8) 1/s: below alpha = 0.8"],
    );
    assert_names(
        &message(spec_with("eps0 = 1e-2", "eps0 = 0.0")),
        &["`eps0` = 0"],
    );
    // With lambda = 0.2, min(alpha, 2 lambda) = 0.4.
    assert_names(
        &message(spec_with("eps0 = 1e-2", "eps0 = 0.5\nlambda = 0.2")),
        &["`eps0` = 0.5", "below min(alpha, 2 lambda) = 0.4"],
    );
}

#[test]
fn a_must_be_square() {
    let msg = message(spec_with(
        "rho = 0.04",
        "rho = 0.04\nA = [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]\nB = [[0.0], [1.0]]",
    ));
    assert_names(&msg, &["`A` = 2 x 3", "square"]);
}

#[test]
fn b_rows_must_match_a() {
    let msg = message(spec_with(
        "rho = 0.04",
        "rho = 0.04\nA = [[0.0, 1.0], [0.0, 0.0]]\nB = [[0.0], [1.0], [1.0]]",
    ));
    assert_names(&msg, &["`B` = 3 x 1", "as many rows as A (2)"]);
}

#[test]
fn ragged_matrix_rows_are_named() {
    let msg = message(spec_with(
        "rho = 0.04",
        "rho = 0.04\nA = [[0.0, 1.0], [0.0]]\nB = [[0.0], [1.0]]",
    ));
    assert_names(&msg, &["`A[1]`", "has 1 entries, row 0 has 2"]);
}

#[test]
fn nan_is_refused_where_it_stands() {
    assert_names(
        &message(spec_with("alpha = 0.8", "alpha = nan")),
        &["`alpha` = NaN", "finite"],
    );
    assert_names(
        &message(spec_with("rho = 0.04", "rho = inf")),
        &["`rho` = inf", "finite"],
    );
    let msg = message(spec_with(
        "rho = 0.04",
        "rho = 0.04\nA = [[0.0, nan], [0.0, 0.0]]\nB = [[0.0], [1.0]]",
    ));
    assert_names(&msg, &["`A[0][1]` = NaN"]);
    assert_names(
        &message(spec_with("pos_bound = 8e-4", "pos_bound = nan")),
        &["`noise.pos_bound` = NaN"],
    );
}

#[test]
fn unknown_keys_are_refused() {
    assert_names(
        &message(spec_with("rho = 0.04", "rho = 0.04\nrhoo = 1.0")),
        &["bad.toml", "unknown field `rhoo`"],
    );
    assert_names(
        &message(spec_with("b = 15.0", "b = 15.0\nbee = 2.0")),
        &["unknown field `bee`"],
    );
}

#[test]
fn unknown_method_and_convention_are_refused() {
    assert_names(
        &message(spec_with("\"theorem2\"", "\"theorem3\"")),
        &["`method` = \"theorem3\"", "theorem1"],
    );
    assert_names(
        &message(spec_with("\"norm2\"", "\"box\"")),
        &["`noise.convention` = \"box\""],
    );
    assert_names(
        &message(spec_with("convention = \"norm2\"", "")),
        &["`noise.convention`", "explicit convention"],
    );
}

#[test]
fn omega_signs_follow_theorem2() {
    let msg = message(spec_with(
        "omega = [-1.0, -1.0, 5.0, -5.0]",
        "omega = [1.0, -1.0, 5.0, -5.0]",
    ));
    assert_names(&msg, &["`theorem2.omega`", "Omega_beta1, Omega_beta2 < 0"]);
}

#[test]
fn infeasible_lmis_are_an_error_not_a_result() {
    // An unstable mode that B cannot reach: (14) and (29) have no solution.
    let s = spec_with(
        "rho = 0.04",
        "rho = 0.04\nA = [[1.0, 0.0], [0.0, 0.0]]\nB = [[0.0], [1.0]]",
    )
    .unwrap();
    let err = design(&s).unwrap_err();
    assert!(matches!(err, DesignError::Infeasible { .. }), "{err}");
    assert_names(
        &err.to_string(),
        &["bad.toml", "infeasible", "PrimalInfeasible"],
    );
}

#[test]
fn gains_of_the_wrong_shape_or_nan_are_refused() {
    let s = spec_with("b = 15.0", "b = 15.0").unwrap();
    let err = certify(&s, &DMatrix::from_element(2, 2, -1.0)).unwrap_err();
    assert_names(&err.to_string(), &["`K` = 2 x 2", "m x n = 2 x 4"]);
    let mut k = DMatrix::from_row_slice(2, 4, &[-8.0, 0.0, -6.0, 0.0, 0.0, -8.0, 0.0, -6.0]);
    k[(1, 1)] = f64::NAN;
    assert_names(
        &certify(&s, &k).unwrap_err().to_string(),
        &["`K` = NaN", "finite"],
    );
}

#[test]
fn destabilising_gains_cannot_be_certified() {
    let s = spec_with("b = 15.0", "b = 15.0").unwrap();
    let k = DMatrix::from_row_slice(2, 4, &[1.0, 0.0, -6.0, 0.0, 0.0, 1.0, 0.0, -6.0]);
    // kp > 0 makes A + BK unstable, so A + BK + (alpha/2) I is not Hurwitz and (29) has no
    // solution at any b: refused as such from K, before any solve, never as a bound.
    let err = certify(&s, &k).unwrap_err();
    assert!(
        matches!(
            err,
            DesignError::NotCertified {
                b: Some(15.0),
                b_threshold: None,
                ..
            }
        ),
        "{err}"
    );
    assert_names(
        &err.to_string(),
        &["bad.toml", "does not certify at b = 15", "nor at any b"],
    );
    // Theorem 1's certification: (14) needs the same F Hurwitz.
    let t1 = Spec::from_toml_str(
        "method = \"theorem1\"\nalpha = 0.8\nrho = 0.04\neps0 = 1e-3\n",
        "t1.toml",
    )
    .unwrap();
    let err = certify(&t1, &k).unwrap_err();
    assert!(
        matches!(err, DesignError::NotCertified { b: None, .. }),
        "{err}"
    );
    assert_names(&err.to_string(), &["t1.toml", "LMI (14) infeasible"]);
}

#[test]
fn values_no_robot_has_are_refused_before_any_solve() {
    // Issue 18: rho = 1e300 was "certified" (e_p_sampled 5e298 m), b = 1e12 ended in an
    // internal message. Each is refused at load, naming the key, the value and its range.
    for (from, to, parts) in [
        (
            "rho = 0.04",
            "rho = 1e300",
            &["`rho` = 1e300", "[0, 100] m/s^2"][..],
        ),
        (
            "b = 15.0",
            "b = 1e12",
            &["`theorem2.b` = 1e12", "(0, 10000]"],
        ),
        (
            "pos_bound = 8e-4",
            "pos_bound = 3.0",
            &["`noise.pos_bound` = 3", "[0, 1] m"],
        ),
        (
            "alpha = 0.8",
            "alpha = 1e9",
            &["`alpha` = 1e9", "[1e-6, 100] 1/s"],
        ),
        (
            "omega = [-1.0, -1.0, 5.0, -5.0]",
            "omega = [-1.0, -1e-9, 5.0, -5.0]",
            &[
                "`theorem2.omega[1]` = -1e-9",
                "magnitude must lie in [1e-6, 1e6]",
            ],
        ),
        (
            "convention = \"norm2\"",
            "convention = \"norm2\"\n[body]\nmass = 1e9",
            &["`body.mass` = 1e9", "(0, 10000] kg"],
        ),
        (
            "rho = 0.04",
            "rho = 0.04\nA = [[0.0, 1.0], [0.0, 1e300]]\nB = [[0.0], [1.0]]",
            &["`A[1][1]` = 1e300", "[-1e6, 1e6]"],
        ),
    ] {
        assert_names(&message(spec_with(from, to)), parts);
    }
    // The edges are accepted: a range is inclusive where the table says so.
    for (from, to) in [("rho = 0.04", "rho = 100.0"), ("rho = 0.04", "rho = 0.0")] {
        spec_with(from, to).unwrap();
    }
}

#[test]
fn a_missing_required_key_is_named_with_its_place_not_line_1() {
    for key in ["method", "alpha", "rho", "eps0"] {
        let text: String = THEOREM2
            .lines()
            .filter(|l| !l.starts_with(&format!("{key} =")))
            .map(|l| format!("{l}\n"))
            .collect();
        let msg = Spec::from_toml_str(&text, "bad.toml")
            .unwrap_err()
            .to_string();
        assert_names(
            &msg,
            &["bad.toml", &format!("`{key}` = (absent)"), "top level"],
        );
        assert!(!msg.contains("line 1"), "{msg}");
    }
}
