//! The one home of the value checks of every input file (design spec, scenario, gains file):
//! each error names the file, the key, the value and why, as ``origin: `key` = value: reason``.
//!
//! The spec reader ([`crate::spec`]), the designer and the testbench's scenario reader all use
//! [`Checker`], each with its own error type (`E: From<Invalid>`), so a rule such as "finite and > 0" or "K is
//! 2 x 4" is written once.

use crate::gain::Gain;
use crate::ranges::{Range, number};
use nalgebra::DMatrix;
use std::marker::PhantomData;

/// One value outside its domain: where (`origin`, `key`), what (`value`) and why (`reason`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{origin}: `{key}` = {value}: {reason}")]
pub struct Invalid {
    /// The file (or other origin) the value came from.
    pub origin: String,
    /// The key, with indices (`robots[2].K[1][3]`).
    pub key: String,
    /// The value as the user wrote it (or as parsed).
    pub value: String,
    /// The rule it breaks.
    pub reason: String,
}

/// Checks the values of one input file, naming it in every error (of type `E`).
pub struct Checker<'a, E> {
    origin: &'a str,
    error: PhantomData<fn() -> E>,
}

impl<'a, E: From<Invalid>> Checker<'a, E> {
    /// A checker for the values of `origin` (a file name).
    pub fn new(origin: &'a str) -> Self {
        Checker {
            origin,
            error: PhantomData,
        }
    }

