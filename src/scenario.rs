//! Scenario files (`scenarios/*.toml`): the world, the rover's start, a seed, a duration, the
//! link, what the controller does, timed faults and pass criteria. Unknown fields, wrong types,
//! missing worlds and criteria on unknown metrics are refused before anything runs, with the
//! file, line and field.

use std::path::{Path, PathBuf};

use mammoth_kinematics::{BodyPose, LEG_COUNT, RoverGeometry};
use mammoth_world::World;
use serde::Deserialize;
use toml::Spanned;

use crate::twin::{ActuatorId, StartState};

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

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    name: String,
    #[serde(default)]
    description: String,
    world: Option<Spanned<String>>,
    #[serde(default = "default_seed")]
    seed: u64,
    duration_s: Spanned<f64>,
    link: Option<Spanned<String>>,
    #[serde(default)]
    stop_when_done: bool,
    start: Spanned<StartFile>,
    #[serde(default)]
    controller: ControllerFile,
    task: Spanned<TaskFile>,
    #[serde(default)]
    faults: Vec<Spanned<FaultFile>>,
    #[serde(default)]
    criteria: Vec<Spanned<String>>,
}

fn default_seed() -> u64 {
    1
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StartFile {
    position: [f64; 2],
    #[serde(default)]
    yaw_deg: f64,
    height_m: Option<f64>,
    #[serde(default)]
    hips_deg: [f64; LEG_COUNT],
    thighs_deg: Option<[f64; LEG_COUNT]>,
    #[serde(default)]
    steer_deg: [f64; LEG_COUNT],
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ControllerFile {
    link_timeout_s: Option<f64>,
    beta_min_deg: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
enum TaskFile {
    Hold,
    Teleop {
        timeline: Vec<TeleopStepFile>,
    },
    Waypoints {
        waypoints: Vec<WaypointFile>,
        #[serde(default = "default_speed")]
        max_speed_mps: f64,
        #[serde(default = "default_yaw_rate")]
        max_yaw_rate_dps: f64,
        #[serde(default = "default_epsilon")]
        epsilon: f64,
    },
    Trial {
        number: u8,
        t1: [f64; 2],
        #[serde(default = "default_side")]
        side_m: f64,
    },
}

fn default_speed() -> f64 {
    0.1
}
fn default_yaw_rate() -> f64 {
    5.0
}
fn default_epsilon() -> f64 {
    0.05
}
fn default_side() -> f64 {
    1.0
}
fn default_hip_rate() -> f64 {
    6.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TeleopStepFile {
    at_s: f64,
    #[serde(default)]
    velocity_mps: [f64; 2],
    #[serde(default)]
    yaw_rate_dps: f64,
    hips_deg: Option<[f64; LEG_COUNT]>,
    #[serde(default = "default_hip_rate")]
    hip_rate_dps: f64,
    height_m: Option<f64>,
    raised_leg: Option<usize>,
    raised_thigh_deg: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WaypointFile {
    x: f64,
    y: f64,
    #[serde(default)]
    yaw_deg: f64,
    height_m: f64,
    #[serde(default)]
    hips_deg: [f64; LEG_COUNT],
    raised_leg: Option<usize>,
    raised_thigh_deg: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
enum FaultFile {
    Estop {
        at_s: f64,
    },
    EstopRelease {
        at_s: f64,
    },
    ActuatorStuck {
        at_s: f64,
        actuator: String,
    },
    ActuatorLimp {
        at_s: f64,
        actuator: String,
    },
    SensorNoise {
        at_s: f64,
        factor: f64,
    },
    SensorDropout {
        at_s: f64,
        sensor: String,
        duration_s: f64,
    },
    PacketLoss {
        at_s: f64,
        probability: f64,
        #[serde(default)]
        jitter_s: f64,
        duration_s: Option<f64>,
    },
    LinkSilence {
        at_s: f64,
        duration_s: f64,
    },
}

/// Where the controller's link goes.
#[derive(Clone, Debug, PartialEq)]
pub enum LinkSpec {
    /// The twin in this process, in lockstep.
    InProcess,
    /// `mammoth serve` (or the rover) at this address.
    Udp(std::net::SocketAddr),
}

impl std::str::FromStr for LinkSpec {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        if s == "in-process" {
            return Ok(Self::InProcess);
        }
        let addr = s
            .strip_prefix("udp://")
            .ok_or_else(|| format!("`{s}` is neither `in-process` nor `udp://HOST:PORT`"))?;
        use std::net::ToSocketAddrs;
        addr.to_socket_addrs()
            .ok()
            .and_then(|mut a| a.next())
            .map(Self::Udp)
            .ok_or_else(|| format!("`{addr}` is not a HOST:PORT address"))
    }
}

/// A body sensor stream that can drop out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorStream {
    /// The IMU.
    Imu,
    /// The localisation.
    Localisation,
    /// The DXL-Pro mobility and status reads.
    Rotary,
    /// The linear manager's broadcast.
    Linear,
}

/// One timed fault.
#[derive(Clone, Debug, PartialEq)]
pub enum FaultKind {
    /// Press the E-STOP.
    Estop,
    /// Release it.
    EstopRelease,
    /// An actuator seizes where it is.
    ActuatorStuck(ActuatorId),
    /// An actuator loses power.
    ActuatorLimp(ActuatorId),
    /// Scale the body sensors' noise.
    SensorNoise(f64),
    /// A stream goes silent for a while (s).
    SensorDropout(SensorStream, f64),
    /// The link loses packets with this probability and delays them up to `jitter` (s), for a
    /// while (s) or to the end.
    PacketLoss {
        /// Loss probability.
        probability: f64,
        /// Largest delay (s).
        jitter: f64,
        /// How long (s); `None` to the end.
        duration: Option<f64>,
    },
    /// The link carries nothing for a while (s).
    LinkSilence(f64),
}

/// A fault and when it strikes.
#[derive(Clone, Debug, PartialEq)]
pub struct Fault {
    /// Time (s).
    pub at: f64,
    /// What.
    pub kind: FaultKind,
}

/// A comparison.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Comparison {
    /// `<`
    Less,
    /// `<=`
    LessOrEqual,
    /// `>`
    Greater,
    /// `>=`
    GreaterOrEqual,
}

impl Comparison {
    /// Whether `value op limit` holds.
    pub fn holds(self, value: f64, limit: f64) -> bool {
        match self {
            Self::Less => value < limit,
            Self::LessOrEqual => value <= limit,
            Self::Greater => value > limit,
            Self::GreaterOrEqual => value >= limit,
        }
    }

    /// The operator as written.
    pub fn symbol(self) -> &'static str {
        match self {
            Self::Less => "<",
            Self::LessOrEqual => "<=",
            Self::Greater => ">",
            Self::GreaterOrEqual => ">=",
        }
    }
}

/// A pass criterion: `metric op limit`.
#[derive(Clone, Debug, PartialEq)]
pub struct Criterion {
    /// The metric's name (see [`METRICS`]).
    pub metric: String,
    /// The comparison.
    pub op: Comparison,
    /// The limit.
    pub limit: f64,
}

impl Criterion {
    /// As written: `beta_min_deg > 0`.
    pub fn name(&self) -> String {
        format!("{} {} {}", self.metric, self.op.symbol(), self.limit)
    }
}

/// The scalar metrics a criterion may name; `energy_j.leg1_hip` and its kin name one actuator.
pub const METRICS: &[&str] = &[
    "body_drift_m",
    "body_speed_mean_mps",
    "distance_m",
    "beta_min_deg",
    "final_position_error_m",
    "final_yaw_error_deg",
    "heading_error_max_deg",
    "energy_j_total",
    "attitude_max_deg",
    "speed_final_mps",
    "task_done",
    "link_timeouts",
    "stability_stops",
    "parallelogram_error_max_deg",
    "final_x_m",
    "final_y_m",
    "final_z_m",
];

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
    /// Link timeout of the controller (s).
    pub link_timeout: f64,
    /// Stability floor of the controller (rad).
    pub beta_min: f64,
    /// The task.
    pub task: TaskSpec,
    /// Timed faults, in order.
    pub faults: Vec<Fault>,
    /// Pass criteria.
    pub criteria: Vec<Criterion>,
}

/// The 16 actuator names.
fn actuator(name: &str) -> Option<ActuatorId> {
    ActuatorId::all().find(|a| a.name() == name)
}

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
        let line_of = |offset: usize| text[..offset.min(text.len())].matches('\n').count() + 1;
        let fail = |offset: Option<usize>, field: &str, message: String| ScenarioError {
            path: path.to_path_buf(),
            line: offset.map(line_of),
            field: (!field.is_empty()).then(|| field.to_string()),
            message,
        };
        let file: ScenarioFile = toml::from_str(text)
            .map_err(|e| fail(e.span().map(|s| s.start), "", e.message().to_string()))?;
        let world = match &file.world {
            None => crate::default_world(),
            Some(w) => {
                let p = path.parent().unwrap_or(Path::new(".")).join(w.get_ref());
                World::load(&p).map_err(|e| fail(Some(w.span().start), "world", e.to_string()))?
            }
        };
        let duration = *file.duration_s.get_ref();
        if !(duration.is_finite() && duration > 0.0) {
            return Err(fail(
                Some(file.duration_s.span().start),
                "duration_s",
                format!("{duration} s is not a positive duration"),
            ));
        }
        let link = match &file.link {
            None => LinkSpec::InProcess,
            Some(l) => l
                .get_ref()
                .parse()
                .map_err(|m: String| fail(Some(l.span().start), "link", m))?,
        };
        let g = RoverGeometry::mammoth();
        let start = check_start(&file.start, &world, &g)
            .map_err(|(field, m)| fail(Some(file.start.span().start), &field, m))?;
        let beta_min = file.controller.beta_min_deg.unwrap_or(3.0);
        let link_timeout = file.controller.link_timeout_s.unwrap_or(0.5);
        if !(link_timeout.is_finite() && link_timeout > 0.0) {
            return Err(fail(
                None,
                "controller.link_timeout_s",
                "must be positive".into(),
            ));
        }
        let task = check_task(file.task.get_ref(), &g)
            .map_err(|(field, m)| fail(Some(file.task.span().start), &field, m))?;
        let mut faults = Vec::new();
        for (i, f) in file.faults.iter().enumerate() {
            let at = Some(f.span().start);
            let fault = check_fault(f.get_ref(), duration)
                .map_err(|(field, m)| fail(at, &format!("faults[{i}]{field}"), m))?;
            faults.push(fault);
        }
        faults.sort_by(|a, b| a.at.total_cmp(&b.at));
        let mut criteria = Vec::new();
        for (i, c) in file.criteria.iter().enumerate() {
            let criterion = parse_criterion(c.get_ref())
                .map_err(|m| fail(Some(c.span().start), &format!("criteria[{i}]"), m))?;
            criteria.push(criterion);
        }
        Ok(Self {
            name: file.name,
            description: file.description,
            source: path.to_path_buf(),
            world,
            seed: file.seed,
            duration,
            stop_when_done: file.stop_when_done,
            link,
            start,
            link_timeout,
            beta_min: beta_min.to_radians(),
            task,
            faults,
            criteria,
        })
    }
}

