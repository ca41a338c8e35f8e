//! The documented range of every numeric key of a design spec (the table of docs/designer.md,
//! "Ranges"), the one home of those numbers: [`crate::spec`] and [`crate::body`] check each
//! value against its range before any solve, and the designer's command line its flags
//! (`--from`, `--to`, `--points`, `--robots`, `--box`) against the same ranges.
//!
//! A range is not a statement about the theorems (they hold for any positive rho or b); it says
//! which values a wheeled robot in a formation can have, wide enough for any such robot and
//! narrow enough that the conic solver sees data it can scale. Values outside are refused,
//! naming the key and the value (`rho = 1e300`, `theorem2.b = 1e12`), never solved into a
//! "certified" figure of 1e298 m or a solver failure.

use std::fmt;

/// An interval of admissible values: `[lo, hi]`, or `(lo, hi]` when `lo_open`, or `[lo, hi)`
/// when `hi_open`, with the unit the key is in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// The lower end.
    pub lo: f64,
    /// Whether the lower end is excluded.
    pub lo_open: bool,
    /// The upper end.
    pub hi: f64,
    /// Whether the upper end is excluded.
    pub hi_open: bool,
    /// The unit ("m/s^2", "1/s"; "" for a number without one).
    pub unit: &'static str,
}

impl Range {
    /// `(lo, hi]`.
    pub const fn above(lo: f64, hi: f64, unit: &'static str) -> Range {
        Range {
            lo,
            lo_open: true,
            hi,
            hi_open: false,
            unit,
        }
    }

    /// `[lo, hi]`.
    pub const fn closed(lo: f64, hi: f64, unit: &'static str) -> Range {
        Range {
            lo,
            lo_open: false,
            hi,
            hi_open: false,
            unit,
        }
    }

    /// `[lo, hi)`.
    pub const fn below(lo: f64, hi: f64, unit: &'static str) -> Range {
        Range {
            lo,
            lo_open: false,
            hi,
            hi_open: true,
            unit,
        }
    }

    /// Whether `v` lies in the range (NaN never does).
    pub fn contains(&self, v: f64) -> bool {
        let lo_ok = if self.lo_open {
            v > self.lo
        } else {
            v >= self.lo
        };
        let hi_ok = if self.hi_open {
            v < self.hi
        } else {
            v <= self.hi
        };
        lo_ok && hi_ok
    }

    /// The range with its upper end lowered to `hi` (open): `eps0 < min(alpha, 2 lambda)`.
    pub fn capped_below(self, hi: f64) -> Range {
        if hi <= self.hi {
            Range {
                hi,
                hi_open: true,
                ..self
            }
        } else {
            self
        }
    }

    /// The rule a value outside breaks, for error messages: "must lie in (0, 100] m/s^2 (the
    /// ranges of docs/designer.md)".
    pub fn rule(&self) -> String {
        format!("must lie in {self} (the ranges of docs/designer.md)")
    }
}

impl fmt::Display for Range {
    /// `(0, 100] m/s^2`, the way the docs' table writes it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}{}, {}{}",
            if self.lo_open { "(" } else { "[" },
            number(self.lo),
            number(self.hi),
            if self.hi_open { ")" } else { "]" },
        )?;
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}

/// A number as the messages and the docs write it: Rust's shortest form (`0.04`, `20`,
/// `0.0005`), or with an exponent when that is shorter and the plain form is long (`1e300`
/// rather than 301 digits, `1e-9`, `1e6`).
pub fn number(v: f64) -> String {
    let plain = v.to_string();
    let exp = format!("{v:e}");
    if plain.len() > 6 && exp.len() < plain.len() {
        exp
    } else {
        plain
    }
}

