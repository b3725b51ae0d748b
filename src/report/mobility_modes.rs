//! `mammoth report mobility-modes`: the experiments of sec. 5.2 in the twin and in the kinematic
//! model alone, in parallel, beside the thesis: `table_5_1.md` (distance per cycle),
//! `table_5_2.md` (energy per distance), every run's JSON, and the plots of Figs 5.5, 5.7 and
//! 5.9.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use mammoth::scenario::run_loop::{CycleView, Observer};
use mammoth::scenario::{RunOptions, RunResult, Scenario, TaskSpec, run};
use mammoth_control::messages::rotary_index;
use mammoth_kinematics::LEG_COUNT;

use mammoth::twin::ActuatorRole;

/// A sec. 5.2 trial: its scenario and the thesis's figures.
#[derive(Clone, Copy, Debug)]
pub struct Trial {
    /// Scenario file stem.
    pub name: &'static str,
    /// Table 5.1 distance per cycle, physical (m), for the modes.
    pub per_cycle: Option<f64>,
    /// Table 5.1's kinematic simulation per cycle (m), for the modes.
    pub kinematic_per_cycle: Option<f64>,
    /// Table 5.2 energy per distance (kJ/m).
    pub energy_per_m: f64,
    /// Table 5.2 speed (mm/s).
    pub speed_mm_s: f64,
    /// Table 5.2 energy (kJ).
    pub energy_kj: f64,
    /// Table 5.1 cycles, for the modes.
    pub cycles: Option<f64>,
}

impl Trial {
    /// The mean electrical power of the thesis's trial (W): Table 5.2's energy per distance
    /// times its speed.
    pub fn power_w(&self) -> f64 {
        self.energy_per_m * self.speed_mm_s
    }

    /// The thesis's energy per cycle (kJ): Table 5.2's energy over Table 5.1's cycles.
    pub fn energy_per_cycle_kj(&self) -> Option<f64> {
        self.cycles.map(|c| self.energy_kj / c)
    }
}

/// The eleven trials of Tables 5.1 and 5.2.
pub const TRIALS: [Trial; 11] = [
    Trial {
        name: "rowing_trial1",
        per_cycle: Some(0.33),
        kinematic_per_cycle: Some(0.36),
        energy_per_m: 48.0,
        speed_mm_s: 7.0,
        energy_kj: 126.8,
        cycles: Some(8.0),
    },
    Trial {
        name: "rowing_trial2",
        per_cycle: Some(0.31),
        kinematic_per_cycle: Some(0.36),
        energy_per_m: 49.3,
        speed_mm_s: 7.0,
        energy_kj: 138.3,
        cycles: Some(9.0),
    },
    Trial {
        name: "rowing_trial3",
        per_cycle: Some(0.33),
        kinematic_per_cycle: Some(0.36),
        energy_per_m: 45.3,
        speed_mm_s: 8.0,
        energy_kj: 120.2,
        cycles: Some(8.0),
    },
    Trial {
        name: "inchworming_trial1",
        per_cycle: Some(0.12),
        kinematic_per_cycle: Some(0.24),
        energy_per_m: 36.4,
        speed_mm_s: 10.0,
        energy_kj: 89.2,
        cycles: Some(21.0),
    },
    Trial {
        name: "inchworming_trial2",
        per_cycle: Some(0.15),
        kinematic_per_cycle: Some(0.24),
        energy_per_m: 28.8,
        speed_mm_s: 12.0,
        energy_kj: 88.0,
        cycles: Some(20.5),
    },
    Trial {
        name: "driving_trial1",
        per_cycle: None,
        kinematic_per_cycle: None,
        energy_per_m: 3.4,
        speed_mm_s: 59.0,
        energy_kj: 9.3,
        cycles: None,
    },
    Trial {
        name: "driving_trial2",
        per_cycle: None,
        kinematic_per_cycle: None,
        energy_per_m: 2.8,
        speed_mm_s: 75.0,
        energy_kj: 7.5,
        cycles: None,
    },
    Trial {
        name: "driving_trial3",
        per_cycle: None,
        kinematic_per_cycle: None,
        energy_per_m: 2.0,
        speed_mm_s: 116.0,
        energy_kj: 5.3,
        cycles: None,
    },
    Trial {
        name: "driving_trial4",
        per_cycle: None,
        kinematic_per_cycle: None,
        energy_per_m: 2.0,
        speed_mm_s: 113.0,
        energy_kj: 5.3,
        cycles: None,
    },
    Trial {
        name: "driving_trial5",
        per_cycle: None,
        kinematic_per_cycle: None,
        energy_per_m: 1.4,
        speed_mm_s: 151.0,
        energy_kj: 3.7,
        cycles: None,
    },
    Trial {
        name: "driving_trial6",
        per_cycle: None,
        kinematic_per_cycle: None,
        energy_per_m: 1.5,
        speed_mm_s: 153.0,
        energy_kj: 4.2,
        cycles: None,
    },
];

