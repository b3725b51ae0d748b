//! One full evaluation of the rover model: what a controller or planner needs per state.

use nalgebra::Vector3;

use crate::{
    ContactSet, LEG_COUNT, LegJacobian, RoverFrames, RoverGeometry, RoverState, Stability,
    contact_jacobians,
};

/// Frames, contact Jacobians, centre of mass and stability of one state.
#[derive(Clone, Debug, PartialEq)]
pub struct RoverEvaluation {
    /// Every frame of every leg, in I.
    pub frames: RoverFrames,
    /// J_{C_i}^I of each leg.
    pub contact_jacobians: [LegJacobian; LEG_COUNT],
    /// r_CoM^I (A.15).
    pub centre_of_mass: Vector3<f64>,
    /// beta and eta for the legs in contact; `None` with fewer than two.
    pub stability: Option<Stability>,
}

impl RoverGeometry {
    /// Evaluate the whole model at `state` with the legs in `contacts` on the ground.
    pub fn evaluate(&self, state: &RoverState, contacts: ContactSet) -> RoverEvaluation {
        let frames = self.forward_kinematics(state);
        let contact_jacobians = contact_jacobians(self, state, &frames);
        let centre_of_mass = self.centre_of_mass(&frames);
        let stability = self
            .stability_with_com(&frames, contacts, &centre_of_mass)
            .ok();
        RoverEvaluation {
            frames,
            contact_jacobians,
            centre_of_mass,
            stability,
        }
    }
}
