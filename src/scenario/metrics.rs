//! What a run measures: the body's path and attitude, stability, goal errors, the parallelogram,
//! every actuator's energy (eq. 5.1), the task's progress and the link's counters. In-process
//! runs measure the twin's true state; UDP runs only the controller's estimate.

use std::collections::BTreeMap;

use mammoth_control::estimator::wrap;
use mammoth_control::link_stats::LinkStats;
use mammoth_control::messages::SensorFrame;
use mammoth_control::path_follower::PathFollower;
use mammoth_control::validation_trials::{Segment, Targets, expected_heading, segment_of};
use mammoth_control::{Controller, Overlay, StopReason, Task};
use mammoth_kinematics::{BodyPose, LEG_COUNT};
use serde::Serialize;

use super::localisation_metrics::{LocalisationMeter, LocalisationMetrics};
use super::mobility_metrics::{ModeMeter, ModeMetrics};
use super::run_loop::CycleView;
use super::soil_metrics::{SoilMeter, SoilMetrics};
use super::suspension_metrics::{SuspensionMeter, SuspensionMetrics};
use super::{Scenario, TaskSpec};
use crate::plan_following::{FollowMeter, PlanFollowingMetrics, Recovery};
use crate::twin::{ActuatorId, ActuatorRole};

/// The final body pose, in the JSON's units.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct FinalPose {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// z (m).
    pub z: f64,
    /// Roll (deg).
    pub roll: f64,
    /// Pitch (deg).
    pub pitch: f64,
    /// Yaw (deg).
    pub yaw: f64,
}

/// What a run measured.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Metrics {
    /// Where the numbers come from: `truth` (the twin in-process), `estimate` (over UDP) or
    /// `kinematic` (`--kinematic`: the kinematic model alone, no energy).
    pub source: &'static str,
    /// Distance between the start and final body positions (m).
    pub body_drift_m: f64,
    /// The same in the ground plane (m): the drift without the wheels settling into soil.
    pub body_drift_xy_m: f64,
    /// Mean body speed over the run (m/s).
    pub body_speed_mean_mps: f64,
    /// Path length of the body in the ground plane (m).
    pub distance_m: f64,
    /// Least stability beta (deg).
    pub beta_min_deg: f64,
    /// Largest |roll| or |pitch| (deg).
    pub attitude_max_deg: f64,
    /// Body speed at the end (m/s).
    pub speed_final_mps: f64,
    /// The final pose.
    pub final_pose: FinalPose,
    /// Distance from the goal at the end, where the task has one (m).
    pub final_position_error_m: Option<f64>,
    /// Yaw error at the end, where the task has a goal (deg).
    pub final_yaw_error_deg: Option<f64>,
    /// Largest deviation from the trial's heading profile (deg), for the trials.
    pub heading_error_max_deg: Option<f64>,
    /// Largest |q_U + q_Lo| (deg), where the twin is in-process.
    pub parallelogram_error_max_deg: Option<f64>,
    /// Eq. (5.1): the electrical energy of all 16 actuators (J), from the currents they report
    /// (the servos' present current, the linear manager's motor current), as on the rover.
    pub energy_j_total: f64,
    /// The energy the actuators drew from the 24 V bus through their drives (J), where the twin
    /// is in-process: the PWM duty times the winding current plus the electronics, none for a
    /// braking motor.
    pub bus_energy_j_total: Option<f64>,
    /// Each actuator's energy (J).
    pub energy_j: BTreeMap<String, f64>,
    /// Whether the task finished.
    pub task_done: bool,
    /// Control cycles stopped by the link timeout.
    pub link_timeouts: u64,
    /// Control cycles stopped by the stability floor.
    pub stability_stops: u64,
    /// The controller's link counters.
    pub link: LinkStats,
    /// `energy_j_total` per metre along the direction of travel (kJ/m): a mode's direction, or
    /// for any other task the line from the start to the end; absent under 1 cm.
    pub energy_per_distance_kj_m: Option<f64>,
    /// A plan task's measurements (ch. 7).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plan_following: Option<PlanFollowingMetrics>,
    /// A rowing or inchworming task's measurements (sec. 5.2).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mobility: Option<ModeMetrics>,
    /// A suspension task's measurements (sec. 5.3).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub suspension: Option<SuspensionMetrics>,
    /// The soil's measurements, where a wheel met deformable soil in-process.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub soil: Option<SoilMetrics>,
    /// The estimate against the truth and the fixes received, in-process.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub localisation: Option<LocalisationMetrics>,
}