/// The bands: the twin's distance per cycle (m) for rowing and inchworming.
pub const ROWING_BAND: (f64, f64) = (0.28, 0.37);
/// Inchworming's band (m).
pub const INCHWORMING_BAND: (f64, f64) = (0.10, 0.25);
/// The energy per distance must lie within this share of the thesis's.
pub const ENERGY_TOLERANCE: f64 = 0.25;
/// The kinematic-only runs must lie within this share of the thesis's kinematic simulation.
pub const KINEMATIC_TOLERANCE: f64 = 0.10;

/// Arguments of `mammoth report mobility-modes`.
#[derive(Debug, Clone, clap::Args)]
pub struct MobilityArgs {
    /// Where the trials' scenario files are.
    #[arg(long, value_name = "DIR", default_value = "scenarios")]
    pub scenarios: PathBuf,
    /// Parallel runs (default: every core).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=256))]
    pub jobs: Option<u64>,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "reports/mobility_modes")]
    pub out: PathBuf,
}

/// One sample of a run's time series.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// Body displacement along the direction of travel (m).
    pub along: f64,
    /// Completed cycles.
    pub cycles: u32,
    /// Hip angles (deg).
    pub hips: [f64; LEG_COUNT],
    /// Hip rates from the estimate (deg/s).
    pub hip_rates: [f64; LEG_COUNT],
    /// Hip currents as read (A).
    pub hip_currents: [f64; LEG_COUNT],
    /// Thigh angles (deg).
    pub thighs: [f64; LEG_COUNT],
}

/// Records a run's [`Sample`]s.
pub struct Series {
    psi: f64,
    start: Option<[f64; 2]>,
    pub samples: Vec<Sample>,
}

impl Series {
    fn new(scenario: &Scenario) -> Self {
        let psi = match &scenario.task {
            TaskSpec::Mode(m) => m.psi(),
            _ => 0.0,
        };
        Self {
            psi,
            start: None,
            samples: Vec::new(),
        }
    }
}

impl Observer for Series {
    fn cycle(&mut self, view: &CycleView) {
        let p = view.state.pose.position;
        let start = *self.start.get_or_insert([p.x, p.y]);
        let status = view.controller.status();
        let rates = status.estimate.map(|e| e.leg_rates);
        let legs = &view.state.legs;
        self.samples.push(Sample {
            t: view.time,
            along: (p.x - start[0]) * self.psi.cos() + (p.y - start[1]) * self.psi.sin(),
            cycles: status.mode.map_or(0, |m| m.cycles),
            hips: std::array::from_fn(|l| legs[l].hip.to_degrees()),
            hip_rates: std::array::from_fn(|l| rates.map_or(0.0, |r| r[l][0].to_degrees())),
            hip_currents: std::array::from_fn(|l| {
                view.frame.rotary[rotary_index(l, ActuatorRole::Hip)].current
            }),
            thighs: std::array::from_fn(|l| legs[l].thigh.to_degrees()),
        });
    }
}

/// One trial run in the twin or the kinematic model.
pub struct ModeRun {
    /// The trial.
    pub trial: Trial,
    /// Whether the kinematic model ran it.
    pub kinematic: bool,
    /// The result.
    pub result: RunResult,
    /// Its time series.
    pub series: Vec<Sample>,
}

