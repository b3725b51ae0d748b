//! The planner benchmark's results (`mammoth bench planners`, Table 6.1's experiment): the runs
//! batched by planner and sample count, the OMPL benchmark log, the CSV, the plots and the
//! summary table.

use std::path::Path;

use anyhow::Result;
use mammoth_planner::{PlanOutcome, PlannerConfig, PlannerKind};

use super::ompl_log::ompl_log;
use super::output::write_file;

/// One run of the experiment.
#[derive(Clone, Copy, Debug)]
pub struct Run {
    /// The planner.
    pub planner: PlannerKind,
    /// Sample count of a batch planner; `None` for an anytime one.
    pub samples: Option<usize>,
    /// Its seed.
    pub seed: u64,
}

/// The results of one batch: one planner at one sample count.
#[derive(Clone, Debug)]
pub struct Batch {
    /// The planner.
    pub planner: PlannerKind,
    /// Its sample count (`None`: anytime).
    pub samples: Option<usize>,
    /// Trials.
    pub trials: usize,
    /// Successes.
    pub successes: usize,
    /// Median time of all trials (s).
    pub median_time: f64,
    /// Costs of the successful trials.
    pub costs: Vec<f64>,
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

pub fn summarise(runs: &[Run], outcomes: &[PlanOutcome]) -> Vec<Batch> {
    let mut out: Vec<Batch> = Vec::new();
    // Each batch's run times, in the order of `out`.
    let mut times: Vec<Vec<f64>> = Vec::new();
    for (r, o) in runs.iter().zip(outcomes) {
        let i = match out
            .iter()
            .position(|b| b.planner == r.planner && b.samples == r.samples)
        {
            Some(i) => i,
            None => {
                times.push(Vec::new());
                out.push(Batch {
                    planner: r.planner,
                    samples: r.samples,
                    trials: 0,
                    successes: 0,
                    median_time: 0.0,
                    costs: Vec::new(),
                });
                out.len() - 1
            }
        };
        times[i].push(o.time_s);
        let b = &mut out[i];
        b.trials += 1;
        if o.success {
            b.successes += 1;
            b.costs.push(o.cost);
        }
    }
    for (b, t) in out.iter_mut().zip(&mut times) {
        b.median_time = median(t);
    }
    out
}

/// Each planner's outcomes, for the plots.
pub type PlannerRuns<'a> = Vec<(PlannerKind, Vec<&'a PlanOutcome>)>;

pub fn runs_by_planner<'a>(runs: &[Run], outcomes: &'a [PlanOutcome]) -> PlannerRuns<'a> {
    let mut out: PlannerRuns<'a> = Vec::new();
    for (r, o) in runs.iter().zip(outcomes) {
        match out.iter_mut().find(|(p, _)| *p == r.planner) {
            Some((_, v)) => v.push(o),
            None => out.push((r.planner, vec![o])),
        }
    }
    out
}

/// What a benchmark's costs are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CostUnit {
    /// The rover's work (eq. 6.2).
    KiloJoule,
    /// An abstract problem's path length.
    Length,
}

impl CostUnit {
    /// The unit in a column heading or axis label.
    fn label(self) -> &'static str {
        match self {
            CostUnit::KiloJoule => "kJ",
            CostUnit::Length => "length",
        }
    }

    /// The CSV's cost column.
    fn column(self) -> &'static str {
        match self {
            CostUnit::KiloJoule => "cost_kj",
            CostUnit::Length => "cost",
        }
    }
}

pub fn table(world: &str, unit: CostUnit, batches: &[Batch], total_s: f64) -> String {
    let mut s = format!("{world}: planner benchmark ({total_s:.1} s)\n");
    let cost = format!("median cost {}", unit.label());
    s += &format!("planner          samples  trials  success  {cost:>14}  median time s\n");
    for b in batches {
        let mut costs = b.costs.clone();
        let n = b.samples.map_or("-".to_string(), |n| n.to_string());
        s += &format!(
            "{:<16} {:>7}  {:>6}  {:>6.0} %  {:>14.3}  {:>13.3}\n",
            b.planner.label(),
            n,
            b.trials,
            100.0 * b.successes as f64 / b.trials.max(1) as f64,
            median(&mut costs),
            b.median_time
        );
    }
    s
}

