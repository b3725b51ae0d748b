//! What a plan-following run reports, and the meter that gathers it cycle by cycle.

use std::collections::BTreeMap;
use std::sync::Arc;

use mammoth_control::Task;
use mammoth_kinematics::{LEG_COUNT, RoverState};
use mammoth_planner::SubspaceCost;
use serde::Serialize;

use super::follow::{RateLimits, Step, accumulated_work, follower_path, nominal_times};
use super::plan_file::PlanFile;
use super::recovery::Replan;
use super::work::{WorkMeter, rmse};
use crate::scenario::CycleView;
use crate::twin::touches::{Touch, TouchKind};
use crate::twin::{ActuatorId, ActuatorRole};

/// A plan made ready for the follower: the plan, the follower's steps, their nominal times and
/// the plan's accumulated work at each.
#[derive(Clone, Debug, PartialEq)]
pub struct PreparedPlan {
    /// The plan.
    pub plan: PlanFile,
    /// The follower's steps (lifts and set-downs inserted).
    pub steps: Vec<Step>,
    /// The nominal time of each step (s).
    pub times: Vec<f64>,
    /// The plan's accumulated work by sub-space at each step (kJ).
    pub work: Vec<[f64; 11]>,
}

impl PreparedPlan {
    /// Prepare `plan` for a rover of `geometry` followed within `limits`.
    pub fn new(
        plan: PlanFile,
        geometry: &mammoth_kinematics::RoverGeometry,
        limits: &RateLimits,
    ) -> Self {
        let steps = follower_path(geometry, &plan.waypoints());
        let times = nominal_times(&steps, limits);
        let work = accumulated_work(&steps);
        Self {
            plan,
            steps,
            times,
            work,
        }
    }
}

/// How much further than the follower's epsilon the true state may end from the goal and still
/// have reached it (m, in the follower's summed difference): the fiducial localisation's +-10 cm
/// (sec. 3.4), the accuracy with which the rover, and the thesis's judges, knew where it was.
/// With that localisation in the loop the truth ends within epsilon alone by chance: eight clean
/// runs through `a_noisier_localisation_region_makes_a_tight_pass_fail_more_often`'s gate end
/// 0.02 to 0.12 m from the goal, four of them beyond epsilon, so a bound at epsilon would class
/// the rover's successes as failures.
pub const GOAL_TRUTH_MARGIN: f64 = 2.0 * mammoth_control::LOCALISATION_SIGMA;

/// The outcome classes of sec. 7.2, decided from the twin's truth: the goal is reached when
/// the true state is within the follower's epsilon of it plus [`GOAL_TRUTH_MARGIN`], whatever
/// the controller's estimate says.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The goal reached with no contact with an obstacle or wall.
    Success,
    /// The goal reached, an obstacle or wall touched on the way.
    Partial,
    /// The follower could not progress (a collision, a stability stop, a stuck actuator), it
    /// stopped where its estimate, not the truth, was at the goal, or the goal was not reached
    /// in the scenario's time.
    Stopped,
    /// The rover tipped over (see [`PlanFollowingMetrics::tipped_over`]).
    Tipped,
}

impl Outcome {
    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Success => "success",
            Self::Partial => "partial",
            Self::Stopped => "stopped",
            Self::Tipped => "tipped",
        }
    }
}

/// Electrical energy by actuator group (kJ), as Fig. 7.6.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct GroupEnergy {
    /// The four hips.
    pub hips: f64,
    /// The four thighs.
    pub thighs: f64,
    /// The four ankles (steering).
    pub ankles: f64,
    /// The four wheels.
    pub wheels: f64,
}

