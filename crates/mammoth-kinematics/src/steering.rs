//! Steering and driving (sec. 4.3.2, eqs 4.21-4.23).

use nalgebra::{Vector3, Vector4, Vector6};

use crate::{LEG_COUNT, LegPoint, RoverFrames, RoverGeometry, RoverState, point_velocity};

/// A leg's steering angle and wheel rate for a desired motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SteerDrive {
    /// q_S (rad, in (-pi, pi]) by eq. (4.21); `None` when the steering frame does not move in its
    /// xy-plane, so any angle will do.
    pub steer: Option<f64>,
    /// q_A'-dot (rad/s), signed: positive rolls the wheel along +y_C.
    pub wheel_rate: f64,
}

impl RoverGeometry {
    /// S_i v_{S_i}^I of eq. (4.22): the steering frame's velocity expressed in S_i.
    pub fn steering_frame_velocity(
        &self,
        state: &RoverState,
        frames: &RoverFrames,
        leg: usize,
        body_rates: &Vector6<f64>,
        leg_rates: &Vector4<f64>,
    ) -> Vector3<f64> {
        let j = self.leg_jacobian(state, frames, leg, LegPoint::Steering);
        let v = point_velocity(&j, body_rates, leg_rates);
        frames.legs[leg].steering.rotation.transpose() * v.fixed_rows::<3>(0)
    }

    /// q_S of eq. (4.21): `-atan2(v_x, v_y)` of the steering frame's velocity in S_i, which turns
    /// the wheel's rolling direction onto that velocity; `None` below 1e-9 m/s.
    pub fn steering_angle(
        &self,
        state: &RoverState,
        frames: &RoverFrames,
        leg: usize,
        body_rates: &Vector6<f64>,
        leg_rates: &Vector4<f64>,
    ) -> Option<f64> {
        let v = self.steering_frame_velocity(state, frames, leg, body_rates, leg_rates);
        (v.x.hypot(v.y) > 1e-9).then(|| -v.x.atan2(v.y))
    }

    /// q_A'-dot of eq. (4.23), divided by the wheel radius L7 (FACTS.md errata) and signed: the
    /// contact velocity along y_C (the rolling direction) over L7, for the steering in `state`.
    pub fn wheel_rate(
        &self,
        state: &RoverState,
        frames: &RoverFrames,
        leg: usize,
        body_rates: &Vector6<f64>,
        leg_rates: &Vector4<f64>,
    ) -> f64 {
        let j = self.leg_jacobian(state, frames, leg, LegPoint::Contact);
        let v = point_velocity(&j, body_rates, leg_rates);
        let rolling = frames.legs[leg].contact.y_axis();
        rolling.dot(&v.fixed_rows::<3>(0)) / self.wheel_radius
    }

    /// Steering angles (4.21) and wheel rates (4.23) of all legs for body rates p-dot and leg
    /// rates gamma-dot; the wheel rates are those with each wheel steered as returned.
    pub fn steer_and_drive(
        &self,
        state: &RoverState,
        body_rates: &Vector6<f64>,
        leg_rates: &[Vector4<f64>; LEG_COUNT],
    ) -> [SteerDrive; LEG_COUNT] {
        let frames = self.forward_kinematics(state);
        let steer: [Option<f64>; LEG_COUNT] = std::array::from_fn(|leg| {
            self.steering_angle(state, &frames, leg, body_rates, &leg_rates[leg])
        });
        let mut steered = *state;
        for (joints, s) in steered.legs.iter_mut().zip(steer) {
            if let Some(s) = s {
                joints.steer = s;
            }
        }
        let frames = self.forward_kinematics(&steered);
        std::array::from_fn(|leg| SteerDrive {
            steer: steer[leg],
            wheel_rate: self.wheel_rate(&steered, &frames, leg, body_rates, &leg_rates[leg]),
        })
    }
}
