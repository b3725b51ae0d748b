//! Kinematic model of the MAMMOTH wheel-on-leg rover (W. Reid, PhD thesis 2018, ch. 4 and
//! app. A), shared by the twin, the planner and the on-board controller.
//!
//! - [`RoverGeometry`]: every constant of the model; its default is Table 4.1 with the masses of
//!   App. A.3, so another rover can be described by changing it.
//! - [`RoverState`]: body pose p ([`BodyPose`], XYZ Euler angles) and each leg's articulation
//!   gamma_i = (q_H, q_U, q_S, delta) ([`LegJoints`]); the lower thigh follows as q_Lo = -q_U.
//! - Forward kinematics ([`RoverGeometry::forward_kinematics`]) gives the inertial frames
//!   B, H, U, Lo, S, A, C of every leg ([`RoverFrames`]).
//! - Velocity kinematics by recursive kinematic propagation: [`RoverGeometry::leg_jacobian`]
//!   (6 x 10, columns [`JACOBIAN_COLUMNS`]), its split into P and Q ([`split_jacobian`]), the
//!   stacked model ([`StackedJacobian`]) and odometry ([`body_rates_from_contacts`], eq. 4.20).
//! - Steering and driving ([`RoverGeometry::steer_and_drive`], eqs 4.21-4.23) and the Euler-rate
//!   map ([`euler_rate_matrix`], A.8).
//! - Centre of mass ([`RoverGeometry::centre_of_mass`], A.9-A.15) and force-angle stability
//!   ([`RoverGeometry::stability`], eqs 4.8-4.12).
//! - The thigh: stroke and angle ([`ThighTriangle`], A.17-A.20) and the thigh solve on terrain
//!   ([`RoverGeometry::solve_thigh_on_terrain`], A.21-A.22).
//! - Mobility ([`RoverGeometry::mobility`], eqs 4.24-4.25).
//!
//! SI units and radians throughout; legs are indexed 0..4 (numbered 1..4 counter-clockwise from
//! front left in anything a person reads).
//!
//! ```
//! use mammoth_kinematics::{BodyPose, ContactSet, RoverGeometry, RoverState};
//!
//! let rover = RoverGeometry::default();
//! // Table 7.1's start: body 0.7 m up, hips at 0, thighs solved for flat ground.
//! let pose = BodyPose::new(4.5, 4.0, 0.7, 0.0, 0.0, 0.0);
//! let thighs = rover.solve_thighs_on_terrain(&pose, [0.0; 4], [0.0; 4], |_, _| 0.0)?;
//! let mut state = RoverState::uniform(pose, 0.0, thighs[0].thigh);
//! for (leg, solved) in state.legs.iter_mut().zip(&thighs) {
//!     leg.thigh = solved.thigh;
//! }
//! let eval = rover.evaluate(&state, ContactSet::ALL);
//! let beta = eval.stability.unwrap().beta.to_degrees();
//! assert!((beta - 52.8).abs() < 0.1);
//! # Ok::<(), mammoth_kinematics::KinematicsError>(())
//! ```

mod com;
mod contacts;
mod error;
mod evaluate;
mod forward;
mod frame;
mod geometry;
mod jacobian;
mod mobility;
mod odometry;
mod pose;
mod stability;
mod state;
mod steering;
mod terrain_solve;
mod thigh;

pub use com::LegMassPoints;
pub use contacts::ContactSet;
pub use error::{KinematicsError, Unreachable};
pub use evaluate::RoverEvaluation;
pub use forward::{LegFrames, RoverFrames};
pub use frame::{DhRow, Frame, skew, unskew};
pub use geometry::{JointLimits, LEG_COUNT, MassModel, OutOfLimits, RoverGeometry};
pub use jacobian::{
    ArticulationJacobian, JACOBIAN_COLUMNS, LegJacobian, LegPoint, StackedJacobian,
    contact_jacobians, point_velocity, split_jacobian,
};
pub use mobility::{MOBILITY_VARIABLES, Mobility};
pub use odometry::{ContactRows, body_rates_from_contacts};
pub use pose::{
    BodyPose, euler_rate_matrix, euler_rates_from_angular_velocity, rot_x, rot_y, rot_z,
};
pub use stability::{Stability, TipOverEdge, force_angle_holds, force_angle_stability};
pub use state::{LegJoints, RoverState};
pub use steering::SteerDrive;
pub use terrain_solve::{ThighSolution, ThighSweep};
pub use thigh::ThighTriangle;