impl Metrics {
    /// The value of a scalar metric named by a criterion.
    pub fn value(&self, name: &str) -> Option<f64> {
        if let Some(actuator) = name.strip_prefix("energy_j.") {
            return self.energy_j.get(actuator).copied();
        }
        if let Some(v) = self.plan_following.as_ref().and_then(|p| p.value(name)) {
            return v;
        }
        if let Some(v) = self.suspension.as_ref().and_then(|s| s.value(name)) {
            return v;
        }
        if let Some(v) = self.soil.as_ref().and_then(|s| s.value(name)) {
            return v;
        }
        if name.starts_with("localisation_") {
            return self.localisation.as_ref()?.value(name);
        }
        if let Some(leg) = name.strip_prefix("slip_m.") {
            return self.mobility.as_ref()?.slip_m.get(leg).copied();
        }
        Some(match name {
            "body_drift_m" => self.body_drift_m,
            "body_drift_xy_m" => self.body_drift_xy_m,
            "body_speed_mean_mps" => self.body_speed_mean_mps,
            "distance_m" => self.distance_m,
            "beta_min_deg" => self.beta_min_deg,
            "attitude_max_deg" => self.attitude_max_deg,
            "speed_final_mps" => self.speed_final_mps,
            "final_position_error_m" => self.final_position_error_m?,
            "final_yaw_error_deg" => self.final_yaw_error_deg?,
            "heading_error_max_deg" => self.heading_error_max_deg?,
            "parallelogram_error_max_deg" => self.parallelogram_error_max_deg?,
            "energy_j_total" => self.energy_j_total,
            "bus_energy_j_total" => self.bus_energy_j_total?,
            "task_done" => f64::from(u8::from(self.task_done)),
            "link_timeouts" => self.link_timeouts as f64,
            "stability_stops" => self.stability_stops as f64,
            "final_x_m" => self.final_pose.x,
            "final_y_m" => self.final_pose.y,
            "final_z_m" => self.final_pose.z,
            "energy_per_distance_kj_m" => self.energy_per_distance_kj_m?,
            "cycles" => f64::from(self.mobility.as_ref()?.cycles),
            "distance_per_cycle_m" => self.mobility.as_ref()?.distance_per_cycle_m?,
            "distance_along_m" => self.mobility.as_ref()?.distance_along_m,
            _ => return None,
        })
    }
}

/// The metrics as they accumulate over a run; [`Meter::finish`] gives the [`Metrics`].
pub struct Meter {
    targets: Option<Targets>,
    goal: Option<([f64; 2], f64)>,
    start: Option<BodyPose>,
    last: Option<BodyPose>,
    distance: f64,
    beta_min: f64,
    attitude_max: f64,
    heading_max: Option<f64>,
    parallelogram_max: Option<f64>,
    speed: f64,
    link_timeouts: u64,
    stability_stops: u64,
    done: bool,
    telemetry_energy: BTreeMap<String, f64>,
    last_status_stamp: f64,
    last_linear_stamp: f64,
    follow: Option<FollowMeter>,
    recovery: Option<Recovery>,
    mode: Option<ModeMeter>,
    suspension: Option<SuspensionMeter>,
    soil: SoilMeter,
    localisation: LocalisationMeter,
}

