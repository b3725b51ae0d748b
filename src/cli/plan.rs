//! `mammoth plan`: plan a path for MAMMOTH in a world file's planning problem (thesis ch. 6),
//! or for a point in an abstract problem file (`--problem`, docs/planning-problems.md).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use mammoth::plan_following::{PlanFile, PlanRequest};
use mammoth_planner::{PlanOutcome, PlannerConfig, PlannerKind, Problem, RoverProblem, plan};
use mammoth_world::{MAX_SAMPLES, MAX_TIME_LIMIT_S, World};

/// Arguments of `mammoth plan`. Every default comes from the world file's `[planning]`.
#[derive(Debug, Clone, clap::Args)]
pub struct PlanArgs {
    #[command(flatten)]
    pub source: super::problem::Source,
    /// The planner: hbfmt, bfmt, fmt, rrtstar, informed-rrtstar or bitstar.
    #[arg(long, default_value = "hbfmt")]
    pub planner: PlannerKind,
    /// Full-space samples n (the most iterations for the anytime planners), 2 to 200,000.
    #[arg(long, value_parser = clap::value_parser!(u64).range(2..=MAX_SAMPLES as u64))]
    pub samples: Option<u64>,
    #[command(flatten)]
    pub problem_args: ProblemArgs,
    /// Seed of the planner's random numbers.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Write the result as JSON to this file (`-` for standard output).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Write the path as OMPL's `PathGeometric::printAsMatrix` prints it: one complete state a
    /// line, SI units (a rover state: x y z yaw q_H1..4 q_U1..4 raised, -1 for none). A plan
    /// task reads it back (`plan_file`).
    #[arg(long, value_name = "FILE")]
    pub path_out: Option<PathBuf>,
}

/// Problem and planner settings shared by `plan` and `bench planners`.
#[derive(Debug, Clone, clap::Args)]
pub struct ProblemArgs {
    /// HBFMT*'s sub-space samples n#, 2 to 200,000.
    #[arg(long, value_parser = clap::value_parser!(u64).range(2..=MAX_SAMPLES as u64))]
    pub sub_samples: Option<u64>,
    /// Singe radius r_singe (m).
    #[arg(long, value_parser = non_negative)]
    pub r_singe: Option<f64>,
    /// Tunnel radius r_tunnel (kJ).
    #[arg(long, value_parser = positive)]
    pub r_tunnel: Option<f64>,
    /// Uniform fraction l, in (0, 1].
    #[arg(long, value_parser = fraction)]
    pub ell: Option<f64>,
    /// Static-stability margin beta_min (deg).
    #[arg(long, value_parser = angle_margin)]
    pub beta_min_deg: Option<f64>,
    /// Turn collision-based feedback sampling (Alg. 9) on.
    #[arg(long, conflicts_with = "no_feedback_sampling")]
    pub feedback_sampling: bool,
    /// Turn it off.
    #[arg(long)]
    pub no_feedback_sampling: bool,
    /// Equality constraints, e.g. `q_h1=0,q_h4=0` (deg for yaw and hips, m for x, y, z),
    /// sampled within ±0.1 deg as in sec. 7.1 (the same number, ±1.7 mm, for x, y, z).
    #[arg(long, value_parser = fixes)]
    pub fix: Option<Fixes>,
    /// Planning time limit (s), at most 86,400.
    #[arg(long, value_parser = time_limit)]
    pub time_limit: Option<f64>,
}

fn number(text: &str) -> Result<f64, String> {
    super::list_arg::numbers::<1>(text).map(|[v]| v)
}

fn positive(text: &str) -> Result<f64, String> {
    number(text).and_then(|v| {
        if v > 0.0 {
            Ok(v)
        } else {
            Err(format!("{v} must be > 0"))
        }
    })
}

fn time_limit(text: &str) -> Result<f64, String> {
    positive(text).and_then(|v| {
        if v <= MAX_TIME_LIMIT_S {
            Ok(v)
        } else {
            Err(format!("{v} s is more than {MAX_TIME_LIMIT_S} s"))
        }
    })
}

fn non_negative(text: &str) -> Result<f64, String> {
    number(text).and_then(|v| {
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(format!("{v} must be >= 0"))
        }
    })
}

fn fraction(text: &str) -> Result<f64, String> {
    number(text).and_then(|v| {
        if v > 0.0 && v <= 1.0 {
            Ok(v)
        } else {
            Err(format!("{v} must be in (0, 1]"))
        }
    })
}

fn angle_margin(text: &str) -> Result<f64, String> {
    number(text).and_then(|v| {
        if (0.0..90.0).contains(&v) {
            Ok(v)
        } else {
            Err(format!("{v} deg must be in [0, 90)"))
        }
    })
}

/// Equality constraints: dimension names of the 8-DOF space and values in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Fixes(pub Vec<(String, f64)>);

/// `name=value,...` with names of the 8-DOF space; values in deg (angles) or m.
fn fixes(text: &str) -> Result<Fixes, String> {
    let mut out: Vec<(String, f64)> = Vec::new();
    for part in text.split(',').map(str::trim) {
        let (name, value) = part
            .split_once('=')
            .ok_or_else(|| format!("'{part}' is not name=value"))?;
        let (name, v) = mammoth::plan_following::fixed_dimension(name, number(value)?)?;
        if out.iter().any(|(n, _)| *n == name) {
            return Err(format!("'{name}' is fixed twice"));
        }
        out.push((name, v));
    }
    Ok(Fixes(out))
}

/// The world, its rover problem and the planner settings, flags over the file's defaults.
pub fn problem_and_config(
    world_path: &std::path::Path,
    args: &ProblemArgs,
) -> Result<(World, RoverProblem, PlannerConfig)> {
    let world = World::load(world_path)?;
    let (problem, config) = request(args)
        .problem(&world)
        .with_context(|| world_path.display().to_string())?;
    Ok((world, problem, config))
}

