//! `mammoth report plan-following`: the ten successful traverses of Table 7.2 planned and
//! followed in the twin, in parallel, and compared with the plan and with the thesis: a table
//! (`plan_following.md`), every run's JSON, and the plots of Figs 7.4-7.7.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use mammoth::plan_following::{Outcome, PlanFollowingMetrics};
use mammoth::scenario::{RunOptions, RunResult, Scenario, TaskSpec, run};

/// The trials of Table 7.2, in its order, with the thesis's figures where it gives them: plan,
/// simulated and physical mechanical work (kJ).
pub const TRIALS: [(u32, Option<[f64; 3]>); 10] = [
    (10, None),
    (29, None),
    (47, None),
    (56, Some([4.65, 4.71, 5.07])),
    (55, None),
    (32, None),
    (49, None),
    (38, None),
    (61, Some([4.4, 4.2, 4.39])),
    (66, None),
];

/// Arguments of `mammoth report plan-following`.
#[derive(Debug, Clone, clap::Args)]
pub struct PlanFollowingArgs {
    /// Where the scenario files are (`plan_following_trialN.toml`).
    #[arg(long, value_name = "DIR", default_value = "scenarios")]
    pub scenarios: PathBuf,
    /// Only these trials, e.g. `56,61` (default: all ten of Table 7.2).
    #[arg(long, value_delimiter = ',')]
    pub trials: Option<Vec<u32>>,
    /// Runs at once (default: one per core).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=256))]
    pub jobs: Option<u64>,
    /// Make N attempts at each trial, as the rover made 66 at the ten: attempt a plans with
    /// planner seed a and runs with the scenario's seed + a (the sensors' noise), and the
    /// report gives the outcomes' distribution (`attempts.md`, `attempts.png`), exiting 0 once
    /// every attempt has run. 1 to 1,000.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1000))]
    pub attempts: Option<u64>,
    /// With `--attempts`: every attempt recovers from a stop by planning again
    /// (`replan_on_stop`), and the table gives the outcomes with and without recovery (a run
    /// is the same as without until its first stop, where the run without recovery ends).
    #[arg(long, requires = "attempts")]
    pub replan_on_stop: bool,
    /// Where to write the table, the JSON and the plots.
    #[arg(long, value_name = "DIR", default_value = "reports/plan_following")]
    pub out: PathBuf,
}

/// One trial's run.
pub struct TrialRun {
    /// Its number in Table 7.2.
    pub trial: u32,
    /// The world's name.
    pub world: String,
    /// Its obstacles, for the path plots.
    pub obstacles: Vec<mammoth_world::Obstacle>,
    /// How far the planner's map inflates them (m; sec. 7.1's 10 cm).
    pub margin: f64,
    /// The run.
    pub result: RunResult,
}

impl TrialRun {
    /// Trial `trial`'s run `result` of `scenario`.
    fn new(trial: u32, scenario: &Scenario, result: RunResult) -> Self {
        let world = &scenario.world;
        Self {
            trial,
            world: world.name.clone(),
            obstacles: world.obstacles.clone(),
            margin: world.planning.as_ref().map_or(0.1, |p| p.obstacle_margin),
            result,
        }
    }
}

impl TrialRun {
    /// The plan-following metrics (every trial is a plan task).
    pub fn plan(&self) -> &PlanFollowingMetrics {
        self.result
            .metrics
            .plan_following
            .as_ref()
            .expect("the report runs only plan tasks, which report plan following")
    }
}

