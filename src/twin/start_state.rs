//! Where the rover starts: a body pose, hips, thighs (or solved for the terrain) and steering.

use mammoth_kinematics::{BodyPose, LEG_COUNT, RoverGeometry};
use mammoth_world::World;

use crate::twin::TwinError;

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

    /// The start's thigh angles (rad): as given, or each solved so its wheel touches `world`'s
    /// terrain; with the hips and thighs checked against `geometry`'s limits.
    pub fn thighs_on(
        &self,
        geometry: &RoverGeometry,
        world: &World,
    ) -> Result<[f64; LEG_COUNT], TwinError> {
        geometry.limits.check_hips(&self.hips)?;
        let thighs = match self.thighs {
            Some(t) => t,
            None => geometry
                .solve_thighs_on_terrain(&self.pose, self.hips, self.steer, |x, y| {
                    world.height_at(x, y)
                })?
                .map(|s| s.thigh),
        };
        geometry.limits.check_thighs(&thighs)?;
        Ok(thighs)
    }
}
