//! The one closed loop of a run: every control cycle the clock says when it is, the link brings
//! the latest sensor frame, the controller decides, its commands go back over the link, and the
//! run's metrics and observers look at the result.
//!
//! The loop is generic over the link ([`Link`]: the controller's [`Transport`], plus the twin
//! itself when it runs in this process) and over the clock ([`CycleClock`]): [`Lockstep`] steps
//! the in-process twin cycle by cycle as fast as the machine goes; [`WallClock`] follows hardware
//! that runs on its own clock (`mammoth serve`, or the rover), in real time times its speed. It
//! is the same split as copper-rs's simulation mode, where only the source and sink at the
//! hardware boundary and the clock are swapped.

use std::time::{Duration, Instant};

use mammoth_control::link_stats::LinkStats;
use mammoth_control::messages::{ActuatorCommands, SensorFrame};
use mammoth_control::teleop::{HeightMode, HipGoal, TeleopInput};
use mammoth_control::{Controller, Task, Transport, UdpLink};
use mammoth_kinematics::{BodyPose, ContactSet, RoverEvaluation, RoverState};

use super::metrics::Meter;
use super::runner::RunError;
use super::{Scenario, TaskSpec};
use crate::hardware::FaultSchedule;
use crate::twin::Twin;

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
    /// The legs on the ground: in-process the wheels on the world in the physics
    /// ([`Twin::wheels_on_ground`]), over UDP the controller's assumption.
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

/// The hardware side as the loop sees it: the controller's [`Transport`] and, when the twin runs
/// in this process, the twin (the run then measures the truth) and the faults to apply to it.
pub trait Link: Transport {
    /// The twin, if it runs in this process.
    fn twin(&self) -> Option<&Twin> {
        None
    }

    /// Apply the faults due by `t` (s); hardware in another process applies its own.
    fn apply_faults(&mut self, _schedule: &mut FaultSchedule, _t: f64) {}
}

impl Link for UdpLink {}

/// When the control cycles happen and what time each one is.
pub trait CycleClock {
    /// Wait for the next cycle and return its time as known before the frame is in (s).
    fn tick(&mut self) -> f64;

    /// The cycle's time once `frame` is in: `Ok(None)` to skip a cycle (nothing heard yet), an
    /// error when nothing has been heard for too long.
    fn time_of(&mut self, frame: &SensorFrame) -> Result<Option<f64>, RunError>;
}

/// The in-process clock: cycle k is at k times the control period; no waiting.
#[derive(Clone, Copy, Debug)]
pub struct Lockstep {
    cycle: f64,
    k: u64,
}

impl Lockstep {
    /// Cycles every `cycle` s from 0.
    pub fn new(cycle: f64) -> Self {
        Self { cycle, k: 0 }
    }
}

impl CycleClock for Lockstep {
    fn tick(&mut self) -> f64 {
        self.k += 1;
        self.k as f64 * self.cycle
    }

    fn time_of(&mut self, _frame: &SensorFrame) -> Result<Option<f64>, RunError> {
        Ok(Some(self.k as f64 * self.cycle))
    }
}

/// The clock of hardware that runs on its own: cycles every control period of wall time
/// (divided by the hardware's speed factor); a cycle's time is the newest sensor stamp, advanced
/// by the wall time since it arrived times the speed, so that a silent link still lets time run
/// on and the timeouts fire.
#[derive(Debug)]
pub struct WallClock {
    period: Duration,
    speed: f64,
    started: Instant,
    next: Instant,
    anchor: Option<(f64, Instant)>,
    now: f64,
    answer_within: Duration,
    peer: String,
}

impl WallClock {
    /// Cycles every `cycle` s of the hardware's time, the hardware running at `speed` times real
    /// time; the run fails when `peer` has sent nothing within `answer_within` of the start.
    pub fn new(cycle: f64, speed: f64, answer_within: Duration, peer: String) -> Self {
        let started = Instant::now();
        Self {
            period: Duration::from_secs_f64(cycle / speed),
            speed,
            started,
            next: started,
            anchor: None,
            now: f64::NEG_INFINITY,
            answer_within,
            peer,
        }
    }
}

