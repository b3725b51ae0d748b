//! The command-line interface: subcommands and their flags (clap derive).

use clap::{Parser, Subcommand};

pub mod kin;
pub mod list_arg;
pub mod map_out;
pub mod plan;
pub mod planner_bench;
pub mod problem;
pub mod rig;
pub mod run;
pub mod scenarios;
pub mod serve;
pub mod soak;
pub mod sweep;

use kin::KinArgs;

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
    /// Write the rover's URDF (the committed urdf/mammoth.urdf is this output).
    Urdf(UrdfArgs),
    /// Run a scenario: the controller and the twin in closed loop, headless, as fast as the
    /// machine goes; a summary, JSON metrics, a rerun recording; exit 0 pass, 1 fail, 2 error.
    Run(run::RunArgs),
    /// List the scenario files, one line each.
    Scenarios(scenarios::ScenariosArgs),
    /// Run the twin as stand-in hardware answering the UDP protocol of docs/protocol.md.
    Serve(serve::ServeArgs),
    /// Plan a path with HBFMT*, BFMT*, FMT* or a baseline in a world's planning problem or an
    /// abstract problem file; exit 0 with a path, 1 without, 2 on bad input.
    Plan(plan::PlanArgs),
    /// Write an abstract planning problem (docs/planning-problems.md) generated from a seed:
    /// `mammoth problem maze` or `mammoth problem cluttered --dim N`.
    Problem(problem::ProblemCmdArgs),
    /// Benchmarks: `mammoth bench planners` runs the thesis's planner experiment (Table 6.1),
    /// `mammoth bench soak` soaks `mammoth serve` over a lossy link.
    Bench(planner_bench::BenchArgs),
    /// Reports that reproduce the thesis's experiments: `mammoth report plan-following` plans
    /// and follows the ten traverses of Table 7.2 (ch. 7) and compares them with the plans;
    /// `mammoth report mobility-modes` runs the rowing, inchworming and driving trials of sec. 5.2.
    Report(ReportArgs),
    /// Monte-Carlo sweeps over seeds and scenario fields: `mammoth sweep SWEEP.toml --out DIR
    /// [--jobs N] [--shard K/N]` runs the cases (one JSON each, finished ones skipped);
    /// `mammoth sweep merge DIR` gathers them into cases.csv, summary.md and plots.
    Sweep(sweep::SweepArgs),
    /// Test rigs: `mammoth rig wheel` runs a wheel on a carriage over a soil bin (drawbar pull,
    /// torque and sinkage against slip).
    Rig(rig::RigArgs),
}

/// Arguments of `mammoth report`.
#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// Which report.
    #[command(subcommand)]
    pub what: ReportWhat,
}

/// The reports.
#[derive(Debug, Subcommand)]
pub enum ReportWhat {
    /// Table 7.2's traverses planned with HBFMT* and followed in the twin (Figs 7.4-7.7).
    PlanFollowing(crate::report::plan_following::PlanFollowingArgs),
    /// Tables 5.1 and 5.2: rowing, inchworming and driving in the twin and in the kinematic
    /// model, beside the thesis (Figs 5.5, 5.7, 5.9).
    MobilityModes(crate::report::mobility_modes::MobilityArgs),
    /// Beyond the thesis (sec. 5.2.4's open question): driving, rowing and inchworming up
    /// inclines of soft sand and of the Mars Lab's soil; a table and a mobility map.
    SoftSoil(crate::report::soft_soil::SoftSoilArgs),
}

/// Arguments of `mammoth urdf`.
#[derive(Debug, clap::Args)]
pub struct UrdfArgs {
    /// Write to this file instead of standard output.
    #[arg(long, value_name = "FILE")]
    pub out: Option<std::path::PathBuf>,
}

/// Run `mammoth urdf`.
pub fn urdf(args: &UrdfArgs) -> anyhow::Result<std::process::ExitCode> {
    let text = mammoth::twin::urdf_writer::urdf(&mammoth::twin::rover_build::RoverBuild::default());
    match &args.out {
        Some(path) => write_file(path, &text)?,
        None => print!("{text}"),
    }
    Ok(std::process::ExitCode::SUCCESS)
}

pub use crate::report::output::{write_file, write_results};
