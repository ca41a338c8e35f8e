//! One run of a sweep, reduced to what `sweep.csv` keeps, and the CSV's exact text form.
//!
//! One row per run and follower: `index,seed,follower,e_p_ss,e_v_ss,bound,ratio,holds,
//! saturated_fraction,collisions,min_distance`. Numbers are written in Rust's shortest
//! round-trip form, so reading a file back and writing it again gives the same bytes (what makes
//! merged shards identical to an unsharded sweep); a missing value is an empty field.

use super::error::{SweepError, invalid};
use crate::summary::Summary;

/// The columns of `sweep.csv`.
pub const HEADER: &str = "index,seed,follower,e_p_ss,e_v_ss,bound,ratio,holds,saturated_fraction,collisions,min_distance";

/// One follower of one run (the fields of `summary.json`'s `followers[]`).
#[derive(Debug, Clone, PartialEq)]
pub struct FollowerRecord {
    pub name: String,
    /// Steady-state max ||e_p|| (m); None without a steady window.
    pub e_p_ss: Option<f64>,
    pub e_v_ss: Option<f64>,
    /// The certified bound on ||e_p|| (m).
    pub bound: Option<f64>,
    pub holds: Option<bool>,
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

    /// The rows of this run, each ending in a newline.
    pub fn csv_rows(&self) -> String {
        let mut out = String::new();
        for f in &self.followers {
            out.push_str(&format!(
                "{},{},{},{},{},{},{},{},{:?},{},{}\n",
                self.index,
                self.seed,
                f.name,
                num(f.e_p_ss),
                num(f.e_v_ss),
                num(f.bound),
                num(f.ratio()),
                f.holds.map_or(String::new(), |h| h.to_string()),
                f.saturated_fraction,
                self.collisions,
                num(self.min_distance),
            ));
        }
        out
    }
}

fn num(x: Option<f64>) -> String {
    x.map_or(String::new(), |v| format!("{v:?}"))
}

/// The whole file: header, then the runs in index order.
pub fn csv_text(records: &[RunRecord]) -> String {
    let mut out = String::from(HEADER);
    out.push('\n');
    for r in records {
        out.push_str(&r.csv_rows());
    }
    out
}

/// Reads `sweep.csv` text back into runs (rows of one index grouped, in file order); `file`
/// names it in errors.
pub fn parse_csv(text: &str, file: &str) -> Result<Vec<RunRecord>, SweepError> {
    let mut lines = text.lines();
    match lines.next() {
        Some(h) if h == HEADER => {}
        other => {
            return Err(invalid(
                file,
                "line 1",
                format!("\"{}\"", other.unwrap_or("")),
                format!("expected the header {HEADER}"),
            ));
        }
    }
    let mut runs: Vec<RunRecord> = Vec::new();
    for (n, line) in lines.enumerate() {
        let at = format!("line {}", n + 2);
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 11 {
            return Err(invalid(
                file,
                &at,
                format!("\"{line}\""),
                "expected 11 comma-separated fields",
            ));
        }
        let col = |i: usize| format!("{at}, column {}", HEADER.split(',').nth(i).unwrap_or("?"));
        let int = |i: usize| -> Result<u64, SweepError> {
            f[i].parse()
                .map_err(|_| invalid(file, col(i), f[i], "not a non-negative integer"))
        };
        let opt = |i: usize| -> Result<Option<f64>, SweepError> {
            if f[i].is_empty() {
                return Ok(None);
            }
            f[i].parse()
                .map(Some)
                .map_err(|_| invalid(file, col(i), f[i], "not a number"))
        };
        let index = int(0)? as usize;
        let seed = int(1)?;
        let holds = match f[7] {
            "" => None,
            "true" => Some(true),
            "false" => Some(false),
            v => return Err(invalid(file, col(7), v, "expected true, false or empty")),
        };
        let follower = FollowerRecord {
            name: f[2].to_string(),
            e_p_ss: opt(3)?,
            e_v_ss: opt(4)?,
            bound: opt(5)?,
            holds,
            saturated_fraction: opt(8)?
                .ok_or_else(|| invalid(file, col(8), "\"\"", "must be given"))?,
        };
        let collisions = int(9)? as usize;
        let min_distance = opt(10)?;
        match runs.last_mut() {
            Some(r) if r.index == index => {
                if r.seed != seed || r.collisions != collisions || r.min_distance != min_distance {
                    return Err(invalid(
                        file,
                        &at,
                        format!("\"{line}\""),
                        format!(
                            "disagrees with the earlier rows of run {index} on the run's fields"
                        ),
                    ));
                }
                r.followers.push(follower);
            }
            _ => runs.push(RunRecord {
                index,
                seed,
                followers: vec![follower],
                collisions,
                min_distance,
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
        let text = csv_text(&sample());
        let back = parse_csv(&text, "sweep.csv").unwrap();
        assert_eq!(back, sample());
        assert_eq!(csv_text(&back), text);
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
        let text = format!("{HEADER}\n0,2,a,x,,,,,0,0,\n");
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
        let text = format!("{HEADER}\n0,2,a,1,1,1,1,maybe,0,0,\n");
        let e = parse_csv(&text, "s.csv").unwrap_err().to_string();
        assert!(e.contains("holds") && e.contains("maybe"), "{e}");
    }
}
