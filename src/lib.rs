//! The MAMMOTH digital twin: the rover of `urdf/mammoth.urdf` in a rapier3d world, driven by
//! models of its DXL-Pro servos and ballscrew linear actuators.
//!
//! - [`rover_build::RoverBuild`]: the physical rover (masses, solids, actuator limits) beyond the
//!   kinematic model; [`urdf_writer::urdf`] writes the URDF from it.
//! - [`robot_description::RobotDescription`]: a URDF read with urdf-rs and checked.

pub mod actuators;
pub mod robot_description;
pub mod rover_build;
pub mod urdf_writer;