    /// The file the values come from.
    pub fn origin(&self) -> &'a str {
        self.origin
    }

    /// The error for `key = value` breaking `reason`.
    pub fn err(&self, key: &str, value: impl std::fmt::Display, reason: &str) -> E {
        E::from(Invalid {
            origin: self.origin.to_string(),
            key: key.to_string(),
            value: value.to_string(),
            reason: reason.to_string(),
        })
    }

    /// `v` if it is a finite number.
    pub fn finite(&self, key: &str, v: f64) -> Result<f64, E> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(key, v, "must be a finite number"))
        }
    }

    /// `v` if it is finite and inside `range` (its documented range, [`crate::ranges`]); the
    /// error writes the value as the user would (`1e300`, not 301 digits) and the range.
    pub fn in_range(&self, key: &str, v: f64, range: &Range) -> Result<f64, E> {
        let v = self.finite(key, v)?;
        if range.contains(v) {
            Ok(v)
        } else {
            Err(self.err(key, number(v), &range.rule()))
        }
    }

    /// An integer `n` inside `range` (`[solver] max_iter`, `b_points`).
    pub fn count_in_range(&self, key: &str, n: i64, range: &Range) -> Result<usize, E> {
        if range.contains(n as f64) {
            Ok(n as usize)
        } else {
            Err(self.err(key, n, &range.rule()))
        }
    }

    /// `v` if it is finite and > 0.
    pub fn positive(&self, key: &str, v: f64) -> Result<f64, E> {
        if self.finite(key, v)? > 0.0 {
            Ok(v)
        } else {
            Err(self.err(key, v, "must be > 0"))
        }
    }

    /// `v` if it is finite and >= 0.
    pub fn non_negative(&self, key: &str, v: f64) -> Result<f64, E> {
        if self.finite(key, v)? >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(key, v, "must be >= 0"))
        }
    }

    /// A matrix given as rows: at least one row, all of the same non-zero length, finite entries.
    pub fn matrix(&self, key: &str, rows: &[Vec<f64>]) -> Result<DMatrix<f64>, E> {
        self.matrix_in(key, rows, None)
    }

    /// A matrix given as rows, as [`Checker::matrix`], with every entry inside `entry` when given.
    pub fn matrix_in(
        &self,
        key: &str,
        rows: &[Vec<f64>],
        entry: Option<&Range>,
    ) -> Result<DMatrix<f64>, E> {
        let n_rows = rows.len();
        if n_rows == 0 {
            return Err(self.err(key, "[]", "must have at least one row"));
        }
        let n_cols = rows[0].len();
        if n_cols == 0 {
            return Err(self.err(key, "[[]]", "rows must not be empty"));
        }
        for (i, row) in rows.iter().enumerate() {
            if row.len() != n_cols {
                return Err(self.err(
                    &format!("{key}[{i}]"),
                    format!("{row:?}"),
                    &format!("has {} entries, row 0 has {n_cols}", row.len()),
                ));
            }
            for (j, v) in row.iter().enumerate() {
                let at = format!("{key}[{i}][{j}]");
                match entry {
                    Some(r) => self.in_range(&at, *v, r)?,
                    None => self.finite(&at, *v)?,
                };
            }
        }
        Ok(DMatrix::from_fn(n_rows, n_cols, |i, j| rows[i][j]))
    }

    /// A gain K of u = K e (9) given as rows (a gains file's `K`): the rule of
    /// [`Checker::matrix_in`] with every entry inside `entry`.
    pub fn gain(&self, key: &str, rows: &[Vec<f64>], entry: &Range) -> Result<Gain, E> {
        let m = self.matrix_in(key, rows, Some(entry))?;
        Gain::from_matrix(m).map_err(|e| self.err(key, format!("{rows:?}"), &e.to_string()))
    }

    /// The follower's gain K of u = K e (9) as the FMU takes it: 2 rows (the x and y axes) of 4
    /// (e_px, e_py, e_vx, e_vy), finite entries.
    pub fn follower_gain(&self, key: &str, rows: &[Vec<f64>]) -> Result<[[f64; 4]; 2], E> {
        if rows.len() != 2 || rows.iter().any(|r| r.len() != 4) {
            return Err(self.err(
                key,
                format!("{rows:?}"),
                "must be 2 x 4 (rows of u = K e, columns e_px, e_py, e_vx, e_vy)",
            ));
        }
        let mut k = [[0.0; 4]; 2];
        for (i, row) in rows.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                k[i][j] = self.finite(&format!("{key}[{i}][{j}]"), *v)?;
            }
        }
        Ok(k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c() -> Checker<'static, Invalid> {
        Checker::new("spec.toml")
    }

    #[test]
    fn errors_name_file_key_value_and_rule() {
        let e = c().positive("alpha", -1.0).unwrap_err();
        assert_eq!(e.to_string(), "spec.toml: `alpha` = -1: must be > 0");
        let e = c().non_negative("rho", f64::NAN).unwrap_err();
        assert_eq!(e.reason, "must be a finite number");
        assert_eq!(c().non_negative("rho", 0.0), Ok(0.0));
    }

    #[test]
    fn a_follower_gain_is_2_x_4_and_finite() {
        let good = vec![vec![1.0, 0.0, 2.0, 0.0], vec![0.0, 1.0, 0.0, 2.0]];
        assert_eq!(c().follower_gain("K", &good).unwrap()[1][3], 2.0);
        let short = vec![vec![1.0, 0.0, 2.0]];
        assert!(
            c().follower_gain("K", &short)
                .unwrap_err()
                .reason
                .contains("2 x 4")
        );
        let mut inf = good.clone();
        inf[1][2] = f64::INFINITY;
        assert_eq!(c().follower_gain("K", &inf).unwrap_err().key, "K[1][2]");
    }

    #[test]
    fn a_value_outside_its_range_is_refused_with_the_range() {
        let r = crate::ranges::RHO;
        let e = c().in_range("rho", 1e300, &r).unwrap_err();
        assert_eq!(
            e.to_string(),
            "spec.toml: `rho` = 1e300: must lie in [0, 100] m/s^2 (the ranges of docs/designer.md)"
        );
        assert_eq!(c().in_range("rho", 0.04, &r), Ok(0.04));
        assert_eq!(
            c().in_range("rho", f64::NAN, &r).unwrap_err().reason,
            "must be a finite number"
        );
        let e = c()
            .matrix_in("A", &[vec![0.0, 1e7]], Some(&crate::ranges::DYNAMICS_ENTRY))
            .unwrap_err();
        assert_eq!((e.key.as_str(), e.value.as_str()), ("A[0][1]", "1e7"));
    }

    #[test]
    fn a_matrix_has_rows_of_one_length() {
        let ragged = vec![vec![1.0, 2.0], vec![3.0]];
        assert_eq!(c().matrix("A", &ragged).unwrap_err().key, "A[1]");
        assert_eq!(
            c().matrix("A", &[]).unwrap_err().reason,
            "must have at least one row"
        );
    }
}
