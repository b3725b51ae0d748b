//! Scenarios: a file (`scenarios/*.toml`) naming the world, the rover's start, a seed, a
//! duration, the link, what the controller does, timed faults and pass criteria; and the one
//! closed-loop run that carries it out, with the metrics its criteria judge.
//!
//! - [`Scenario`]: a checked file. Unknown fields, wrong types, numbers out of their range (NaN
//!   and infinities included), missing worlds and criteria on unknown metrics are refused before
//!   anything runs, with the file, line and field ([`ScenarioError`]).
//! - [`run`]: the run itself ([`run_loop`]: one loop over a [`mammoth_control::Transport`] and
//!   an injected clock, in-process in lockstep or over UDP on the wall clock).
//! - [`metrics`] and [`criteria`]: what a run measures and how criteria judge it.

pub(crate) mod check;
mod check_plan;
pub mod criteria;
mod file;
pub mod link_spec;
pub mod localisation_metrics;
pub mod metrics;
pub mod mobility_metrics;
pub mod run_loop;
pub mod runner;
pub mod setup;
pub mod soil_metrics;
pub mod suspension_metrics;

use std::path::{Path, PathBuf};

use mammoth_control::ControllerConfig;
use mammoth_kinematics::LEG_COUNT;
use mammoth_world::World;

pub use crate::hardware::faults::{Fault, FaultKind, SensorStream};
pub use criteria::{Comparison, Criterion, METRICS};
pub use link_spec::LinkSpec;
pub use metrics::{FinalPose, Metrics};
pub use run_loop::{CycleView, Observer};
pub use runner::{CriterionResult, RunError, RunOptions, RunResult, run};
pub use setup::prepare;

use crate::twin::{RoverBuild, StartState};
use file::ScenarioFile;

/// A scenario that cannot be run, and where.
#[derive(Debug, thiserror::Error)]
#[error("{}{}: {}{message}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default(), field.as_ref().map(|f| format!("field `{f}`: ")).unwrap_or_default())]
pub struct ScenarioError {
    /// The file.
    pub path: PathBuf,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// The field, where known.
    pub field: Option<String>,
    /// What is wrong.
    pub message: String,
}

/// What the controller is told to do.
#[derive(Clone, Debug, PartialEq)]
pub enum TaskSpec {
    /// Stand still.
    Hold,
    /// Teleoperation requests from the given times (s) on.
    Teleop(Vec<TeleopStep>),
    /// Follow waypoints.
    Waypoints {
        /// The path.
        waypoints: Vec<mammoth_control::path_follower::Waypoint>,
        /// Largest speed (m/s).
        max_speed: f64,
        /// Largest yaw rate (rad/s).
        max_yaw_rate: f64,
        /// Tolerance.
        epsilon: f64,
    },
    /// Follow a plan (ch. 7).
    Plan(Box<PlanTask>),
    /// Row or inchworm (sec. 4.4), as set up before the first cycle.
    Mode(Box<mammoth_control::mobility_modes::MobilityMode>),
    /// Drive with the actively articulated suspension (sec. 4.5).
    Suspension(mammoth_control::suspension::SuspensionConfig),
    /// A trial of sec. 5.1 on the square of side `side` from `t1`.
    Trial {
        /// 1..=5.
        number: u8,
        /// T1 (m).
        t1: [f64; 2],
        /// Side (m).
        side: f64,
    },
}

/// Where a `plan` task's plan comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum PlanSource {
    /// Planned before the run from the world's `[planning]` section.
    Planner(crate::plan_following::PlanRequest),
    /// A plan in hand (read from a file, or planned by [`prepare`]), made ready for the
    /// follower.
    Ready(std::sync::Arc<crate::plan_following::metrics::PreparedPlan>),
}

/// A `plan` task.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanTask {
    /// The plan.
    pub source: PlanSource,
    /// The follower's tuning.
    pub follower: mammoth_control::path_follower::FollowerConfig,
    /// No progress for this long is a stop (s).
    pub stall_s: f64,
    /// Recovery: the planner and settings to plan again with when the follower stops, and the
    /// most replans; `None` (the default) ends the run at a stop.
    pub replan: Option<(crate::plan_following::PlanRequest, u32)>,
}

impl TaskSpec {
    /// A plan task's plan, once it is in hand (read from its file, or planned by [`prepare`]),
    /// with the task.
    pub fn prepared_plan(
        &self,
    ) -> Option<(
        &PlanTask,
        &std::sync::Arc<crate::plan_following::metrics::PreparedPlan>,
    )> {
        match self {
            Self::Plan(task) => match &task.source {
                PlanSource::Ready(plan) => Some((task, plan)),
                PlanSource::Planner(_) => None,
            },
            _ => None,
        }
    }
}

/// One teleoperation request.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TeleopStep {
    /// From this time (s).
    pub at: f64,
    /// Body velocity x, y (m/s).
    pub velocity: [f64; 2],
    /// Yaw rate (rad/s).
    pub yaw_rate: f64,
    /// Hip goals (rad), `None` to hold.
    pub hips: Option<[f64; LEG_COUNT]>,
    /// Hip rate (rad/s).
    pub hip_rate: f64,
    /// Body clearance to hold (m), `None` to keep.
    pub height: Option<f64>,
    /// A raised leg (0-based) and its thigh (rad).
    pub raised: Option<(usize, f64)>,
}

