//! The embedded forward kinematics of sec. 3.3.1: desired body rates plus hip and thigh goals in,
//! all 16 actuator commands out.
//!
//! - Hips move towards their goals at their rate limits.
//! - Thigh rates keep each wheel in contact on the ground, v_{C,z} = 0 (the z-row of eq. 4.19,
//!   solved for q_U-dot as in eq. 4.45), while the body height follows its mode and the body is
//!   kept level; the thighs' load cells share the weight among the wheels on the ground
//!   ([`TeleopConfig::load_gain`]); a raised leg's thigh goes to its own goal.
//! - Steering angles by eq. (4.21) from the resulting body and joint rates, taking of q_S and
//!   q_S + 180 deg (with the wheel reversed) the one nearer the ankle's angle; the ankles turn at
//!   most 60 deg/s (sec. 5.1.2).
//! - Wheel rates by eq. (4.23) (signed, divided by L7); a wheel is not driven while its ankle still
//!   has 45 deg or more to turn (sec. 5.1.2).

use std::f64::consts::PI;

use mammoth_kinematics::{
    ContactSet, LEG_COUNT, LegPoint, RoverFrames, RoverGeometry, point_velocity,
};
use nalgebra::{Vector4, Vector6};

use crate::actuators::ActuatorRole;
use crate::estimator::{Estimate, wrap};
use crate::messages::{ActuatorCommands, LinearActuatorCommand, RotaryCommand, rotary_index};

/// A hip's goal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HipGoal {
    /// Target angle (rad).
    pub position: f64,
    /// Largest rate to get there at (rad/s).
    pub max_rate: f64,
}

/// How the thighs set the body's height.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HeightMode {
    /// Keep the height the body has (z-dot = 0).
    Keep,
    /// Drive the body's clearance above its contacts to this height (m).
    Hold(f64),
}

/// One cycle's request.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TeleopInput {
    /// Body velocity in the inertial frame (m/s, x and y).
    pub velocity: [f64; 2],
    /// Yaw rate (rad/s).
    pub yaw_rate: f64,
    /// Hip goals.
    pub hips: [HipGoal; LEG_COUNT],
    /// Body height.
    pub height: HeightMode,
    /// A lifted leg and its thigh goal (rad).
    pub raised: Option<(usize, f64)>,
}

impl TeleopInput {
    /// Stand still, hips where they are.
    pub fn hold(estimate: &Estimate) -> Self {
        Self {
            velocity: [0.0; 2],
            yaw_rate: 0.0,
            hips: estimate.state.legs.map(|l| HipGoal {
                position: l.hip,
                max_rate: 0.0,
            }),
            height: HeightMode::Keep,
            raised: None,
        }
    }

    /// The legs that touch the ground.
    pub fn contacts(&self) -> ContactSet {
        match self.raised {
            Some((leg, _)) => ContactSet::all_but(leg),
            None => ContactSet::ALL,
        }
    }
}

/// How the thighs' linear actuators are driven.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ThighControl {
    /// As the rover drove them in sec. 5.2 and ch. 7: every screw sent to its goal at a
    /// constant [`CONSTANT_THIGH_SPEED`] ("at a constant speed of 11 mm/s to make it easier to
    /// synchronize all thighs", sec. 7.2.1) and stopped there by the linear manager's loop; a
    /// loaded screw is slower, and nothing keeps the four in step.
    #[default]
    ConstantSpeed,
    /// As the rover drove them in sec. 5.3: the PWM limit set from the rate asked for (sec.
    /// 3.2.3, "a PWM limit is included within the proportional controller"), twice the stroke
    /// rate with 3 mm/s at least, for headroom over the dead band.
    PwmLimited,
    /// The twin's own addition, which the rover did not have: PWM-limited, and in inchworming
    /// one reference for the four thighs paced by the screw that lags most
    /// ([`crate::mobility_modes::inchworming::ThighReference`]), the wheels driven from it.
    Synchronised,
}

/// The rover's constant thigh speed of sec. 7.2.1 (m/s).
pub const CONSTANT_THIGH_SPEED: f64 = 0.011;