/// The flags as a planning request (planner and seed left to the caller).
pub fn request(args: &ProblemArgs) -> PlanRequest {
    PlanRequest {
        sub_samples: args.sub_samples.map(|n| n as usize),
        r_singe: args.r_singe,
        r_tunnel_kj: args.r_tunnel,
        ell: args.ell,
        beta_min: args.beta_min_deg.map(f64::to_radians),
        feedback_sampling: if args.feedback_sampling {
            Some(true)
        } else if args.no_feedback_sampling {
            Some(false)
        } else {
            None
        },
        fixed: args.fix.clone().map(|f| f.0).unwrap_or_default(),
        time_limit_s: args.time_limit,
        ..PlanRequest::default()
    }
}

/// Run `mammoth plan`: exit 0 with a path, 1 without, 2 on bad input.
pub fn run(args: &PlanArgs) -> Result<ExitCode> {
    let world_path = match args.source.subject() {
        super::problem::Subject::World(path) => path,
        super::problem::Subject::Problem(path) => return run_abstract(args, path),
    };
    let (world, problem, mut config) = problem_and_config(world_path, &args.problem_args)?;
    config.seed = args.seed;
    if let Some(n) = args.samples {
        config.samples = n as usize;
    }
    let outcome = plan(&problem, args.planner, &config);
    let json = PlanFile::from_outcome(&world.name, &problem, args.planner, &config, &outcome);
    let summary = summary(&world, args.planner, &config, &json);
    report(args, &summary, &json)?;
    write_path(args, &outcome)?;
    Ok(exit(&outcome))
}

/// The summary on standard output (on standard error when the JSON goes to standard output),
/// and the JSON where `--json` says.
fn report(args: &PlanArgs, summary: &str, json: &impl serde::Serialize) -> Result<()> {
    let to_stdout = args.json.as_deref().is_some_and(|p| p.as_os_str() == "-");
    if to_stdout {
        eprint!("{summary}");
    } else {
        print!("{summary}");
    }
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(json)? + "\n";
        if to_stdout {
            print!("{text}");
        } else {
            super::write_file(path, &text)?;
        }
    }
    Ok(())
}

/// The path matrix where `--path-out` says (nothing without a path).
fn write_path(args: &PlanArgs, outcome: &PlanOutcome) -> Result<()> {
    match &args.path_out {
        Some(path) if outcome.success => {
            super::write_file(path, &mammoth::plan_following::path_matrix(&outcome.path))
        }
        _ => Ok(()),
    }
}

fn exit(outcome: &PlanOutcome) -> ExitCode {
    if outcome.success {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

/// The result of `mammoth plan --problem` as JSON.
#[derive(Debug, serde::Serialize)]
struct AbstractPlan<'a> {
    problem: &'a str,
    planner: &'a str,
    samples: usize,
    seed: u64,
    success: bool,
    /// Euclidean path length (`null` without a path).
    cost: Option<f64>,
    time_s: f64,
    graph_states: usize,
    collision_checks: u64,
    nearest_neighbour_queries: u64,
    /// The path's states, start to goal.
    path: &'a [Vec<f64>],
}

fn run_abstract(args: &PlanArgs, path: &std::path::Path) -> Result<ExitCode> {
    let problem = super::problem::load(path)?;
    let mut config = super::problem::config(&args.problem_args)?;
    config.seed = args.seed;
    if let Some(n) = args.samples {
        config.samples = n as usize;
    }
    let o = plan(&problem, args.planner, &config);
    let mut summary = format!(
        "{} in {} ({}-D, {} obstacles): n = {}, seed {}\n",
        args.planner.label(),
        problem.name(),
        problem.space().dim(),
        problem.obstacle_count(),
        config.samples,
        config.seed
    );
    summary += &if o.success {
        format!(
            "  path found: length {:.4}, {} waypoints\n",
            o.cost,
            o.path.len()
        )
    } else {
        "  no path found\n".to_string()
    };
    summary += &format!(
        "  {:.3} s, {} samples, {} collision checks, {} nearest-neighbour queries\n",
        o.time_s, o.samples, o.counters.collision_checks, o.counters.nearest_queries
    );
    let json = AbstractPlan {
        problem: problem.name(),
        planner: args.planner.name(),
        samples: config.samples,
        seed: config.seed,
        success: o.success,
        cost: o.success.then_some(o.cost),
        time_s: o.time_s,
        graph_states: o.samples,
        collision_checks: o.counters.collision_checks,
        nearest_neighbour_queries: o.counters.nearest_queries,
        path: &o.path,
    };
    report(args, &summary, &json)?;
    write_path(args, &o)?;
    Ok(exit(&o))
}

fn summary(world: &World, kind: PlannerKind, c: &PlannerConfig, j: &PlanFile) -> String {
    let mut s = format!(
        "{} in {}: n = {}, n# = {}, seed {}\n",
        kind.label(),
        world.name,
        c.samples,
        c.sub_samples,
        c.seed
    );
    match j.cost_kj {
        Some(cost) => {
            let raised = j.path.iter().filter(|w| w.raised_leg.is_some()).count();
            s += &format!(
                "  path found: {cost:.3} kJ, {} waypoints ({raised} with a leg raised)\n",
                j.path.len()
            );
        }
        None => s += "  no path found\n",
    }
    s += &format!(
        "  {:.3} s, {} samples, {} collision checks, {} nearest-neighbour queries, {} sub-space paths\n",
        j.time_s, j.samples, j.collision_checks, j.nearest_neighbour_queries, j.subspace_paths
    );
    s
}