fn deg4(d: [f64; LEG_COUNT]) -> [f64; LEG_COUNT] {
    d.map(f64::to_radians)
}

type FieldError = (String, String);

fn check_start(
    s: &Spanned<StartFile>,
    world: &World,
    g: &RoverGeometry,
) -> Result<StartState, FieldError> {
    let s = s.get_ref();
    let e = |f: &str, m: String| (format!("start.{f}"), m);
    if !world.extent().contains(s.position[0], s.position[1]) {
        return Err(e(
            "position",
            format!(
                "{:?} is outside the world's extent {:?}",
                s.position, world.size
            ),
        ));
    }
    g.limits
        .check_hips(&deg4(s.hips_deg))
        .map_err(|o| e("hips_deg", o.to_string()))?;
    let ground = world.height_at(s.position[0], s.position[1]);
    let (z, thighs) = match (s.thighs_deg, s.height_m) {
        (Some(_), Some(_)) => {
            return Err(e(
                "thighs_deg",
                "give thighs_deg or height_m, not both".into(),
            ));
        }
        (Some(t), None) => {
            let t = deg4(t);
            g.limits
                .check_thighs(&t)
                .map_err(|o| e("thighs_deg", o.to_string()))?;
            // The lowest wheel touches the ground.
            let lowest = t.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            (ground + g.standing_height(lowest), Some(t))
        }
        (None, h) => {
            let h = h.unwrap_or(0.7);
            if g.thigh_for_standing_height(h).is_none() {
                return Err(e(
                    "height_m",
                    format!("{h} m cannot be stood at (the thighs reach 0.228..0.795 m)"),
                ));
            }
            (ground + h, None)
        }
    };
    Ok(StartState {
        pose: BodyPose::new(
            s.position[0],
            s.position[1],
            z,
            0.0,
            0.0,
            s.yaw_deg.to_radians(),
        ),
        hips: deg4(s.hips_deg),
        thighs,
        steer: deg4(s.steer_deg),
    })
}