/// A checked scenario.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Its name.
    pub name: String,
    /// What it shows.
    pub description: String,
    /// The file it came from.
    pub source: PathBuf,
    /// The world.
    pub world: World,
    /// The rover (its kinematic model inside); MAMMOTH.
    pub rover: RoverBuild,
    /// Seed of every random draw.
    pub seed: u64,
    /// Simulated time (s).
    pub duration: f64,
    /// End early once the task is done.
    pub stop_when_done: bool,
    /// The link.
    pub link: LinkSpec,
    /// The rover's start.
    pub start: StartState,
    /// The controller's settings (timeouts per stream, stability floor).
    pub controller: ControllerConfig,
    /// The task.
    pub task: TaskSpec,
    /// The RGB-D camera on the mast, when fitted.
    pub camera: Option<mammoth_perception::DepthCamera>,
    /// The body sensors' noise (`[sensors]`).
    pub sensor_noise: crate::twin::sensors::SensorNoise,
    /// Timed faults, in order.
    pub faults: Vec<Fault>,
    /// Pass criteria.
    pub criteria: Vec<Criterion>,
}

/// The seed of a file that names none.
pub const DEFAULT_SEED: u64 = 1;

impl Scenario {
    /// Read and check a scenario file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            path: path.to_path_buf(),
            line: None,
            field: None,
            message: format!("cannot read the scenario: {e}"),
        })?;
        Self::from_toml(&text, path)
    }

    /// Parse and check scenario text; `path` names it and anchors relative paths.
    pub fn from_toml(text: &str, path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let line_of = |offset: usize| {
            let end = offset.min(text.len());
            text.as_bytes()[..end]
                .iter()
                .filter(|&&b| b == b'\n')
                .count()
                + 1
        };
        let fail = |offset: Option<usize>, field: &str, message: String| ScenarioError {
            path: path.to_path_buf(),
            line: offset.map(line_of),
            field: (!field.is_empty()).then(|| field.to_string()),
            message,
        };
        let bad = |b: check::Bad| fail(b.at, &b.field, b.message);
        let file: ScenarioFile = toml::from_str(text)
            .map_err(|e| fail(e.span().map(|s| s.start), "", e.message().to_string()))?;
        let mut world = match &file.world {
            None => crate::default_world(),
            Some(w) => {
                let p = path.parent().unwrap_or(Path::new(".")).join(w.get_ref());
                World::load(&p).map_err(|e| fail(Some(w.span().start), "world", e.to_string()))?
            }
        };
        if let Some(soil) = &file.soil {
            world.soil =
                mammoth_world::SoilMap::from_table(soil.get_ref().clone(), &world.extent())
                    .map_err(|(field, message)| fail(Some(soil.span().start), &field, message))?;
        }
        if let Some(ceiling) = &file.ceiling {
            world.ceiling =
                mammoth_world::Ceiling::from_table(ceiling.get_ref().clone(), &world.extent())
                    .map_err(|(field, message)| {
                        fail(Some(ceiling.span().start), &field, message)
                    })?;
        }
        let duration = check::duration(&file.duration_s).map_err(bad)?;
        let link = match &file.link {
            None => LinkSpec::InProcess,
            Some(l) => l
                .get_ref()
                .parse()
                .map_err(|m: String| fail(Some(l.span().start), "link", m))?,
        };
        let rover = check::rover(file.rover.as_ref()).map_err(bad)?;
        let g = &rover.geometry;
        let start = check::start(&file.start, &world, g).map_err(bad)?;
        let task = check::task(&file.task, &world, g, duration, path).map_err(bad)?;
        let controller = check::controller(file.controller.as_ref(), &task).map_err(bad)?;
        let camera = check::camera(file.camera.as_ref(), &task).map_err(bad)?;
        let sensor_noise = check::sensors(file.sensors.as_ref()).map_err(bad)?;
        let mut faults = Vec::new();
        for (i, f) in file.faults.iter().enumerate() {
            faults.push(check::fault(i, f, duration).map_err(bad)?);
        }
        faults.sort_by(|a, b| a.at.total_cmp(&b.at));
        let mut criteria = Vec::new();
        for (i, c) in file.criteria.iter().enumerate() {
            let criterion = criteria::parse_criterion(c.get_ref())
                .map_err(|m| fail(Some(c.span().start), &format!("criteria[{i}]"), m))?;
            criteria.push(criterion);
        }
        Ok(Self {
            name: file.name,
            description: file.description,
            source: path.to_path_buf(),
            world,
            rover,
            seed: file.seed.unwrap_or(DEFAULT_SEED),
            duration,
            stop_when_done: file.stop_when_done,
            link,
            start,
            controller,
            task,
            camera,
            sensor_noise,
            faults,
            criteria,
        })
    }
}
