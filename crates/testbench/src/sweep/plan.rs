//! Which runs a sweep (or one shard of it) makes, and with which seeds.
//!
//! Run `index` of a sweep of N runs uses the noise seed `base_seed + index` (wrapping), where
//! `base_seed` is the scenario's `seed`: run 0 is exactly `testbench run` of the scenario. Shard
//! K of M (1-based) takes the indices i with `i % M == K - 1`, so shards are balanced and their
//! union is the whole sweep; every run depends only on its own seed, so a merged set of shards
//! is the unsharded sweep.

use super::error::SweepError;
use serde::{Deserialize, Serialize};

/// Shard `k` of `m` (1 <= k <= m).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub k: usize,
    pub m: usize,
}

impl Shard {
    /// Parses `K/M` (as `--shard` takes it).
    pub fn parse(text: &str) -> Result<Shard, SweepError> {
        let bad = |why: &str| SweepError::Usage(format!("--shard `{text}`: {why}"));
        let (k, m) = text.split_once('/').ok_or_else(|| bad("expected K/M"))?;
        let k: usize = k.trim().parse().map_err(|_| bad("K is not a count"))?;
        let m: usize = m.trim().parse().map_err(|_| bad("M is not a count"))?;
        if m == 0 || k == 0 || k > m {
            return Err(bad("need 1 <= K <= M"));
        }
        Ok(Shard { k, m })
    }

    /// Whether run `index` belongs to this shard.
    pub fn contains(&self, index: usize) -> bool {
        index % self.m == self.k - 1
    }
}

/// The sweep's seeds: N runs from `base_seed`, optionally one shard of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Plan {
    pub base_seed: u64,
    /// Runs of the whole sweep (all shards).
    pub total_runs: usize,
    /// None: the whole sweep.
    pub shard: Option<Shard>,
}

impl Plan {
    pub fn new(
        base_seed: u64,
        total_runs: usize,
        shard: Option<Shard>,
    ) -> Result<Plan, SweepError> {
        if total_runs == 0 {
            return Err(SweepError::Usage("--seeds must be at least 1".into()));
        }
        Ok(Plan {
            base_seed,
            total_runs,
            shard,
        })
    }

    /// The noise seed of run `index`.
    pub fn seed(&self, index: usize) -> u64 {
        self.base_seed.wrapping_add(index as u64)
    }

    /// The indices this plan runs, ascending.
    pub fn indices(&self) -> Vec<usize> {
        (0..self.total_runs)
            .filter(|&i| self.shard.is_none_or(|s| s.contains(i)))
            .collect()
    }

    /// The same plan without the shard (what merged shards describe).
    pub fn whole(&self) -> Plan {
        Plan {
            shard: None,
            ..*self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_sweep() {
        let m = 3;
        let mut seen = vec![0; 10];
        for k in 1..=m {
            let p = Plan::new(5, 10, Some(Shard { k, m })).unwrap();
            for i in p.indices() {
                seen[i] += 1;
                assert_eq!(p.seed(i), 5 + i as u64);
            }
        }
        assert_eq!(seen, vec![1; 10]);
    }

    #[test]
    fn bad_shards_are_refused_with_the_text() {
        for t in ["0/2", "3/2", "1", "a/2", "1/0"] {
            let e = Shard::parse(t).unwrap_err().to_string();
            assert!(e.contains(t), "{e}");
        }
        assert_eq!(Shard::parse("2/4").unwrap(), Shard { k: 2, m: 4 });
    }
}