/// `alpha` of (14) and (29), 1/s: the decay rate of the certified ellipsoid. At 100 1/s the
/// error's time constant is 10 ms, the FMU's control period.
pub const ALPHA: Range = Range::closed(1e-6, 100.0, "1/s");
/// `rho`, the bound on the leader's acceleration (Assumption 2): up to 10 g.
pub const RHO: Range = Range::closed(0.0, 100.0, "m/s^2");
/// `lambda`, the decay rate of the formation's shape (Assumption 1).
pub const LAMBDA: Range = Range::closed(1e-6, 1000.0, "1/s");
/// `eps0` of (16); its upper end is lowered to min(alpha, 2 lambda) so that xi > 0.
pub const EPS0: Range = Range::below(1e-9, 100.0, "1/s");
/// `eps0_cap`, the velocity cap 1/eps0_cap of R_r in (28b) (Theorem 2, min-bound). Below 1e-6
/// the cap (above 1e6) leaves the solver's data badly scaled: at 1e-9 Example 2's solve ends in
/// a spurious dual infeasibility.
pub const EPS0_CAP: Range = Range::closed(1e-6, 10.0, "1/s");
/// `margin`, the relative margin of every strict inequality.
pub const MARGIN: Range = Range::below(1e-12, 0.1, "");
/// `[solver] max_iter` and `--max-iter`.
pub const MAX_ITER: Range = Range::closed(1.0, 1e6, "");
/// `control_period`, the FMU's sampling period h.
pub const CONTROL_PERIOD: Range = Range::closed(1e-5, 1.0, "s");
/// Every entry of `A` and `B` of (8).
pub const DYNAMICS_ENTRY: Range = Range::closed(-1e6, 1e6, "");
/// Every entry of a gain K (a gains file's `K`).
pub const GAIN_ENTRY: Range = Range::closed(-1e6, 1e6, "");
/// `theorem1.s_max`, `min_bound.s_max`: the gain budget ||S||_2.
pub const S_MAX: Range = Range::above(0.0, 1e6, "");
/// `u_max`, `theorem1.u_max`, `theorem2.u_max`: bounds on ||u|| (the followers' rho).
pub const U_MAX: Range = Range::above(0.0, 1000.0, "m/s^2");
/// `theorem2.b`, `b_from`, `b_to`, `--from`, `--to`: the scalar b of (29).
pub const B: Range = Range::above(0.0, 1e4, "");
/// `theorem2.b_points`, `--points`: the points of a b range.
pub const B_POINTS: Range = Range::closed(2.0, 1e5, "");
/// `|theorem2.omega[i]|`, the weights of Theorem 2's objective (their signs are the theorem's).
pub const OMEGA: Range = Range::closed(1e-6, 1e6, "");
/// `noise.pos_bound` and the position entries of `--box`: per-component position noise.
pub const POS_BOUND: Range = Range::closed(0.0, 1.0, "m");
/// `noise.vel_bound` and the velocity entries of `--box`: per-component velocity noise.
pub const VEL_BOUND: Range = Range::closed(0.0, 10.0, "m/s");
/// `noise.delta_ep` = max ||delta_ep||^2 (2 pos_bound^2 at the largest pos_bound).
pub const DELTA_EP: Range = Range::closed(0.0, 2.0, "m^2");
/// `noise.delta_ev` = max ||delta_ev||^2 (2 vel_bound^2 at the largest vel_bound).
pub const DELTA_EV: Range = Range::closed(0.0, 200.0, "m^2/s^2");
/// `--robots` of design-chain: the head and its followers.
pub const ROBOTS: Range = Range::closed(2.0, 1000.0, "");

