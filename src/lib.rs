//! The MAMMOTH digital twin: the rover of `urdf/mammoth.urdf` in a rapier3d world, driven by
//! models of its DXL-Pro servos and ballscrew linear actuators, and everything that runs the
//! on-board controller (`mammoth-control`) against it.
//!
//! - [`twin`]: the physical rover ([`twin::RoverBuild`], the URDF), the rapier world, the
//!   actuator and sensor models, and [`twin::Twin`], stepped at 500 Hz.
//! - [`hardware`]: the embedded managers on their bus schedule around the twin, the in-process
//!   link, `mammoth serve` on UDP, the lossy channel and the timed faults.
//! - [`scenario`]: scenario files, the one closed-loop run over any link with its metrics and
//!   criteria.
//! - `recording`: rerun recordings of a run, with their default viewer layout (the `rerun`
//!   feature, on by default; `--no-default-features` builds everything else without it).
//! - `ros2`: the twin as a ROS 2 node, `mammoth serve --ros2` (the `ros2` feature, on by
//!   default).
//!
//! ```
//! use mammoth::scenario::{RunOptions, run};
//! use mammoth::scenario::Scenario;
//!
//! let scenario = Scenario::from_toml(
//!     r#"
//!     name = "stand_briefly"
//!     duration_s = 2.0
//!     criteria = ["beta_min_deg > 50", "body_drift_xy_m < 0.005"]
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

pub mod hardware;
pub mod output_file;
pub mod plan_following;
#[cfg(feature = "rerun")]
pub mod recording;
#[cfg(feature = "ros2")]
pub mod ros2;
pub mod scenario;
pub mod sweep;
pub mod twin;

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
pub fn default_robot() -> twin::RobotDescription {
    twin::RobotDescription::from_str(DEFAULT_URDF, "urdf/mammoth.urdf")
        .expect("the embedded URDF is checked by the tests")
}
