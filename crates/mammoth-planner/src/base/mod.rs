//! The roles of a planning problem, as OMPL's `ompl::base` names them: the state space
//! (sampling, metric, interpolation), the state validity checker, the motion validator, the
//! objective, the problem definition and the termination condition.

pub mod motion;
pub mod motion_order;
pub mod objective;
pub mod problem;
pub mod space;
pub mod termination;
pub mod validity;