impl ThighControl {
    /// Its name in files: `constant_speed`, `pwm_limited`, `synchronised`.
    pub fn name(self) -> &'static str {
        match self {
            Self::ConstantSpeed => "constant_speed",
            Self::PwmLimited => "pwm_limited",
            Self::Synchronised => "synchronised",
        }
    }

    /// The speed cap sent with a stroke goal for a thigh moving at `stroke_rate` (m/s).
    pub fn speed(self, stroke_rate: f64) -> f64 {
        match self {
            Self::ConstantSpeed => CONSTANT_THIGH_SPEED,
            Self::PwmLimited | Self::Synchronised => {
                (2.0 * stroke_rate.abs()).clamp(0.003, crate::BALLSCREW_MAX_SPEED)
            }
        }
    }
}

impl std::str::FromStr for ThighControl {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        [Self::ConstantSpeed, Self::PwmLimited, Self::Synchronised]
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| {
                format!("`{s}` is not a thigh control: constant_speed, pwm_limited or synchronised")
            })
    }
}

/// Tuning of the embedded kinematics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TeleopConfig {
    /// Ankle rate limit (rad/s): 60 deg/s.
    pub ankle_rate_limit: f64,
    /// A wheel is not driven while its ankle has this much or more left to turn (rad): 45 deg.
    pub drive_hold_angle: f64,
    /// How far ahead of the present the position goals are set (s).
    pub lead: f64,
    /// Body-height gain (1/s).
    pub height_gain: f64,
    /// Levelling gain on roll and pitch (1/s).
    pub level_gain: f64,
    /// Gain of a raised thigh towards its goal (1/s).
    pub raised_gain: f64,
    /// Largest body height rate (m/s).
    pub max_height_rate: f64,
    /// Load sharing (rad/s per N), while the body's height is held: a wheel on the ground
    /// whose thigh's load cell reads less
    /// than the mean of the legs on the ground is pushed down, one that reads more is eased up.
    /// The z-row of eq. 4.19 alone holds the wheels where the kinematics puts them; on firm
    /// ground four wheels are one too many for that, and the thighs' small errors leave the
    /// body on a diagonal pair with the other two wheels unloaded or lifting off (the fall onto
    /// leg 1 of sec. 7.2.2 is one; in the twin, without it, trial 56's leg 1 drifts 8 deg up in
    /// 140 s and the rover tips). 5e-6 rad/s per N makes the 750 N between a thigh that carries
    /// its share and one that hangs 0.004 rad/s, four times that drift; four times more set the
    /// loads rocking between the diagonals.
    pub load_gain: f64,
    /// The largest thigh rate load sharing adds (rad/s).
    pub max_load_rate: f64,
    /// How the thighs are driven.
    pub thigh_control: ThighControl,
}

impl Default for TeleopConfig {
    fn default() -> Self {
        Self {
            ankle_rate_limit: 60f64.to_radians(),
            drive_hold_angle: 45f64.to_radians(),
            lead: 0.5,
            height_gain: 0.5,
            level_gain: 0.5,
            raised_gain: 1.0,
            max_height_rate: 0.02,
            load_gain: 5e-6,
            max_load_rate: 0.02,
            thigh_control: ThighControl::default(),
        }
    }
}

/// What the kinematics decided besides the commands.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TeleopReport {
    /// Each ankle's target (rad).
    pub steer_targets: [f64; LEG_COUNT],
    /// Whether each wheel is held while its ankle turns.
    pub drive_held: [bool; LEG_COUNT],
    /// Each wheel's commanded ground speed (m/s): the contact point's speed in the ground plane.
    pub contact_speeds: [f64; LEG_COUNT],
    /// The body rates asked for.
    pub body_rates: Vector6<f64>,
    /// Each leg's joint rates.
    pub leg_rates: [Vector4<f64>; LEG_COUNT],
}

/// Commands that hold every actuator where the estimate says it is: hips and ankles at their
/// angles, wheels stopped, thighs at their strokes.
pub fn hold_commands(geometry: &RoverGeometry, estimate: &Estimate) -> ActuatorCommands {
    let mut c = ActuatorCommands::default();
    let t = &geometry.thigh_triangle;
    for (leg, j) in estimate.state.legs.iter().enumerate() {
        c.rotary[rotary_index(leg, ActuatorRole::Hip)] = RotaryCommand {
            position: j.hip,
            velocity: 0.0,
        };
        c.rotary[rotary_index(leg, ActuatorRole::Steer)] = RotaryCommand {
            position: j.steer,
            velocity: 0.0,
        };
        c.rotary[rotary_index(leg, ActuatorRole::Wheel)] = RotaryCommand::default();
        c.linear[leg] = LinearActuatorCommand {
            stroke: t.stroke_from_angle(j.thigh),
            speed: 0.0,
        };
    }
    c
}

