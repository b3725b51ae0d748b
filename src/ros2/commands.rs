//! Who commands the rover through the ROS 2 face, and with what.
//!
//! - `/cmd_vel` (geometry_msgs/Twist, body frame): body rates through the on-board controller's
//!   teleoperation, exactly as a scenario's teleoperation timeline. Without a twist newer than
//!   [`CMD_VEL_TIMEOUT`], or with a zero one, the controller holds the rover where it is (its
//!   hold task), so a node that dies leaves the rover standing.
//! - Joint goals in the layout of ros2_control's forward command controllers (one
//!   std_msgs/Float64MultiArray of four values, legs 1-4, per [`JointGroup`]): they bypass the
//!   controller's tasks but not its limits ([`mammoth_control::Controller::clamp`]). The joints
//!   no goal names hold where they were. While goals keep coming (each group's last value
//!   stays, as in ros2_control) they are sent every control cycle; once none has come for the
//!   managers' [`WATCHDOG`], nothing is sent, and the managers' own watchdog stops the rover as
//!   it does for a silent UDP client. A twist hands the rover back to the controller.

use mammoth_control::estimator::Estimate;
use mammoth_control::messages::ActuatorCommands;
use mammoth_control::teleop::{HeightMode, HipGoal, TeleopInput, hold_commands};
use mammoth_control::{
    Controller,
    actuators::{ActuatorRole, rotary_index},
};
use mammoth_kinematics::LEG_COUNT;

use super::messages::Twist;
pub use crate::hardware::bus::WATCHDOG;

/// A twist older than this (s of simulated time) is no longer in force, as with
/// diff_drive_controller's `cmd_vel_timeout` (0.5 s by default there too).
pub const CMD_VEL_TIMEOUT: f64 = 0.5;

/// A group of four joints, one per leg, commanded as one forward command controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointGroup {
    /// Hip angles q_H (rad).
    Hips,
    /// Upper thigh angles q_U (rad), turned into ballscrew strokes by eq. (A.18).
    Thighs,
    /// Steering angles q_S (rad).
    Steering,
    /// Wheel rates (rad/s).
    Wheels,
}

impl JointGroup {
    /// All four.
    pub const ALL: [JointGroup; 4] = [Self::Hips, Self::Thighs, Self::Steering, Self::Wheels];

    /// The controller's name: its goals come on `/<name>/commands`.
    pub fn controller_name(self) -> &'static str {
        match self {
            Self::Hips => "hip_position_controller",
            Self::Thighs => "thigh_position_controller",
            Self::Steering => "steer_position_controller",
            Self::Wheels => "wheel_velocity_controller",
        }
    }
}

/// What the face does this control cycle.
#[derive(Clone, Debug, PartialEq)]
pub enum Decision {
    /// Give the controller this teleoperation request and send what it decides.
    Teleop(TeleopInput),
    /// Let the controller hold the rover where it is, and send what it decides.
    Hold,
    /// Send these joint goals.
    Direct(ActuatorCommands),
    /// Send nothing: joint goals have stopped coming.
    Silent,
}

/// Joint goals in force.
#[derive(Clone, Copy, Debug)]
struct Direct {
    commands: ActuatorCommands,
    last: f64,
}

/// The arbiter between the twist and the joint goals.
#[derive(Clone, Debug, Default)]
pub struct CommandArbiter {
    twist: Option<(Twist, f64)>,
    hips: Option<[f64; LEG_COUNT]>,
    direct: Option<Direct>,
    last_command: Option<f64>,
}

impl CommandArbiter {
    /// Take a twist that arrived at `now` (s); a value that is not finite is refused.
    pub fn take_twist(&mut self, twist: Twist, now: f64) -> Result<(), String> {
        let v = [
            twist.linear.x,
            twist.linear.y,
            twist.linear.z,
            twist.angular.x,
            twist.angular.y,
            twist.angular.z,
        ];
        if v.iter().any(|x| !x.is_finite()) {
            return Err("a twist that is not finite".into());
        }
        self.twist = Some((twist, now));
        self.direct = None;
        self.last_command = Some(now);
        Ok(())
    }

