//! Running a scenario: the twin and the controller in closed loop (in-process, in lockstep, as
//! fast as the machine goes; or over UDP against `mammoth serve` in real time), the scenario's
//! faults on time, and the metrics its criteria judge.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use mammoth_control::estimator::wrap;
use mammoth_control::link_stats::LinkStats;
use mammoth_control::messages::{ActuatorCommands, SensorFrame};
use mammoth_control::teleop::{HeightMode, HipGoal, TeleopInput};
use mammoth_control::validation_trials::{Segment, Targets, expected_heading, segment_of};
use mammoth_control::{Controller, StopReason, Task, Transport, UdpLink};
use mammoth_kinematics::{
    BodyPose, ContactSet, LEG_COUNT, RoverEvaluation, RoverGeometry, RoverState,
};
use serde::Serialize;

use crate::closed_loop::RealTimeLoop;
use crate::faults::FaultSchedule;
use crate::inprocess_link::InProcessLink;
use crate::lossy_channel::LinkFaults;
use crate::scenario::{LinkSpec, Scenario, TaskSpec};
use crate::setup;
use crate::twin::{ActuatorId, JointRole, Twin};

/// Why a run could not be done.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The rover cannot be placed as the scenario says.
    #[error("{0}")]
    Twin(#[from] crate::twin::TwinError),
    /// The link failed.
    #[error("{0}")]
    Link(#[from] mammoth_control::TransportError),
}

/// The final body pose, in the JSON's units.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct FinalPose {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// z (m).
    pub z: f64,
    /// Roll (deg).
    pub roll: f64,
    /// Pitch (deg).
    pub pitch: f64,
    /// Yaw (deg).
    pub yaw: f64,
}

/// What a run measured.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Metrics {
    /// Where the numbers come from: `truth` (in-process) or `estimate` (over UDP).
    pub source: &'static str,
    /// Distance between the start and final body positions (m).
    pub body_drift_m: f64,
    /// Mean body speed over the run (m/s).
    pub body_speed_mean_mps: f64,
    /// Path length of the body in the ground plane (m).
    pub distance_m: f64,
    /// Least stability beta (deg).
    pub beta_min_deg: f64,
    /// Largest |roll| or |pitch| (deg).
    pub attitude_max_deg: f64,
    /// Body speed at the end (m/s).
    pub speed_final_mps: f64,
    /// The final pose.
    pub final_pose: FinalPose,
    /// Distance from the goal at the end, where the task has one (m).
    pub final_position_error_m: Option<f64>,
    /// Yaw error at the end, where the task has a goal (deg).
    pub final_yaw_error_deg: Option<f64>,
    /// Largest deviation from the trial's heading profile (deg), for the trials.
    pub heading_error_max_deg: Option<f64>,
    /// Largest |q_U + q_Lo| (deg), where the twin is in-process.
    pub parallelogram_error_max_deg: Option<f64>,
    /// Eq. (5.1): the electrical energy of all 16 actuators (J).
    pub energy_j_total: f64,
    /// Each actuator's energy (J).
    pub energy_j: BTreeMap<String, f64>,
    /// Whether the task finished.
    pub task_done: bool,
    /// Control cycles stopped by the link timeout.
    pub link_timeouts: u64,
    /// Control cycles stopped by the stability floor.
    pub stability_stops: u64,
    /// The controller's link counters.
    pub link: LinkStats,
}

