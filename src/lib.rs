//! The MAMMOTH digital twin: the rover of `urdf/mammoth.urdf` in a rapier3d world, driven by
//! models of its DXL-Pro servos and ballscrew linear actuators, and everything that runs the
//! on-board controller against it.
//!
//! - [`rover_build::RoverBuild`]: the physical rover (masses, solids, actuator limits) beyond the
//!   kinematic model; [`urdf_writer::urdf`] writes the URDF from it.
//! - [`robot_description::RobotDescription`]: a URDF read with urdf-rs and checked.
//! - [`twin::Twin`]: the URDF as one rapier3d multibody on a [`mammoth_world::World`], with the
//!   [`actuators`] and the E-STOP, stepped at 500 Hz.
//! - [`hardware_bus::HardwareBus`] and [`sensors`]: the embedded managers' bus timing and the
//!   IMU and localisation; [`inprocess_link::InProcessLink`] and [`hardware_server`] put them
//!   behind the controller's `Transport`, in-process or over UDP.
//! - [`scenario::Scenario`], [`runner::run`] and [`recording::Recorder`]: scenario files, the
//!   closed-loop run with its metrics and criteria, and rerun recordings.
//!
//! ```
//! use mammoth::runner::{RunOptions, run};
//! use mammoth::scenario::Scenario;
//!
//! let scenario = Scenario::from_toml(
//!     r#"
//!     name = "stand_briefly"
//!     duration_s = 2.0
//!     criteria = ["beta_min_deg > 50", "body_drift_m < 0.005"]
//!     [start]
//!     position = [4.5, 4.0]
//!     height_m = 0.7
//!     [task]
//!     kind = "hold"
//!     "#,
//!     "stand_briefly.toml",
//! )?;
//! let result = run(&scenario, &RunOptions::default(), &mut [])?;
//! assert!(result.pass, "{:?}", result.criteria);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod actuators;
pub mod closed_loop;
pub mod faults;
pub mod hardware_bus;
pub mod hardware_server;
pub mod inprocess_link;
pub mod lossy_channel;
pub mod output_file;
pub mod physics_world;
pub mod rapier_rover;
pub mod recording;
pub mod robot_description;
pub mod rover_build;
pub mod runner;
pub mod scenario;
pub mod sensors;
pub mod setup;
pub mod twin;
pub mod urdf_writer;

/// The Mars Lab world file, embedded so that the binary runs from anywhere.
pub const DEFAULT_WORLD_TOML: &str = include_str!("../worlds/mars_lab.toml");

/// The rover's URDF, embedded likewise.
pub const DEFAULT_URDF: &str = include_str!("../urdf/mammoth.urdf");

/// The embedded Mars Lab.
pub fn default_world() -> mammoth_world::World {
    mammoth_world::World::from_toml(DEFAULT_WORLD_TOML, "worlds/mars_lab.toml")
        .expect("the embedded Mars Lab is checked by the tests")
}

/// The embedded URDF.
pub fn default_robot() -> robot_description::RobotDescription {
    robot_description::RobotDescription::from_str(DEFAULT_URDF, "urdf/mammoth.urdf")
        .expect("the embedded URDF is checked by the tests")
}
