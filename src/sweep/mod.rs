//! Sweeps: Monte-Carlo runs of scenarios over seeds and a grid or random sample of their fields,
//! on one machine or sliced into shards for a batch scheduler (`docs/cluster.md`), then merged.
//!
//! - [`file`](mod@file): sweep files, checked against every scenario, and their cases.
//! - [`overrides`]: a scenario field set by its dotted path.
//! - [`case`]: one case run alone, its result written atomically; a finished case is skipped.
//! - [`merge`](mod@merge): every shard's cases gathered into `cases.csv` and `summary.md` (pass rates with
//!   Wilson 95 % intervals, quantiles of the chosen metrics).

pub mod case;
pub mod file;
pub mod merge;
pub mod overrides;

pub use case::{CaseRecord, finished, run_case};
pub use file::{Case, Sweep, SweepError};
pub use merge::{Merged, merge};

/// The cases shard `k` of `n` (1-based, as `--shard K/N` and Slurm's array index) runs: case i
/// with i mod n = k - 1.
pub fn shard(cases: &[Case], k: usize, n: usize) -> Vec<&Case> {
    cases.iter().filter(|c| c.index % n == k - 1).collect()
}
