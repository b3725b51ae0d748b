//! The controller in closed loop with a link, stepping in lockstep: each control cycle the link
//! brings the hardware up to the cycle's time, the controller decides, the link carries the
//! commands.

use mammoth_control::{Controller, Transport, TransportError};

/// A controller and its link.
pub struct ClosedLoop<T: Transport> {
    /// The link.
    pub link: T,
    /// The controller.
    pub controller: Controller,
    time: f64,
}

impl<T: Transport> ClosedLoop<T> {
    /// Start at time `start` (s).
    pub fn new(link: T, controller: Controller, start: f64) -> Self {
        Self {
            link,
            controller,
            time: start,
        }
    }

    /// The time of the last cycle (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Run control cycles until `end` (s) or until `observe` returns false after a cycle.
    pub fn run_until(
        &mut self,
        end: f64,
        mut observe: impl FnMut(&Controller, &T) -> bool,
    ) -> Result<(), TransportError> {
        let cycle = self.controller.config().cycle;
        while self.time + cycle <= end + 1e-9 {
            self.time += cycle;
            self.controller.cycle(self.time, &mut self.link)?;
            if !observe(&self.controller, &self.link) {
                break;
            }
        }
        Ok(())
    }
}
