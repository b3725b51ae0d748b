//! Where the rover starts: a body pose, hips, thighs (or solved for the terrain) and steering.

use mammoth_kinematics::{BodyPose, LEG_COUNT};

/// Where the rover starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StartState {
    /// Body pose (m, rad).
    pub pose: BodyPose,
    /// Hip angles (rad).
    pub hips: [f64; LEG_COUNT],
    /// Thigh angles (rad); `None` solves each so that its wheel touches the terrain.
    pub thighs: Option<[f64; LEG_COUNT]>,
    /// Steering angles (rad).
    pub steer: [f64; LEG_COUNT],
}

impl StartState {
    /// Table 7.1's start: (4.5, 4.0, 0.7) m, yaw 0, hips 0, thighs solved for the ground.
    pub fn table_7_1() -> Self {
        Self {
            pose: BodyPose::new(4.5, 4.0, 0.7, 0.0, 0.0, 0.0),
            hips: [0.0; LEG_COUNT],
            thighs: None,
            steer: [0.0; LEG_COUNT],
        }
    }
}
