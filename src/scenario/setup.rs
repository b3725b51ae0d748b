//! Building what a scenario describes: the twin behind its managers, the controller and its task.

use mammoth_control::path_follower::{FollowerConfig, PathFollower};
use mammoth_control::suspension::Suspension;
use mammoth_control::validation_trials::{Targets, trial};
use mammoth_control::{Controller, Overlay, Task};

use super::runner::RunError;
use super::{PlanSource, Scenario, TaskSpec};
use crate::hardware::HardwareBus;
use crate::twin::depth_camera::TwinCamera;
use crate::twin::{Twin, TwinError};

/// The twin at the scenario's start, behind its managers.
pub fn hardware(scenario: &Scenario) -> Result<HardwareBus, TwinError> {
    let twin = Twin::new(
        scenario.world.clone(),
        &crate::default_robot(),
        scenario.rover.clone(),
        &scenario.start,
        scenario.seed,
    )?;
    let mut bus = HardwareBus::new(twin, scenario.sensor_noise, scenario.seed);
    if let Some(camera) = scenario.camera {
        bus.fit_camera(TwinCamera::new(camera, scenario.controller.mapping.mount));
    }
    Ok(bus)
}

/// The controller the scenario configures, its task set for time 0.
pub fn controller(scenario: &Scenario) -> Controller {
    let mut c = Controller::new(scenario.rover.geometry.clone(), scenario.controller);
    if let Some(task) = task_at(scenario, 0.0) {
        c.set_task(task, 0.0);
    }
    c
}

/// The controller's task at time `now` (s): teleoperation follows its timeline, so it is
/// re-chosen every cycle by the run loop; the others are set once.
pub fn task_at(scenario: &Scenario, now: f64) -> Option<Task> {
    match &scenario.task {
        TaskSpec::Hold => Some(Task::Hold),
        TaskSpec::Teleop(_) => None,
        TaskSpec::Waypoints {
            waypoints,
            max_speed,
            max_yaw_rate,
            epsilon,
        } => {
            let config = FollowerConfig {
                max_speed: *max_speed,
                max_yaw_rate: *max_yaw_rate,
                epsilon: *epsilon,
                ..FollowerConfig::default()
            };
            Some(Task::Follow(
                Box::new(PathFollower::new(waypoints.clone(), config)),
                Overlay::default(),
            ))
        }
        TaskSpec::Plan(_) => {
            // An unplanned task has nothing to follow yet: [`prepare`] plans it first.
            let Some((task, plan)) = scenario.task.prepared_plan() else {
                return Some(Task::Hold);
            };
            let waypoints = plan.steps.iter().map(|s| s.waypoint).collect();
            Some(Task::Follow(
                Box::new(PathFollower::new(waypoints, task.follower)),
                Overlay::default(),
            ))
        }
        TaskSpec::Mode(mode) => Some(Task::Mode(mode.clone())),
        TaskSpec::Suspension(config) => Some(Task::Suspension(Box::new(Suspension::new(*config)))),
        TaskSpec::Trial { number, t1, side } => {
            let g = &scenario.rover.geometry;
            let t = trial(*number, Targets::square(*t1, *side), now, g)?;
            Some(Task::Follow(
                Box::new(PathFollower::new(t.waypoints, t.follower)),
                t.overlay,
            ))
        }
    }
}

/// The scenario ready to run: a `plan` task that names a planner is planned now, before the
/// traverse (sec. 7.1), from the world's `[planning]` section; anything else is as it was.
pub fn prepare(scenario: &Scenario) -> Result<Scenario, RunError> {
    let TaskSpec::Plan(task) = &scenario.task else {
        return Ok(scenario.clone());
    };
    let PlanSource::Planner(request) = &task.source else {
        return Ok(scenario.clone());
    };
    let plan = request
        .plan(&scenario.world)
        .map_err(|e| RunError::Plan(format!("{}: {e}", scenario.source.display())))?;
    let g = &scenario.rover.geometry;
    let limits = super::check_plan::limits(&task.follower, g);
    let mut ready = scenario.clone();
    ready.task = TaskSpec::Plan(Box::new(super::PlanTask {
        source: PlanSource::Ready(std::sync::Arc::new(
            crate::plan_following::metrics::PreparedPlan::new(plan, g, &limits),
        )),
        ..(**task).clone()
    }));
    Ok(ready)
}