    /// Take a group's goals that arrived at `now` (s): four finite values, legs 1-4. The first
    /// goals start from the rover held where `estimate` has it.
    pub fn take_goals(
        &mut self,
        group: JointGroup,
        values: &[f64],
        controller: &Controller,
        estimate: Option<&Estimate>,
        now: f64,
    ) -> Result<(), String> {
        if values.len() != LEG_COUNT {
            return Err(format!(
                "{} takes {LEG_COUNT} values (legs 1-4), not {}",
                group.controller_name(),
                values.len()
            ));
        }
        if values.iter().any(|v| !v.is_finite()) {
            return Err(format!(
                "{} got a value that is not finite",
                group.controller_name()
            ));
        }
        let geometry = controller.geometry();
        let base = match (self.direct, estimate) {
            (Some(d), _) => d.commands,
            (None, Some(e)) => hold_commands(geometry, e),
            (None, None) => return Err("no estimate of the rover yet to hold from".into()),
        };
        let mut c = base;
        for (leg, &v) in values.iter().enumerate() {
            match group {
                JointGroup::Hips => {
                    let hip = &mut c.rotary[rotary_index(leg, ActuatorRole::Hip)];
                    hip.position = v;
                    hip.velocity = 0.0;
                }
                JointGroup::Thighs => {
                    c.linear[leg].stroke = geometry.thigh_triangle.stroke_from_angle(v);
                    c.linear[leg].speed = 0.0;
                }
                JointGroup::Steering => {
                    let steer = &mut c.rotary[rotary_index(leg, ActuatorRole::Steer)];
                    steer.position = v;
                    steer.velocity = 0.0;
                }
                JointGroup::Wheels => {
                    c.rotary[rotary_index(leg, ActuatorRole::Wheel)].velocity = v;
                }
            }
        }
        self.direct = Some(Direct {
            commands: controller.clamp(c),
            last: now,
        });
        self.hips = None;
        self.last_command = Some(now);
        Ok(())
    }

    /// When the last command of either kind came (s).
    pub fn last_command(&self) -> Option<f64> {
        self.last_command
    }

    /// What to do at `now` (s), the controller's estimate being `estimate`.
    pub fn decide(&mut self, now: f64, estimate: Option<&Estimate>) -> Option<Decision> {
        if let Some(d) = &self.direct {
            return Some(if now - d.last <= WATCHDOG {
                Decision::Direct(d.commands)
            } else {
                Decision::Silent
            });
        }
        // A zero twist (what a teleop node sends with no key down) holds too: the
        // teleoperation's levelling on the noisy estimate would otherwise steer and roll the
        // wheels by millimetres a second.
        let moving = |t: &Twist| t.linear.x != 0.0 || t.linear.y != 0.0 || t.angular.z != 0.0;
        let Some((twist, _)) = self
            .twist
            .filter(|(t, at)| now - at <= CMD_VEL_TIMEOUT && moving(t))
        else {
            self.hips = None;
            return Some(Decision::Hold);
        };
        let estimate = estimate?;
        // The hips stay where they were when this stretch of teleoperation began.
        let hips = *self
            .hips
            .get_or_insert_with(|| estimate.state.legs.map(|l| l.hip));
        // REP 103: the twist is in the body frame; the teleoperation takes I's x and y.
        let v = estimate.state.pose.rotation()
            * nalgebra::Vector3::new(twist.linear.x, twist.linear.y, 0.0);
        Some(Decision::Teleop(TeleopInput {
            velocity: [v.x, v.y],
            yaw_rate: twist.angular.z,
            hips: hips.map(|position| HipGoal {
                position,
                max_rate: 0.0,
            }),
            height: HeightMode::Keep,
            raised: None,
        }))
    }
}

#[cfg(test)]
mod tests {
    use mammoth_control::ControllerConfig;
    use mammoth_kinematics::{BodyPose, RoverGeometry, RoverState};
    use nalgebra::{Vector4, Vector6};

    use super::*;
    use crate::ros2::messages::Vector3;

    fn estimate(yaw: f64) -> Estimate {
        let pose = BodyPose::new(4.5, 4.0, 0.7, 0.0, 0.0, yaw);
        let state = RoverState::uniform(pose, 0.1, 0.75);
        Estimate {
            state,
            leg_rates: [Vector4::zeros(); LEG_COUNT],
            wheel_rates: [0.0; LEG_COUNT],
            body_rates: Vector6::zeros(),
            clearance: 0.7,
            thigh_forces: [0.0; LEG_COUNT],
            position_sigma: 0.05,
            yaw_sigma: 0.02,
            time: 0.0,
        }
    }

