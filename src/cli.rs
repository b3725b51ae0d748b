//! The command-line interface: subcommands and their flags (clap derive).

use clap::{Parser, Subcommand};

use crate::kin_cmd::KinArgs;

/// Digital twin of the MAMMOTH wheel-on-leg rover (Reid 2018): its kinematic model, and the
/// tools built on it.
#[derive(Debug, Parser)]
#[command(name = "mammoth", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Evaluate the kinematic model: frames, Jacobians, thigh stroke, mobility.
    Kin(KinArgs),
}
