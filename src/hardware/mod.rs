//! The stand-in hardware around the twin: the rover's embedded managers on their bus schedule
//! (sec. 3.3.1), the controller's links to them (in this process, or `mammoth serve` over UDP),
//! a channel that loses, delays and silences packets, and a scenario's timed faults.
//!
//! - [`HardwareBus`]: the DXL-Pro manager, the linear-actuator manager, the sensor streams and
//!   the watchdog, stepping the twin.
//! - [`InProcessLink`]: a `Transport` to the bus in this process, in lockstep.
//! - [`HardwareServer`]: the bus answering docs/protocol.md on three UDP ports (`mammoth serve`).
//! - [`lossy_channel`] and [`faults`]: what a scenario does to the link and the hardware.

pub mod bus;
pub mod faults;
pub mod inprocess_link;
pub mod kinematic_rover;
pub mod lossy_channel;
pub mod server;

pub use bus::HardwareBus;
pub use faults::FaultSchedule;
pub use inprocess_link::InProcessLink;
pub use server::{HardwareServer, ServeReport};