/// What a plan-following run measured.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlanFollowingMetrics {
    /// `success`, `partial`, `stopped` or `tipped` (sec. 7.2), from the truth.
    pub outcome: Outcome,
    /// The follower's summed difference (m and rad, as epsilon) between the twin's true state
    /// and the goal when the controller's estimate reached it; null if it never did.
    pub goal_error_true: Option<f64>,
    /// Why it stopped, when it did.
    pub stopped_because: Option<String>,
    /// Every contact of a rover link with an obstacle or a wall.
    pub obstacle_contacts: Vec<Touch>,
    /// Whether the rover tipped: beta from the wheels really on the ground below 0 for
    /// [`TIP_CYCLES`] cycles, a link other than a wheel on the ground, or the true roll or pitch
    /// beyond [`TIP_ATTITUDE_DEG`].
    pub tipped_over: bool,
    /// When it first tipped (s).
    pub tipped_at_s: Option<f64>,
    /// From the first actuator motion to within epsilon of the goal (s); null if never reached.
    pub traverse_time_s: Option<f64>,
    /// The traverse's start (s): the first actuator motion.
    pub traverse_start_s: f64,
    /// The traverse's end (s): the goal reached, or the run's end.
    pub traverse_end_s: f64,
    /// The plan's cost (kJ).
    pub plan_cost_kj: f64,
    /// Its split by sub-space (kJ).
    pub plan_cost_by_subspace_kj: BTreeMap<String, f64>,
    /// Eq. 6.2 on the twin's true trajectory over the traverse (kJ).
    pub mechanical_work_kj: f64,
    /// Its split by sub-space (kJ).
    pub mechanical_work_kj_by_subspace: BTreeMap<String, f64>,
    /// Eq. 7.1's RMSE per sub-space (J).
    pub rmse_by_subspace_j: BTreeMap<String, f64>,
    /// Eq. 7.1's NRMSE per sub-space (null where the twin's work has no range).
    pub nrmse_by_subspace: BTreeMap<String, Option<f64>>,
    /// Eq. 7.2 over the traverse, every actuator (kJ).
    pub electrical_energy_kj: f64,
    /// By actuator (kJ).
    pub electrical_energy_kj_by_actuator: BTreeMap<String, f64>,
    /// By group (kJ).
    pub electrical_energy_kj_by_group: GroupEnergy,
    /// The plan's waypoints, and the follower's steps (with the lifts and set-downs).
    pub plan_waypoints: usize,
    /// See `plan_waypoints`.
    pub follower_steps: usize,
    /// The twin's accumulated work against tau, 0 to 1 in 50 steps, by sub-space (kJ).
    pub work_against_tau: Vec<[f64; 11]>,
    /// The plan's, likewise.
    pub plan_work_against_tau: Vec<[f64; 11]>,
    /// The twin's body x, y (m) and hips q_H1..q_H4 (deg) against tau, 0 to 1 in 100 steps
    /// (Fig. 7.7).
    pub path_against_tau: Vec<[f64; 6]>,
    /// The plan's, likewise.
    pub plan_path_against_tau: Vec<[f64; 6]>,
    /// The replans after stops, with `replan_on_stop` (empty without it).
    pub replans: Vec<Replan>,
}

impl PlanFollowingMetrics {
    /// The scalar named by a criterion, if it is one of these.
    pub fn value(&self, name: &str) -> Option<Option<f64>> {
        let nrmse_max = |from: usize, to: usize| {
            SubspaceCost::NAMES[from..to]
                .iter()
                .filter_map(|n| self.nrmse_by_subspace.get(*n).copied().flatten())
                .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))))
        };
        if let Some(n) = name.strip_prefix("nrmse.") {
            return self.nrmse_by_subspace.get(n).copied();
        }
        if let Some(n) = name.strip_prefix("rmse_j.") {
            return self.rmse_by_subspace_j.get(n).copied().map(Some);
        }
        let flag = |b: bool| Some(f64::from(u8::from(b)));
        Some(match name {
            "outcome_success" => flag(self.outcome == Outcome::Success),
            "stopped" => flag(self.outcome == Outcome::Stopped),
            "goal_error_true" => self.goal_error_true,
            "obstacle_contacts" => Some(self.obstacle_contacts.len() as f64),
            "tipped_over" => flag(self.tipped_over),
            "traverse_time_s" => self.traverse_time_s,
            "plan_cost_kj" => Some(self.plan_cost_kj),
            "mechanical_work_kj" => Some(self.mechanical_work_kj),
            "work_error" => (self.plan_cost_kj > 0.0)
                .then(|| (self.mechanical_work_kj - self.plan_cost_kj).abs() / self.plan_cost_kj),
            "hip_nrmse_max" => nrmse_max(3, 7),
            "thigh_nrmse_max" => nrmse_max(7, 11),
            "electrical_energy_kj" => Some(self.electrical_energy_kj),
            "replans" => Some(self.replans.len() as f64),
            "energy_over_work" => (self.mechanical_work_kj > 0.0)
                .then(|| self.electrical_energy_kj / self.mechanical_work_kj),
            _ => return None,
        })
    }

    /// The names [`PlanFollowingMetrics::value`] knows.
    pub const SCALARS: [&'static str; 14] = [
        "outcome_success",
        "stopped",
        "goal_error_true",
        "obstacle_contacts",
        "tipped_over",
        "traverse_time_s",
        "plan_cost_kj",
        "mechanical_work_kj",
        "work_error",
        "hip_nrmse_max",
        "thigh_nrmse_max",
        "electrical_energy_kj",
        "energy_over_work",
        "replans",
    ];
}