/// The fastest a thigh turns at q_U = `q` (rad/s): the ballscrew's full speed through the
/// stroke per radian there (A.20).
pub fn max_thigh_rate(geometry: &RoverGeometry, q: f64) -> f64 {
    crate::BALLSCREW_MAX_SPEED / geometry.thigh_triangle.stroke_per_radian(q)
}

/// One cycle of the embedded kinematics.
pub fn teleop(
    geometry: &RoverGeometry,
    estimate: &Estimate,
    input: &TeleopInput,
    config: &TeleopConfig,
) -> (ActuatorCommands, TeleopReport) {
    let g = geometry;
    let state = &estimate.state;
    let contacts = input.contacts();
    let frames = g.forward_kinematics(state);
    // Hip rates towards the goals.
    let mut leg_rates = [Vector4::zeros(); LEG_COUNT];
    for (leg, goal) in input.hips.iter().enumerate() {
        // A goal that is not a number holds the hip (scenario files refuse one; a request from
        // elsewhere may still carry one).
        let (target, rate) = match (goal.position.is_finite(), goal.max_rate.is_finite()) {
            (true, true) => (
                goal.position.clamp(g.limits.hip_min, g.limits.hip_max),
                goal.max_rate.abs(),
            ),
            _ => (state.legs[leg].hip, 0.0),
        };
        let error = target - state.legs[leg].hip;
        leg_rates[leg][0] = (error / config.lead).clamp(-rate, rate);
    }
    // Body rates: the request, the height mode and levelling.
    let z_rate = match input.height {
        HeightMode::Keep => 0.0,
        HeightMode::Hold(z) => (config.height_gain * (z - estimate.clearance))
            .clamp(-config.max_height_rate, config.max_height_rate),
    };
    let p = &state.pose;
    let body_rates = Vector6::new(
        input.velocity[0],
        input.velocity[1],
        z_rate,
        -config.level_gain * p.roll,
        -config.level_gain * p.pitch,
        input.yaw_rate,
    );
    // Thigh rates: wheels in contact stay on the ground (z-row of eq. 4.19).
    let mean_load = {
        let n = contacts.len().max(1) as f64;
        contacts
            .iter()
            .map(|leg| estimate.thigh_forces[leg])
            .sum::<f64>()
            / n
    };
    for (leg, rates) in leg_rates.iter_mut().enumerate() {
        let q = state.legs[leg].thigh;
        // Only with a height to hold: the thighs' pushes up and eases down do not cancel
        // exactly (the self-locking screw resists a push more than a release), and without a
        // height goal the body would creep (5 cm in 45 s of `drive_highway`).
        let sharing = match input.height {
            HeightMode::Hold(_) => (config.load_gain * (mean_load - estimate.thigh_forces[leg]))
                .clamp(-config.max_load_rate, config.max_load_rate),
            HeightMode::Keep => 0.0,
        };
        let rate = if contacts.contains(leg) {
            let j = g.leg_jacobian(state, &frames, leg, LegPoint::Contact);
            let mut others = *rates;
            others[1] = 0.0;
            let z_without_thigh = point_velocity(&j, &body_rates, &others)[2];
            let per_thigh = j[(2, 7)];
            let hold = if per_thigh.abs() > 1e-6 {
                -z_without_thigh / per_thigh
            } else {
                0.0
            };
            // q_U rising lowers the wheel.
            hold + if sharing.is_finite() { sharing } else { 0.0 }
        } else {
            let goal = input.raised.map_or(q, |(_, goal)| goal);
            config.raised_gain * (goal - q)
        };
        let limit = max_thigh_rate(g, q);
        rates[1] = rate.clamp(-limit, limit);
    }
    commands_from_rates(
        g,
        estimate,
        &frames,
        contacts,
        &body_rates,
        &leg_rates,
        config,
    )
}

