//! What several designer test files share: a Theorem 2 spec every test varies one key of.

/// A valid Theorem 2 spec (Example 2's noise bounds in the norm2 convention, b = 15).
pub const THEOREM2: &str = r#"
method = "theorem2"
alpha = 0.8
rho = 0.04
eps0 = 1e-2
[theorem2]
b = 15.0
omega = [-1.0, -1.0, 5.0, -5.0]
[noise]
pos_bound = 8e-4
vel_bound = 1e-3
convention = "norm2"
"#;

/// `base` with its first `from` replaced by `to` (a test bug if `from` is not there).
pub fn variant(base: &str, from: &str, to: &str) -> String {
    assert!(base.contains(from), "test bug: `{from}` not in the spec");
    base.replacen(from, to, 1)
}