    fn controller() -> Controller {
        Controller::new(RoverGeometry::mammoth(), ControllerConfig::default())
    }

    fn forward(speed: f64) -> Twist {
        Twist {
            linear: Vector3 {
                x: speed,
                ..Vector3::default()
            },
            ..Twist::default()
        }
    }

    #[test]
    fn a_twist_in_the_body_frame_becomes_a_request_in_the_world_frame_until_it_lapses() {
        let e = estimate(90f64.to_radians());
        let mut a = CommandArbiter::default();
        assert_eq!(a.decide(0.0, Some(&e)), Some(Decision::Hold));
        a.take_twist(forward(0.1), 1.0).unwrap();
        let Some(Decision::Teleop(input)) = a.decide(1.2, Some(&e)) else {
            panic!("teleoperation expected");
        };
        // Facing +y, "forwards" is +y in I.
        assert!(input.velocity[0].abs() < 1e-12 && (input.velocity[1] - 0.1).abs() < 1e-12);
        assert!(input.hips.iter().all(|h| h.position == 0.1));
        assert_eq!(input.height, HeightMode::Keep);
        assert_eq!(
            a.decide(1.0 + CMD_VEL_TIMEOUT + 0.01, Some(&e)),
            Some(Decision::Hold)
        );
        a.take_twist(forward(0.0), 1.8).unwrap();
        assert_eq!(
            a.decide(1.8, Some(&e)),
            Some(Decision::Hold),
            "a zero twist holds"
        );
        assert!(a.take_twist(forward(f64::NAN), 2.0).is_err());
    }

    #[test]
    fn joint_goals_override_one_group_within_the_limits_then_fall_silent_after_the_watchdog() {
        let c = controller();
        let e = estimate(0.0);
        let mut a = CommandArbiter::default();
        a.take_goals(JointGroup::Hips, &[0.2, -0.2, 9.0, 0.0], &c, Some(&e), 1.0)
            .unwrap();
        let Some(Decision::Direct(cmd)) = a.decide(1.0, Some(&e)) else {
            panic!("joint goals expected");
        };
        let g = c.geometry();
        let hip = |leg| cmd.rotary[rotary_index(leg, ActuatorRole::Hip)].position;
        assert_eq!((hip(0), hip(1), hip(3)), (0.2, -0.2, 0.0));
        assert_eq!(hip(2), g.limits.hip_max, "clamped into the hip's range");
        // The other groups hold where the estimate has them: wheels stopped, thighs at their
        // strokes.
        for leg in 0..LEG_COUNT {
            assert_eq!(
                cmd.rotary[rotary_index(leg, ActuatorRole::Wheel)].velocity,
                0.0
            );
            let stroke = g.thigh_triangle.stroke_from_angle(0.75);
            assert!((cmd.linear[leg].stroke - stroke).abs() < 1e-12);
        }
        a.take_goals(JointGroup::Wheels, &[1.0; 4], &c, Some(&e), 1.1)
            .unwrap();
        let Some(Decision::Direct(cmd)) = a.decide(1.1 + WATCHDOG, Some(&e)) else {
            panic!("joint goals expected");
        };
        assert_eq!(hip(0), 0.2, "the hips' goal stays");
        assert_eq!(
            cmd.rotary[rotary_index(2, ActuatorRole::Wheel)].velocity,
            1.0
        );
        assert_eq!(
            a.decide(1.1 + WATCHDOG + 0.01, Some(&e)),
            Some(Decision::Silent)
        );
        // A twist hands the rover back to the controller.
        a.take_twist(forward(0.05), 2.0).unwrap();
        assert!(matches!(a.decide(2.0, Some(&e)), Some(Decision::Teleop(_))));
    }

    #[test]
    fn malformed_joint_goals_are_refused_and_change_nothing() {
        let c = controller();
        let e = estimate(0.0);
        let mut a = CommandArbiter::default();
        for bad in [&[0.1; 3][..], &[0.1; 5][..], &[0.1, f64::NAN, 0.1, 0.1][..]] {
            assert!(
                a.take_goals(JointGroup::Steering, bad, &c, Some(&e), 1.0)
                    .is_err()
            );
        }
        assert!(
            a.take_goals(JointGroup::Steering, &[0.0; 4], &c, None, 1.0)
                .is_err()
        );
        assert_eq!(a.decide(1.0, Some(&e)), Some(Decision::Hold));
        assert_eq!(a.last_command(), None);
    }
}
