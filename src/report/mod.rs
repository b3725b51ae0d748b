//! The reports that reproduce the thesis's experiments and what they write: their tables, JSON,
//! plots and logs. The command line (`src/cli/`) parses the flags and calls these.
//!
//! - [`plan_following`] and [`plan_following_plots`]: Table 7.2 and Figs 7.4-7.7, and many
//!   attempts at the ten traverses (`mammoth report plan-following`).
//! - [`mobility_modes`] and [`mobility_plots`]: Tables 5.1 and 5.2, Figs 5.5, 5.7 and 5.9
//!   (`mammoth report mobility-modes`).
//! - [`soft_soil`]: inclines of soft soil (`mammoth report soft-soil`).
//! - [`planner_bench`], [`planner_plots`], [`ompl_log`] and [`partial_csv`]: the planner
//!   benchmark's results (`mammoth bench planners`).
//! - [`sweep_plots`]: a sweep's plots (`mammoth sweep merge`).
//! - [`parallel`], [`progress`] and [`output`]: the worker pool, its progress bar and the files
//!   written.

pub mod mobility_modes;
pub mod mobility_plots;
pub mod ompl_log;
pub mod output;
pub mod parallel;
pub mod partial_csv;
pub mod plan_following;
pub mod plan_following_plots;
pub mod planner_bench;
pub mod planner_plots;
pub mod progress;
pub mod soft_soil;
pub mod sweep_plots;
