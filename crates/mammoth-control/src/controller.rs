//! The on-board controller: estimation, the task (hold, teleoperation, path following with
//! joint programs over it, or a mobility mode), the embedded kinematics and the safety layer.
//! Time comes in as an argument; the controller never reads a clock.
//!
//! Safety, every cycle, in this order: when any sensor stream (rotary, linear, IMU, localisation)
//! has been silent for longer than its own timeout every joint is commanded to stop where it is
//! (a live IMU does not hide frozen encoders); with the stability beta of the estimate below its
//! floor motion stops (the rover holds); and no command ever leaves past a joint limit.

use mammoth_kinematics::{ContactSet, LEG_COUNT, RoverGeometry};
use mammoth_perception::{Mapper, MapperConfig};

use crate::actuators::ActuatorRole;
use crate::estimator::{Estimate, Estimator, EstimatorConfig};
use crate::load_contact::LoadContacts;
use crate::messages::{ActuatorCommands, SensorFrame, rotary_index};
use crate::mobility_modes::{MobilityMode, ModeStatus, aligned_first, goals_to_actuators};
use crate::path_follower::PathFollower;
use crate::suspension::{Suspension, SuspensionStatus};
use crate::teleop::{
    HeightMode, HipGoal, TeleopConfig, TeleopInput, commands_from_rates, hold_commands, teleop,
};
use crate::transport::{Transport, TransportError};

/// A triangle wave between `low` and `high` at `rate`, starting at `start` (s) from `from`, first
/// heading to `high`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wave {
    /// Lower turning value.
    pub low: f64,
    /// Upper turning value.
    pub high: f64,
    /// Speed (units per second).
    pub rate: f64,
    /// Value at the start.
    pub from: f64,
    /// Start time (s).
    pub start: f64,
}

impl Wave {
    /// The value at time `t`.
    pub fn at(&self, t: f64) -> f64 {
        let span = self.high - self.low;
        if span <= 0.0 || self.rate <= 0.0 {
            return self.from;
        }
        // Position along an unfolded saw: 0 at `low`, span at `high`, 2 span back at `low`.
        let phase0 = (self.from - self.low).clamp(0.0, span);
        let s = (phase0 + self.rate * (t - self.start).max(0.0)).rem_euclid(2.0 * span);
        self.low + if s <= span { s } else { 2.0 * span - s }
    }
}

/// Joint programs laid over a task, as the operator ran them in the trials of sec. 5.1.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Overlay {
    /// Hip angles of each leg (rad), or `None` to leave the hips to the task.
    pub hips: Option<[Wave; LEG_COUNT]>,
    /// Body clearance (m), or `None` to leave it to the task.
    pub height: Option<Wave>,
}

/// What the controller is doing.
#[derive(Clone, Debug, PartialEq)]
pub enum Task {
    /// Stand still.
    Hold,
    /// Follow a teleoperation request until told otherwise.
    Teleop(TeleopInput),
    /// Follow a path, with joint programs over it.
    Follow(Box<PathFollower>, Overlay),
    /// Row or inchworm (sec. 4.4).
    Mode(Box<MobilityMode>),
    /// Drive with the legs conforming to the terrain map (sec. 4.5).
    Suspension(Box<Suspension>),
}

/// A sensor stream the controller needs, each watched for silence on its own.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stream {
    /// The DXL-Pro mobility reads (hip, ankle and wheel positions and velocities).
    Rotary,
    /// The linear manager's broadcast (thigh strokes).
    Linear,
    /// The IMU (attitude, body rates).
    Imu,
    /// The localisation fixes.
    Localisation,
}

impl Stream {
    /// All four.
    pub const ALL: [Stream; 4] = [Self::Rotary, Self::Linear, Self::Imu, Self::Localisation];

    /// Its name: `rotary`, `linear`, `imu`, `localisation`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Rotary => "rotary",
            Self::Linear => "linear",
            Self::Imu => "imu",
            Self::Localisation => "localisation",
        }
    }

    /// The time of this stream's oldest reading in `frame` (every unit of it must be fresh).
    pub fn stamp(self, frame: &SensorFrame) -> f64 {
        match self {
            Self::Rotary => frame
                .rotary
                .iter()
                .map(|r| r.mobility_stamp)
                .fold(f64::INFINITY, f64::min),
            Self::Linear => frame
                .linear
                .iter()
                .map(|l| l.stamp)
                .fold(f64::INFINITY, f64::min),
            Self::Imu => frame.imu.stamp,
            Self::Localisation => frame.localisation.stamp,
        }
    }
}