impl Metrics {
    /// The value of a scalar metric named by a criterion.
    pub fn value(&self, name: &str) -> Option<f64> {
        if let Some(actuator) = name.strip_prefix("energy_j.") {
            return self.energy_j.get(actuator).copied();
        }
        Some(match name {
            "body_drift_m" => self.body_drift_m,
            "body_speed_mean_mps" => self.body_speed_mean_mps,
            "distance_m" => self.distance_m,
            "beta_min_deg" => self.beta_min_deg,
            "attitude_max_deg" => self.attitude_max_deg,
            "speed_final_mps" => self.speed_final_mps,
            "final_position_error_m" => self.final_position_error_m?,
            "final_yaw_error_deg" => self.final_yaw_error_deg?,
            "heading_error_max_deg" => self.heading_error_max_deg?,
            "parallelogram_error_max_deg" => self.parallelogram_error_max_deg?,
            "energy_j_total" => self.energy_j_total,
            "task_done" => f64::from(u8::from(self.task_done)),
            "link_timeouts" => self.link_timeouts as f64,
            "stability_stops" => self.stability_stops as f64,
            "final_x_m" => self.final_pose.x,
            "final_y_m" => self.final_pose.y,
            "final_z_m" => self.final_pose.z,
            _ => return None,
        })
    }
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

/// Everything an observer (the recorder, the progress bar) sees after a control cycle.
pub struct CycleView<'a> {
    /// Time (s).
    pub time: f64,
    /// The twin, when it runs in this process.
    pub twin: Option<&'a Twin>,
    /// The controller.
    pub controller: &'a Controller,
    /// What it commanded, if anything.
    pub commands: Option<&'a ActuatorCommands>,
    /// The frame it decided on.
    pub frame: &'a SensorFrame,
    /// The legs on the ground.
    pub contacts: ContactSet,
    /// The rover as the run measures it: the twin's true state in-process, the controller's
    /// estimate over UDP.
    pub state: &'a RoverState,
    /// The kinematic model evaluated at `state` with `contacts` (frames, CoM, stability).
    pub evaluation: &'a RoverEvaluation,
    /// The link's counters.
    pub link: LinkStats,
}

/// Something that watches a run.
pub trait Observer {
    /// After every control cycle.
    fn cycle(&mut self, view: &CycleView);
}

/// Options of a run.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Replace the scenario's seed.
    pub seed: Option<u64>,
    /// Replace the scenario's link.
    pub link: Option<LinkSpec>,
    /// For UDP runs: the server's speed factor (real time = 1).
    pub speed: Option<f64>,
}

/// The accumulating metrics.
struct Meter {
    targets: Option<Targets>,
    goal: Option<([f64; 2], f64)>,
    start: Option<BodyPose>,
    last: Option<BodyPose>,
    distance: f64,
    beta_min: f64,
    attitude_max: f64,
    heading_max: Option<f64>,
    parallelogram_max: Option<f64>,
    speed: f64,
    link_timeouts: u64,
    stability_stops: u64,
    done: bool,
    telemetry_energy: BTreeMap<String, f64>,
    last_status_stamp: f64,
    last_linear_stamp: f64,
}

impl Meter {
    fn new(scenario: &Scenario) -> Self {
        let (targets, goal) = match &scenario.task {
            TaskSpec::Trial { t1, side, .. } => {
                (Some(Targets::square(*t1, *side)), Some((*t1, 0.0)))
            }
            TaskSpec::Waypoints { waypoints, .. } => {
                let w = waypoints.last().expect("checked non-empty");
                (None, Some((w.position, w.yaw)))
            }
            _ => (None, None),
        };
        Self {
            targets,
            goal,
            start: None,
            last: None,
            distance: 0.0,
            beta_min: f64::INFINITY,
            attitude_max: 0.0,
            heading_max: None,
            parallelogram_max: None,
            speed: 0.0,
            link_timeouts: 0,
            stability_stops: 0,
            done: false,
            telemetry_energy: BTreeMap::new(),
            last_status_stamp: f64::NEG_INFINITY,
            last_linear_stamp: f64::NEG_INFINITY,
        }
    }