impl CycleClock for WallClock {
    fn tick(&mut self) -> f64 {
        self.next += self.period;
        if let Some(wait) = self.next.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
        self.now.max(0.0)
    }

    fn time_of(&mut self, frame: &SensorFrame) -> Result<Option<f64>, RunError> {
        let newest = frame.newest();
        if newest.is_finite() && self.anchor.is_none_or(|(t, _)| newest > t) {
            self.anchor = Some((newest, Instant::now()));
        }
        let Some((stamp, at)) = self.anchor else {
            if self.started.elapsed() > self.answer_within {
                return Err(RunError::NoAnswer {
                    peer: self.peer.clone(),
                    seconds: self.answer_within.as_secs_f64(),
                });
            }
            return Ok(None);
        };
        self.now = self
            .now
            .max(stamp + at.elapsed().as_secs_f64() * self.speed);
        Ok(Some(self.now))
    }
}

/// How long to let the rover settle after its task is done (s).
const SETTLE_AFTER_DONE: f64 = 2.0;

/// Run `scenario` over `link` on `clock` with `controller` (its task already set) to its end,
/// telling `observers` about every cycle. Returns the metrics gathered and the time reached.
pub fn run_loop<L: Link, C: CycleClock>(
    scenario: &Scenario,
    link: &mut L,
    clock: &mut C,
    controller: &mut Controller,
    observers: &mut [&mut dyn Observer],
) -> Result<(Meter, f64), RunError> {
    let mut schedule = FaultSchedule::new(scenario.faults.clone());
    let mut meter = Meter::new(scenario);
    let geometry = &scenario.rover.geometry;
    let half_cycle = 0.5 * controller.config().cycle;
    let mut done_at: Option<f64> = None;
    let mut previous: Option<(f64, BodyPose)> = None;
    let mut end;
    loop {
        let before = clock.tick();
        link.apply_faults(&mut schedule, before);
        let frame = link.receive(before)?;
        let Some(t) = clock.time_of(&frame)? else {
            continue;
        };
        follow_timeline(scenario, controller, t);
        let commands = controller.step(t, &frame);
        if let Some(c) = &commands {
            link.send(t, c)?;
        }
        if let Some((state, contacts, speed)) = measured(link.twin(), controller, previous, t) {
            previous = Some((t, state.pose));
            let view = CycleView {
                time: t,
                twin: link.twin(),
                controller,
                commands: commands.as_ref(),
                frame: &frame,
                contacts,
                state: &state,
                evaluation: &geometry.evaluate(&state, contacts),
                link: link.stats(),
            };
            meter.observe(&view, speed);
            for o in observers.iter_mut() {
                o.cycle(&view);
            }
            meter.recover(controller, t);
        }
        end = t;
        if t + half_cycle >= scenario.duration {
            break;
        }
        if scenario.stop_when_done && (controller.status().done || meter.plan_finished()) {
            let at = *done_at.get_or_insert(t);
            if t - at >= SETTLE_AFTER_DONE {
                break;
            }
        }
    }
    Ok((meter, end))
}

/// The rover as the run measures it at `t`: the twin's truth (its state, the wheels touching
/// the world, its speed), or without the twin the controller's estimate (`None` until it has
/// one), its assumed contacts and the speed since `previous`.
fn measured(
    twin: Option<&Twin>,
    controller: &Controller,
    previous: Option<(f64, BodyPose)>,
    t: f64,
) -> Option<(RoverState, ContactSet, f64)> {
    match twin {
        Some(twin) => Some((
            twin.rover_state(),
            twin.wheels_on_ground(),
            twin.body_velocity().0.norm(),
        )),
        None => {
            let estimate = controller.status().estimate?;
            let pose = estimate.state.pose;
            let speed = previous.map_or(0.0, |(t0, p)| {
                (pose.position - p.position).norm() / (t - t0).max(1e-9)
            });
            Some((estimate.state, controller.contacts(), speed))
        }
    }
}

/// Give the controller the teleoperation request of the scenario's timeline at `t`, if it has
/// one (before the controller decides).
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
