//! The MAMMOTH rover's on-board controller (thesis sec. 3.3), and the boundary that lets the very
//! same code drive the twin or the real hardware.
//!
//! - [`actuators`]: the one table of the 16 actuators (names, roles, rotary slots) that the
//!   protocol, the controller and the twin share.
//! - [`messages`]: the [`SensorFrame`] read from the hardware and the [`ActuatorCommands`]
//!   written to it.
//! - [`Transport`]: how the controller reaches hardware; [`UdpLink`] speaks the wire protocol of
//!   docs/protocol.md ([`protocol`]: epochs, sequence numbers, the bus schedule), with
//!   [`assembler`] folding what arrives into frames; the twin's in-process link lives in the root
//!   package.
//! - [`Controller`]: the state [`estimator`] (odometry, eq. 4.20, fused with localisation), the
//!   embedded kinematics for teleoperation ([`teleop`], eqs 4.21-4.23), the [`path_follower`] of
//!   sec. 3.3.2, the [`mobility_modes`] of sec. 4.4 (rowing, inchworming), the actively
//!   articulated [`suspension`] of sec. 4.5 on the terrain map of `mammoth-perception` (built
//!   from the RGB-D clouds as they come), and the safety layer
//!   (joint limits, stability floor, and a silence limit per sensor stream, [`StreamTimeouts`]).
//! - [`validation_trials`]: the five trials of sec. 5.1 as manoeuvres.
//!
//! Time is always passed in; nothing here reads a clock, so the same code runs in lockstep with
//! the twin, faster than real time, or on the rover. It depends on the kinematic model only: no
//! physics engine, no viewer (a test checks the dependency tree).
//!
//! ```
//! use mammoth_control::{Controller, ControllerConfig, SensorFrame};
//! use mammoth_kinematics::RoverGeometry;
//!
//! let mut controller = Controller::new(RoverGeometry::default(), ControllerConfig::default());
//! // Nothing has been received yet: nothing is commanded.
//! assert!(controller.step(0.0, &SensorFrame::default()).is_none());
//! ```

pub mod actuators;
pub mod assembler;
pub mod controller;
pub mod estimator;
pub mod link_stats;
pub mod load_contact;
pub mod messages;
pub mod mobility_modes;
pub mod path_follower;
pub mod protocol;
pub mod suspension;
pub mod teleop;
pub mod transport;
pub mod udp_link;
pub mod validation_trials;

pub use controller::{
    Controller, ControllerConfig, ControllerStatus, Overlay, StopReason, Stream, StreamTimeouts,
    Task, Wave,
};
pub use link_stats::LinkStats;
pub use messages::{ActuatorCommands, SensorFrame};
pub use transport::{Transport, TransportError};
pub use udp_link::UdpLink;

/// The DXL-Pro's no-load output speed, 33.1 rev/min (datasheet; the thesis gives only the wheels'
/// 22.1 RPM operating point), rad/s.
pub const DXL_NO_LOAD_SPEED: f64 = 33.1 * std::f64::consts::TAU / 60.0;

/// The ceiling-fiducial localisation's accuracy per axis (m): the thesis's +-10 cm as 2 sigma.
pub const LOCALISATION_SIGMA: f64 = 0.05;

/// A typical yaw uncertainty of a fiducial fix (rad): 1 deg, what a fix with the usual dozen
/// markers in view reports (docs/localisation.md).
pub const LOCALISATION_YAW_SIGMA: f64 = 1.0 * std::f64::consts::PI / 180.0;

/// The thigh ballscrew's maximum speed (sec. 3.2.3), m/s.
pub const BALLSCREW_MAX_SPEED: f64 = 0.0112;

/// The linear manager's stop band (m of stroke): its position loop does not drive errors below
/// this, so a screw sent to a goal stops up to this far from it (assumed: three of the 10-bit
/// potentiometer's 0.11 mm steps, so the loop does not dither on the reading's noise).
pub const THIGH_STOP_BAND: f64 = 3.0e-4;