/// Cycles of beta below 0 that make a tip-over (0.15 s at 20 Hz): a wheel that loses the ground
/// for a cycle on a bump is not one.
pub const TIP_CYCLES: u32 = 3;

/// A body rolled or pitched beyond this (deg) has tipped over. Assumed: steeper than any slope
/// of the Mars Lab worlds (the yard's steepest is under 20 deg) and than the 13-19 deg the
/// suspension trials pitch to, so that only a rover falling over reaches it.
pub const TIP_ATTITUDE_DEG: f64 = 35.0;

/// The body's true height above the plane of the wheels on the ground, as the estimator's
/// clearance is from the joints: the body's height less the mean height of their contacts
/// (the estimator's own [`clearance`](mammoth_control::estimator::clearance), on frames in I).
fn true_clearance(view: &CycleView) -> f64 {
    view.state.pose.position.z
        + mammoth_control::estimator::clearance(&view.evaluation.frames, view.contacts)
}

/// A joint that has moved this far (rad), or the body this far (m), has started the traverse.
const MOTION_RAD: f64 = 0.5 * std::f64::consts::PI / 180.0;
const MOTION_M: f64 = 0.01;

/// Progress smaller than this in the follower's summed difference (m and rad) is none.
const PROGRESS: f64 = 0.01;

/// Gathers a plan-following run's metrics.
pub struct FollowMeter {
    plan: Arc<PreparedPlan>,
    /// The plan being followed: the first, or the latest replan's.
    current: Arc<PreparedPlan>,
    stall_s: f64,
    work: WorkMeter,
    first: Option<RoverState>,
    start: Option<f64>,
    reached: Option<f64>,
    /// When the controller's estimate reached the goal, the truth's difference then, and the
    /// tolerance on it (the follower's epsilon and [`GOAL_TRUTH_MARGIN`]).
    claimed: Option<(f64, f64, f64)>,
    best: (usize, f64),
    last_progress: f64,
    stopped: Option<(f64, String)>,
    below_zero: u32,
    tipped: Option<f64>,
    touches: Vec<Touch>,
    energy_at_start: Option<Vec<(String, f64)>>,
    energy_at_end: Option<Vec<(String, f64)>>,
    last_time: f64,
    path: Vec<(f64, [f64; 6])>,
}

impl FollowMeter {
    /// A meter for following `plan`; no progress for `stall_s` (s) is a stop.
    pub fn new(plan: Arc<PreparedPlan>, stall_s: f64) -> Self {
        Self {
            current: plan.clone(),
            plan,
            stall_s,
            work: WorkMeter::default(),
            first: None,
            start: None,
            reached: None,
            claimed: None,
            best: (0, f64::INFINITY),
            last_progress: 0.0,
            stopped: None,
            below_zero: 0,
            tipped: None,
            touches: Vec::new(),
            energy_at_start: None,
            energy_at_end: None,
            last_time: 0.0,
            path: Vec::new(),
        }
    }