/// Run the report: exit 0 when every trial passes its criteria, 1 otherwise, 2 on bad input.
pub fn run_report(args: &PlanFollowingArgs) -> Result<ExitCode> {
    let wanted: Vec<(u32, Option<[f64; 3]>)> = match &args.trials {
        None => TRIALS.to_vec(),
        Some(list) => {
            let mut v = Vec::new();
            for n in list {
                match TRIALS.iter().find(|t| t.0 == *n) {
                    Some(t) => v.push(*t),
                    None => bail!(
                        "--trials: {n} is not one of Table 7.2's trials (10, 29, 47, 56, 55, 32, 49, 38, 61, 66)"
                    ),
                }
            }
            v
        }
    };
    let mut scenarios = Vec::new();
    for (n, _) in &wanted {
        let path = args.scenarios.join(format!("plan_following_trial{n}.toml"));
        let scenario = Scenario::load(&path)?;
        if !matches!(scenario.task, TaskSpec::Plan(_)) {
            bail!(
                "{}: the report's trials are plan tasks ([task] kind = \"plan\")",
                path.display()
            );
        }
        scenarios.push((*n, scenario));
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    if let Some(n) = args.attempts {
        return attempts(args, &scenarios, n);
    }
    let results = super::parallel::in_parallel(
        scenarios,
        super::parallel::jobs_or_cores(args.jobs),
        |(trial, scenario)| {
            run(&scenario, &RunOptions::default(), &mut [])
                .map(|result| TrialRun::new(trial, &scenario, result))
                .with_context(|| scenario.source.display().to_string())
        },
    );
    let runs = results.into_iter().collect::<Result<Vec<_>>>()?;
    let thesis: Vec<Option<[f64; 3]>> = wanted.iter().map(|w| w.1).collect();
    let table = table(&runs, &thesis);
    super::output::write_file(&args.out.join("plan_following.md"), &table)?;
    super::output::write_results(
        &args.out.join("plan_following.json"),
        runs.iter().map(|r| &r.result),
    )?;
    super::plan_following_plots::draw_all(&args.out, &runs)?;
    print!("{table}");
    println!("wrote {}", args.out.display());
    Ok(if runs.iter().all(|r| r.result.pass) {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// The table: each trial's outcome, plan cost, twin work and energy, beside the thesis.
pub fn table(runs: &[TrialRun], thesis: &[Option<[f64; 3]>]) -> String {
    let mut s = String::from(
        "| trial | world | outcome | contacts | tipped | traverse s | plan kJ | twin work kJ | twin/plan | hip NRMSE max (free) | electrical kJ | electrical/work | thesis plan / sim / physical kJ | thesis physical/plan | criteria |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (r, t) in runs.iter().zip(thesis) {
        let p = r.plan();
        let free_hips = r
            .result
            .criteria
            .iter()
            .filter(|c| c.name.starts_with("nrmse.q_h") || c.name.starts_with("hip_nrmse"))
            .filter_map(|c| c.value)
            .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
        let opt =
            |v: Option<f64>, digits: usize| v.map_or("-".to_string(), |v| format!("{v:.digits$}"));
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {:.3} | {:.3} | {:.3} | {} | {:.1} | {:.0} | {} | {} | {} |\n",
            r.trial,
            r.world,
            p.outcome.name(),
            p.obstacle_contacts.len(),
            if p.tipped_over { "yes" } else { "no" },
            opt(p.traverse_time_s, 0),
            p.plan_cost_kj,
            p.mechanical_work_kj,
            p.mechanical_work_kj / p.plan_cost_kj.max(1e-12),
            opt(free_hips, 3),
            p.electrical_energy_kj,
            p.electrical_energy_kj / p.mechanical_work_kj.max(1e-12),
            t.map_or("-".into(), |[a, b, c]| format!("{a} / {b} / {c}")),
            t.map_or("-".into(), |[a, _, c]| format!("{:.3}", c / a)),
            if r.result.pass { "pass" } else { "FAIL" },
        );
    }
    s += "\nContacts: every touch of a rover link with an obstacle or a wall (link, part, time, peak force in plan_following.json). \
          The thesis's absolute kJ cannot come from eq. 6.2's printed constants in a 17 m lab (FACTS.md); compare the ratios.\n";
    s
}

/// Sec. 7.2's 66 attempts at the ten traverses: 10 succeeded, 7 partly (a corner hit, the
/// traverse not impeded), 21 were stopped by a collision, 5 tipped over; 9 failed on software
/// and 2 on the E-STOP remote's battery. The text accounts for 54 of the 66. The outcome
/// classes in the order of the tables and the plot.
pub const ROVER_ATTEMPTS: [(Outcome, u32); 4] = [
    (Outcome::Success, 10),
    (Outcome::Partial, 7),
    (Outcome::Stopped, 21),
    (Outcome::Tipped, 5),
];

/// `--attempts N`: every trial N times, in parallel, and the outcomes' distribution.
fn attempts(args: &PlanFollowingArgs, scenarios: &[(u32, Scenario)], n: u64) -> Result<ExitCode> {
    let mut jobs = Vec::new();
    for (trial, scenario) in scenarios {
        let path = &scenario.source;
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let doc: toml::Table = toml::from_str(&text).with_context(|| path.display().to_string())?;
        for a in 0..n {
            let mut point = vec![(
                "task.planner_seed".to_string(),
                toml::Value::Integer(a as i64),
            )];
            if args.replan_on_stop {
                point.push(("task.replan_on_stop".into(), toml::Value::Boolean(true)));
            }
            let s = mammoth::sweep::file::scenario_at(&doc, path, &point)
                .map_err(anyhow::Error::msg)?;
            jobs.push((*trial, a, s));
        }
    }
    let results = super::parallel::in_parallel(
        jobs,
        super::parallel::jobs_or_cores(args.jobs),
        |(trial, a, scenario)| {
            let options = RunOptions {
                seed: Some(scenario.seed.wrapping_add(a)),
                ..RunOptions::default()
            };
            run(&scenario, &options, &mut [])
                .map(|result| TrialRun::new(trial, &scenario, result))
                .with_context(|| format!("{} attempt {a}", scenario.source.display()))
        },
    );
    let runs = results.into_iter().collect::<Result<Vec<_>>>()?;
    let mut table = attempts_table(&runs, n);
    if args.replan_on_stop {
        table += &recovery_table(&runs);
    }
    super::output::write_file(&args.out.join("attempts.md"), &table)?;
    super::output::write_results(
        &args.out.join("attempts.json"),
        runs.iter().map(|r| &r.result),
    )?;
    super::plan_following_plots::attempts(&args.out.join("attempts.png"), &runs)?;
    print!("{table}");
    println!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}

/// How many of `outcomes` fall in each class, in the order of [`ROVER_ATTEMPTS`].
pub fn outcome_counts(outcomes: impl IntoIterator<Item = Outcome>) -> [usize; 4] {
    let mut counts = [0; 4];
    for o in outcomes {
        if let Some(k) = ROVER_ATTEMPTS.iter().position(|(class, _)| *class == o) {
            counts[k] += 1;
        }
    }
    counts
}

/// The outcome of `run` had it not recovered: a run that replanned is the same as one without
/// recovery until its first stop, where that one ends stopped.
pub fn outcome_without_recovery(run: &TrialRun) -> Outcome {
    let p = run.plan();
    if p.replans.is_empty() {
        p.outcome
    } else {
        Outcome::Stopped
    }
}

/// `--replan-on-stop`: the outcomes over every attempt without and with recovery, and how many
/// replans it took.
pub fn recovery_table(runs: &[TrialRun]) -> String {
    let mut s = String::from(
        "\nRecovery (`replan_on_stop`): the same attempts without and with planning again after a stop.\n\n\
         | | success | partial | stopped | tipped | success rate | reached (success or partial) | replans |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    let n = runs.len().max(1) as f64;
    for (label, with) in [("without recovery", false), ("with recovery", true)] {
        let outcome = |r: &TrialRun| {
            if with {
                r.plan().outcome
            } else {
                outcome_without_recovery(r)
            }
        };
        let [a, b, c, d] = outcome_counts(runs.iter().map(outcome));
        let replans: usize = if with {
            runs.iter().map(|r| r.plan().replans.len()).sum()
        } else {
            0
        };
        s += &format!(
            "| {label} | {a} | {b} | {c} | {d} | {:.0} % | {:.0} % | {replans} |\n",
            100.0 * a as f64 / n,
            100.0 * (a + b) as f64 / n
        );
    }
    s
}

/// Each trial's outcome counts over its attempts and the work ratio over its successes, the
/// twin's totals, and the rover's 66 attempts.
pub fn attempts_table(runs: &[TrialRun], n: u64) -> String {
    let mut s = format!(
        "{n} attempts per trial (planner seeds 0-{}, noise seeds the scenario's + 0-{})\n\n\
         | trial | success | partial | stopped | tipped | success rate | twin/plan work over successes (median, range) |\n\
         |---|---|---|---|---|---|---|\n",
        n - 1,
        n - 1
    );
    let mut trials: Vec<u32> = runs.iter().map(|r| r.trial).collect();
    trials.dedup();
    let row = |label: String, mine: &[&TrialRun]| {
        let mut ratios: Vec<f64> = mine
            .iter()
            .map(|r| r.plan())
            .filter(|p| p.outcome == Outcome::Success)
            .map(|p| p.mechanical_work_kj / p.plan_cost_kj.max(1e-12))
            .collect();
        ratios.sort_by(f64::total_cmp);
        let work = match (ratios.first(), ratios.last()) {
            (Some(lo), Some(hi)) => format!("{:.3} ({lo:.3}-{hi:.3})", ratios[ratios.len() / 2]),
            _ => "-".into(),
        };
        let [a, b, c, d] = outcome_counts(mine.iter().map(|r| r.plan().outcome));
        format!(
            "| {label} | {a} | {b} | {c} | {d} | {:.0} % | {work} |\n",
            100.0 * a as f64 / mine.len().max(1) as f64
        )
    };
    for t in &trials {
        let mine: Vec<&TrialRun> = runs.iter().filter(|r| r.trial == *t).collect();
        s += &row(t.to_string(), &mine);
    }
    s += &row("twin, all".into(), &runs.iter().collect::<Vec<_>>());
    let rover: u32 = ROVER_ATTEMPTS.iter().map(|r| r.1).sum();
    s += &format!(
        "| rover, 66 attempts (sec. 7.2) | {} | {} | {} | {} | {:.0} % of the {rover} the text classifies | - |\n",
        ROVER_ATTEMPTS[0].1,
        ROVER_ATTEMPTS[1].1,
        ROVER_ATTEMPTS[2].1,
        ROVER_ATTEMPTS[3].1,
        100.0 * f64::from(ROVER_ATTEMPTS[0].1) / f64::from(rover)
    );
    s += "\nThe rover's other attempts failed on software (9) or the E-STOP remote's battery (2), which the twin does not model; the text leaves 12 unaccounted for.\n";
    s
}
