//! The gain K of the control law u = K e (9): the one type the designer returns and certifies,
//! gains files hold and the follower FMU takes.
//!
//! K has m rows (one per input; the x and y accelerations of the follower) and n columns (one per
//! state of e; e_px, e_py, e_vx, e_vy for the paper's double integrator (8)), every entry finite.
//! The follower FMU takes the paper's shape, 2 x 4 ([`Gain::follower`]).

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// A gain K of u = K e (9): at least one row, all rows of the same non-zero length, finite
/// entries. It reads as its matrix (`Deref` to `DMatrix<f64>`) for the linear algebra of the
/// designer; serialised as the rows gains files write (`"K": [[...], ...]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Vec<Vec<f64>>", into = "Vec<Vec<f64>>")]
pub struct Gain(DMatrix<f64>);

/// Why rows or a matrix are no gain: the shape or an entry (its row and column).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GainError {
    /// No rows, or rows of different or zero length.
    #[error("must have at least one row, all rows of the same non-zero length")]
    Shape,
    /// An entry is NaN or infinite.
    #[error("entry [{row}][{col}] = {value} is not finite")]
    NotFinite {
        /// The row of the entry.
        row: usize,
        /// The column of the entry.
        col: usize,
        /// The entry.
        value: f64,
    },
}

impl Gain {
    /// K from its rows: at least one, all of the same non-zero length, finite entries.
    pub fn from_rows(rows: &[Vec<f64>]) -> Result<Gain, GainError> {
        let n = rows.first().map_or(0, Vec::len);
        if n == 0 || rows.iter().any(|r| r.len() != n) {
            return Err(GainError::Shape);
        }
        Gain::from_matrix(DMatrix::from_fn(rows.len(), n, |i, j| rows[i][j]))
    }

    /// K from a matrix with at least one entry, every entry finite.
    pub fn from_matrix(k: DMatrix<f64>) -> Result<Gain, GainError> {
        if k.is_empty() {
            return Err(GainError::Shape);
        }
        for i in 0..k.nrows() {
            for j in 0..k.ncols() {
                let value = k[(i, j)];
                if !value.is_finite() {
                    return Err(GainError::NotFinite {
                        row: i,
                        col: j,
                        value,
                    });
                }
            }
        }
        Ok(Gain(k))
    }

    /// The follower's K as the FMU takes it: 2 rows (x, y) of 4 (e_px, e_py, e_vx, e_vy).
    pub fn from_follower(k: [[f64; 4]; 2]) -> Result<Gain, GainError> {
        Gain::from_matrix(DMatrix::from_fn(2, 4, |i, j| k[i][j]))
    }

    /// The rows of K (the JSON form).
    pub fn rows(&self) -> Vec<Vec<f64>> {
        (0..self.0.nrows())
            .map(|i| self.0.row(i).iter().copied().collect())
            .collect()
    }

    /// K as a matrix (a copy).
    pub fn to_dmatrix(&self) -> DMatrix<f64> {
        self.0.clone()
    }

    /// K as a matrix.
    pub fn as_dmatrix(&self) -> &DMatrix<f64> {
        &self.0
    }

    /// K in the FMU's shape, 2 x 4 (None for any other shape).
    pub fn follower(&self) -> Option<[[f64; 4]; 2]> {
        (self.0.shape() == (2, 4))
            .then(|| std::array::from_fn(|i| std::array::from_fn(|j| self.0[(i, j)])))
    }
}

impl std::ops::Deref for Gain {
    type Target = DMatrix<f64>;

    fn deref(&self) -> &DMatrix<f64> {
        &self.0
    }
}

impl TryFrom<Vec<Vec<f64>>> for Gain {
    type Error = GainError;

    fn try_from(rows: Vec<Vec<f64>>) -> Result<Gain, GainError> {
        Gain::from_rows(&rows)
    }
}

impl From<Gain> for Vec<Vec<f64>> {
    fn from(k: Gain) -> Vec<Vec<f64>> {
        k.rows()
    }
}

impl From<Gain> for DMatrix<f64> {
    fn from(k: Gain) -> DMatrix<f64> {
        k.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gain_is_rectangular_and_finite() {
        let rows = vec![vec![-8.0, 0.0, -6.0, 0.0], vec![0.0, -8.0, 0.0, -6.0]];
        let k = Gain::from_rows(&rows).unwrap();
        assert_eq!(k.rows(), rows);
        assert_eq!(k.shape(), (2, 4));
        assert_eq!(k.follower().unwrap()[1][3], -6.0);
        assert_eq!(Gain::from_follower(k.follower().unwrap()).unwrap(), k);
        assert_eq!(Gain::from_rows(&[]), Err(GainError::Shape));
        assert_eq!(
            Gain::from_rows(&[vec![1.0, 2.0], vec![3.0]]),
            Err(GainError::Shape)
        );
        let nan = vec![vec![1.0, f64::NAN]];
        assert!(matches!(
            Gain::from_rows(&nan),
            Err(GainError::NotFinite { row: 0, col: 1, .. })
        ));
        assert_eq!(Gain::from_rows(&[vec![1.0, 2.0]]).unwrap().follower(), None);
    }

    #[test]
    fn a_gain_serialises_as_its_rows() {
        let k = Gain::from_rows(&[vec![1.0, 2.5], vec![3.0, 4.0]]).unwrap();
        let json = serde_json::to_string(&k).unwrap();
        assert_eq!(json, "[[1.0,2.5],[3.0,4.0]]");
        assert_eq!(serde_json::from_str::<Gain>(&json).unwrap(), k);
        assert!(serde_json::from_str::<Gain>("[[1.0], []]").is_err());
    }
}