fn check_raised(
    leg: Option<usize>,
    thigh: Option<f64>,
    g: &RoverGeometry,
) -> Result<Option<(usize, f64)>, String> {
    match (leg, thigh) {
        (None, None) => Ok(None),
        (Some(l), t) if (1..=LEG_COUNT).contains(&l) => {
            let q = t.map_or(g.limits.thigh_min, f64::to_radians);
            g.limits
                .check_thigh(l - 1, q)
                .map(|q| Some((l - 1, q)))
                .map_err(|o| format!("raised {o}"))
        }
        (Some(l), _) => Err(format!("there is no leg {l}: legs are numbered 1 to 4")),
        (None, Some(_)) => Err("raised_thigh_deg needs raised_leg".into()),
    }
}

fn check_task(t: &TaskFile, g: &RoverGeometry) -> Result<TaskSpec, FieldError> {
    use mammoth_control::path_follower::Waypoint;
    match t {
        TaskFile::Hold => Ok(TaskSpec::Hold),
        TaskFile::Teleop { timeline } => {
            let mut steps = Vec::new();
            for (i, s) in timeline.iter().enumerate() {
                let f = |field: &str| format!("task.timeline[{i}].{field}");
                if let Some(prev) = steps.last().map(|p: &TeleopStep| p.at)
                    && s.at_s < prev
                {
                    return Err((f("at_s"), format!("{} s comes before {prev} s", s.at_s)));
                }
                let raised = check_raised(s.raised_leg, s.raised_thigh_deg, g)
                    .map_err(|m| (f("raised_leg"), m))?;
                steps.push(TeleopStep {
                    at: s.at_s,
                    velocity: s.velocity_mps,
                    yaw_rate: s.yaw_rate_dps.to_radians(),
                    hips: s.hips_deg.map(deg4),
                    hip_rate: s.hip_rate_dps.to_radians(),
                    height: s.height_m,
                    raised,
                });
            }
            if steps.is_empty() {
                return Err(("task.timeline".into(), "is empty".into()));
            }
            Ok(TaskSpec::Teleop(steps))
        }
        TaskFile::Waypoints {
            waypoints,
            max_speed_mps,
            max_yaw_rate_dps,
            epsilon,
        } => {
            let mut out = Vec::new();
            for (i, w) in waypoints.iter().enumerate() {
                let raised = check_raised(w.raised_leg, w.raised_thigh_deg, g)
                    .map_err(|m| (format!("task.waypoints[{i}].raised_leg"), m))?;
                out.push(Waypoint {
                    position: [w.x, w.y],
                    height: w.height_m,
                    yaw: w.yaw_deg.to_radians(),
                    hips: deg4(w.hips_deg),
                    raised,
                });
            }
            if out.is_empty() {
                return Err(("task.waypoints".into(), "is empty".into()));
            }
            Ok(TaskSpec::Waypoints {
                waypoints: out,
                max_speed: *max_speed_mps,
                max_yaw_rate: max_yaw_rate_dps.to_radians(),
                epsilon: *epsilon,
            })
        }
        TaskFile::Trial { number, t1, side_m } => {
            if !(1..=5).contains(number) {
                return Err((
                    "task.number".into(),
                    format!("there is no trial {number}: 1 to 5"),
                ));
            }
            Ok(TaskSpec::Trial {
                number: *number,
                t1: *t1,
                side: *side_m,
            })
        }
    }
}