impl Meter {
    pub fn new(scenario: &Scenario) -> Self {
        let (targets, goal) = match &scenario.task {
            TaskSpec::Trial { t1, side, .. } => {
                (Some(Targets::square(*t1, *side)), Some((*t1, 0.0)))
            }
            TaskSpec::Waypoints { waypoints, .. } => {
                let w = waypoints.last().expect("checked non-empty");
                (None, Some((w.position, w.yaw)))
            }
            TaskSpec::Plan(_) => match scenario.task.prepared_plan() {
                Some((_, plan)) => {
                    let w = plan
                        .steps
                        .last()
                        .expect("a checked plan has a goal")
                        .waypoint;
                    (None, Some((w.position, w.yaw)))
                }
                None => (None, None),
            },
            _ => (None, None),
        };
        let follow = scenario
            .task
            .prepared_plan()
            .map(|(task, plan)| FollowMeter::new(plan.clone(), task.stall_s));
        let recovery = scenario.task.prepared_plan().and_then(|(task, _)| {
            let (request, max) = task.replan.clone()?;
            let g = &scenario.rover.geometry;
            Some(Recovery::new(
                request,
                std::sync::Arc::new(scenario.world.clone()),
                g.clone(),
                crate::scenario::check_plan::limits(&task.follower, g),
                max,
            ))
        });
        Self {
            follow,
            recovery,
            mode: matches!(scenario.task, TaskSpec::Mode(_)).then(ModeMeter::default),
            suspension: match &scenario.task {
                TaskSpec::Suspension(config) => {
                    Some(SuspensionMeter::new(&scenario.world, config.velocity))
                }
                _ => None,
            },
            soil: SoilMeter::default(),
            localisation: LocalisationMeter::default(),
            targets,
            goal,
            start: None,
            last: None,
            distance: 0.0,
            beta_min: f64::INFINITY,
            attitude_max: 0.0,
            heading_max: None,
            parallelogram_max: None,
            speed: 0.0,
            link_timeouts: 0,
            stability_stops: 0,
            done: false,
            telemetry_energy: BTreeMap::new(),
            last_status_stamp: f64::NEG_INFINITY,
            last_linear_stamp: f64::NEG_INFINITY,
        }
    }

    /// Account for one cycle, the body moving at `speed` (m/s).
    pub fn observe(&mut self, view: &CycleView, speed: f64) {
        let pose = view.state.pose;
        self.start.get_or_insert(pose);
        if let Some(last) = self.last {
            self.distance += (pose.position - last.position).xy().norm();
        }
        self.last = Some(pose);
        self.speed = speed;
        self.attitude_max = self
            .attitude_max
            .max(pose.roll.abs().to_degrees())
            .max(pose.pitch.abs().to_degrees());
        if let Some(s) = &view.evaluation.stability {
            self.beta_min = self.beta_min.min(s.beta.to_degrees());
        }
        let status = view.controller.status();
        match status.stop {
            Some(StopReason::LinkTimeout { .. }) => self.link_timeouts += 1,
            Some(StopReason::Stability(_)) => self.stability_stops += 1,
            None => {}
        }
        self.done |= status.done;
        if let (Some(t), Some((next, _))) = (&self.targets, status.waypoint) {
            let segment = segment_of(t, next);
            if segment != Segment::SpotTurn
                && let Some(want) = expected_heading(t, [pose.position.x, pose.position.y], segment)
            {
                let e = wrap(pose.yaw - want).abs().to_degrees();
                self.heading_max = Some(self.heading_max.map_or(e, |m| m.max(e)));
            }
        }
        if let Some(twin) = view.twin {
            let e = (0..LEG_COUNT)
                .map(|leg| {
                    let id = ActuatorId::new(leg, ActuatorRole::Thigh);
                    (twin.joint_position(id) + twin.lower_thigh_position(leg)).abs()
                })
                .fold(0.0, f64::max)
                .to_degrees();
            self.parallelogram_max = Some(self.parallelogram_max.map_or(e, |m| m.max(e)));
        }
        self.integrate_telemetry(view.frame);
        if let Some(f) = &mut self.follow {
            f.observe(view);
        }
        if let Some(m) = &mut self.mode {
            m.observe(view);
        }
        if let Some(s) = &mut self.suspension {
            s.observe(view);
        }
        self.soil.observe(view);
        self.localisation.observe(view);
    }

    /// With `replan_on_stop`, plan again when the follower has stopped at `t` and give the
    /// controller the new plan (see [`crate::plan_following::recovery`]).
    pub fn recover(&mut self, controller: &mut Controller, t: f64) {
        let (Some(follow), Some(recovery)) = (&mut self.follow, &mut self.recovery) else {
            return;
        };
        let Some(because) = follow.stop_to_recover() else {
            return;
        };
        let (Task::Follow(follower, _), Some(estimate)) =
            (controller.task(), controller.status().estimate)
        else {
            return;
        };
        if !recovery.can_replan() {
            return;
        }
        let config = follower.config;
        let passed = follow.passed(follower.aim_index());
        let because = because.to_string();
        if let Some((plan, waypoints)) = recovery.replan(t, &because, &estimate, &passed) {
            controller.set_task(
                Task::Follow(
                    Box::new(PathFollower::new(waypoints, config)),
                    Overlay::default(),
                ),
                t,
            );
            follow.resume(t, plan);
        }
    }

