//! Plan following (thesis ch. 7): a plan from HBFMT* (or a file written by `mammoth plan`)
//! handed to the on-board path follower, executed in the twin with its legs lifted over
//! obstacles where the plan lifts them, and measured against the plan: contacts with obstacles
//! and the outcome of sec. 7.2, tip-over, mechanical work by sub-space (eq. 6.2 on the twin's
//! true trajectory), its RMSE and NRMSE against the plan over tau (eq. 7.1), electrical energy
//! per actuator and group (eq. 7.2, Fig. 7.6) and the traverse time of sec. 7.1.
//!
//! - [`PlanFile`]: the plan as a file; [`PlanRequest`]: planning before the traverse from a
//!   world's `[planning]` section.
//! - [`follow`]: from the plan to the follower's waypoints (lifts and set-downs as the planner
//!   modelled them), the plan's nominal time line and accumulated work.
//! - [`work`]: the twin's accumulated work and eq. 7.1.
//! - [`metrics`]: what a plan-following run reports.

pub mod follow;
pub mod metrics;
pub mod plan_file;
pub mod planning;
pub mod recovery;
pub mod work;

pub use metrics::{FollowMeter, GOAL_TRUTH_MARGIN, Outcome, PlanFollowingMetrics};
pub use plan_file::{CostSplit, PlanFile, PlanFileError, PlanWaypoint, path_matrix};
pub use planning::{FIXABLE, PlanRequest, PlanningError, fixed_dimension};
pub use recovery::{DEFAULT_MAX_REPLANS, Recovery, Replan};
