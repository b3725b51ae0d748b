//! Building what a scenario describes: the twin behind its managers, the controller, its task.

use mammoth_control::path_follower::{FollowerConfig, PathFollower};
use mammoth_control::validation_trials::{Targets, trial};
use mammoth_control::{Controller, ControllerConfig, Overlay, Task};
use mammoth_kinematics::RoverGeometry;

use crate::hardware_bus::HardwareBus;
use crate::rover_build::RoverBuild;
use crate::scenario::{Scenario, TaskSpec};
use crate::sensors::SensorNoise;
use crate::twin::{Twin, TwinError};

/// The twin at the scenario's start, behind its managers.
pub fn hardware(scenario: &Scenario) -> Result<HardwareBus, TwinError> {
    let twin = Twin::new(
        scenario.world.clone(),
        &crate::default_robot(),
        RoverBuild::default(),
        &scenario.start,
        scenario.seed,
    )?;
    Ok(HardwareBus::new(
        twin,
        SensorNoise::default(),
        scenario.seed,
    ))
}

/// The controller the scenario configures, without a task.
pub fn controller(scenario: &Scenario) -> Controller {
    let config = ControllerConfig {
        link_timeout: scenario.link_timeout,
        beta_min: scenario.beta_min,
        ..ControllerConfig::default()
    };
    Controller::new(RoverGeometry::mammoth(), config)
}

/// The controller's task at time `now` (s): teleoperation follows its timeline, so it is
/// re-chosen every cycle; the others are set once.
pub fn task_at(scenario: &Scenario, now: f64) -> Option<Task> {
    let g = RoverGeometry::mammoth();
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
        TaskSpec::Trial { number, t1, side } => {
            let t = trial(*number, Targets::square(*t1, *side), now, &g)?;
            Some(Task::Follow(
                Box::new(PathFollower::new(t.waypoints, t.follower)),
                t.overlay,
            ))
        }
    }
}
