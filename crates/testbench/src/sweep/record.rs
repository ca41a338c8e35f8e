//! One run of a sweep, reduced to what `sweep.csv` keeps, and the CSV's exact text form.
//!
//! One row per run and follower: `index,seed,follower,e_p_ss,e_v_ss,bound,ratio,holds,
//! saturated_fraction,collisions,min_distance`. Numbers are written in Rust's shortest
//! round-trip form, so reading a file back and writing it again gives the same bytes (what makes
//! merged shards identical to an unsharded sweep); a missing value is an empty field; a name
//! with a comma, a quote or a newline is quoted ([`formation_sim::csvio`]).

use super::error::{SweepError, invalid};
use crate::summary::Summary;
use formation_sim::csvio;
use formation_sim::error::SimError;
use serde::{Deserialize, Serialize};

/// One follower of one run (the fields of `summary.json`'s `followers[]`). Serialized as the
/// sweep journal's follower, with its numbers as exact text (`super::journal`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FollowerRecord {
    pub name: String,
    /// Steady-state max ||e_p|| (m); None without a steady window.
    #[serde(with = "super::exact::opt")]
    pub e_p_ss: Option<f64>,
    #[serde(with = "super::exact::opt")]
    pub e_v_ss: Option<f64>,
    /// The certified bound on ||e_p|| (m).
    #[serde(with = "super::exact::opt")]
    pub bound: Option<f64>,
    pub holds: Option<bool>,
    #[serde(with = "super::exact")]
    pub saturated_fraction: f64,
}

impl FollowerRecord {
    /// e_p_ss / bound.
    pub fn ratio(&self) -> Option<f64> {
        Some(self.e_p_ss? / self.bound?)
    }
}

/// One run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRecord {
    /// Position in the sweep (0-based); the seed is the plan's seed of it.
    pub index: usize,
    pub seed: u64,
    pub followers: Vec<FollowerRecord>,
    pub collisions: usize,
    pub min_distance: Option<f64>,
}

impl RunRecord {
    pub fn from_summary(index: usize, s: &Summary) -> RunRecord {
        RunRecord {
            index,
            seed: s.seed,
            followers: s
                .followers
                .iter()
                .map(|f| FollowerRecord {
                    name: f.name.clone(),
                    e_p_ss: f.e_p_ss,
                    e_v_ss: f.e_v_ss,
                    bound: f.bound,
                    holds: f.holds,
                    saturated_fraction: f.saturated_fraction,
                })
                .collect(),
            collisions: s.collisions.len(),
            min_distance: s.min_distance,
        }
    }

    /// Every follower holds its bound (a follower without a figure does not).
    pub fn held(&self) -> bool {
        self.followers.iter().all(|f| f.holds == Some(true))
    }

    /// The largest e_p_ss / bound over the followers, and whose.
    pub fn max_ratio(&self) -> Option<(f64, &str)> {
        self.followers
            .iter()
            .filter_map(|f| f.ratio().map(|r| (r, f.name.as_str())))
            .fold(None, |best, (r, n)| match best {
                Some((b, _)) if b >= r => best,
                _ => Some((r, n)),
            })
    }

    /// The rows of this run.
    pub fn csv_rows(&self) -> Vec<CsvRow> {
        self.followers
            .iter()
            .map(|f| CsvRow {
                index: self.index,
                seed: self.seed,
                follower: f.name.clone(),
                e_p_ss: f.e_p_ss,
                e_v_ss: f.e_v_ss,
                bound: f.bound,
                ratio: f.ratio(),
                holds: f.holds,
                saturated_fraction: f.saturated_fraction,
                collisions: self.collisions,
                min_distance: self.min_distance,
            })
            .collect()
    }
}

/// One line of `sweep.csv` (the header is these field names): a run's fields repeated on each
/// of its followers' rows. Numbers in [`csvio::debug`] form, an empty field for `None`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CsvRow {
    pub index: usize,
    pub seed: u64,
    pub follower: String,
    #[serde(serialize_with = "csvio::debug_opt")]
    pub e_p_ss: Option<f64>,
    #[serde(serialize_with = "csvio::debug_opt")]
    pub e_v_ss: Option<f64>,
    #[serde(serialize_with = "csvio::debug_opt")]
    pub bound: Option<f64>,
    /// e_p_ss / bound (written for the reader; recomputed, not read back).
    #[serde(serialize_with = "csvio::debug_opt")]
    pub ratio: Option<f64>,
    pub holds: Option<bool>,
    #[serde(serialize_with = "csvio::debug")]
    pub saturated_fraction: f64,
    pub collisions: usize,
    #[serde(serialize_with = "csvio::debug_opt")]
    pub min_distance: Option<f64>,
}