/// The CSV's header; [`csv_row`] gives its rows. `first_solution_s` is the time of the first
/// path (the anytime planners improve it until `time_s`).
pub fn csv_header(unit: CostUnit) -> String {
    format!(
        "planner,samples,seed,success,{},time_s,first_solution_s,graph_states,collision_checks,nearest_queries,subspace_paths\n",
        unit.column()
    )
}

/// One run as a row of the CSV.
pub fn csv_row(r: &Run, o: &PlanOutcome) -> String {
    let if_solved = |v: f64| {
        if o.success {
            v.to_string()
        } else {
            String::new()
        }
    };
    let first = o.cost_history.first().map_or(o.time_s, |&(t, _)| t);
    format!(
        "{},{},{},{},{},{},{},{},{},{},{}\n",
        r.planner.name(),
        r.samples.map_or(String::new(), |n| n.to_string()),
        r.seed,
        o.success,
        if_solved(o.cost),
        o.time_s,
        if_solved(first),
        o.samples,
        o.counters.collision_checks,
        o.counters.nearest_queries,
        o.subspace_paths
    )
}

/// Every run, in the order of `runs`.
pub fn csv(unit: CostUnit, runs: &[Run], outcomes: &[PlanOutcome]) -> String {
    let mut s = csv_header(unit);
    for (r, o) in runs.iter().zip(outcomes) {
        s += &csv_row(r, o);
    }
    s
}

/// Everything a finished benchmark writes.
pub struct Written<'a> {
    /// The problem's name.
    pub name: &'a str,
    /// The world or problem file.
    pub source: &'a Path,
    /// The runs, in the order of `outcomes`.
    pub runs: &'a [Run],
    /// Their outcomes.
    pub outcomes: &'a [PlanOutcome],
    /// The planners' common configuration.
    pub base: &'a PlannerConfig,
    /// Trials per batch.
    pub trials: u64,
    /// Wall time of the whole benchmark (s).
    pub total_s: f64,
    /// What a cost is.
    pub unit: CostUnit,
}

impl Written<'_> {
    /// Write the OMPL log and the CSV into `out` (names ending in `suffix`), call `done` once
    /// they are written (the partial CSV is no longer needed), then the plots, and print the
    /// table.
    pub fn write(&self, out: &Path, suffix: &str, done: impl FnOnce() -> Result<()>) -> Result<()> {
        let time_limit = self.base.time_limit_s.unwrap_or(f64::INFINITY);
        let log = ompl_log(
            self.name,
            self.source,
            self.runs,
            self.outcomes,
            self.base,
            self.trials,
            self.total_s,
            time_limit,
        );
        write_file(&out.join(format!("benchmark{suffix}.log")), &log)?;
        write_file(
            &out.join(format!("runs{suffix}.csv")),
            &csv(self.unit, self.runs, self.outcomes),
        )?;
        done()?;
        let batches = summarise(self.runs, self.outcomes);
        let by_planner = runs_by_planner(self.runs, self.outcomes);
        super::planner_plots::cost_vs_time(
            &out.join(format!("cost_vs_time{suffix}.png")),
            self.name,
            self.unit.label(),
            &by_planner,
        )?;
        super::planner_plots::success_vs_time(
            &out.join(format!("success_vs_time{suffix}.png")),
            self.name,
            &batches,
            &by_planner,
            time_limit,
        )?;
        print!("{}", table(self.name, self.unit, &batches, self.total_s));
        println!("wrote {}", out.display());
        Ok(())
    }
}