/// How long each stream may be silent before the controller stops the rover (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StreamTimeouts {
    /// DXL-Pro mobility reads (8 Hz): 0.5 s is four missed reads.
    pub rotary: f64,
    /// Thigh broadcasts (10 Hz): 0.5 s.
    pub linear: f64,
    /// IMU (50 Hz): 0.5 s.
    pub imu: f64,
    /// Localisation (10 Hz): 1 s; the estimate coasts on odometry meanwhile.
    pub localisation: f64,
}

impl Default for StreamTimeouts {
    fn default() -> Self {
        Self {
            rotary: 0.5,
            linear: 0.5,
            imu: 0.5,
            localisation: 1.0,
        }
    }
}

impl StreamTimeouts {
    /// The same limit for every stream (s).
    pub fn all(limit: f64) -> Self {
        Self {
            rotary: limit,
            linear: limit,
            imu: limit,
            localisation: limit,
        }
    }

    /// The limit of `stream` (s).
    pub fn of(&self, stream: Stream) -> f64 {
        match stream {
            Stream::Rotary => self.rotary,
            Stream::Linear => self.linear,
            Stream::Imu => self.imu,
            Stream::Localisation => self.localisation,
        }
    }

    /// The first stream of `frame` silent for longer than its limit at `now`, and for how long.
    pub fn expired(&self, now: f64, frame: &SensorFrame) -> Option<(Stream, f64)> {
        Stream::ALL.into_iter().find_map(|s| {
            let silence = now - s.stamp(frame);
            (silence > self.of(s)).then_some((s, silence))
        })
    }
}

/// Why the controller is holding the rover against its task.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StopReason {
    /// A stream has been silent for longer than its timeout (s since its last reading).
    LinkTimeout {
        /// The silent stream.
        stream: Stream,
        /// How long it has been silent (s).
        silence: f64,
    },
    /// Stability beta (rad) below the floor.
    Stability(f64),
}

/// Tuning.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerConfig {
    /// Control period (s).
    pub cycle: f64,
    /// Silence after which every joint is stopped, per stream (s).
    pub timeouts: StreamTimeouts,
    /// Stability floor (rad).
    pub beta_min: f64,
    /// The estimator's noise figures.
    pub estimator: EstimatorConfig,
    /// The embedded kinematics' tuning.
    pub teleop: TeleopConfig,
    /// The terrain map built from the RGB-D camera's clouds, once they come (sec. 4.5.2).
    pub mapping: MapperConfig,
}

impl Default for ControllerConfig {
    fn default() -> Self {
        Self {
            cycle: 0.05,
            timeouts: StreamTimeouts::default(),
            beta_min: 3f64.to_radians(),
            estimator: EstimatorConfig::default(),
            teleop: TeleopConfig::default(),
            mapping: MapperConfig::default(),
        }
    }
}

/// What the controller did in its last cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerStatus {
    /// Time of the cycle (s).
    pub time: f64,
    /// Why it holds, if it does.
    pub stop: Option<StopReason>,
    /// Stability beta of the estimate (rad).
    pub beta: Option<f64>,
    /// The estimate.
    pub estimate: Option<Estimate>,
    /// Path progress: (next waypoint, waypoints).
    pub waypoint: Option<(usize, usize)>,
    /// A mobility mode's primitive and cycles.
    pub mode: Option<ModeStatus>,
    /// The suspension's phase and each leg's terrain.
    pub suspension: Option<SuspensionStatus>,
    /// Whether the task is finished.
    pub done: bool,
}

/// The controller.
#[derive(Clone, Debug)]
pub struct Controller {
    geometry: RoverGeometry,
    config: ControllerConfig,
    estimator: Estimator,
    task: Task,
    task_started: f64,
    last_cycle: f64,
    status: ControllerStatus,
    mapper: Option<Mapper>,
    loads: LoadContacts,
}

impl Controller {
    /// A controller that holds the rover until given a task.
    pub fn new(geometry: RoverGeometry, config: ControllerConfig) -> Self {
        Self {
            estimator: Estimator::new(geometry.clone(), config.estimator),
            geometry,
            config,
            task: Task::Hold,
            task_started: 0.0,
            last_cycle: f64::NEG_INFINITY,
            status: ControllerStatus {
                time: f64::NEG_INFINITY,
                stop: None,
                beta: None,
                estimate: None,
                waypoint: None,
                mode: None,
                suspension: None,
                done: false,
            },
            mapper: None,
            loads: LoadContacts::default(),
        }
    }

