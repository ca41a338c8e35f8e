//! An output folder written all or nothing: output-guard's [`Staging`](output_guard::Staging),
//! the one home of the rule for every tool. A command writes into a staging folder and
//! [`Staging::commit`](output_guard::Staging::commit) moves the files into place at the end,
//! removing the files of the same command that the new run did not write (a `--no-plots` re-run
//! leaves no old PNG or report). A command that fails, or is stopped by SIGINT / SIGTERM, leaves
//! the target as it was (and does not create it).

pub use output_guard::Staging as Staged;
