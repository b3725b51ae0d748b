//! The TOML layout of a scenario file (serde; unknown fields are refused). Degrees where a
//! field's name says `_deg` or `_dps`, seconds for `_s`, metres for `_m` and `_mps`. Absent
//! numbers take their defaults from the controller's own configuration (one place each), and
//! every number is checked against its range afterwards, in [`super::check`].

use mammoth_kinematics::LEG_COUNT;
use serde::Deserialize;
use toml::Spanned;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ScenarioFile {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub world: Option<Spanned<String>>,
    /// The soil, in place of the world's: a table like a world file's `[soil]`.
    #[serde(default)]
    pub soil: Option<Spanned<toml::Value>>,
    /// The localisation's ceiling, in place of the world's: a table like a world file's
    /// `[ceiling]`.
    #[serde(default)]
    pub ceiling: Option<Spanned<toml::Value>>,
    pub seed: Option<u64>,
    pub duration_s: Spanned<f64>,
    pub link: Option<Spanned<String>>,
    #[serde(default)]
    pub stop_when_done: bool,
    pub start: Spanned<StartFile>,
    /// The rover as built: its units and its thighs' drive.
    #[serde(default)]
    pub rover: Option<Spanned<RoverFile>>,
    #[serde(default)]
    pub controller: Option<Spanned<ControllerFile>>,
    pub task: Spanned<TaskFile>,
    #[serde(default)]
    pub camera: Option<Spanned<CameraFile>>,
    #[serde(default)]
    pub sensors: Option<Spanned<SensorsFile>>,
    #[serde(default)]
    pub faults: Vec<Spanned<FaultFile>>,
    #[serde(default)]
    pub criteria: Vec<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct StartFile {
    pub position: [f64; 2],
    #[serde(default)]
    pub yaw_deg: f64,
    /// The body's pitch at the start (deg, positive nose down), to stand across a slope.
    #[serde(default)]
    pub pitch_deg: f64,
    pub height_m: Option<f64>,
    #[serde(default)]
    pub hips_deg: [f64; LEG_COUNT],
    pub thighs_deg: Option<[f64; LEG_COUNT]>,
    #[serde(default)]
    pub steer_deg: [f64; LEG_COUNT],
}

/// `[rover]`: which rover of the build this is.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RoverFile {
    /// The seed the 16 units are drawn from.
    pub units_seed: Option<u64>,
    /// The spreads' scale: 0 gives identical nominal units, 1 the stated spreads.
    pub spread: Option<f64>,
    /// The thighs' dead zone (mm of stroke).
    pub thigh_backlash_mm: Option<f64>,
    /// The thighs' axial drive stiffness (N/um).
    pub thigh_stiffness_n_per_um: Option<f64>,
    /// Units set outright: `[rover.units.leg2_hip] gear_friction_nm = 2.0`.
    #[serde(default)]
    pub units: std::collections::BTreeMap<String, std::collections::BTreeMap<String, f64>>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ControllerFile {
    /// Every stream's timeout at once.
    pub link_timeout_s: Option<f64>,
    pub rotary_timeout_s: Option<f64>,
    pub linear_timeout_s: Option<f64>,
    pub imu_timeout_s: Option<f64>,
    pub localisation_timeout_s: Option<f64>,
    pub beta_min_deg: Option<f64>,
    /// Frame-to-frame ICP in the terrain mapping.
    pub icp: Option<bool>,
    /// How the thighs are driven: `constant_speed`, `pwm_limited` or `synchronised`.
    pub thigh_control: Option<Spanned<String>>,
    /// How the estimator fuses the localisation: `rover_ekf` (a plan task's default) or
    /// `odometry_weighted` (every other task's).
    pub localisation_fusion: Option<Spanned<String>>,
}

/// The RGB-D camera on the mast: fitted by a `[camera]` section or by a suspension task.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CameraFile {
    pub enabled: Option<bool>,
    /// Width and height (pixels).
    pub resolution: Option<[f64; 2]>,
    /// Scale of the published depth noise.
    pub noise_scale: Option<f64>,
}

/// The body sensors' noise, as multiples of the modelled figures.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SensorsFile {
    /// The ceiling localisation's (+-10 cm at 1).
    pub localisation_noise_scale: Option<f64>,
    /// The IMU's.
    pub imu_noise_scale: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub(crate) enum TaskFile {
    // A struct variant, not a unit one: serde lets a unit variant of an internally tagged enum
    // take any other field silently.
    Hold {},
    // (Steps and waypoints are inline tables, where toml cannot give spans: their errors name
    // the index and point at the task.)
    Teleop {
        timeline: Vec<TeleopStepFile>,
    },
    Waypoints {
        waypoints: Vec<WaypointFile>,
        max_speed_mps: Option<f64>,
        max_yaw_rate_dps: Option<f64>,
        epsilon: Option<f64>,
    },
    Trial {
        number: u8,
        t1: [f64; 2],
        side_m: Option<f64>,
    },
    Plan(Box<PlanTaskFile>),
    Rowing {
        #[serde(default)]
        direction_deg: f64,
        cycles: Option<f64>,
        distance_m: Option<f64>,
        hip_rate_dps: Option<f64>,
    },
    Inchworming {
        #[serde(default)]
        direction_deg: f64,
        cycles: Option<f64>,
        distance_m: Option<f64>,
        thigh_rate_mm_s: Option<f64>,
    },
    Suspension {
        velocity_mps: f64,
        distance_m: f64,
        lookahead_m: Option<f64>,
        gain: Option<f64>,
        start_after_m: Option<f64>,
        articulated: Option<bool>,
    },
}

/// A `plan` task: a plan file, or a planner with the settings of `mammoth plan` over the
/// world's `[planning]` section; and the follower's limits.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PlanTaskFile {
    pub plan_file: Option<String>,
    pub planner: Option<String>,
    pub samples: Option<u64>,
    pub sub_samples: Option<u64>,
    pub beta_min_deg: Option<f64>,
    pub r_tunnel_kj: Option<f64>,
    pub r_singe_m: Option<f64>,
    pub ell: Option<f64>,
    /// Equality constraints: dimension = value (deg for yaw and hips, m for x, y, z).
    pub fix: Option<std::collections::BTreeMap<String, f64>>,
    pub feedback_sampling: Option<bool>,
    pub planner_seed: Option<u64>,
    pub time_limit_s: Option<f64>,
    pub max_speed_mps: Option<f64>,
    pub max_yaw_rate_dps: Option<f64>,
    pub epsilon: Option<f64>,
    pub lookahead: Option<f64>,
    pub stall_s: Option<f64>,
    /// Plan again from the estimate when the follower stops (off by default).
    pub replan_on_stop: Option<bool>,
    /// The most replans (3).
    pub max_replans: Option<u32>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TeleopStepFile {
    pub at_s: f64,
    #[serde(default)]
    pub velocity_mps: [f64; 2],
    #[serde(default)]
    pub yaw_rate_dps: f64,
    pub hips_deg: Option<[f64; LEG_COUNT]>,
    pub hip_rate_dps: Option<f64>,
    pub height_m: Option<f64>,
    pub raised_leg: Option<usize>,
    pub raised_thigh_deg: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct WaypointFile {
    pub x: f64,
    pub y: f64,
    #[serde(default)]
    pub yaw_deg: f64,
    pub height_m: f64,
    #[serde(default)]
    pub hips_deg: [f64; LEG_COUNT],
    pub raised_leg: Option<usize>,
    pub raised_thigh_deg: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub(crate) enum FaultFile {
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
    LocalisationBias {
        at_s: f64,
        x_m: f64,
        y_m: f64,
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
