//! `mammoth bench planners`: the thesis's planner experiment (sec. 6.5.2, Table 6.1) on one
//! world: batches of trials per planner and sample count, an OMPL benchmark log (readable by
//! `ompl_benchmark_statistics.py` and Planner Arena), a CSV of every run, and PNG plots of cost
//! and success rate against computation time in the style of Fig. 6.6. Runs go seed by seed
//! through every batch, so that the batches' times are comparable. Each run is also
//! appended to `runs.partial.csv` as it finishes, so an interrupted sweep keeps what it ran; the
//! file goes once the complete CSV is written.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{Context, Result};
use mammoth_planner::{PlanOutcome, PlannerConfig, PlannerKind, Problem, plan};

use super::plan::{ProblemArgs, problem_and_config};
use super::problem::Subject;
use crate::report::partial_csv::PartialCsv;
use crate::report::planner_bench::{CostUnit, Run, Written, csv_header, csv_row};
use crate::report::progress::Progress;

/// `mammoth bench ...`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Which benchmark.
    #[command(subcommand)]
    pub what: BenchWhat,
}

/// The benchmarks.
#[derive(Debug, clap::Subcommand)]
pub enum BenchWhat {
    /// Benchmark planners on a world's planning problem (Table 6.1).
    Planners(Box<PlannersArgs>),
    /// Soak `mammoth serve`: the controller at full rate over a lossy link for hours of
    /// simulated time, the server's memory sampled; exit 0 when it stays flat.
    Soak(super::soak::SoakArgs),
}

/// Arguments of `mammoth bench planners`.
#[derive(Debug, clap::Args)]
pub struct PlannersArgs {
    #[command(flatten)]
    pub source: super::problem::Source,
    /// Planners, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "hbfmt,bfmt,fmt")]
    pub planners: Vec<PlannerKind>,
    /// Trials per batch, 1 to 100,000.
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    pub trials: u64,
    /// Seed of the first trial (trial i has seed first + i).
    #[arg(long, default_value_t = 0)]
    pub first_seed: u64,
    /// Sample counts of the FMT* family's batches, as MATLAB ranges `start:step:end`,
    /// comma-separated (Table 6.1). The anytime planners run one batch to the time limit.
    #[arg(long, default_value = "1000:1000:4000,5000:5000:25000", value_parser = sample_ranges)]
    pub samples: SampleCounts,
    #[command(flatten)]
    pub problem_args: ProblemArgs,
    /// Run only slice K of N (`K/N`, 1-based) of the runs, for spreading a sweep over machines;
    /// each shard writes its own log, and OMPL's tools merge logs.
    #[arg(long, value_parser = shard)]
    pub shard: Option<(usize, usize)>,
    /// Trials run at once, 1 to 1,024 (default: the number of cores).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub jobs: Option<u64>,
    /// Threads of one trial's neighbourhood search, 1 to 1,024 (default: the number of cores
    /// when one trial runs at a time, else 1). Results do not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub threads: Option<u64>,
    /// Directory for the log, the CSV and the plots (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// The most sample counts (batches per planner) a sweep may ask for.
const MAX_BATCHES: usize = 1000;

/// Parsed sample counts.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleCounts(pub Vec<usize>);

fn sample_ranges(text: &str) -> Result<SampleCounts, String> {
    let mut out = Vec::new();
    for part in text.split(',').map(str::trim) {
        let nums: Vec<usize> = part
            .split(':')
            .map(|p| {
                p.trim()
                    .parse::<usize>()
                    .map_err(|_| format!("'{p}' in '{part}' is not a whole number"))
            })
            .collect::<Result<_, _>>()?;
        let max = mammoth_world::MAX_SAMPLES;
        match nums[..] {
            [n] if (2..=max).contains(&n) => out.push(n),
            [a, step, b] if a >= 2 && step > 0 && b >= a && b <= max => {
                if (b - a) / step >= MAX_BATCHES {
                    return Err(format!("'{part}' makes more than {MAX_BATCHES} batches"));
                }
                out.extend((a..=b).step_by(step));
            }
            _ => {
                return Err(format!(
                    "'{part}' is not N or start:step:end with 2 <= start <= end <= {max}, step > 0"
                ));
            }
        }
        if out.len() > MAX_BATCHES {
            return Err(format!("more than {MAX_BATCHES} sample counts"));
        }
    }
    out.sort_unstable();
    out.dedup();
    Ok(SampleCounts(out))
}

/// `--shard K/N`: slice K (1-based) of N.
pub(crate) fn shard(text: &str) -> Result<(usize, usize), String> {
    let (k, n) = text
        .split_once('/')
        .ok_or_else(|| format!("'{text}' is not K/N"))?;
    let (k, n): (usize, usize) = (
        k.trim()
            .parse()
            .map_err(|_| format!("'{k}' is not a number"))?,
        n.trim()
            .parse()
            .map_err(|_| format!("'{n}' is not a number"))?,
    );
    if n == 0 || k == 0 || k > n || n > 100_000 {
        return Err(format!("shard {k}/{n}: need 1 <= K <= N <= 100,000"));
    }
    Ok((k, n))
}

/// The order in which to run `runs`: seed by seed, each seed through every batch. A machine's
/// slow spell (a shared VM, thermal throttling) then falls on every planner and sample count
/// alike, and the times of different batches can be compared.
fn seed_by_seed(runs: &[Run]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..runs.len()).collect();
    order.sort_by_key(|&i| runs[i].seed);
    order
}

