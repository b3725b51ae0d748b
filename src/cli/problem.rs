//! Abstract planning problems (docs/planning-problems.md): `mammoth problem maze|cluttered`
//! writes one from a seed, and `mammoth plan --problem` / `mammoth bench planners --problem`
//! read one.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use mammoth_planner::{BoxProblem, BoxProblemFile, PlannerConfig};

use super::plan::ProblemArgs;

/// What `mammoth plan` and `mammoth bench planners` plan in: `--world FILE` or `--problem FILE`.
#[derive(Debug, Clone, clap::Args)]
pub struct Source {
    /// The world file, with a `[planning]` section.
    #[arg(
        long,
        value_name = "FILE",
        required_unless_present = "problem",
        conflicts_with = "problem"
    )]
    pub world: Option<PathBuf>,
    /// An abstract problem file (JSON, docs/planning-problems.md) instead of a world.
    #[arg(long, value_name = "FILE")]
    pub problem: Option<PathBuf>,
}

/// The file a [`Source`] names.
pub enum Subject<'a> {
    /// A world file, planned for the rover.
    World(&'a Path),
    /// An abstract problem file.
    Problem(&'a Path),
}

impl Source {
    /// The one file given (clap requires exactly one).
    pub fn subject(&self) -> Subject<'_> {
        match (&self.world, &self.problem) {
            (Some(w), _) => Subject::World(w),
            (None, Some(p)) => Subject::Problem(p),
            (None, None) => unreachable!("clap requires --world or --problem"),
        }
    }
}

/// Arguments of `mammoth problem`.
#[derive(Debug, clap::Args)]
pub struct ProblemCmdArgs {
    /// Which problem.
    #[command(subcommand)]
    pub kind: ProblemKind,
    /// Write the file here instead of to standard output.
    #[arg(long, value_name = "FILE", global = true)]
    pub out: Option<PathBuf>,
}

/// The generators.
#[derive(Debug, clap::Subcommand)]
pub enum ProblemKind {
    /// A 2-D maze with loops: a carved maze of unit cells, a tenth of its inner walls removed.
    Maze {
        /// Cells along each side, 2 to 100.
        #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u64).range(2..=100))]
        cells: u64,
        /// Seed of the maze.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// A cluttered unit hypercube: boxes bounded in two or three axes, half of them across the
    /// start-goal diagonal.
    Cluttered {
        /// Dimensions, 2 to 16.
        #[arg(long, value_parser = clap::value_parser!(u64).range(2..=16))]
        dim: u64,
        /// Obstacles, 1 to 10,000.
        #[arg(long, default_value_t = 40, value_parser = clap::value_parser!(u64).range(1..=10_000))]
        obstacles: u64,
        /// Seed of the obstacles.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
}

/// Run `mammoth problem`.
pub fn run(args: &ProblemCmdArgs) -> Result<ExitCode> {
    let file = match args.kind {
        ProblemKind::Maze { cells, seed } => mammoth_planner::maze(cells as usize, seed),
        ProblemKind::Cluttered {
            dim,
            obstacles,
            seed,
        } => mammoth_planner::cluttered_hypercube(dim as usize, obstacles as usize, seed),
    };
    let text = file.to_json();
    match &args.out {
        Some(path) => super::write_file(path, &text)?,
        None => print!("{text}"),
    }
    Ok(ExitCode::SUCCESS)
}

/// The problem in file `path`; errors name the file and the field (or line and column).
pub fn load(path: &Path) -> Result<BoxProblem> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let file = BoxProblemFile::parse(&text).with_context(|| path.display().to_string())?;
    Ok(file.problem().expect("checked by parse"))
}

/// The planner settings for an abstract problem: the planners' defaults and the flags that
/// apply to any problem (HBFMT*'s n#, r_singe, r_tunnel, l and the time limit). The rover's
/// own flags are refused.
pub fn config(args: &ProblemArgs) -> Result<PlannerConfig> {
    let rover_only = [
        ("--beta-min-deg", args.beta_min_deg.is_some()),
        ("--feedback-sampling", args.feedback_sampling),
        ("--no-feedback-sampling", args.no_feedback_sampling),
        ("--fix", args.fix.is_some()),
    ];
    if let Some((flag, _)) = rover_only.iter().find(|(_, set)| *set) {
        bail!("{flag} applies to a world's rover problem (--world), not to --problem");
    }
    let mut c = PlannerConfig::default();
    if let Some(n) = args.sub_samples {
        c.sub_samples = n as usize;
    }
    if let Some(r) = args.r_singe {
        c.r_singe = r;
    }
    if let Some(r) = args.r_tunnel {
        c.r_tunnel = r;
    }
    if let Some(l) = args.ell {
        c.ell = l;
    }
    c.time_limit_s = args.time_limit;
    Ok(c)
}
