//! `mammoth plan`: plan a path for MAMMOTH in a world file's planning problem (thesis ch. 6).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use mammoth_planner::{PlanOutcome, PlannerConfig, PlannerKind, RoverOptions, RoverProblem, plan};
use mammoth_world::{MAX_SAMPLES, MAX_TIME_LIMIT_S, PlanningSetup, World};
use serde::Serialize;

/// Arguments of `mammoth plan`. Every default comes from the world file's `[planning]`.
#[derive(Debug, Clone, clap::Args)]
pub struct PlanArgs {
    /// The world file, with a `[planning]` section.
    #[arg(long, value_name = "FILE")]
    pub world: PathBuf,
    /// The planner: hbfmt, bfmt, fmt, rrtstar, informed-rrtstar or bitstar.
    #[arg(long, default_value = "hbfmt")]
    pub planner: PlannerKind,
    /// Full-space samples n (the most iterations for the anytime planners), 2 to 200,000.
    #[arg(long, value_parser = clap::value_parser!(u64).range(2..=MAX_SAMPLES as u64))]
    pub samples: Option<u64>,
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// Seed of the planner's random numbers.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Write the result as JSON to this file (`-` for standard output).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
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

const DIMENSIONS: [&str; 8] = ["x", "y", "z", "yaw", "q_h1", "q_h2", "q_h3", "q_h4"];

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
        let name = name.trim().to_lowercase();
        if !DIMENSIONS.contains(&name.as_str()) {
            return Err(format!(
                "no dimension '{name}' (one of {})",
                DIMENSIONS.join(", ")
            ));
        }
        if out.iter().any(|(n, _)| *n == name) {
            return Err(format!("'{name}' is fixed twice"));
        }
        let v = number(value)?;
        let v = if matches!(name.as_str(), "x" | "y" | "z") {
            v
        } else {
            v.to_radians()
        };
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
    let Some(setup) = world.planning.clone() else {
        bail!(
            "{}: this world has no [planning] section (start, goal and parameters)",
            world_path.display()
        );
    };
    let options = options(&setup, args);
    let problem = RoverProblem::new(&world, &setup.start, &setup.goal, options)
        .with_context(|| format!("{}: the planning problem", world_path.display()))?;
    let config = PlannerConfig {
        samples: setup.samples,
        sub_samples: args.sub_samples.map_or(setup.sub_samples, |n| n as usize),
        r_singe: args.r_singe.unwrap_or(setup.r_singe),
        r_tunnel: args.r_tunnel.unwrap_or(setup.r_tunnel_kj),
        ell: args.ell.unwrap_or(setup.ell),
        time_limit_s: Some(args.time_limit.unwrap_or(setup.time_limit_s)),
        ..PlannerConfig::default()
    };
    Ok((world, problem, config))
}

fn options(setup: &PlanningSetup, args: &ProblemArgs) -> RoverOptions {
    let fixed = args.fix.clone().map(|f| f.0).unwrap_or_default();
    RoverOptions {
        beta_min: args.beta_min_deg.map_or(setup.beta_min, f64::to_radians),
        feedback_sampling: if args.feedback_sampling {
            true
        } else if args.no_feedback_sampling {
            false
        } else {
            setup.feedback_sampling
        },
        obstacle_margin: setup.obstacle_margin,
        xy_range: Some([setup.x_range, setup.y_range]),
        z_range: setup.z_range,
        yaw_range: setup.yaw_range,
        hip_range: setup.hip_range,
        fixed,
        ..RoverOptions::default()
    }
}

/// One waypoint in the JSON output.
#[derive(Serialize)]
pub struct WaypointJson {
    x: f64,
    y: f64,
    z: f64,
    yaw_deg: f64,
    hips_deg: [f64; 4],
    thighs_deg: [f64; 4],
    /// 1..4, or null.
    raised_leg: Option<usize>,
}

/// The cost split of Fig. 7.5, kJ.
#[derive(Serialize)]
pub struct CostSplitJson {
    translation: f64,
    z: f64,
    yaw: f64,
    q_h1: f64,
    q_h2: f64,
    q_h3: f64,
    q_h4: f64,
    q_u1: f64,
    q_u2: f64,
    q_u3: f64,
    q_u4: f64,
}

/// The JSON written by `mammoth plan`.
#[derive(Serialize)]
pub struct PlanJson {
    world: String,
    planner: String,
    seed: u64,
    samples_requested: usize,
    success: bool,
    /// Null when no path was found.
    cost_kj: Option<f64>,
    cost_by_subspace_kj: Option<CostSplitJson>,
    time_s: f64,
    samples: usize,
    collision_checks: u64,
    nearest_neighbour_queries: u64,
    subspace_paths: usize,
    path: Vec<WaypointJson>,
}

/// The JSON of one outcome.
pub fn plan_json(
    world: &World,
    problem: &RoverProblem,
    kind: PlannerKind,
    config: &PlannerConfig,
    o: &PlanOutcome,
) -> PlanJson {
    let split = o.success.then(|| {
        let c = problem.cost_by_subspace(&o.path);
        CostSplitJson {
            translation: c.translation,
            z: c.z,
            yaw: c.yaw,
            q_h1: c.hips[0],
            q_h2: c.hips[1],
            q_h3: c.hips[2],
            q_h4: c.hips[3],
            q_u1: c.thighs[0],
            q_u2: c.thighs[1],
            q_u3: c.thighs[2],
            q_u4: c.thighs[3],
        }
    });
    PlanJson {
        world: world.name.clone(),
        planner: kind.name().into(),
        seed: config.seed,
        samples_requested: config.samples,
        success: o.success,
        cost_kj: o.success.then_some(o.cost),
        cost_by_subspace_kj: split,
        time_s: o.time_s,
        samples: o.samples,
        collision_checks: o.counters.collision_checks,
        nearest_neighbour_queries: o.counters.nearest_queries,
        subspace_paths: o.subspace_paths,
        path: o
            .path
            .iter()
            .map(|s| {
                let w = problem.waypoint(s);
                WaypointJson {
                    x: w.position[0],
                    y: w.position[1],
                    z: w.position[2],
                    yaw_deg: w.yaw.to_degrees(),
                    hips_deg: w.hips.map(f64::to_degrees),
                    thighs_deg: w.thighs.map(f64::to_degrees),
                    raised_leg: w.raised_leg.map(|l| l + 1),
                }
            })
            .collect(),
    }
}

/// Run `mammoth plan`: exit 0 with a path, 1 without, 2 on bad input.
pub fn run(args: &PlanArgs) -> Result<ExitCode> {
    let (world, problem, mut config) = problem_and_config(&args.world, &args.problem)?;
    config.seed = args.seed;
    if let Some(n) = args.samples {
        config.samples = n as usize;
    }
    let outcome = plan(&problem, args.planner, &config);
    let json = plan_json(&world, &problem, args.planner, &config, &outcome);
    let summary = summary(&world, args.planner, &config, &json);
    let to_stdout = args.json.as_deref().is_some_and(|p| p.as_os_str() == "-");
    if to_stdout {
        eprint!("{summary}");
    } else {
        print!("{summary}");
    }
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&json)? + "\n";
        if to_stdout {
            print!("{text}");
        } else {
            super::write_file(path, &text)?;
        }
    }
    Ok(if outcome.success {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn summary(world: &World, kind: PlannerKind, c: &PlannerConfig, j: &PlanJson) -> String {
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