    /// Account for one cycle, the body moving at `speed` (m/s).
    fn observe(&mut self, view: &CycleView, speed: f64) {
        let pose = view.state.pose;
        self.start.get_or_insert(pose);
        if let Some(last) = self.last {
            self.distance += (pose.position - last.position).xy().norm();
        }
        self.last = Some(pose);
        self.speed = speed;
        self.attitude_max = self
            .attitude_max
            .max(pose.roll.abs().to_degrees())
            .max(pose.pitch.abs().to_degrees());
        if let Some(s) = &view.evaluation.stability {
            self.beta_min = self.beta_min.min(s.beta.to_degrees());
        }
        let status = view.controller.status();
        match status.stop {
            Some(StopReason::LinkTimeout(_)) => self.link_timeouts += 1,
            Some(StopReason::Stability(_)) => self.stability_stops += 1,
            None => {}
        }
        self.done |= status.done;
        if let (Some(t), Some((next, _))) = (&self.targets, status.waypoint) {
            let segment = segment_of(t, next);
            if segment != Segment::SpotTurn
                && let Some(want) = expected_heading(t, [pose.position.x, pose.position.y], segment)
            {
                let e = wrap(pose.yaw - want).abs().to_degrees();
                self.heading_max = Some(self.heading_max.map_or(e, |m| m.max(e)));
            }
        }
        if let Some(twin) = view.twin {
            let e = (0..LEG_COUNT)
                .map(|leg| {
                    let id = ActuatorId {
                        leg,
                        role: JointRole::Thigh,
                    };
                    (twin.joint_position(id) + twin.lower_thigh_position(leg)).abs()
                })
                .fold(0.0, f64::max)
                .to_degrees();
            self.parallelogram_max = Some(self.parallelogram_max.map_or(e, |m| m.max(e)));
        }
        self.integrate_telemetry(view.frame);
    }

    /// Eq. (5.1) from the reported currents and voltages, for runs without the twin in hand.
    fn integrate_telemetry(&mut self, frame: &SensorFrame) {
        let status = frame.rotary[0].status_stamp;
        if status > self.last_status_stamp {
            let dt = if self.last_status_stamp.is_finite() {
                status - self.last_status_stamp
            } else {
                0.0
            };
            for (i, r) in frame.rotary.iter().enumerate() {
                let name = mammoth_control::messages::rotary_name(i);
                *self.telemetry_energy.entry(name).or_default() += r.current * r.voltage * dt;
            }
            self.last_status_stamp = status;
        }
        let linear = frame.linear[0].stamp;
        if linear > self.last_linear_stamp {
            let dt = if self.last_linear_stamp.is_finite() {
                linear - self.last_linear_stamp
            } else {
                0.0
            };
            for (leg, l) in frame.linear.iter().enumerate() {
                let name = format!("leg{}_thigh", leg + 1);
                *self.telemetry_energy.entry(name).or_default() += l.current * l.voltage * dt;
            }
            self.last_linear_stamp = linear;
        }
    }

    fn finish(
        self,
        sim_time: f64,
        energy: Option<Vec<(String, f64)>>,
        link: LinkStats,
        source: &'static str,
    ) -> Metrics {
        let start = self.start.unwrap_or_default();
        let end = self.last.unwrap_or_default();
        let energy_j: BTreeMap<String, f64> = match energy {
            Some(e) => e.into_iter().collect(),
            None => self.telemetry_energy,
        };
        let final_position_error_m = self
            .goal
            .map(|(p, _)| (end.position.x - p[0]).hypot(end.position.y - p[1]));
        let final_yaw_error_deg = self
            .goal
            .map(|(_, yaw)| wrap(end.yaw - yaw).abs().to_degrees());
        Metrics {
            source,
            body_drift_m: (end.position - start.position).norm(),
            body_speed_mean_mps: if sim_time > 0.0 {
                self.distance / sim_time
            } else {
                0.0
            },
            distance_m: self.distance,
            beta_min_deg: if self.beta_min.is_finite() {
                self.beta_min
            } else {
                f64::NAN
            },
            attitude_max_deg: self.attitude_max,
            speed_final_mps: self.speed,
            final_pose: FinalPose {
                x: end.position.x,
                y: end.position.y,
                z: end.position.z,
                roll: end.roll.to_degrees(),
                pitch: end.pitch.to_degrees(),
                yaw: end.yaw.to_degrees(),
            },
            final_position_error_m,
            final_yaw_error_deg,
            heading_error_max_deg: self.heading_max,
            parallelogram_error_max_deg: self.parallelogram_max,
            energy_j_total: energy_j.values().sum(),
            energy_j,
            task_done: self.done,
            link_timeouts: self.link_timeouts,
            stability_stops: self.stability_stops,
            link,
        }
    }
}

