//! What a planner needs to know about a planning problem (sec. 6.1.1): the space, the start
//! and goal, validity of states and motions, the arc cost, and optionally the sub-space of a
//! hierarchy (sec. 6.2).

use crate::motion_order::coarse_to_fine;
use crate::{Metric, StateSpace};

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

/// A planning problem (X_free, x_init, x_goal) with an arc cost.
///
/// A state is a slice of [`Problem::state_len`] values: the [`StateSpace`]'s `dim()` sampled
/// values first, then any values derived from them (the rover's thigh angles and raised leg).
pub trait Problem: Sync {
    /// The sampled space and its metric. The metric must be a lower bound of [`Problem::cost`]
    /// (planners use it for neighbourhoods and as an admissible heuristic).
    fn space(&self) -> &StateSpace;

    /// Length of a full state.
    fn state_len(&self) -> usize {
        self.space().dim()
    }

    /// The initial state, complete.
    fn start(&self) -> &[f64];

    /// The goal state, complete.
    fn goal(&self) -> &[f64];

    /// Make `x` (sampled values set, `state_len()` long) a valid complete state in place: derive
    /// the other values and check collisions and constraints (with any feedback the problem
    /// applies, Alg. 9). False if no valid state follows from these sampled values.
    fn complete(&self, x: &mut [f64], counters: &mut Counters) -> bool;

    /// Arc cost J(a, b) of the straight motion between two complete states.
    fn cost(&self, a: &[f64], b: &[f64]) -> f64;

    /// `cost(a, b)` into `out[j]` for each `b`, state `nodes[j]` of the flat `states`
    /// (`state_len()` values each): one call for a whole neighbourhood, which a problem may
    /// answer with a loop that inlines its cost. The same values as `cost`, to the bit.
    fn costs_to(&self, a: &[f64], states: &[f64], nodes: &[u32], out: &mut [f64]) {
        let stride = self.state_len();
        for (o, &b) in out.iter_mut().zip(nodes) {
            let b = b as usize * stride;
            *o = self.cost(a, &states[b..b + stride]);
        }
    }

    /// Whether the straight motion from `a` to `b` (both complete and valid) is valid, checked
    /// at the problem's resolution.
    fn motion_valid(&self, a: &[f64], b: &[f64], counters: &mut Counters) -> bool;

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

/// Whether the interior points of the straight motion from `a` to `b` (`length` long, checked
/// every `resolution` at most, coarse to fine) all satisfy `free`; each point counts as a
/// collision check.
pub(crate) fn straight_line_free(
    space: &StateSpace,
    a: &[f64],
    b: &[f64],
    length: f64,
    resolution: f64,
    counters: &mut Counters,
    mut free: impl FnMut(&[f64]) -> bool,
) -> bool {
    let steps = (length / resolution).ceil().max(1.0) as usize;
    let mut p = vec![0.0; space.dim()];
    coarse_to_fine(steps).all(|s| {
        space.interpolate(a, b, s as f64 / steps as f64, &mut p);
        counters.collision_checks += 1;
        free(&p)
    })
}
