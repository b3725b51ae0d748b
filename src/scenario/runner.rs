//! Running a scenario: its twin and controller set up, the one loop of [`super::run_loop`] on
//! the clock its link needs, and the metrics judged by its criteria.

use std::time::{Duration, Instant};

use mammoth_control::{Transport, UdpLink};
use serde::Serialize;

use super::criteria::Comparison;
use super::metrics::Metrics;
use super::run_loop::{Link, Lockstep, Observer, WallClock, run_loop};
use super::{LinkSpec, Scenario, setup};
use crate::hardware::InProcessLink;
use crate::hardware::lossy_channel::LinkFaults;

/// The fastest speed factor a UDP run may assume of its server (`mammoth serve --speed`).
pub const MAX_SPEED: f64 = 100.0;
/// How long a UDP run waits for the first packet before it gives up (s of wall time).
pub const ANSWER_WITHIN_S: f64 = 5.0;

/// Why a run could not be done.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The rover cannot be placed as the scenario says.
    #[error("{0}")]
    Twin(#[from] crate::twin::TwinError),
    /// The link failed.
    #[error("{0}")]
    Link(#[from] mammoth_control::TransportError),
    /// Nothing answered at the other end of the link.
    #[error(
        "no answer from {peer} in {seconds} s: is `mammoth serve` (or the rover) running there?"
    )]
    NoAnswer {
        /// The link's address.
        peer: String,
        /// How long the run waited (s).
        seconds: f64,
    },
    /// An option is out of its range.
    #[error("{0}")]
    Options(String),
    /// A plan task could not be planned.
    #[error("{0}")]
    Plan(String),
}

/// One criterion's verdict.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CriterionResult {
    /// As written.
    pub name: String,
    /// The metric's value (`null` if the run has none).
    pub value: Option<f64>,
    /// The limit.
    pub limit: f64,
    /// Whether it holds.
    pub ok: bool,
}

/// What a run produced.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunResult {
    /// The scenario's name.
    pub scenario: String,
    /// The seed used.
    pub seed: u64,
    /// Simulated time (s).
    pub sim_time_s: f64,
    /// Wall time (s).
    pub wall_time_s: f64,
    /// Simulated over wall time.
    pub real_time_factor: f64,
    /// Whether every criterion holds.
    pub pass: bool,
    /// The criteria.
    pub criteria: Vec<CriterionResult>,
    /// The metrics.
    pub metrics: Metrics,
}

/// Options of a run, over the scenario's own settings.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Replace the scenario's seed.
    pub seed: Option<u64>,
    /// Replace the scenario's link.
    pub link: Option<LinkSpec>,
    /// For UDP runs: the server's speed factor (real time = 1; at most [`MAX_SPEED`]).
    pub speed: Option<f64>,
    /// For UDP runs: how long to wait for the first packet (s; default [`ANSWER_WITHIN_S`]).
    pub answer_within_s: Option<f64>,
    /// Run against the kinematic model alone ([`crate::hardware::kinematic_rover`]) instead of
    /// the twin.
    pub kinematic: bool,
}

impl RunOptions {
    /// The scenario as these options change it (its seed and link).
    pub fn apply(&self, scenario: &Scenario) -> Scenario {
        let mut s = scenario.clone();
        if let Some(seed) = self.seed {
            s.seed = seed;
        }
        if let Some(link) = &self.link {
            s.link = link.clone();
        }
        s
    }

    /// The speed factor, checked.
    fn speed(&self) -> Result<f64, RunError> {
        let speed = self.speed.unwrap_or(1.0);
        if speed.is_finite() && speed > 0.0 && speed <= MAX_SPEED {
            Ok(speed)
        } else {
            Err(RunError::Options(format!(
                "--speed {speed} is not in (0, {MAX_SPEED}]"
            )))
        }
    }
}

/// Judge the criteria.
fn judge(scenario: &Scenario, metrics: &Metrics) -> (bool, Vec<CriterionResult>) {
    let results: Vec<CriterionResult> = scenario
        .criteria
        .iter()
        .map(|c| {
            let value = metrics.value(&c.metric).filter(|v| !v.is_nan());
            CriterionResult {
                name: c.name(),
                value,
                limit: c.limit,
                ok: value.is_some_and(|v| Comparison::holds(c.op, v, c.limit)),
            }
        })
        .collect();
    (results.iter().all(|r| r.ok), results)
}

/// Run `scenario` (as `options` change it) to its end, telling `observers` about every cycle.
pub fn run(
    scenario: &Scenario,
    options: &RunOptions,
    observers: &mut [&mut dyn Observer],
) -> Result<RunResult, RunError> {
    let scenario = setup::prepare(&options.apply(scenario))?;
    let speed = options.speed()?;
    let wall = Instant::now();
    let mut controller = setup::controller(&scenario);
    let cycle = controller.config().cycle;
    let (meter, end, link_stats, energy) = match scenario.link.clone() {
        _ if options.kinematic => {
            if scenario.link != LinkSpec::InProcess {
                return Err(RunError::Options(
                    "--kinematic runs the model in this process: it takes no --link".into(),
                ));
            }
            let mut link = crate::hardware::kinematic_rover::KinematicRover::new(
                scenario.rover.geometry.clone(),
                scenario.world.clone(),
                &scenario.start,
            )?;
            let mut clock = Lockstep::new(cycle);
            let (meter, end) =
                run_loop(&scenario, &mut link, &mut clock, &mut controller, observers)?;
            (meter, end, link.stats(), None)
        }
        LinkSpec::InProcess => {
            let bus = setup::hardware(&scenario)?;
            let mut link = InProcessLink::new(bus, LinkFaults::default(), scenario.seed);
            let mut clock = Lockstep::new(cycle);
            let (meter, end) =
                run_loop(&scenario, &mut link, &mut clock, &mut controller, observers)?;
            let energy = link
                .twin()
                .map(|t| (t.energy_by_actuator(), t.total_bus_energy()));
            (meter, end, link.stats(), energy)
        }
        LinkSpec::Udp(addr) => {
            let mut link = UdpLink::connect(addr)?;
            let answer = options.answer_within_s.unwrap_or(ANSWER_WITHIN_S);
            let mut clock = WallClock::new(
                cycle,
                speed,
                Duration::from_secs_f64(answer.clamp(0.0, 3600.0)),
                scenario.link.to_string(),
            );
            let (meter, end) =
                run_loop(&scenario, &mut link, &mut clock, &mut controller, observers)?;
            (meter, end, link.stats(), None)
        }
    };
    let source = if options.kinematic {
        "kinematic"
    } else if energy.is_some() {
        "truth"
    } else {
        "estimate"
    };
    let (energy, bus_energy) = match energy {
        Some((e, bus)) => (Some(e), Some(bus)),
        None => (None, None),
    };
    let metrics = meter.finish(end, energy, bus_energy, link_stats, source);
    let (pass, criteria) = judge(&scenario, &metrics);
    let wall_time_s = wall.elapsed().as_secs_f64();
    Ok(RunResult {
        scenario: scenario.name.clone(),
        seed: scenario.seed,
        sim_time_s: end,
        wall_time_s,
        real_time_factor: if wall_time_s > 0.0 {
            end / wall_time_s
        } else {
            f64::INFINITY
        },
        pass,
        criteria,
        metrics,
    })
}
