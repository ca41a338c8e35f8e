//! Monte-Carlo and worst-case noise studies on the testbench: how tight are the certified
//! bounds of Theorem 2 ((38)) and Theorem 1 ((15))?
//!
//! - [`plan`]: which runs, which seeds (run i uses seed `scenario.seed + i`), shards K/M;
//! - [`runner`]: the runs in parallel (rayon), no per-run files, one progress bar;
//! - [`record`]: one run reduced to `sweep.csv`'s rows, and their exact text form;
//! - [`stats`]: `sweep.json`'s figures (held, max e_p_ss / bound and its seed, quantiles);
//! - [`journal`]: each finished run appended as it finishes, what `--resume` goes on from;
//!   [`exact`]: its numbers (and sweep.csv's) as exact text;
//! - [`output`]: writing and reading a sweep directory; [`merge`]: shards into one sweep;
//! - [`worst`]: the attaining noise of the designer's exact worst case
//!   (`designer::worst_case`), written as a replay file and simulated;
//! - [`plots`]: the studies' PNGs; [`figures`]: a sweep's histogram and its worst seed re-run
//!   with its time series;
//! - [`gains`]: parameter sweeps over gains (gains files, or b / s_max / alpha designed);
//! - [`platoon`]: the error along a chain (Remark 3), with [`fit`] for its growth;
//! - [`columnar`]: every study's table also as Parquet, beside its CSV;
//! - [`cli`]: `testbench sweep`, `merge`, `worst`, `sweep-gains`, `platoon`.

pub mod cli;
pub mod columnar;
pub mod error;
pub mod exact;
pub mod figures;
pub mod fit;
pub mod gains;
pub mod journal;
pub mod merge;
pub mod output;
pub mod plan;
pub mod platoon;
pub mod plots;
pub mod record;
pub mod runner;
pub mod stats;
pub mod worst;

pub use cli::{merge_main, platoon_main, sweep_gains_main, sweep_main, worst_main};
pub use error::SweepError;
pub use plan::{Plan, Shard};
pub use runner::{SweepOptions, SweepRuns, run_plan};
