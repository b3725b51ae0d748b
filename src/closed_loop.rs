//! The controller in closed loop with hardware that runs on its own clock.

use mammoth_control::{Controller, Transport, TransportError};

/// The controller against hardware that runs on its own clock (`mammoth serve`, or the rover),
/// cycling in real time. The controller's time follows the hardware's: the newest sensor stamp,
/// advanced by the wall time since it arrived times `speed` (the server's real-time factor), so
/// that a silent link still lets time run on and the timeout fire.
pub struct RealTimeLoop<T: Transport> {
    /// The link.
    pub link: T,
    /// The controller.
    pub controller: Controller,
    speed: f64,
    clock: Option<(f64, std::time::Instant)>,
    now: f64,
}

impl<T: Transport> RealTimeLoop<T> {
    /// A loop for hardware running at `speed` times real time.
    pub fn new(link: T, controller: Controller, speed: f64) -> Self {
        Self {
            link,
            controller,
            speed,
            clock: None,
            now: f64::NEG_INFINITY,
        }
    }

    /// The controller's time of the last cycle (s, the hardware's clock).
    pub fn time(&self) -> f64 {
        self.now
    }

    /// Cycle until the hardware's time passes `end` (s), `wall_limit` of wall time passes, or
    /// `observe` (given the controller, the link and the frame decided on) returns false.
    /// `prepare` is given the controller and the cycle's time before it decides (to set its
    /// task, say).
    pub fn run_until(
        &mut self,
        end: f64,
        wall_limit: std::time::Duration,
        mut prepare: impl FnMut(&mut Controller, f64),
        mut observe: impl FnMut(&Controller, &T, &mammoth_control::SensorFrame) -> bool,
    ) -> Result<(), TransportError> {
        let period =
            std::time::Duration::from_secs_f64(self.controller.config().cycle / self.speed);
        let started = std::time::Instant::now();
        let mut next = started;
        while started.elapsed() < wall_limit {
            next += period;
            if let Some(wait) = next.checked_duration_since(std::time::Instant::now()) {
                std::thread::sleep(wait);
            }
            let frame = self.link.receive(self.now.max(0.0))?;
            let newest = frame.newest();
            if newest.is_finite() && self.clock.is_none_or(|(t, _)| newest > t) {
                self.clock = Some((newest, std::time::Instant::now()));
            }
            let Some((stamp, at)) = self.clock else {
                continue; // nothing heard yet
            };
            let now = stamp + at.elapsed().as_secs_f64() * self.speed;
            self.now = now.max(self.now);
            prepare(&mut self.controller, self.now);
            if let Some(c) = self.controller.step(self.now, &frame) {
                self.link.send(self.now, &c)?;
            }
            if self.now >= end || !observe(&self.controller, &self.link, &frame) {
                break;
            }
        }
        Ok(())
    }
}