/// Run `mammoth report mobility-modes`.
pub fn run_report(args: &MobilityArgs) -> Result<ExitCode> {
    let mut work = Vec::new();
    for trial in TRIALS {
        let path = args.scenarios.join(format!("{}.toml", trial.name));
        let scenario = Scenario::load(&path)?;
        let is_mode = matches!(scenario.task, TaskSpec::Mode(_));
        if is_mode != trial.per_cycle.is_some() {
            bail!(
                "{}: {} must be a {} task",
                path.display(),
                trial.name,
                if trial.per_cycle.is_some() {
                    "rowing or inchworming"
                } else {
                    "driving (waypoints)"
                }
            );
        }
        if is_mode {
            work.push((trial, scenario.clone(), true));
        }
        work.push((trial, scenario, false));
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let results = super::parallel::in_parallel(
        work,
        super::parallel::jobs_or_cores(args.jobs),
        |(trial, scenario, kinematic)| {
            let mut series = Series::new(&scenario);
            let options = RunOptions {
                kinematic,
                ..RunOptions::default()
            };
            run(&scenario, &options, &mut [&mut series])
                .map(|result| ModeRun {
                    trial,
                    kinematic,
                    result,
                    series: series.samples,
                })
                .with_context(|| scenario.source.display().to_string())
        },
    );
    let runs = results.into_iter().collect::<Result<Vec<_>>>()?;
    let (t51, ok51) = table_5_1(&runs);
    let (t52, ok52) = table_5_2(&runs);
    super::output::write_file(&args.out.join("table_5_1.md"), &t51)?;
    super::output::write_file(&args.out.join("table_5_2.md"), &t52)?;
    super::output::write_results(
        &args.out.join("mobility_modes.json"),
        runs.iter().map(|r| &r.result),
    )?;
    super::mobility_plots::draw_all(&args.out, &runs)?;
    print!("{t51}\n{t52}");
    println!("wrote {}", args.out.display());
    let criteria = runs.iter().all(|r| r.result.pass);
    Ok(if criteria && ok51 && ok52 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn twin_and_kinematic<'a>(
    runs: &'a [ModeRun],
    name: &str,
) -> (Option<&'a ModeRun>, Option<&'a ModeRun>) {
    let find = |k: bool| {
        runs.iter()
            .find(|r| r.trial.name == name && r.kinematic == k)
    };
    (find(false), find(true))
}

fn per_cycle(r: Option<&ModeRun>) -> Option<f64> {
    r?.result.metrics.mobility.as_ref()?.distance_per_cycle_m
}

fn show(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "-".into(), |v| format!("{v:.digits$}"))
}

/// Table 5.1: distance per cycle, twin and kinematic model beside the thesis; whether each is in
/// its band.
pub fn table_5_1(runs: &[ModeRun]) -> (String, bool) {
    let mut s = String::from(
        "Table 5.1: distance per cycle (m). Band: the twin's range the thesis's physical trials \
         allow (rowing 0.28-0.37, inchworming 0.10-0.25); kinematic: within 10 % of the thesis's \
         kinematic simulation.\n\n\
         | trial | cycles | twin distance m | twin per cycle | thesis physical | twin in band | kinematic per cycle | thesis kinematic | kinematic error | within 10 % |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    let mut ok = true;
    for trial in TRIALS.iter().filter(|t| t.per_cycle.is_some()) {
        let (twin, kin) = twin_and_kinematic(runs, trial.name);
        let m = twin.and_then(|r| r.result.metrics.mobility.as_ref());
        let band = if trial.name.starts_with("rowing") {
            ROWING_BAND
        } else {
            INCHWORMING_BAND
        };
        let twin_pc = per_cycle(twin);
        let in_band = twin_pc.is_some_and(|v| (band.0..=band.1).contains(&v));
        let kin_pc = per_cycle(kin);
        let thesis_kin = trial.kinematic_per_cycle.expect("a mode trial");
        let kin_err = kin_pc.map(|v| v / thesis_kin - 1.0);
        let kin_ok = kin_err.is_some_and(|e| e.abs() <= KINEMATIC_TOLERANCE);
        ok &= in_band && kin_ok;
        s += &format!(
            "| {} | {} | {} | {} | {:.2} | {} | {} | {:.2} | {} | {} |\n",
            trial.name,
            m.map_or(0, |m| m.cycles),
            show(m.map(|m| m.distance_along_m), 2),
            show(twin_pc, 3),
            trial.per_cycle.expect("a mode trial"),
            if in_band { "yes" } else { "**no**" },
            show(kin_pc, 3),
            thesis_kin,
            kin_err.map_or_else(|| "-".into(), |e| format!("{:+.1} %", 100.0 * e)),
            if kin_ok { "yes" } else { "**no**" },
        );
    }
    (s, ok)
}

/// Table 5.2: energy per distance of every trial in the twin beside the thesis.
pub fn table_5_2(runs: &[ModeRun]) -> (String, bool) {
    let mut s = String::from(
        "Table 5.2: energy per distance along the direction of travel (eq. 5.1, all 16 actuators).\n\n\
         Power and energy per cycle compare the twin with the rover like for like: the power is \
         Table 5.2's energy per distance times its speed, the energy per cycle its energy over \
         Table 5.1's cycles.\n\n\
         | trial | distance m | speed mm/s | twin energy kJ | twin kJ/m | thesis kJ/m | error | within 25 % | twin W | thesis W | twin kJ/cycle | thesis kJ/cycle |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let mut ok = true;
    for trial in TRIALS {
        let (twin, _) = twin_and_kinematic(runs, trial.name);
        let Some(r) = twin else { continue };
        let m = &r.result.metrics;
        let along = m
            .mobility
            .as_ref()
            .map_or(m.body_drift_m, |x| x.distance_along_m);
        let speed = along / r.result.sim_time_s.max(1e-9);
        let epm = m.energy_per_distance_kj_m;
        let err = epm.map(|v| v / trial.energy_per_m - 1.0);
        let within = err.is_some_and(|e| e.abs() <= ENERGY_TOLERANCE);
        ok &= within;
        let power = m.energy_j_total / r.result.sim_time_s.max(1e-9);
        let per_cycle = m
            .mobility
            .as_ref()
            .filter(|x| x.cycles > 0)
            .map(|x| m.energy_j_total / 1e3 / f64::from(x.cycles));
        s += &format!(
            "| {} | {:.2} | {:.0} | {:.1} | {} | {:.1} | {} | {} | {:.0} | {:.0} | {} | {} |\n",
            trial.name,
            along,
            1e3 * speed,
            m.energy_j_total / 1e3,
            show(epm, 2),
            trial.energy_per_m,
            err.map_or_else(|| "-".into(), |e| format!("{:+.0} %", 100.0 * e)),
            if within { "yes" } else { "**no**" },
            power,
            trial.power_w(),
            show(per_cycle, 2),
            show(trial.energy_per_cycle_kj(), 2),
        );
    }
    (s, ok)
}
