//! What `sweep.json` says about a set of runs: how many held the bound, the largest
//! e_p_ss / bound and its seed, and quantiles of the errors.
//!
//! Everything is computed from the runs in index order, so the same runs give the same numbers
//! (to the bit) however they were split into shards.

use super::record::{FollowerRecord, RunRecord};
use serde::{Deserialize, Serialize};

/// Quantiles of a sample, linear interpolation between order statistics (Hyndman-Fan type 7,
/// as NumPy's default): q(p) = x_(j) + (h - j) (x_(j+1) - x_(j)), h = p (n - 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quantiles {
    pub n: usize,
    pub min: f64,
    pub p05: f64,
    pub p25: f64,
    pub p50: f64,
    pub p75: f64,
    pub p95: f64,
    pub p99: f64,
    pub max: f64,
    pub mean: f64,
}

/// The type-7 quantile `p` of an ascending, non-empty slice.
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    let h = p * (sorted.len() - 1) as f64;
    let j = h.floor() as usize;
    match sorted.get(j + 1) {
        Some(&next) => sorted[j] + (h - j as f64) * (next - sorted[j]),
        None => sorted[j],
    }
}

impl Quantiles {
    /// None for an empty sample. NaNs must not occur (they are not in a run's summary).
    pub fn of(values: &[f64]) -> Option<Quantiles> {
        if values.is_empty() {
            return None;
        }
        let mut s = values.to_vec();
        s.sort_by(f64::total_cmp);
        let q = |p| quantile(&s, p);
        Some(Quantiles {
            n: s.len(),
            min: s[0],
            p05: q(0.05),
            p25: q(0.25),
            p50: q(0.5),
            p75: q(0.75),
            p95: q(0.95),
            p99: q(0.99),
            max: s[s.len() - 1],
            mean: values.iter().sum::<f64>() / values.len() as f64,
        })
    }
}

/// One follower across the runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FollowerStats {
    pub name: String,
    /// Runs in which this follower held its bound.
    pub held: usize,
    /// Runs without a steady-state figure for it.
    pub no_window: usize,
    /// The certified bound (the same in every run unless the designer's answer varied).
    pub bound_min: Option<f64>,
    pub bound_max: Option<f64>,
    pub e_p_ss: Option<Quantiles>,
    pub e_v_ss: Option<Quantiles>,
    /// e_p_ss / bound.
    pub ratio: Option<Quantiles>,
    pub max_saturated_fraction: f64,
}

/// The figures of `sweep.json` (besides the scenario and the plan).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepStats {
    /// Runs in this file.
    pub runs: usize,
    /// Runs in which every follower held its bound.
    pub held: usize,
    /// Seeds of the runs that did not (a follower above its bound or without a figure).
    pub not_held_seeds: Vec<u64>,
    /// Largest e_p_ss / bound over runs and followers; above 1 is a counterexample.
    pub max_ratio: Option<f64>,
    pub worst_seed: Option<u64>,
    pub worst_follower: Option<String>,
    pub runs_with_collisions: usize,
    /// Quantiles of e_p_ss / bound pooled over followers and runs.
    pub quantiles: Option<Quantiles>,
    pub followers: Vec<FollowerStats>,
}

fn follower_stats(name: &str, fs: &[&FollowerRecord]) -> FollowerStats {
    let col = |g: fn(&FollowerRecord) -> Option<f64>| {
        fs.iter().filter_map(|f| g(f)).collect::<Vec<f64>>()
    };
    let bounds = col(|f| f.bound);
    FollowerStats {
        name: name.to_string(),
        held: fs.iter().filter(|f| f.holds == Some(true)).count(),
        no_window: fs.iter().filter(|f| f.e_p_ss.is_none()).count(),
        bound_min: bounds.iter().copied().reduce(f64::min),
        bound_max: bounds.iter().copied().reduce(f64::max),
        e_p_ss: Quantiles::of(&col(|f| f.e_p_ss)),
        e_v_ss: Quantiles::of(&col(|f| f.e_v_ss)),
        ratio: Quantiles::of(&col(|f| f.ratio())),
        max_saturated_fraction: fs.iter().map(|f| f.saturated_fraction).fold(0.0, f64::max),
    }
}

impl SweepStats {
    /// `records` in index order.
    pub fn of(records: &[RunRecord]) -> SweepStats {
        let mut names: Vec<&str> = Vec::new();
        for r in records {
            for f in &r.followers {
                if !names.contains(&f.name.as_str()) {
                    names.push(&f.name);
                }
            }
        }
        let followers = names
            .iter()
            .map(|name| {
                let fs: Vec<&FollowerRecord> = records
                    .iter()
                    .flat_map(|r| r.followers.iter().filter(|f| f.name == *name))
                    .collect();
                follower_stats(name, &fs)
            })
            .collect();
        let mut worst: Option<(f64, u64, String)> = None;
        for r in records {
            if let Some((ratio, who)) = r.max_ratio()
                && worst.as_ref().is_none_or(|(w, _, _)| ratio > *w)
            {
                worst = Some((ratio, r.seed, who.to_string()));
            }
        }
        let ratios: Vec<f64> = records
            .iter()
            .flat_map(|r| r.followers.iter().filter_map(|f| f.ratio()))
            .collect();
        SweepStats {
            runs: records.len(),
            held: records.iter().filter(|r| r.held()).count(),
            not_held_seeds: records
                .iter()
                .filter(|r| !r.held())
                .map(|r| r.seed)
                .collect(),
            max_ratio: worst.as_ref().map(|w| w.0),
            worst_seed: worst.as_ref().map(|w| w.1),
            worst_follower: worst.map(|w| w.2),
            runs_with_collisions: records.iter().filter(|r| r.collisions > 0).count(),
            quantiles: Quantiles::of(&ratios),
            followers,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type7_quantiles_match_numpy() {
        // numpy.quantile([1, 2, 3, 4, 10], [0.05, 0.25, 0.5, 0.75, 0.95, 0.99])
        //   = [1.2, 2.0, 3.0, 4.0, 8.8, 9.76]
        let q = Quantiles::of(&[4.0, 1.0, 10.0, 3.0, 2.0]).unwrap();
        let want = [1.2, 2.0, 3.0, 4.0, 8.8, 9.76];
        let got = [q.p05, q.p25, q.p50, q.p75, q.p95, q.p99];
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{got:?} vs {want:?}");
        }
        assert_eq!((q.min, q.max, q.mean, q.n), (1.0, 10.0, 4.0, 5));
        assert_eq!(Quantiles::of(&[7.0]).unwrap().p95, 7.0);
        assert!(Quantiles::of(&[]).is_none());
    }
}
