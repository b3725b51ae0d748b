//! The alternative mobility modes of sec. 4.4: rowing (4.4.1) and inchworming (4.4.2).
//!
//! Each mode is a finite state machine over motion primitives whose body and joint rates come
//! from the velocity kinematics (eq. 4.19) with the mode's constraints; the rates become
//! ordinary actuator commands through the embedded kinematics
//! ([`crate::teleop::commands_from_rates`]), so a mode runs in-process, over UDP and on
//! hardware alike, under the controller's joint limits, stability floor and link timeouts.
//!
//! - [`direction`]: psi, zeta, V^zeta and iota (eqs 4.26-4.30).
//! - [`rowing`]: hip motion -> body motion -> hip motion ... (Fig. 4.6, eqs 4.28-4.34).
//! - [`inchworming`]: raise -> lower -> raise ... (Fig. 4.7, eqs 4.35-4.40).
//!
//! Two readings of the printed equations differ from the thesis's own text; both are chosen so
//! the body moves along +x_I', and tests pin it for every quadrant of psi:
//!
//! - Eq. 4.28's q'_H,o and q'_H,f are swapped for Table 4.1's hip sign (q_H turns a leg
//!   counter-clockwise): from the printed q'_H,o the body motion drives the body along -x_I'.
//!   Fig. 5.7 agrees with the swap: hips 1 and 4, along the direction of travel at the start of
//!   the body motion, start at the rate limit while hips 2 and 3 accelerate.
//! - The S_A / S_B lists after eq. 4.40 anchor the rear wheels while raising, which pushes the
//!   body backwards; the text (the front wheels anchored while raising, the rear while
//!   lowering) is what moves it forwards, and is what runs here.

pub mod direction;
pub mod inchworming;
pub mod rowing;

use mammoth_kinematics::{LEG_COUNT, RoverGeometry};
use nalgebra::{Vector4, Vector6};

use crate::actuators::ActuatorRole;
use crate::estimator::{Estimate, wrap};
use crate::messages::{ActuatorCommands, LinearActuatorCommand, RotaryCommand, rotary_index};
use crate::teleop::{TeleopConfig, TeleopReport, hold_commands};

pub use direction::TravelDirection;
pub use inchworming::{InchwormPhase, Inchworming};
pub use rowing::{Rowing, RowingPhase};

/// How far a mode goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Extent {
    /// This many complete cycles.
    Cycles(u32),
    /// Until the body has moved this far along the direction of travel (m).
    Distance(f64),
}

/// How far a mode has gone: its completed cycles, against its [`Extent`], from where its first
/// cycle began.
#[derive(Clone, Debug, PartialEq)]
pub struct Course {
    extent: Extent,
    cycles: u32,
    origin: Option<[f64; 2]>,
    finished: bool,
}

impl Course {
    /// A course of `extent`, not begun.
    pub fn new(extent: Extent) -> Self {
        Self {
            extent,
            cycles: 0,
            origin: None,
            finished: false,
        }
    }

    /// Whether the course is run: finished already, or the body has gone its distance along
    /// `direction` since the first cycle began (which finishes it).
    pub fn over(&mut self, estimate: &Estimate, direction: &TravelDirection) -> bool {
        if let (Extent::Distance(d), Some(origin)) = (self.extent, self.origin)
            && progress(estimate, origin, direction) >= d
        {
            self.finished = true;
        }
        self.finished
    }

    /// The first cycle begins where the body is (later calls keep the first origin).
    pub fn begin(&mut self, estimate: &Estimate) {
        let p = estimate.state.pose.position;
        self.origin.get_or_insert([p.x, p.y]);
    }

    /// A cycle is complete; whether it was the last (which finishes the course).
    pub fn complete_cycle(&mut self) -> bool {
        self.cycles += 1;
        if let Extent::Cycles(n) = self.extent
            && self.cycles >= n
        {
            self.finished = true;
        }
        self.finished
    }

    /// Completed cycles.
    pub fn cycles(&self) -> u32 {
        self.cycles
    }

    /// Whether the first cycle has begun.
    pub fn begun(&self) -> bool {
        self.origin.is_some()
    }
}