/// The second half of the embedded kinematics: body and joint rates in, the 16 actuator commands
/// out. Hip and thigh goals a lead ahead on their rates; for each wheel in `contacts` the steering
/// angle of eq. (4.21) and the drive rate of eq. (4.23), the wheel held while its ankle has
/// [`TeleopConfig::drive_hold_angle`] or more to turn. The mobility modes (rowing, inchworming)
/// compute their own rates and share this.
pub fn commands_from_rates(
    geometry: &RoverGeometry,
    estimate: &Estimate,
    frames: &RoverFrames,
    contacts: ContactSet,
    body_rates: &Vector6<f64>,
    leg_rates: &[Vector4<f64>; LEG_COUNT],
    config: &TeleopConfig,
) -> (ActuatorCommands, TeleopReport) {
    let g = geometry;
    let state = &estimate.state;
    let body_rates = *body_rates;
    let mut commands = ActuatorCommands::default();
    let mut report = TeleopReport {
        body_rates,
        leg_rates: *leg_rates,
        ..TeleopReport::default()
    };
    let t = &g.thigh_triangle;
    let (stroke_min, stroke_max) = g.thigh_stroke_range();
    for (leg, &rates) in leg_rates.iter().enumerate() {
        let joints = state.legs[leg];
        // Hip: a goal ahead on its path, at its rate.
        let hip_goal =
            (joints.hip + rates[0] * config.lead).clamp(g.limits.hip_min, g.limits.hip_max);
        commands.rotary[rotary_index(leg, ActuatorRole::Hip)] = RotaryCommand {
            position: hip_goal,
            velocity: rates[0].abs(),
        };
        // Thigh: a stroke ahead on its path, at the speed its control sends.
        let q_goal =
            (joints.thigh + rates[1] * config.lead).clamp(g.limits.thigh_min, g.limits.thigh_max);
        let stroke_rate = t.stroke_rate(joints.thigh, rates[1]);
        commands.linear[leg] = LinearActuatorCommand {
            stroke: t.stroke_from_angle(q_goal).clamp(stroke_min, stroke_max),
            speed: config.thigh_control.speed(stroke_rate),
        };
        // Steering (4.21) and drive (4.23) for a wheel on the ground.
        let mut steer_target = joints.steer;
        let mut wheel_rate = 0.0;
        if contacts.contains(leg) {
            let v_s = g.steering_frame_velocity(state, frames, leg, &body_rates, &rates);
            if v_s.x.hypot(v_s.y) > 1e-4 {
                let wanted = -v_s.x.atan2(v_s.y);
                // q_S or q_S + pi, whichever the ankle is nearer; the latter drives backwards
                // (the projection below turns negative by itself).
                let forward = wrap(wanted - joints.steer);
                let backward = wrap(wanted + PI - joints.steer);
                let turn = if forward.abs() <= backward.abs() {
                    forward
                } else {
                    backward
                };
                steer_target = joints.steer + turn;
                let j = g.leg_jacobian(state, frames, leg, LegPoint::Contact);
                let v_c = point_velocity(&j, &body_rates, &rates);
                report.contact_speeds[leg] = v_c.x.hypot(v_c.y);
                // The rolling direction y_C at the target angle: R_S (-sin q_S, cos q_S, 0).
                let r_s = frames.legs[leg].steering.rotation;
                let rolling =
                    r_s * nalgebra::Vector3::new(-steer_target.sin(), steer_target.cos(), 0.0);
                wheel_rate = rolling.dot(&v_c.fixed_rows::<3>(0)) / g.wheel_radius;
                if turn.abs() >= config.drive_hold_angle {
                    wheel_rate = 0.0;
                    report.drive_held[leg] = true;
                }
            }
        }
        report.steer_targets[leg] = steer_target;
        commands.rotary[rotary_index(leg, ActuatorRole::Steer)] = RotaryCommand {
            position: steer_target,
            velocity: config.ankle_rate_limit,
        };
        commands.rotary[rotary_index(leg, ActuatorRole::Wheel)] = RotaryCommand {
            position: 0.0,
            velocity: wheel_rate,
        };
    }
    (commands, report)
}
