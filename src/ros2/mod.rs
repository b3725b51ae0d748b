//! The twin as a ROS 2 robot (`mammoth serve --ros2`, the `ros2` feature): a pure-Rust DDS node
//! (ros2-client on RustDDS, no ROS installation) that publishes the twin's clock, joint states,
//! transforms, odometry, IMU, depth cloud and power, and takes `/cmd_vel` through the on-board
//! controller's teleoperation or joint goals in ros2_control's forward-command layout.
//! docs/ros2.md is the reference.
//!
//! - [`messages`]: the standard message types, as serde structs in their `.msg` field order.
//! - [`robot_messages`]: those messages built from the twin and the controller.
//! - [`commands`]: who commands the rover, the twist or the joint goals, under which timeouts.
//! - [`face`]: the node and its loop.

pub mod commands;
pub mod face;
pub mod messages;
pub mod robot_messages;

pub use face::{Ros2Options, Ros2Report, serve};
