//! The rover's configuration: body pose plus each leg's articulation vector gamma_i (sec. 4.1).

use nalgebra::Vector4;

use crate::{BodyPose, LEG_COUNT};

/// gamma_i = (q_H, q_U, q_S, delta) of one leg (rad); the lower thigh follows as q_Lo = -q_U.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LegJoints {
    /// q_H: hip angle.
    pub hip: f64,
    /// q_U: upper thigh angle.
    pub thigh: f64,
    /// q_S: steering (ankle) angle.
    pub steer: f64,
    /// delta: wheel-ground contact angle (0 puts the contact on the steering axis).
    pub contact_angle: f64,
}

impl LegJoints {
    /// A leg with the given hip and thigh angles, steering 0 and contact angle 0.
    pub fn new(hip: f64, thigh: f64) -> Self {
        Self {
            hip,
            thigh,
            ..Self::default()
        }
    }

    /// gamma_i as a vector (q_H, q_U, q_S, delta).
    pub fn to_vector(&self) -> Vector4<f64> {
        Vector4::new(self.hip, self.thigh, self.steer, self.contact_angle)
    }

    /// The leg from gamma_i = (q_H, q_U, q_S, delta).
    pub fn from_vector(g: &Vector4<f64>) -> Self {
        Self {
            hip: g[0],
            thigh: g[1],
            steer: g[2],
            contact_angle: g[3],
        }
    }
}

/// The whole configuration of the rover: body pose p and the four legs' gamma_i.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RoverState {
    /// p: body pose.
    pub pose: BodyPose,
    /// gamma_1..gamma_4, indexed 0..4.
    pub legs: [LegJoints; LEG_COUNT],
}

impl RoverState {
    /// A state with every leg at the same hip and thigh angle.
    pub fn uniform(pose: BodyPose, hip: f64, thigh: f64) -> Self {
        Self {
            pose,
            legs: [LegJoints::new(hip, thigh); LEG_COUNT],
        }
    }
}