    /// The terrain map, once a depth cloud has come.
    pub fn mapper(&self) -> Option<&Mapper> {
        self.mapper.as_ref()
    }

    /// The kinematic model it runs.
    pub fn geometry(&self) -> &RoverGeometry {
        &self.geometry
    }

    /// Its tuning.
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// Give it a task at time `now` (s); wave programs run from their own start times.
    pub fn set_task(&mut self, task: Task, now: f64) {
        self.task = task;
        self.task_started = now;
    }

    /// The task.
    pub fn task(&self) -> &Task {
        &self.task
    }

    /// What happened in the last cycle.
    pub fn status(&self) -> &ControllerStatus {
        &self.status
    }

    /// The wheels down by the thigh load cells.
    pub fn load_contacts(&self) -> &LoadContacts {
        &self.loads
    }

    /// The legs on the ground as the controller takes them: those the task keeps there, or for
    /// the suspension, which lets any wheel leave it, those the load cells say are down.
    pub fn contacts(&self) -> ContactSet {
        match &self.task {
            Task::Suspension(_) => self.loads.contacts(),
            Task::Teleop(i) => i.contacts(),
            Task::Follow(f, _) => f
                .waypoints
                .get(f.next_index().min(f.waypoints.len().saturating_sub(1)))
                .and_then(|w| w.raised)
                .map_or(ContactSet::ALL, |(leg, _)| ContactSet::all_but(leg)),
            Task::Hold | Task::Mode(_) => ContactSet::ALL,
        }
    }

    /// One control cycle at time `now` on the latest `frame`. Before the first complete frame it
    /// returns `None`: there is nothing safe to command yet.
    pub fn step(&mut self, now: f64, frame: &SensorFrame) -> Option<ActuatorCommands> {
        let dt = if self.last_cycle.is_finite() {
            (now - self.last_cycle).max(0.0)
        } else {
            self.config.cycle
        };
        self.last_cycle = now;
        if frame.complete() {
            self.loads
                .update(&std::array::from_fn(|leg| frame.linear[leg].force), dt);
        }
        let contacts = self.contacts();
        let fresh = self.estimator.update(now, frame, contacts).copied();
        let estimate = fresh.or_else(|| self.estimator.estimate().copied())?;
        let g = &self.geometry;
        let evaluation = g.evaluate(&estimate.state, contacts);
        let beta = evaluation.stability.map(|s| s.beta);
        self.status = ControllerStatus {
            time: now,
            stop: None,
            beta,
            estimate: Some(estimate),
            waypoint: None,
            mode: None,
            suspension: None,
            done: false,
        };
        if let Some(cloud) = &frame.depth {
            let mapper = self
                .mapper
                .get_or_insert_with(|| Mapper::new(self.config.mapping));
            let p = &estimate.state.pose;
            let velocity = estimate.body_rates.fixed_rows::<3>(0).into_owned();
            mapper.advance(now, velocity, [p.roll, p.pitch, p.yaw], p);
            // Placed at the track now: a cloud is at most a cycle (2.5 mm at 0.05 m/s) old.
            mapper.update(cloud);
        }
        if let Some((stream, silence)) = self.config.timeouts.expired(now, frame) {
            self.status.stop = Some(StopReason::LinkTimeout { stream, silence });
            return Some(self.clamp(hold_commands(g, &estimate)));
        }
        // A mobility mode or the suspension gives rates; both reach the actuators alike.
        let rates = match &mut self.task {
            Task::Mode(mode) => {
                let rates = mode.step(g, &estimate, &self.config.teleop);
                self.status.mode = Some(mode.status());
                Some(rates)
            }
            Task::Suspension(suspension) => {
                let rates = suspension.step(
                    g,
                    &estimate,
                    self.mapper.as_mut(),
                    &self.config.teleop,
                    &self.loads,
                );
                self.status.suspension = Some(*suspension.status());
                Some(rates)
            }
            Task::Hold | Task::Teleop(_) | Task::Follow(..) => None,
        };
        if let Some(rates) = rates {
            let Some(rates) = rates else {
                self.status.done = true;
                return Some(self.clamp(hold_commands(g, &estimate)));
            };
            // The suspension's beta is on the wheels the load cells say are down: with one
            // lifted to climb, three are down, and at hips 0 the centre of mass is on their
            // diagonal (beta 0, as it was on the rover, which lifted its wheels so); it does not
            // hold on it. A mobility mode holds.
            if let Some(b) = beta
                && b < self.config.beta_min
                && !matches!(self.task, Task::Suspension(_))
            {
                self.status.stop = Some(StopReason::Stability(b));
                return Some(self.clamp(hold_commands(g, &estimate)));
            }
            let frames = g.forward_kinematics(&estimate.state);
            let (commands, report) = commands_from_rates(
                g,
                &estimate,
                &frames,
                ContactSet::ALL,
                &rates.body,
                &rates.legs,
                &self.config.teleop,
            );
            let commands = goals_to_actuators(g, &rates, commands);
            return Some(self.clamp(aligned_first(g, &estimate, commands, &report)));
        }
        let mut input = match &mut self.task {
            Task::Hold | Task::Mode(_) | Task::Suspension(_) => None,
            Task::Teleop(i) => Some(*i),
            Task::Follow(follower, overlay) => {
                let next = follower.step(&estimate, dt);
                self.status.waypoint = Some((follower.next_index(), follower.waypoints.len()));
                next.map(|mut i| {
                    apply_overlay(&mut i, overlay, now, &self.config.teleop);
                    i
                })
            }
        };
        if matches!(self.task, Task::Follow(..)) && input.is_none() {
            self.status.done = true;
        }
        if let Some(b) = beta
            && b < self.config.beta_min
            && input.is_some()
        {
            self.status.stop = Some(StopReason::Stability(b));
            // Hold still: the hips where they are, the thighs in contact keeping it, and a raised
            // leg's thigh where it is (lifting it further is what tips the rover).
            input = Some(TeleopInput {
                raised: input
                    .and_then(|i| i.raised)
                    .map(|(leg, _)| (leg, estimate.state.legs[leg].thigh)),
                ..TeleopInput::hold(&estimate)
            });
        }
        let commands = match input {
            Some(i) => teleop(g, &estimate, &i, &self.config.teleop).0,
            None => hold_commands(g, &estimate),
        };
        Some(self.clamp(commands))
    }

