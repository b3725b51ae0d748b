//! Sampling-based motion planning for the MAMMOTH rover (thesis ch. 6 and sec. 7.1), laid out
//! as OMPL's roles are:
//!
//! - `base`: the [`StateSpace`] (dimensions with bounds, linear or SO(2), equality constraints
//!   [`StateSpace::fix`], sampling, interpolation and the problem's [`Metric`]); the
//!   [`StateValidityChecker`], [`MotionValidator`] and [`Objective`] (the arc cost) of a
//!   problem; the [`Problem`] definition that joins them (start, goal, an optional sub-space
//!   [`Hierarchy`]); and the termination condition, a [`Deadline`].
//! - `problems`: two implementations of them. [`RoverProblem`] is MAMMOTH's 8-DOF problem of
//!   sec. 6.4 (thigh solve, collisions with parry3d, force-angle stability, collision-based
//!   feedback sampling, the work cost of eq. 6.2); [`BoxProblem`] is a point in an
//!   n-dimensional box among box obstacles, read from a [`BoxProblemFile`] (the abstract
//!   problems OMPL's planners solve beside ours, benches/peers/).
//! - `planners`, each seeded and deterministic for its seed: [`fmt_star`] (Alg. 1),
//!   [`bfmt_star`] (Algs 2-4, [`Termination`]), [`hbfmt_star`] (Alg. 5 with Algs 6-9), and the
//!   baselines [`rrt_star`] / Informed RRT* and [`bit_star`]. Every planner keeps to its time
//!   limit. [`plan`] runs any of them by [`PlannerKind`]. Each returns a [`PlanOutcome`]:
//!   success, path, cost, time, samples and [`Counters`] (collision checks, nearest-neighbour
//!   queries).
//! - `samplers`: SampleFree with HBFMT*'s tunnel bias ([`sample_free`], [`TunnelBias`]) and the
//!   [`informed`] sets; `datastructures`: the [`KdTree`] nearest-neighbour index, pruning with
//!   the problem's metric.
//!
//! ```
//! use mammoth_planner::{AxisBox, BoxProblem, PlannerConfig, PlannerKind, plan};
//!
//! // A 10 m x 10 m plane with a wall in the middle and a gap above it.
//! let wall = AxisBox::rectangle([4.5, 0.0], [5.5, 7.0]);
//! let problem = BoxProblem::plane([10.0, 10.0], vec![wall], [1.0, 1.0], [9.0, 1.0]);
//! let config = PlannerConfig { samples: 2000, seed: 7, ..PlannerConfig::default() };
//! let outcome = plan(&problem, PlannerKind::Bfmt, &config);
//! assert!(outcome.success);
//! // Over the wall's top corners: at least 2 x sqrt(3.5^2 + 6^2) + 1.
//! assert!(outcome.cost > 2.0 * (3.5f64.hypot(6.0)) + 1.0 - 1e-9);
//! ```

pub mod base;
mod datastructures;
mod planners;
mod problems;
mod samplers;

pub use base::motion::MotionValidator;
pub use base::objective::Objective;
pub use base::problem::{Counters, Hierarchy, Problem};
pub use base::space::{Dimension, Metric, MetricGroup, SpaceError, StateSpace, Topology, wrap_pi};
pub use base::termination::Deadline;
pub use base::validity::StateValidityChecker;
pub use datastructures::nearest::KdTree;
pub use planners::bfmt::{Singe, Termination, bfmt_star};
pub use planners::bitstar::bit_star;
pub use planners::dispatch::{PlannerConfig, PlannerKind, plan};
pub use planners::fmt::fmt_star;
pub use planners::fmt_tree::{FmtTree, Meeting, Status};
pub use planners::hbfmt::{HbfmtParams, hbfmt_star};
pub use planners::outcome::PlanOutcome;
pub use planners::roadmap::{Neighbourhood, Roadmap, k_fmt, k_rrt};
pub use planners::rrtstar::rrt_star;
pub use problems::boxes::{
    AxisBox, BOX_PROBLEM_FORMAT, BoxProblem, BoxProblemError, BoxProblemFile, ObstacleBox,
    cluttered_hypercube, maze,
};
pub use problems::rover::{
    BodySubspace, PartReach, RoverOptions, RoverProblem, RoverProblemError, SubspaceCost, Waypoint,
};
pub use samplers::informed;
pub use samplers::sampling::{TunnelBias, sample_free};

/// The planners' random number generator, seeded.
pub fn rng(seed: u64) -> rand_chacha::ChaCha8Rng {
    use rand::SeedableRng;
    rand_chacha::ChaCha8Rng::seed_from_u64(seed)
}