    /// Whether the run can end: the controller at its goal (truly or not), or the follower
    /// stopped.
    pub fn finished(&self) -> bool {
        self.claimed.is_some() || self.stopped.is_some()
    }

    /// Why the follower has stopped, if it has and the rover has neither tipped nor reached
    /// the goal: what a replan recovers from.
    pub fn stop_to_recover(&self) -> Option<&str> {
        match (&self.stopped, self.tipped, self.claimed) {
            (Some((_, why)), None, None) => Some(why),
            _ => None,
        }
    }

    /// The state of the plan being followed that the follower had last passed, its aim being
    /// step `aim` of it.
    pub fn passed(&self, aim: usize) -> mammoth_planner::Waypoint {
        let steps = &self.current.steps;
        steps[aim.saturating_sub(1).min(steps.len() - 1)].planned
    }

    /// Go on after a replan at `t` with `plan`: the stop is forgotten and progress is measured
    /// along the new plan. Work, contacts and time still count from the traverse's start and
    /// are compared with the first plan.
    pub fn resume(&mut self, t: f64, plan: Arc<PreparedPlan>) {
        self.current = plan;
        self.stopped = None;
        self.best = (0, f64::INFINITY);
        self.last_progress = t;
    }

    /// Account for one cycle.
    pub fn observe(&mut self, view: &CycleView) {
        let t = view.time;
        self.last_time = t;
        let state = view.state;
        self.work.observe(t, state);
        let p = &state.pose.position;
        let h = state.legs.map(|l| l.hip.to_degrees());
        self.path.push((t, [p.x, p.y, h[0], h[1], h[2], h[3]]));
        let first = *self.first.get_or_insert(*state);
        if self.start.is_none() && moved(&first, state) {
            self.start = Some(t);
            self.last_progress = t;
            self.energy_at_start = view.twin.map(|tw| tw.energy_by_actuator());
        }
        if let Some(twin) = view.twin {
            if twin.touches().len() != self.touches.len() || self.reached.is_none() {
                self.touches = twin.touches().to_vec();
            }
            if self.reached.is_none() && self.stopped.is_none() {
                self.energy_at_end = Some(twin.energy_by_actuator());
            }
        }
        // Tip-over.
        let beta = view.evaluation.stability.map(|s| s.beta);
        if beta.is_none_or(|b| b < 0.0) {
            self.below_zero += 1;
        } else {
            self.below_zero = 0;
        }
        let on_ground = self
            .touches
            .iter()
            .any(|touch| touch.kind == TouchKind::Ground);
        let limit = TIP_ATTITUDE_DEG.to_radians();
        let attitude = state.pose.roll.abs().max(state.pose.pitch.abs()) > limit;
        if self.tipped.is_none() && (self.below_zero >= TIP_CYCLES || on_ground || attitude) {
            self.tipped = Some(t);
        }
        // Progress; the goal from the truth once the controller is there by its estimate.
        let status = view.controller.status();
        if self.claimed.is_none()
            && status.done
            && let (Task::Follow(follower, _), Some(estimate)) =
                (view.controller.task(), status.estimate.as_ref())
            && let Some(goal) = follower.waypoints.last()
        {
            let truth = mammoth_control::estimator::Estimate {
                state: *state,
                clearance: true_clearance(view),
                ..*estimate
            };
            let error = follower.difference(&truth, goal);
            let tolerance = follower.config.epsilon + GOAL_TRUTH_MARGIN;
            self.claimed = Some((t, error, tolerance));
            if error <= tolerance {
                self.reached = Some(t);
            }
        }
        if let (Task::Follow(follower, _), Some(estimate)) =
            (view.controller.task(), status.estimate)
        {
            // Progress is towards the waypoint the follower aims at: the next one may fall
            // behind while the rover cuts towards the one after it.
            let aim = follower.aim_index();
            if let Some(w) = follower.waypoints.get(aim) {
                let d = follower.difference(&estimate, w);
                if aim > self.best.0 || d < self.best.1 - PROGRESS {
                    self.best = (aim, d);
                    self.last_progress = t;
                }
            }
        }
        if self.stopped.is_none() && self.reached.is_none() && t - self.last_progress > self.stall_s
        {
            let why = match status.stop {
                Some(mammoth_control::StopReason::Stability(b)) => format!(
                    "the stability floor held the rover (beta {:.1} deg) at step {} of {}",
                    b.to_degrees(),
                    self.best.0 + 1,
                    self.current.steps.len()
                ),
                Some(mammoth_control::StopReason::LinkTimeout { stream, .. }) => {
                    format!("the {} stream fell silent", stream.name())
                }
                None => format!(
                    "no progress for {:.0} s at step {} of {}",
                    self.stall_s,
                    self.best.0 + 1,
                    self.current.steps.len()
                ),
            };
            self.stopped = Some((t, why));
        }
    }

