//! Honest certification failures (issue 8): a K that Theorem 2 cannot certify at the spec's b is
//! reported as such, with the b range where it does certify; the solver's own failures are typed;
//! the iteration limit is a setting; AlmostSolved is accepted only as an inexact, certified point.

use designer::theorem2::certify_threshold;
use designer::{DesignError, ResultMethod, Status, certify, design};
use formation_spec::Spec;
use nalgebra::DMatrix;
use std::path::Path;

fn model(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../models")
        .join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn spec(text: &str) -> Spec {
    Spec::from_toml_str(text, "test.toml").unwrap_or_else(|e| panic!("spec: {e}"))
}

/// Example 2's spec at another b.
fn example2_at(b: f64) -> Spec {
    spec(&model("example2.design.toml").replace("b = 20.0", &format!("b = {b:?}")))
}

/// Example 1's designed gains (the README's gains.json).
fn k1() -> DMatrix<f64> {
    let res = design(&spec(&model("example1.design.toml"))).unwrap();
    res.k.to_dmatrix()
}

/// The adjoint operator X -> F^T X + X F + (1/b) G^T X G of (29)'s Schur form on symmetric
/// matrices, in the basis E_ii, E_ij + E_ji (i < j), with F = A + BK + (alpha/2) I and G = BK.
fn adjoint_on_symmetric(f: &DMatrix<f64>, g: &DMatrix<f64>, b: f64) -> DMatrix<f64> {
    let n = f.nrows();
    let basis: Vec<DMatrix<f64>> = (0..n)
        .flat_map(|j| (0..=j).map(move |i| (i, j)))
        .map(|(i, j)| {
            let mut e = DMatrix::zeros(n, n);
            e[(i, j)] = 1.0;
            e[(j, i)] = 1.0;
            e
        })
        .collect();
    // Coordinates of a symmetric matrix in that basis: its upper triangle.
    let coords = |m: &DMatrix<f64>| -> Vec<f64> {
        (0..n)
            .flat_map(|j| (0..=j).map(move |i| (i, j)))
            .map(|(i, j)| m[(i, j)])
            .collect()
    };
    let d = basis.len();
    let mut op = DMatrix::zeros(d, d);
    for (c, e) in basis.iter().enumerate() {
        let image = f.transpose() * e + e * f + g.transpose() * e * g / b;
        for (r, v) in coords(&image).into_iter().enumerate() {
            op[(r, c)] = v;
        }
    }
    op
}

/// The symmetric matrix with coordinates `x` in the basis of [`adjoint_on_symmetric`].
fn from_coords(x: &[f64], n: usize) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(n, n);
    let mut it = x.iter();
    for j in 0..n {
        for i in 0..=j {
            let v = *it.next().unwrap();
            m[(i, j)] = v;
            m[(j, i)] = m[(i, j)];
        }
    }
    m
}

#[test]
fn the_readme_case_is_reported_as_not_certifying_with_its_b_range() {
    // `designer certify models/example2.design.toml --gains gains.json` with Example 1's gains.
    let k = k1();
    let err = certify(&example2_at(20.0), &k).unwrap_err();
    let b_k = match &err {
        DesignError::NotCertified {
            b: Some(b),
            b_threshold: Some(b_k),
            ..
        } => {
            assert_eq!(*b, 20.0);
            *b_k
        }
        other => panic!("expected NotCertified, got {other}"),
    };
    let msg = err.to_string();
    for part in [
        "test.toml",
        "K does not certify at b = 20",
        "LMI (29) infeasible for this K at this b",
        "b > b_K",
    ] {
        assert!(msg.contains(part), "`{msg}` should contain `{part}`");
    }
    assert!(
        !msg.contains("iteration"),
        "never an iteration count: {msg}"
    );
    // The threshold is where the solver's certification starts to succeed: 1 % above it the
    // program is solved and certified, and its bound (38) is finite.
    assert!(b_k > 20.0 && b_k < 48.2, "b_K = {b_k}");
    let above = certify(&example2_at(b_k * 1.01), &k).unwrap();
    assert_eq!(above.method, ResultMethod::CertifyTheorem2);
    assert!(above.bounds.e_p_bar.unwrap().is_finite());
    let at_48 = certify(&example2_at(48.2), &k).unwrap();
    assert!(at_48.certified && at_48.bounds.e_p_bar.unwrap().is_finite());
}

