//! The twin: the rover of `urdf/mammoth.urdf` as one rapier3d multibody on a
//! [`mammoth_world::World`], each of its 16 actuators driven by its model, powered by the 24 V
//! bus behind the E-STOP, and sampled by its sensors.
//!
//! - [`RoverBuild`]: the physical rover beyond the kinematic model (masses, solids, actuator
//!   limits); [`urdf_writer::urdf`] writes the URDF from it, [`RobotDescription`] reads one back.
//! - [`physics_world`] and [`rapier_rover`]: the rapier world and the URDF as a multibody in it.
//! - [`actuators`]: the DXL-Pro servos, the ballscrew thighs and the power bus.
//! - [`sensors`]: the IMU and the localisation ([`fiducial_localisation`]); [`depth_camera`]: the RGB-D camera on the mast.
//! - [`Twin`]: all of it stepped at 500 Hz from a [`StartState`].

pub mod actuators;
pub mod depth_camera;
mod digital_twin;
pub mod fiducial_localisation;
pub mod physics_world;
pub mod rapier_rover;
pub mod robot_description;
pub mod rover_build;
pub mod sensors;
mod start_state;
pub mod terramechanics;
pub mod touches;
pub mod urdf_writer;

pub use digital_twin::{THIGH_DAMPING, Twin, TwinError, WHEEL_ON_GROUND, default_gains};
pub use mammoth_control::actuators::{ActuatorId, ActuatorRole};
pub use robot_description::RobotDescription;
pub use rover_build::RoverBuild;
pub use start_state::StartState;