/// Run `mammoth bench`.
pub fn run(args: &BenchArgs) -> Result<ExitCode> {
    match &args.what {
        BenchWhat::Planners(a) => planners(a),
        BenchWhat::Soak(a) => super::soak::run_soak(a),
    }
}

fn planners(args: &PlannersArgs) -> Result<ExitCode> {
    // A world's rover problem or an abstract problem, and what its costs are.
    let (name, path, problem, base, unit): (String, _, Box<dyn Problem>, _, _) =
        match args.source.subject() {
            Subject::World(world_path) => {
                let (world, problem, base) = problem_and_config(world_path, &args.problem_args)?;
                let problem = Box::new(problem);
                (world.name, world_path, problem, base, CostUnit::KiloJoule)
            }
            Subject::Problem(path) => {
                let problem = super::problem::load(path)?;
                let base = super::problem::config(&args.problem_args)?;
                let name = problem.name().to_string();
                (name, path, Box::new(problem), base, CostUnit::Length)
            }
        };
    let problem = &*problem;
    let mut runs = Vec::new();
    for &planner in &args.planners {
        let batches: Vec<Option<usize>> = if planner.is_batch() {
            args.samples.0.iter().map(|&n| Some(n)).collect()
        } else {
            vec![None]
        };
        for samples in batches {
            let seeds = args.first_seed..args.first_seed.saturating_add(args.trials);
            runs.extend(seeds.map(|seed| Run {
                planner,
                samples,
                seed,
            }));
        }
    }
    if let Some((k, n)) = args.shard {
        runs = runs
            .into_iter()
            .enumerate()
            .filter(|(i, _)| i % n == k - 1)
            .map(|(_, r)| r)
            .collect();
    }
    let jobs = args
        .jobs
        .map_or_else(
            || std::thread::available_parallelism().map_or(1, |n| n.get()),
            |j| j as usize,
        )
        .min(runs.len().max(1));
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let suffix = args
        .shard
        .map_or(String::new(), |(k, n)| format!("-shard-{k}-of-{n}"));
    let partial = PartialCsv::create(
        &args.out.join(format!("runs{suffix}.partial.csv")),
        &csv_header(unit),
    )?;
    let progress = Progress::new(runs.len());
    let started = std::time::Instant::now();
    let order = seed_by_seed(&runs);
    let next = AtomicUsize::new(0);
    let results: Vec<Mutex<Option<PlanOutcome>>> = runs.iter().map(|_| Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                while !partial.failed() {
                    let Some(&i) = order.get(next.fetch_add(1, Ordering::Relaxed)) else {
                        break;
                    };
                    let r = &runs[i];
                    let config = PlannerConfig {
                        samples: r.samples.unwrap_or(usize::MAX),
                        seed: r.seed,
                        threads: args
                            .threads
                            .map_or(if jobs > 1 { 1 } else { base.threads }, |t| t as usize),
                        ..base.clone()
                    };
                    let o = plan(problem, r.planner, &config);
                    partial.append(&csv_row(r, &o));
                    *results[i].lock().expect("no panic holding it") = Some(o);
                    progress.finished_one();
                }
            });
        }
    });
    progress.finish();
    partial.check()?;
    let total_s = started.elapsed().as_secs_f64();
    let outcomes: Vec<PlanOutcome> = results
        .into_iter()
        .map(|m| m.into_inner().expect("no panic").expect("every run ran"))
        .collect();
    let written = Written {
        name: &name,
        source: path,
        runs: &runs,
        outcomes: &outcomes,
        base: &base,
        trials: args.trials,
        total_s,
        unit,
    };
    written.write(&args.out, &suffix, || partial.remove())?;
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_go_seed_by_seed_through_every_batch() {
        let mut runs = Vec::new();
        for planner in [PlannerKind::Hbfmt, PlannerKind::Fmt] {
            for samples in [Some(1000), Some(2000)] {
                runs.extend((0..3).map(|seed| Run {
                    planner,
                    samples,
                    seed,
                }));
            }
        }
        let order = seed_by_seed(&runs);
        let seeds: Vec<u64> = order.iter().map(|&i| runs[i].seed).collect();
        assert_eq!(seeds, [0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2]);
        // Within a seed, the batches in the order given; every run exactly once.
        assert_eq!(&order[..4], [0, 3, 6, 9]);
        let mut all = order.clone();
        all.sort_unstable();
        assert_eq!(all, (0..12).collect::<Vec<_>>());
    }

    #[test]
    fn sample_ranges_follow_table_6_1() {
        let SampleCounts(n) = sample_ranges("1000:1000:4000,5000:5000:25000").unwrap();
        assert_eq!(
            n,
            vec![1000, 2000, 3000, 4000, 5000, 10000, 15000, 20000, 25000]
        );
        assert!(sample_ranges("1000:0:4000").is_err());
        assert!(sample_ranges("abc").is_err());
        assert_eq!(shard("2/3"), Ok((2, 3)));
        assert!(shard("4/3").is_err());
    }
}