/// Body and joint rates of one cycle of a mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeRates {
    /// p-dot: body velocity in I and roll, pitch, yaw rates.
    pub body: Vector6<f64>,
    /// Each leg's (q_H, q_U, q_S, delta) rates.
    pub legs: [Vector4<f64>; LEG_COUNT],
    /// Thigh angles the ballscrews are sent to (rad) and the speed they are sent at (m/s),
    /// where the primitive sets them itself: inchworming's terminal at the rover's constant
    /// speed, or its [`inchworming::ThighReference`] with the PWM limit open (below about
    /// 10 mm/s a PWM-limited, loaded screw moves in fits and starts, sec. 3.2.3, so the pace
    /// comes from a goal that moves rather than from the limit).
    pub thigh_targets: Option<([f64; LEG_COUNT], f64)>,
    /// Hip angles the servos hold (rad), where the primitive fixes the hips (inchworming's
    /// eq. 4.37, q_H-dot = 0): the legs' hip rates then stay zero, so the wheels are steered and
    /// driven for the motion alone and not for the servos' small corrections (which, at a few
    /// mm/s of contact speed, swing a slow free wheel's direction through +-90 deg).
    pub hip_goals: Option<[f64; LEG_COUNT]>,
}

/// A mode's primitive, for the status and the recording.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModePhase {
    /// Rowing: the hips reset with the body still.
    HipMotion,
    /// Rowing: the hips propel the body.
    BodyMotion,
    /// Inchworming: hips and thighs go to the start posture.
    Posture,
    /// Inchworming: the thighs raise the body, front wheels anchored.
    Raise,
    /// Inchworming: the thighs lower the body, rear wheels anchored.
    Lower,
}

impl ModePhase {
    /// Its name in files and logs.
    pub fn name(self) -> &'static str {
        match self {
            Self::HipMotion => "hip_motion",
            Self::BodyMotion => "body_motion",
            Self::Posture => "posture",
            Self::Raise => "raise",
            Self::Lower => "lower",
        }
    }

    /// A small integer for time series: 0 posture, 1 hip motion, 2 body motion, 3 raise,
    /// 4 lower.
    pub fn index(self) -> u8 {
        match self {
            Self::Posture => 0,
            Self::HipMotion => 1,
            Self::BodyMotion => 2,
            Self::Raise => 3,
            Self::Lower => 4,
        }
    }
}

/// What a mode reports each cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeStatus {
    /// The primitive running.
    pub phase: ModePhase,
    /// Completed cycles.
    pub cycles: u32,
    /// Whether the first cycle has begun (the start posture is reached).
    pub cycling: bool,
    /// The direction of travel, once the mode has started.
    pub direction: Option<TravelDirection>,
    /// The wheels that should stand still in this primitive (inchworming's S_A legs).
    pub anchored: [bool; LEG_COUNT],
}

/// A mobility mode as a controller task.
#[derive(Clone, Debug, PartialEq)]
pub enum MobilityMode {
    /// Rowing.
    Rowing(Rowing),
    /// Inchworming.
    Inchworming(Inchworming),
}

impl MobilityMode {
    /// One cycle's rates, or `None` once the mode has gone as far as asked.
    pub fn step(
        &mut self,
        geometry: &RoverGeometry,
        estimate: &Estimate,
        config: &TeleopConfig,
    ) -> Option<ModeRates> {
        match self {
            Self::Rowing(r) => r.step(geometry, estimate, config.lead),
            Self::Inchworming(i) => i.step(geometry, estimate, config),
        }
    }

    /// Its state.
    pub fn status(&self) -> ModeStatus {
        match self {
            Self::Rowing(r) => r.status(),
            Self::Inchworming(i) => i.status(),
        }
    }

    /// Its direction of travel psi in I (rad).
    pub fn psi(&self) -> f64 {
        match self {
            Self::Rowing(r) => r.psi,
            Self::Inchworming(i) => i.psi,
        }
    }
}

/// Largest ankle error (rad) at which a mode's motion runs: beyond it the hips, thighs and
/// wheels hold while the ankles turn, so no wheel is dragged sideways across the ground
/// (the 45 deg drive hold of sec. 5.1.2 leaves the hips moving).
pub const STEER_ALIGNMENT: f64 = 0.15;

/// Below this commanded ground speed (m/s) a wheel's rolling direction is not watched: a contact
/// that barely moves (a hip at the end of its stroke, an anchored wheel) has no direction to
/// speak of, and its target angle swings with the estimate's noise.
pub const ALIGNMENT_SPEED: f64 = 0.003;

/// A mode's commands with the motion held until every wheel that moves faster than
/// [`ALIGNMENT_SPEED`] has its ankle within [`STEER_ALIGNMENT`] of its target: meanwhile only
/// the ankles move.
pub fn aligned_first(
    geometry: &RoverGeometry,
    estimate: &Estimate,
    commands: ActuatorCommands,
    report: &TeleopReport,
) -> ActuatorCommands {
    let misaligned = (0..LEG_COUNT).any(|leg| {
        report.contact_speeds[leg] > ALIGNMENT_SPEED
            && wrap(report.steer_targets[leg] - estimate.state.legs[leg].steer).abs()
                > STEER_ALIGNMENT
    });
    if !misaligned {
        return commands;
    }
    let mut held = hold_commands(geometry, estimate);
    for leg in 0..LEG_COUNT {
        let i = rotary_index(leg, ActuatorRole::Steer);
        held.rotary[i] = commands.rotary[i];
    }
    held
}