/// Give the controller the teleoperation request of the scenario's timeline at `t`, if it has
/// one (before the controller decides, in-process and over UDP alike).
fn follow_timeline(scenario: &Scenario, controller: &mut Controller, t: f64) {
    if let Some(input) = teleop_input(scenario, t, controller) {
        controller.set_task(Task::Teleop(input), t);
    }
}

/// The teleoperation request of the timeline at `t`.
fn teleop_input(scenario: &Scenario, t: f64, controller: &Controller) -> Option<TeleopInput> {
    let TaskSpec::Teleop(steps) = &scenario.task else {
        return None;
    };
    let step = steps.iter().rev().find(|s| s.at <= t)?;
    let estimate = controller.status().estimate?;
    let hips = match step.hips {
        Some(h) => h.map(|position| HipGoal {
            position,
            max_rate: step.hip_rate,
        }),
        None => estimate.state.legs.map(|l| HipGoal {
            position: l.hip,
            max_rate: 0.0,
        }),
    };
    Some(TeleopInput {
        velocity: step.velocity,
        yaw_rate: step.yaw_rate,
        hips,
        height: step.height.map_or(HeightMode::Keep, HeightMode::Hold),
        raised: step.raised,
    })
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
                ok: value.is_some_and(|v| c.op.holds(v, c.limit)),
            }
        })
        .collect();
    (results.iter().all(|r| r.ok), results)
}

/// How long to let the rover settle after its task is done (s).
const SETTLE_AFTER_DONE: f64 = 2.0;

/// Run `scenario` to its end, telling `observers` about every cycle.
pub fn run(
    scenario: &Scenario,
    options: &RunOptions,
    observers: &mut [&mut dyn Observer],
) -> Result<RunResult, RunError> {
    let mut scenario = scenario.clone();
    if let Some(seed) = options.seed {
        scenario.seed = seed;
    }
    if let Some(link) = &options.link {
        scenario.link = link.clone();
    }
    match scenario.link.clone() {
        LinkSpec::InProcess => run_in_process(&scenario, observers),
        LinkSpec::Udp(addr) => run_udp(&scenario, addr, options.speed.unwrap_or(1.0), observers),
    }
}