/// The robot's `[body]` keys, the scenarios' and the design spec's (key, range).
pub const BODY: [(&str, Range); 14] = [
    ("length", Range::above(0.0, 10.0, "m")),
    ("width", Range::above(0.0, 10.0, "m")),
    ("mass", Range::above(0.0, 1e4, "kg")),
    ("wheel_radius", Range::above(0.0, 1.0, "m")),
    ("track", Range::above(0.0, 10.0, "m")),
    ("lateral_friction", Range::above(0.0, 10.0, "")),
    ("tau_max", Range::above(0.0, 1e4, "N m")),
    ("accel_limit", Range::above(0.0, 1000.0, "m/s^2")),
    // The FMU's default omega_max is 1e6 rad/s (no clipping in practice): the top of the range.
    ("omega_max", Range::above(0.0, 1e6, "rad/s")),
    ("k_v", Range::above(0.0, 1e4, "1/s")),
    ("k_omega", Range::above(0.0, 1e4, "1/s")),
    ("v_min", Range::above(0.0, 100.0, "m/s")),
    ("speed_min", Range::above(0.0, 100.0, "m/s")),
    ("speed_max", Range::above(0.0, 100.0, "m/s")),
];

/// The range of a `[body]` key.
pub fn body(key: &str) -> Range {
    BODY.iter()
        .find(|(k, _)| *k == key)
        .map(|(_, r)| *r)
        .unwrap_or_else(|| panic!("`{key}` is not a [body] key of ranges::BODY"))
}

/// Every key of a design spec with its range, in the order of the docs' table (the test
/// `the_docs_table_lists_every_range` holds docs/designer.md to it).
pub fn all() -> Vec<(String, Range)> {
    let mut v: Vec<(String, Range)> = [
        ("alpha", ALPHA),
        ("rho", RHO),
        ("lambda", LAMBDA),
        ("eps0", EPS0),
        ("eps0_cap", EPS0_CAP),
        ("margin", MARGIN),
        ("solver.max_iter", MAX_ITER),
        ("control_period", CONTROL_PERIOD),
        ("A, B entries", DYNAMICS_ENTRY),
        ("K entries (gains file)", GAIN_ENTRY),
        ("theorem1.s_max, min_bound.s_max", S_MAX),
        ("u_max, theorem1.u_max, theorem2.u_max", U_MAX),
        ("theorem2.b, b_from, b_to", B),
        ("theorem2.b_points", B_POINTS),
        ("theorem2.omega (magnitude)", OMEGA),
        ("noise.pos_bound", POS_BOUND),
        ("noise.vel_bound", VEL_BOUND),
        ("noise.delta_ep", DELTA_EP),
        ("noise.delta_ev", DELTA_EV),
    ]
    .into_iter()
    .map(|(k, r)| (k.to_string(), r))
    .collect();
    v.extend(BODY.iter().map(|(k, r)| (format!("body.{k}"), *r)));
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_print_as_the_docs_write_them() {
        assert_eq!(RHO.to_string(), "[0, 100] m/s^2");
        assert_eq!(B.to_string(), "(0, 10000]");
        assert_eq!(S_MAX.to_string(), "(0, 1e6]");
        assert_eq!(MARGIN.to_string(), "[1e-12, 0.1)");
        assert_eq!(EPS0.capped_below(0.8).to_string(), "[1e-9, 0.8) 1/s");
        assert_eq!(number(1e300), "1e300");
        assert_eq!(number(0.0005), "0.0005");
        assert_eq!(number(-1.0), "-1");
        assert_eq!(number(1e12), "1e12");
        assert_eq!(number(123456.7), "123456.7");
    }

    #[test]
    fn open_and_closed_ends() {
        assert!(RHO.contains(0.0) && RHO.contains(100.0) && !RHO.contains(100.000001));
        assert!(!B.contains(0.0) && B.contains(1e4) && !B.contains(1e12));
        assert!(MARGIN.contains(1e-12) && !MARGIN.contains(0.1));
        assert!(!RHO.contains(f64::NAN) && !RHO.contains(f64::INFINITY));
    }

    #[test]
    fn the_docs_table_lists_every_range() {
        let doc = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/designer.md"),
        )
        .unwrap();
        for (key, range) in all() {
            let row = format!("| {key} | {range} |");
            assert!(
                doc.contains(&row),
                "docs/designer.md's ranges table has no row `{row}`"
            );
        }
    }
}