/// The whole file: header, then the runs in index order.
pub fn csv_text(records: &[RunRecord]) -> Result<String, SimError> {
    let rows: Vec<CsvRow> = records.iter().flat_map(RunRecord::csv_rows).collect();
    csvio::to_text(&rows)
}

/// Reads `sweep.csv` text back into runs (rows of one index grouped, in file order); `file`
/// names it in errors.
pub fn parse_csv(text: &str, file: &str) -> Result<Vec<RunRecord>, SweepError> {
    let mut runs: Vec<RunRecord> = Vec::new();
    for (line, row) in csvio::from_text::<CsvRow>(text, file)? {
        let follower = FollowerRecord {
            name: row.follower,
            e_p_ss: row.e_p_ss,
            e_v_ss: row.e_v_ss,
            bound: row.bound,
            holds: row.holds,
            saturated_fraction: row.saturated_fraction,
        };
        match runs.last_mut() {
            Some(r) if r.index == row.index => {
                if r.seed != row.seed
                    || r.collisions != row.collisions
                    || r.min_distance != row.min_distance
                {
                    return Err(invalid(
                        file,
                        format!("line {line}"),
                        format!("run {} seed {}", row.index, row.seed),
                        format!(
                            "disagrees with the earlier rows of run {} on the run's fields",
                            row.index
                        ),
                    ));
                }
                r.followers.push(follower);
            }
            _ => runs.push(RunRecord {
                index: row.index,
                seed: row.seed,
                followers: vec![follower],
                collisions: row.collisions,
                min_distance: row.min_distance,
            }),
        }
    }
    Ok(runs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Vec<RunRecord> {
        let f = |name: &str, e: Option<f64>, holds| FollowerRecord {
            name: name.into(),
            e_p_ss: e,
            e_v_ss: e.map(|x| x / 3.0),
            bound: Some(9.107949924490447e-3),
            holds,
            saturated_fraction: 0.1 + 0.2,
        };
        vec![
            RunRecord {
                index: 0,
                seed: 2,
                followers: vec![
                    f("a", Some(1.1215660152820571e-3), Some(true)),
                    f("b", None, None),
                ],
                collisions: 0,
                min_distance: None,
            },
            RunRecord {
                index: 3,
                seed: 5,
                followers: vec![
                    f("a", Some(1e-7), Some(true)),
                    f("b", Some(0.02), Some(false)),
                ],
                collisions: 2,
                min_distance: Some(0.125),
            },
        ]
    }

    #[test]
    fn csv_round_trips_to_the_same_bytes() {
        let mut runs = sample();
        runs[1].followers[0].name = "follower,1 say \"hi\"\nline two".into();
        let text = csv_text(&runs).unwrap();
        let back = parse_csv(&text, "sweep.csv").unwrap();
        assert_eq!(back, runs);
        assert_eq!(csv_text(&back).unwrap(), text);
    }

    #[test]
    fn max_ratio_names_the_follower_and_held_needs_every_follower() {
        let s = sample();
        assert!(!s[0].held(), "a follower without a figure is not held");
        let (r, who) = s[1].max_ratio().unwrap();
        assert_eq!(who, "b");
        assert_eq!(r, 0.02 / 9.107949924490447e-3);
    }

    #[test]
    fn bad_rows_name_the_file_line_and_column() {
        let header = csvio::header::<CsvRow>().join(",");
        assert_eq!(
            header,
            "index,seed,follower,e_p_ss,e_v_ss,bound,ratio,holds,saturated_fraction,collisions,\
             min_distance",
            "the columns of existing sweep.csv files"
        );
        let text = format!("{header}\n0,2,a,x,,,,,0,0,\n");
        let e = parse_csv(&text, "d/sweep.csv").unwrap_err().to_string();
        assert!(
            e.contains("d/sweep.csv")
                && e.contains("line 2")
                && e.contains("e_p_ss")
                && e.contains("x"),
            "{e}"
        );
        let e = parse_csv("nope\n", "s.csv").unwrap_err().to_string();
        assert!(e.contains("s.csv") && e.contains("line 1"), "{e}");
        let text = format!("{header}\n0,2,a,1,1,1,1,maybe,0,0,\n");
        let e = parse_csv(&text, "s.csv").unwrap_err().to_string();
        assert!(e.contains("holds") && e.contains("maybe"), "{e}");
    }
}
