//! The twin in closed loop: scenarios, the twin's acceptance, mobility modes, suspension, mapping,
//! the camera, plan following, faults, the URDF and the loaders under fuzzing.
//!
//! One of three test binaries (each links the whole twin), with a module per area.

#[path = "../common/mod.rs"]
mod common;

mod file_fuzz;
mod imperfect_rover;
mod mobility_modes;
mod plan_following;
mod rgbd_camera;
mod scenario_faults;
mod scenarios;
mod suspension_crossing;
mod terrain_mapping;
mod twin_acceptance;
mod urdf_model;
mod wheel_soil;
