//! Recovery, off by default (`replan_on_stop`): when the follower stops (no progress, the
//! stability floor, a silent stream), plan again to the same goal from where the controller's
//! estimate has the rover, with the obstacles as mapped (the world's, inflated as for the first
//! plan), and follow the new plan. Where the estimate's pose is not a valid start (a wheel
//! against a box is inside its inflated footprint) the new plan starts from the last state of
//! the old one that the follower had passed, and the follower backs onto it first. The
//! simulated clock waits while the planner runs, as the rover stood while its planner ran.

use std::sync::Arc;

use mammoth_control::estimator::Estimate;
use mammoth_control::path_follower::Waypoint as FollowerWaypoint;
use mammoth_kinematics::RoverGeometry;
use mammoth_world::{PlanningPose, World};
use serde::Serialize;

use super::follow::RateLimits;
use super::metrics::PreparedPlan;
use super::planning::{PlanRequest, PlanningError};

/// The most replans a run makes unless its scenario says otherwise (assumed: three stops is a
/// traverse an operator would abandon).
pub const DEFAULT_MAX_REPLANS: u32 = 3;

/// One replan: when, from where, and what came of it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Replan {
    /// When the follower stopped (s).
    pub at_s: f64,
    /// Why it stopped.
    pub because: String,
    /// Where the estimate had the body (x, y, m).
    pub from: [f64; 2],
    /// Whether the new plan starts at the estimate (`true`) or at the last passed state.
    pub from_estimate: bool,
    /// The new plan's cost (kJ), if one was found.
    pub cost_kj: Option<f64>,
    /// Why none was found.
    pub failed: Option<String>,
    /// Wall time the planner took (s).
    pub planning_s: f64,
}

/// The replanner of a run.
pub struct Recovery {
    request: PlanRequest,
    world: Arc<World>,
    geometry: RoverGeometry,
    limits: RateLimits,
    max_replans: u32,
    /// The replans made so far.
    pub replans: Vec<Replan>,
}

impl Recovery {
    /// A replanner with `request`'s planner and settings in `world`, at most `max_replans`
    /// times; each replan draws its samples from the next seed.
    pub fn new(
        request: PlanRequest,
        world: Arc<World>,
        geometry: RoverGeometry,
        limits: RateLimits,
        max_replans: u32,
    ) -> Self {
        Self {
            request,
            world,
            geometry,
            limits,
            max_replans,
            replans: Vec::new(),
        }
    }

    /// Whether another replan may be made: fewer than the most made, and none failed.
    pub fn can_replan(&self) -> bool {
        (self.replans.len() as u32) < self.max_replans
            && self.replans.iter().all(|r| r.failed.is_none())
    }

    /// Plan again at time `t` from `estimate` (or, where that is no valid start, from
    /// `passed`, the last state of the current plan the follower had passed); the follower's
    /// new path, or `None` (recorded) if no plan was found.
    pub fn replan(
        &mut self,
        t: f64,
        because: &str,
        estimate: &Estimate,
        passed: &mammoth_planner::Waypoint,
    ) -> Option<(Arc<PreparedPlan>, Vec<FollowerWaypoint>)> {
        let clock = std::time::Instant::now();
        let pose = estimate.state.pose;
        let here = PlanningPose {
            position: [pose.position.x, pose.position.y, pose.position.z],
            yaw: pose.yaw,
            hips: estimate.state.legs.map(|l| l.hip),
        };
        let back = PlanningPose {
            position: passed.position,
            yaw: passed.yaw,
            hips: passed.hips,
        };
        let mut request = self.request.clone();
        request.seed = request.seed.wrapping_add(1 + self.replans.len() as u64);
        let mut from_estimate = true;
        let mut planned = request.plan_from(&self.world, &here);
        if let Err(PlanningError::Problem(_)) = planned {
            from_estimate = false;
            planned = request.plan_from(&self.world, &back);
        }
        let mut record = Replan {
            at_s: t,
            because: because.to_string(),
            from: [pose.position.x, pose.position.y],
            from_estimate,
            cost_kj: None,
            failed: None,
            planning_s: 0.0,
        };
        let out = match planned {
            Ok(plan) => {
                record.cost_kj = plan.cost_kj;
                let prepared = Arc::new(PreparedPlan::new(plan, &self.geometry, &self.limits));
                let waypoints = prepared.steps.iter().map(|s| s.waypoint).collect();
                Some((prepared, waypoints))
            }
            Err(e) => {
                record.failed = Some(e.to_string());
                None
            }
        };
        record.planning_s = clock.elapsed().as_secs_f64();
        self.replans.push(record);
        out
    }
}
