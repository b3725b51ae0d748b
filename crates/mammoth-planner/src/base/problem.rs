//! The problem definition (sec. 6.1.1): the space, the start and goal, and optionally the
//! sub-space of a hierarchy (sec. 6.2); with the validity checkers and the objective, what a
//! planner needs to know about a planning problem.

use crate::{Metric, MotionValidator, Objective, StateSpace, StateValidityChecker};

/// Work counters every planner reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// State validity checks (collision and stability), including those along edges.
    pub collision_checks: u64,
    /// Nearest-neighbour queries.
    pub nearest_queries: u64,
    /// Candidate samples drawn, valid or not.
    pub sample_attempts: u64,
}

impl std::ops::AddAssign for Counters {
    fn add_assign(&mut self, o: Self) {
        self.collision_checks += o.collision_checks;
        self.nearest_queries += o.nearest_queries;
        self.sample_attempts += o.sample_attempts;
    }
}

/// A planning problem as OMPL's roles divide it: the [`ProblemDefinition`] part here (the
/// space, the start and the goal, and HBFMT*'s extras), a [`StateValidityChecker`], a
/// [`MotionValidator`] and an [`Objective`]. [`crate::RoverProblem`] (MAMMOTH's 8-DOF problem)
/// and [`crate::BoxProblem`] (a point among boxes) are its two implementations.
///
/// A state is a slice of [`Problem::state_len`] values: the [`StateSpace`]'s `dim()` sampled
/// values first, then any values derived from them (the rover's thigh angles and raised leg).
///
/// [`ProblemDefinition`]: Problem
pub trait Problem: StateValidityChecker + MotionValidator + Objective + Sync {
    /// The sampled space and its metric. The metric must be a lower bound of
    /// [`Objective::cost`] (planners use it for neighbourhoods and as an admissible heuristic).
    fn space(&self) -> &StateSpace;

    /// Length of a full state.
    fn state_len(&self) -> usize {
        self.space().dim()
    }

    /// The initial state, complete.
    fn start(&self) -> &[f64];

    /// The goal state, complete.
    fn goal(&self) -> &[f64];

    /// The metric in which singeing measures its radius r_singe (sec. 6.2). Euclidean over all
    /// dimensions unless the problem says otherwise.
    fn singe_metric(&self) -> Metric {
        Metric::euclidean(self.space().dim())
    }

    /// The sub-space searched first by HBFMT*, if the problem has one.
    fn hierarchy(&self) -> Option<Hierarchy<'_>> {
        None
    }
}

/// A sub-space X# embedded in a problem's space: the sub-problem and, for each of its
/// dimensions, the full-space dimension it is.
pub struct Hierarchy<'a> {
    /// The sub-problem (its own validity check, e.g. the body without legs, Fig. 6.1a).
    pub sub: &'a dyn Problem,
    /// `embedding[j]` is the full-space dimension of sub-space dimension j.
    pub embedding: Vec<usize>,
}
