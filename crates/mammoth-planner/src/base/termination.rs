//! Planning time limits.

use std::time::{Duration, Instant};

/// When a query started and when it must stop.
#[derive(Clone, Copy, Debug)]
pub struct Deadline {
    start: Instant,
    limit: Option<Duration>,
}

impl Deadline {
    /// Starting now, with an optional limit in seconds.
    pub fn new(limit_s: Option<f64>) -> Self {
        Self {
            start: Instant::now(),
            limit: limit_s.map(Duration::from_secs_f64),
        }
    }

    /// Seconds since the start.
    pub fn elapsed_s(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    /// Whether the limit has passed.
    pub fn expired(&self) -> bool {
        self.limit.is_some_and(|l| self.start.elapsed() >= l)
    }
}