fn check_fault(f: &FaultFile, duration: f64) -> Result<Fault, FieldError> {
    let field = |n: &str| format!(".{n}");
    let (at, kind) = match f {
        FaultFile::Estop { at_s } => (*at_s, FaultKind::Estop),
        FaultFile::EstopRelease { at_s } => (*at_s, FaultKind::EstopRelease),
        FaultFile::ActuatorStuck { at_s, actuator: a }
        | FaultFile::ActuatorLimp { at_s, actuator: a } => {
            let id = actuator(a).ok_or_else(|| {
                (
                    field("actuator"),
                    format!("no actuator `{a}`: they are leg1_hip .. leg4_wheel (hip, thigh, steer, wheel)"),
                )
            })?;
            let kind = if matches!(f, FaultFile::ActuatorStuck { .. }) {
                FaultKind::ActuatorStuck(id)
            } else {
                FaultKind::ActuatorLimp(id)
            };
            (*at_s, kind)
        }
        FaultFile::SensorNoise { at_s, factor } => {
            if !(factor.is_finite() && *factor >= 0.0) {
                return Err((field("factor"), "must be >= 0".into()));
            }
            (*at_s, FaultKind::SensorNoise(*factor))
        }
        FaultFile::SensorDropout {
            at_s,
            sensor,
            duration_s,
        } => {
            let s = match sensor.as_str() {
                "imu" => SensorStream::Imu,
                "localisation" => SensorStream::Localisation,
                "rotary" => SensorStream::Rotary,
                "linear" => SensorStream::Linear,
                other => {
                    return Err((
                        field("sensor"),
                        format!("no sensor `{other}`: imu, localisation, rotary or linear"),
                    ));
                }
            };
            (*at_s, FaultKind::SensorDropout(s, *duration_s))
        }
        FaultFile::PacketLoss {
            at_s,
            probability,
            jitter_s,
            duration_s,
        } => {
            if !(0.0..=1.0).contains(probability) {
                return Err((
                    field("probability"),
                    format!("{probability} is not in 0..1"),
                ));
            }
            if !(jitter_s.is_finite() && *jitter_s >= 0.0) {
                return Err((field("jitter_s"), "must be >= 0".into()));
            }
            let kind = FaultKind::PacketLoss {
                probability: *probability,
                jitter: *jitter_s,
                duration: *duration_s,
            };
            (*at_s, kind)
        }
        FaultFile::LinkSilence { at_s, duration_s } => (*at_s, FaultKind::LinkSilence(*duration_s)),
    };
    if !(at.is_finite() && (0.0..=duration).contains(&at)) {
        return Err((
            field("at_s"),
            format!("{at} s is outside the run (0..{duration} s)"),
        ));
    }
    Ok(Fault { at, kind })
}

fn parse_criterion(text: &str) -> Result<Criterion, String> {
    let mut parts = text.split_whitespace();
    let (Some(metric), Some(op), Some(limit), None) =
        (parts.next(), parts.next(), parts.next(), parts.next())
    else {
        return Err(format!(
            "`{text}` is not `METRIC OP VALUE`, e.g. `beta_min_deg > 0`"
        ));
    };
    let known = METRICS.contains(&metric)
        || metric
            .strip_prefix("energy_j.")
            .is_some_and(|a| actuator(a).is_some());
    if !known {
        return Err(format!(
            "unknown metric `{metric}`; known: {}, energy_j.leg1_hip .. energy_j.leg4_wheel",
            METRICS.join(", ")
        ));
    }
    let op = match op {
        "<" => Comparison::Less,
        "<=" => Comparison::LessOrEqual,
        ">" => Comparison::Greater,
        ">=" => Comparison::GreaterOrEqual,
        other => return Err(format!("unknown comparison `{other}`: use <, <=, > or >=")),
    };
    let limit: f64 = limit
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite())
        .ok_or_else(|| format!("`{limit}` is not a number"))?;
    Ok(Criterion {
        metric: metric.to_string(),
        op,
        limit,
    })
}