#[test]
fn the_threshold_is_where_29_has_a_solution() {
    // Independent of the designer's formula, per axis (K = K1 (x) I, A, B likewise, and every
    // LMI here is invariant under permuting the axes). Below b_K a dual certificate proves (29)
    // infeasible: X >= 0, X != 0 with L_b^*(X) = mu X, mu >= 0, gives <L_b(R), X> = mu <R, X>
    // >= 0 for every R > 0, while L_b(R) < 0 would make it negative. Above b_K the same
    // eigenvalue is negative and L_b(R) = -I has a solution R > 0: a point of (29) as delta -> 0.
    let s = example2_at(20.0);
    let k = k1();
    let b_k = certify_threshold(&s.a, &s.b, &k, s.alpha).expect("F is Hurwitz for K1");
    let a1 = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b1 = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let k1_axis = DMatrix::from_row_slice(1, 2, &[k[(0, 0)], k[(0, 2)]]);
    let f = &a1 + &b1 * &k1_axis + DMatrix::identity(2, 2) * (s.alpha / 2.0);
    let g = &b1 * &k1_axis;
    let top = |b: f64| {
        let op = adjoint_on_symmetric(&f, &g, b);
        let mu = op
            .complex_eigenvalues()
            .iter()
            .map(|z| z.re)
            .fold(f64::NEG_INFINITY, f64::max);
        (op, mu)
    };
    let (op, mu) = top(b_k * 0.99);
    assert!(mu > 0.0, "largest eigenvalue {mu} below b_K");
    let svd = (op.clone() - DMatrix::identity(3, 3) * mu).svd(false, true);
    let i_min = svd.singular_values.imin();
    // Rounding of a 3 x 3 eigenproblem with entries of order 1e2-1e3: 1e-9 relative is far above
    // it, and far below the other singular values (a simple eigenvalue).
    assert!(
        svd.singular_values[i_min] < 1e-9 * op.norm(),
        "{}",
        svd.singular_values
    );
    let x = from_coords(svd.v_t.unwrap().row(i_min).transpose().as_slice(), 2);
    let x = if x.trace() < 0.0 { -x } else { x };
    let eigs = x.symmetric_eigenvalues();
    assert!(
        eigs.min() >= -1e-9 * eigs.max(),
        "X is a PSD dual certificate: eigenvalues {eigs}"
    );
    let (_, mu_above) = top(b_k * 1.01);
    assert!(mu_above < 0.0, "largest eigenvalue {mu_above} above b_K");
    // R from L_b(R) = F R + R F^T + (1/b) G R G^T = -I, by vectorisation.
    let b = b_k * 1.01;
    let eye = DMatrix::<f64>::identity(2, 2);
    let l = eye.kronecker(&f) + f.kronecker(&eye) + g.kronecker(&g) / b;
    let r = l
        .lu()
        .solve(&DMatrix::from_column_slice(4, 1, &[-1.0, 0.0, 0.0, -1.0]))
        .unwrap();
    let r = DMatrix::from_column_slice(2, 2, r.as_slice());
    assert!(
        r.symmetric_eigenvalues().min() > 0.0,
        "R > 0 with L_b(R) = -I above b_K: {r}"
    );
}

#[test]
fn a_range_below_the_threshold_names_the_threshold() {
    let text = model("example2.design.toml").replace("b = 20.0", "b_from = 5.0\nb_to = 20.0");
    let err = certify(&spec(&text), &k1()).unwrap_err();
    assert!(
        matches!(
            err,
            DesignError::NotCertified {
                b: None,
                b_threshold: Some(_),
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("any b in [5, 20]"), "{err}");
    // A range reaching above b_K certifies at its best b, which lies above b_K.
    let text = model("example2.design.toml").replace("b = 20.0", "b_from = 5.0\nb_to = 60.0");
    let res = certify(&spec(&text), &k1()).unwrap();
    let s = example2_at(20.0);
    let b_k = certify_threshold(&s.a, &s.b, &k1(), s.alpha).unwrap();
    assert!(res.bounds.b.unwrap() > b_k);
}

#[test]
fn the_iteration_limit_is_a_spec_key() {
    let text = model("example2.design.toml") + "\n[solver]\nmax_iter = 3\n";
    let s = spec(&text);
    assert_eq!(s.solver.max_iter, 3);
    let err = design(&s).unwrap_err();
    match &err {
        DesignError::Solver {
            status, iterations, ..
        } => {
            assert_eq!(*status, Status::MaxIterations);
            assert!(*iterations <= 3);
        }
        other => panic!("expected a solver error, got {other}"),
    }
    assert!(err.to_string().contains("max_iter = 3"), "{err}");
    // The default is today's 400, and a limit outside [1, 1e6] is refused by name.
    assert_eq!(
        spec(&model("example2.design.toml")).solver.max_iter,
        formation_spec::spec::DEFAULT_MAX_ITER
    );
    let bad = Spec::from_toml_str(
        &(model("example2.design.toml") + "\n[solver]\nmax_iter = 0\n"),
        "bad.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(bad.contains("`solver.max_iter` = 0"), "{bad}");
}

#[test]
fn almost_solved_is_kept_only_as_an_inexact_certified_point() {
    // Decision: an AlmostSolved point is kept when, and only when, it passes the f64 certificate
    // (every bound is computed from the returned point, so it holds for that point), and the
    // result says so: solver status AlmostSolved and an assumption naming it. Few iterations
    // make Clarabel stop at its reduced tolerances.
    let mut seen_almost = false;
    for max_iter in 1..=30 {
        let text = model("example2.design.toml") + &format!("\n[solver]\nmax_iter = {max_iter}\n");
        let Ok(res) = design(&spec(&text)) else {
            continue;
        };
        let noted = res.assumptions.iter().any(|a| a.contains("AlmostSolved"));
        match res.solver.status {
            Status::AlmostSolved => {
                seen_almost = true;
                assert!(noted, "max_iter {max_iter}: AlmostSolved without a note");
            }
            Status::Solved => assert!(!noted, "max_iter {max_iter}: a note on a Solved result"),
            other => panic!("max_iter {max_iter}: a result with status {other}"),
        }
        assert!(res.certificate.lmis.iter().all(|l| l.max_eigenvalue < 0.0));
    }
    assert!(
        seen_almost,
        "no max_iter in 1..=30 gave AlmostSolved: the rule went untested"
    );
}