    /// Receive, decide and send one cycle over `link` at time `now`.
    pub fn cycle<T: Transport + ?Sized>(
        &mut self,
        now: f64,
        link: &mut T,
    ) -> Result<Option<ActuatorCommands>, TransportError> {
        let frame = link.receive(now)?;
        let commands = self.step(now, &frame);
        if let Some(c) = &commands {
            link.send(now, c)?;
        }
        Ok(commands)
    }

    /// No command past a joint limit: hips within their programmed range, strokes within the
    /// thigh's, speeds within the actuators'. Every command the controller sends has been
    /// through this; goals that bypass its tasks (a ROS 2 joint goal) go through it too.
    pub fn clamp(&self, mut c: ActuatorCommands) -> ActuatorCommands {
        let g = &self.geometry;
        let (s_lo, s_hi) = g.thigh_stroke_range();
        for leg in 0..LEG_COUNT {
            let hip = &mut c.rotary[rotary_index(leg, ActuatorRole::Hip)];
            hip.position = hip.position.clamp(g.limits.hip_min, g.limits.hip_max);
            for role in ActuatorRole::ROTARY {
                let r = &mut c.rotary[rotary_index(leg, role)];
                r.velocity = r
                    .velocity
                    .clamp(-crate::DXL_NO_LOAD_SPEED, crate::DXL_NO_LOAD_SPEED);
            }
            let l = &mut c.linear[leg];
            l.stroke = l.stroke.clamp(s_lo, s_hi);
            l.speed = l.speed.clamp(0.0, crate::BALLSCREW_MAX_SPEED);
        }
        c
    }
}

/// Lay the programs over a request.
fn apply_overlay(input: &mut TeleopInput, overlay: &Overlay, now: f64, config: &TeleopConfig) {
    if let Some(waves) = &overlay.hips {
        for (goal, wave) in input.hips.iter_mut().zip(waves) {
            // Aim a lead ahead on the program, at its rate.
            *goal = HipGoal {
                position: wave.at(now + config.lead),
                max_rate: wave.rate,
            };
        }
    }
    if let Some(wave) = &overlay.height {
        input.height = HeightMode::Hold(wave.at(now));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn waves_turn_at_their_ends() {
        let w = Wave {
            low: -1.0,
            high: 1.0,
            rate: 0.5,
            from: 0.0,
            start: 10.0,
        };
        assert_eq!(w.at(0.0), 0.0);
        assert!((w.at(12.0) - 1.0).abs() < 1e-12);
        assert!((w.at(14.0) - 0.0).abs() < 1e-12);
        assert!((w.at(16.0) + 1.0).abs() < 1e-12);
        assert!((w.at(20.0) - 1.0).abs() < 1e-12);
    }
}
