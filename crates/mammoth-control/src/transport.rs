//! The boundary between the controller and the hardware: the twin in the same process, the twin
//! as a separate process over UDP, or the real rover. The controller only ever sees this trait,
//! and time is handed to it, never read from a clock.

use crate::link_stats::LinkStats;
use crate::messages::{ActuatorCommands, SensorFrame};

/// A failure of the link itself (not of a packet: bad packets are counted and dropped).
#[derive(Debug, thiserror::Error)]
pub enum TransportError {
    /// The operating system refused the socket operation.
    #[error("link I/O: {0}")]
    Io(#[from] std::io::Error),
    /// The hardware side is gone (the simulated rover was dropped, the process ended).
    #[error("link closed: {0}")]
    Closed(String),
}

/// How the controller reaches "hardware".
pub trait Transport {
    /// Everything received by time `now` (s), folded into the latest sensor frame.
    fn receive(&mut self, now: f64) -> Result<SensorFrame, TransportError>;

    /// Send one cycle's commands at time `now` (s).
    fn send(&mut self, now: f64, commands: &ActuatorCommands) -> Result<(), TransportError>;

    /// The link's counters.
    fn stats(&self) -> LinkStats;
}
