//! The controller over real links: UDP hardware-in-the-loop against `mammoth serve`, the HIL
//! sessions' rules, and the ROS 2 face against Cyclone DDS.
//!
//! One of three test binaries (each links the whole twin), with a module per area.

#[path = "../common/mod.rs"]
mod common;

mod hardware_in_the_loop;
mod hil_sessions;
mod ros2_face;