    /// The metrics, `run_energy` being the run's energy by actuator (J) where the twin's own
    /// accounting is not in hand.
    pub fn finish(
        self,
        run_energy: &BTreeMap<String, f64>,
        replans: Vec<Replan>,
    ) -> PlanFollowingMetrics {
        let start = self.start.unwrap_or(0.0);
        let end = self
            .reached
            .or(self.stopped.as_ref().map(|s| s.0))
            .unwrap_or(self.last_time)
            .max(start);
        let series = &self.work.series;
        let at = |t: f64| {
            let k = series.partition_point(|s| s.0 <= t);
            series.get(k.saturating_sub(1)).map_or([0.0; 11], |s| s.1)
        };
        let (w0, w1) = (at(start), at(end));
        let done: [f64; 11] = std::array::from_fn(|i| w1[i] - w0[i]);
        let names = SubspaceCost::NAMES;
        let split = |v: &[f64; 11]| -> BTreeMap<String, f64> {
            names.iter().map(|n| n.to_string()).zip(*v).collect()
        };
        let plan_split = self.plan.plan.split().parts();
        let twin_times: Vec<f64> = series.iter().map(|s| s.0).collect();
        let twin_values: Vec<[f64; 11]> = series.iter().map(|s| s.1).collect();
        let (rmse_j, nrmse) = rmse(
            &twin_times,
            &twin_values,
            start,
            end,
            &self.plan.times,
            &self.plan.work,
        );
        let energy: BTreeMap<String, f64> = match (&self.energy_at_start, &self.energy_at_end) {
            (Some(a), Some(b)) => b
                .iter()
                .map(|(name, e)| {
                    let e0 = a.iter().find(|(n, _)| n == name).map_or(0.0, |x| x.1);
                    (name.clone(), (e - e0) / 1000.0)
                })
                .collect(),
            _ => run_energy
                .iter()
                .map(|(n, e)| (n.clone(), e / 1000.0))
                .collect(),
        };
        let group = |role: ActuatorRole| {
            (0..LEG_COUNT)
                .map(|leg| {
                    energy
                        .get(&ActuatorId::new(leg, role).name())
                        .copied()
                        .unwrap_or(0.0)
                })
                .sum::<f64>()
        };
        let obstacle_contacts: Vec<Touch> = self
            .touches
            .iter()
            .filter(|t| t.kind != TouchKind::Ground && t.start_s <= end)
            .cloned()
            .collect();
        let outcome = if self.tipped.is_some_and(|t| t <= end) {
            Outcome::Tipped
        } else if self.stopped.is_some() || self.reached.is_none() {
            Outcome::Stopped
        } else if obstacle_contacts.is_empty() {
            Outcome::Success
        } else {
            Outcome::Partial
        };
        let stopped_because = match (&self.stopped, self.reached, self.claimed) {
            (Some((_, why)), _, _) => Some(why.clone()),
            (None, None, Some((_, error, tolerance))) => Some(format!(
                "the controller stopped where its estimate was at the goal; the truth was {error:.3} from it (tolerance {tolerance:.3}: epsilon and the localisation's 0.1)"
            )),
            (None, None, None) => Some("the goal was not reached in the scenario's time".into()),
            _ => None,
        };
        let against_tau = |times: &[f64], values: &[[f64; 11]], t0: f64, t1: f64| {
            let base = super::work::at_tau(times, values, t0, t1, 0.0);
            (0..=50)
                .map(|k| {
                    let v = super::work::at_tau(times, values, t0, t1, k as f64 / 50.0);
                    std::array::from_fn(|j| v[j] - base[j])
                })
                .collect::<Vec<[f64; 11]>>()
        };
        let along = |times: &[f64], values: &[[f64; 6]], t0: f64, t1: f64| {
            (0..=100)
                .map(|k| super::work::at_tau(times, values, t0, t1, k as f64 / 100.0))
                .collect::<Vec<[f64; 6]>>()
        };
        let path_t: Vec<f64> = self.path.iter().map(|p| p.0).collect();
        let path_v: Vec<[f64; 6]> = self.path.iter().map(|p| p.1).collect();
        let plan_path: Vec<[f64; 6]> = self
            .plan
            .steps
            .iter()
            .map(|s| {
                let w = &s.waypoint;
                let h = w.hips.map(f64::to_degrees);
                [w.position[0], w.position[1], h[0], h[1], h[2], h[3]]
            })
            .collect();
        let from = twin_times.partition_point(|&s| s < start);
        let plan_end = self.plan.times.last().copied().unwrap_or(0.0);
        PlanFollowingMetrics {
            outcome,
            stopped_because,
            obstacle_contacts,
            goal_error_true: self.claimed.map(|c| c.1),
            tipped_over: self.tipped.is_some(),
            tipped_at_s: self.tipped,
            traverse_time_s: self.reached.map(|r| r - start),
            traverse_start_s: start,
            traverse_end_s: end,
            plan_cost_kj: self.plan.plan.cost_kj.unwrap_or(0.0),
            plan_cost_by_subspace_kj: split(&plan_split),
            mechanical_work_kj: done.iter().sum(),
            mechanical_work_kj_by_subspace: split(&done),
            rmse_by_subspace_j: split(&rmse_j),
            nrmse_by_subspace: names.iter().map(|n| n.to_string()).zip(nrmse).collect(),
            electrical_energy_kj: energy.values().sum(),
            electrical_energy_kj_by_group: GroupEnergy {
                hips: group(ActuatorRole::Hip),
                thighs: group(ActuatorRole::Thigh),
                ankles: group(ActuatorRole::Steer),
                wheels: group(ActuatorRole::Wheel),
            },
            electrical_energy_kj_by_actuator: energy,
            plan_waypoints: self.plan.plan.path.len(),
            follower_steps: self.plan.steps.len(),
            work_against_tau: against_tau(&twin_times[from..], &twin_values[from..], start, end),
            plan_work_against_tau: against_tau(&self.plan.times, &self.plan.work, 0.0, plan_end),
            path_against_tau: along(&path_t, &path_v, start, end),
            plan_path_against_tau: along(&self.plan.times, &plan_path, 0.0, plan_end),
            replans,
        }
    }
}

/// Whether any joint or the body has moved from `first` to `now`.
fn moved(first: &RoverState, now: &RoverState) -> bool {
    let body = (now.pose.position - first.pose.position).norm() > MOTION_M;
    let joints = first.legs.iter().zip(&now.legs).any(|(a, b)| {
        (a.hip - b.hip).abs() > MOTION_RAD
            || (a.thigh - b.thigh).abs() > MOTION_RAD
            || (a.steer - b.steer).abs() > MOTION_RAD
    });
    body || joints
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_scalar_is_a_metric_a_criterion_may_name() {
        for name in PlanFollowingMetrics::SCALARS {
            assert!(crate::scenario::criteria::parse_criterion(&format!("{name} > 0")).is_ok());
        }
        for sub in SubspaceCost::NAMES {
            assert!(
                crate::scenario::criteria::parse_criterion(&format!("nrmse.{sub} < 1")).is_ok()
            );
        }
        assert!(crate::scenario::criteria::parse_criterion("nrmse.q_h5 < 1").is_err());
    }
}