fn run_in_process(
    scenario: &Scenario,
    observers: &mut [&mut dyn Observer],
) -> Result<RunResult, RunError> {
    let wall = Instant::now();
    let bus = setup::hardware(scenario)?;
    let mut link = InProcessLink::new(bus, LinkFaults::default(), scenario.seed);
    let mut controller = setup::controller(scenario);
    if let Some(task) = setup::task_at(scenario, 0.0) {
        controller.set_task(task, 0.0);
    }
    let mut schedule = FaultSchedule::new(scenario.faults.clone());
    let mut meter = Meter::new(scenario);
    let geometry = RoverGeometry::mammoth();
    let cycle = controller.config().cycle;
    let steps = (scenario.duration / cycle).round() as u64;
    let mut done_at: Option<f64> = None;
    let mut t = 0.0;
    for k in 1..=steps {
        t = k as f64 * cycle;
        link.apply_faults(&mut schedule, t);
        follow_timeline(scenario, &mut controller, t);
        let frame = link.receive(t)?;
        let commands = controller.step(t, &frame);
        if let Some(c) = &commands {
            link.send(t, c)?;
        }
        let twin = link.bus().twin();
        let (v, _) = twin.body_velocity();
        let state = twin.rover_state();
        let contacts = controller.contacts();
        let view = CycleView {
            time: t,
            twin: Some(twin),
            controller: &controller,
            commands: commands.as_ref(),
            frame: &frame,
            contacts,
            state: &state,
            evaluation: &geometry.evaluate(&state, contacts),
            link: link.stats(),
        };
        meter.observe(&view, v.norm());
        for o in observers.iter_mut() {
            o.cycle(&view);
        }
        if scenario.stop_when_done && controller.status().done {
            let at = *done_at.get_or_insert(t);
            if t - at >= SETTLE_AFTER_DONE {
                break;
            }
        }
    }
    let energy = link.bus().twin().energy_by_actuator();
    let metrics = meter.finish(t, Some(energy), link.stats(), "truth");
    Ok(result(scenario, t, wall.elapsed(), metrics))
}

fn run_udp(
    scenario: &Scenario,
    addr: std::net::SocketAddr,
    speed: f64,
    observers: &mut [&mut dyn Observer],
) -> Result<RunResult, RunError> {
    let wall = Instant::now();
    let link = UdpLink::connect(addr)?;
    let mut controller = setup::controller(scenario);
    if let Some(task) = setup::task_at(scenario, 0.0) {
        controller.set_task(task, 0.0);
    }
    let mut meter = Meter::new(scenario);
    let geometry = RoverGeometry::mammoth();
    let mut lp = RealTimeLoop::new(link, controller, speed);
    let mut done_at: Option<f64> = None;
    // Twice the scenario's duration of wall time at most, and a minute to find the server.
    let wall_limit = Duration::from_secs_f64(2.0 * scenario.duration / speed + 60.0);
    let mut previous: Option<BodyPose> = None;
    let mut previous_t = 0.0;
    let prepare = |controller: &mut Controller, t: f64| follow_timeline(scenario, controller, t);
    lp.run_until(
        scenario.duration,
        wall_limit,
        prepare,
        |controller, link, frame| {
            let status = controller.status();
            let Some(estimate) = status.estimate else {
                return true;
            };
            let speed = previous.map_or(0.0, |p: BodyPose| {
                (estimate.state.pose.position - p.position).norm()
                    / (status.time - previous_t).max(1e-9)
            });
            previous = Some(estimate.state.pose);
            previous_t = status.time;
            let contacts = controller.contacts();
            let view = CycleView {
                time: status.time,
                twin: None,
                controller,
                commands: None,
                frame,
                contacts,
                state: &estimate.state,
                evaluation: &geometry.evaluate(&estimate.state, contacts),
                link: link.stats(),
            };
            meter.observe(&view, speed);
            for o in observers.iter_mut() {
                o.cycle(&view);
            }
            if scenario.stop_when_done && status.done {
                let at = *done_at.get_or_insert(status.time);
                return status.time - at < SETTLE_AFTER_DONE;
            }
            true
        },
    )?;
    let t = lp.time().max(0.0);
    let metrics = meter.finish(t, None, lp.link.stats(), "estimate");
    Ok(result(scenario, t, wall.elapsed(), metrics))
}

fn result(scenario: &Scenario, sim_time: f64, wall: Duration, metrics: Metrics) -> RunResult {
    let (pass, criteria) = judge(scenario, &metrics);
    let wall_time_s = wall.as_secs_f64();
    RunResult {
        scenario: scenario.name.clone(),
        seed: scenario.seed,
        sim_time_s: sim_time,
        wall_time_s,
        real_time_factor: if wall_time_s > 0.0 {
            sim_time / wall_time_s
        } else {
            f64::INFINITY
        },
        pass,
        criteria,
        metrics,
    }
}
