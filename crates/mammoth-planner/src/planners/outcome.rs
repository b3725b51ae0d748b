//! What every planner reports.

use crate::Counters;

/// The result of one planning query.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanOutcome {
    /// Whether a path was found.
    pub success: bool,
    /// The path's complete states, start to goal (empty on failure).
    pub path: Vec<Vec<f64>>,
    /// Its cost c(pi) (eq. 6.3); infinite on failure.
    pub cost: f64,
    /// Wall time of the query (s).
    pub time_s: f64,
    /// Valid samples drawn (both levels for HBFMT*; tree vertices plus samples for the
    /// incremental planners).
    pub samples: usize,
    /// Work done.
    pub counters: Counters,
    /// Sub-space paths found by HBFMT*'s first level (|Pi#|); 0 for other planners.
    pub subspace_paths: usize,
    /// Best cost over time for the anytime planners: (time s, cost).
    pub cost_history: Vec<(f64, f64)>,
}

impl PlanOutcome {
    /// A failure after `time_s`.
    pub fn failure(time_s: f64, samples: usize, counters: Counters) -> Self {
        Self {
            success: false,
            path: Vec::new(),
            cost: f64::INFINITY,
            time_s,
            samples,
            counters,
            subspace_paths: 0,
            cost_history: Vec::new(),
        }
    }
}
