//! The `mammoth` command end to end: every flag at its extremes, `kin`, `plan`, `problem`, `sweep`, and the
//! on-board crates' dependency boundary.
//!
//! One of three test binaries (each links the whole twin), with a module per area.

#[path = "../common/mod.rs"]
mod common;

mod cli_extremes;
mod dependency_boundary;
mod kin_cli;
mod plan_cli;
mod problem_cli;
mod sweeps;