    /// Whether a plan task has ended: its goal reached or its follower stopped.
    pub fn plan_finished(&self) -> bool {
        self.follow.as_ref().is_some_and(FollowMeter::finished)
    }

    /// Eq. (5.1) from the reported currents and voltages, for runs without the twin in hand.
    fn integrate_telemetry(&mut self, frame: &SensorFrame) {
        let status = frame.rotary[0].status_stamp;
        if status > self.last_status_stamp {
            let dt = if self.last_status_stamp.is_finite() {
                status - self.last_status_stamp
            } else {
                0.0
            };
            for (i, r) in frame.rotary.iter().enumerate() {
                let name = mammoth_control::messages::rotary_name(i);
                *self.telemetry_energy.entry(name).or_default() += r.current * r.voltage * dt;
            }
            self.last_status_stamp = status;
        }
        let linear = frame.linear[0].stamp;
        if linear > self.last_linear_stamp {
            let dt = if self.last_linear_stamp.is_finite() {
                linear - self.last_linear_stamp
            } else {
                0.0
            };
            for (leg, l) in frame.linear.iter().enumerate() {
                let name = ActuatorId::new(leg, ActuatorRole::Thigh).name();
                *self.telemetry_energy.entry(name).or_default() += l.current * l.voltage * dt;
            }
            self.last_linear_stamp = linear;
        }
    }

    pub fn finish(
        self,
        sim_time: f64,
        energy: Option<Vec<(String, f64)>>,
        bus_energy: Option<f64>,
        link: LinkStats,
        source: &'static str,
    ) -> Metrics {
        let start = self.start.unwrap_or_default();
        let end = self.last.unwrap_or_default();
        let energy_j: BTreeMap<String, f64> = match energy {
            Some(e) => e.into_iter().collect(),
            // The kinematic model has no currents: no energy to speak of.
            None if source == "kinematic" => BTreeMap::new(),
            None => self.telemetry_energy,
        };
        let final_position_error_m = self
            .goal
            .map(|(p, _)| (end.position.x - p[0]).hypot(end.position.y - p[1]));
        let final_yaw_error_deg = self
            .goal
            .map(|(_, yaw)| wrap(end.yaw - yaw).abs().to_degrees());
        let replans = self.recovery.map(|r| r.replans).unwrap_or_default();
        let plan_following = self.follow.map(|f| f.finish(&energy_j, replans));
        let mobility = self
            .mode
            .as_ref()
            .map(|m| m.finish(start.position, end.position));
        let energy_j_total: f64 = energy_j.values().sum();
        let along = match &mobility {
            Some(m) => m.distance_along_m,
            None => (end.position - start.position).xy().norm(),
        };
        Metrics {
            plan_following,
            mobility,
            suspension: self.suspension.as_ref().map(SuspensionMeter::finish),
            soil: self.soil.finish(),
            localisation: self.localisation.finish(),
            energy_per_distance_kj_m: (along > 0.01 && !energy_j.is_empty())
                .then(|| energy_j_total / 1e3 / along),
            source,
            body_drift_m: (end.position - start.position).norm(),
            body_drift_xy_m: (end.position - start.position).xy().norm(),
            body_speed_mean_mps: if sim_time > 0.0 {
                self.distance / sim_time
            } else {
                0.0
            },
            distance_m: self.distance,
            beta_min_deg: if self.beta_min.is_finite() {
                self.beta_min
            } else {
                f64::NAN
            },
            attitude_max_deg: self.attitude_max,
            speed_final_mps: self.speed,
            final_pose: FinalPose {
                x: end.position.x,
                y: end.position.y,
                z: end.position.z,
                roll: end.roll.to_degrees(),
                pitch: end.pitch.to_degrees(),
                yaw: end.yaw.to_degrees(),
            },
            final_position_error_m,
            final_yaw_error_deg,
            heading_error_max_deg: self.heading_max,
            parallelogram_error_max_deg: self.parallelogram_max,
            energy_j_total,
            bus_energy_j_total: bus_energy,
            energy_j,
            task_done: self.done,
            link_timeouts: self.link_timeouts,
            stability_stops: self.stability_stops,
            link,
        }
    }
}