/// `commands` with each thigh sent to its target at its speed and each hip to its goal at up to
/// [`HIP_HOLD_RATE`], where the rates carry them.
pub fn goals_to_actuators(
    geometry: &RoverGeometry,
    rates: &ModeRates,
    mut commands: ActuatorCommands,
) -> ActuatorCommands {
    if let Some((targets, speed)) = rates.thigh_targets {
        let t = &geometry.thigh_triangle;
        for (leg, target) in targets.iter().enumerate() {
            commands.linear[leg] = LinearActuatorCommand {
                stroke: t.stroke_from_angle(*target),
                speed,
            };
        }
    }
    if let Some(goals) = rates.hip_goals {
        for (leg, goal) in goals.iter().enumerate() {
            commands.rotary[rotary_index(leg, ActuatorRole::Hip)] = RotaryCommand {
                position: *goal,
                velocity: HIP_HOLD_RATE,
            };
        }
    }
    commands
}

/// The profile velocity (rad/s) of a hip held at a goal: rowing's 6 deg/s.
pub const HIP_HOLD_RATE: f64 = 6.0 * std::f64::consts::PI / 180.0;

/// Rates that take each hip towards `goals` at up to `max_rate`, arriving within `lead`
/// (the body still): the hip motion of rowing and of the inchworming posture.
pub fn hip_rates_towards(
    estimate: &Estimate,
    goals: &[f64; LEG_COUNT],
    max_rate: f64,
    lead: f64,
) -> [f64; LEG_COUNT] {
    std::array::from_fn(|leg| {
        ((goals[leg] - estimate.state.legs[leg].hip) / lead).clamp(-max_rate, max_rate)
    })
}

/// Whether every hip is within `tolerance` of its goal (rad).
pub fn hips_at(estimate: &Estimate, goals: &[f64; LEG_COUNT], tolerance: f64) -> bool {
    (0..LEG_COUNT).all(|leg| (goals[leg] - estimate.state.legs[leg].hip).abs() <= tolerance)
}

/// Gain of the heading hold (1/s).
pub const HEADING_GAIN: f64 = 0.5;
/// Largest yaw rate of the heading hold (rad/s).
pub const HEADING_RATE_MAX: f64 = 2.0 * std::f64::consts::PI / 180.0;

/// The yaw rate that holds the body at the heading it had when the mode started, in the
/// primitives that move the body (rowing's body motion, inchworming's raise and lower). The modes'
/// kinematics hold the body's rotation at zero (eqs 4.31, 4.37), but wheels that slip turn the
/// body, and a turned body moves its legs off the direction of travel (20 inchworming cycles in
/// the twin drift 34 deg without it); this small feedback on the estimate's yaw keeps it.
pub fn heading_hold(estimate: &Estimate, direction: &TravelDirection) -> f64 {
    (-HEADING_GAIN * wrap(estimate.state.pose.yaw - direction.body_yaw))
        .clamp(-HEADING_RATE_MAX, HEADING_RATE_MAX)
}

/// An estimate of the rover standing level at the origin with hips `hips` and every thigh at
/// `thigh` (rad), for the modes' tests.
#[cfg(test)]
pub(crate) fn standing_estimate(hips: [f64; LEG_COUNT], thigh: f64) -> Estimate {
    use mammoth_kinematics::{BodyPose, RoverState};
    let g = RoverGeometry::default();
    let z = g.standing_height(thigh);
    let mut state = RoverState::uniform(BodyPose::new(0.0, 0.0, z, 0.0, 0.0, 0.0), 0.0, thigh);
    for (leg, h) in state.legs.iter_mut().zip(hips) {
        leg.hip = h;
    }
    Estimate {
        state,
        leg_rates: [Vector4::zeros(); LEG_COUNT],
        wheel_rates: [0.0; LEG_COUNT],
        body_rates: Vector6::zeros(),
        clearance: z,
        thigh_forces: [0.0; LEG_COUNT],
        position_sigma: 0.0,
        yaw_sigma: 0.0,
        time: 0.0,
    }
}

/// The body's displacement from `origin` along `direction` (m).
pub fn progress(estimate: &Estimate, origin: [f64; 2], direction: &TravelDirection) -> f64 {
    let p = estimate.state.pose.position;
    let a = direction.axis();
    (p.x - origin[0]) * a.x + (p.y - origin[1]) * a.y
}
