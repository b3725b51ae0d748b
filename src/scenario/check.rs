//! Checking a parsed scenario file: every number against its range (NaN and infinities are
//! refused everywhere), every pose against the world and the joint limits, before anything runs.
//! An error names the field (`task.timeline[2].hip_rate_dps`) and where it is in the file.

use mammoth_control::estimator::{EstimatorConfig, Fusion};
use mammoth_control::mobility_modes::{Extent, Inchworming, MobilityMode, Rowing, rowing};
use mammoth_control::path_follower::{FollowerConfig, Waypoint};
use mammoth_control::{ControllerConfig, DXL_NO_LOAD_SPEED};
use mammoth_kinematics::{BodyPose, LEG_COUNT, RoverGeometry};
use mammoth_world::World;
use toml::Spanned;

use super::file::{
    CameraFile, ControllerFile, FaultFile, RoverFile, SensorsFile, StartFile, TaskFile,
};
use super::{TaskSpec, TeleopStep};
use crate::hardware::faults::{Fault, FaultKind, SensorStream};
use crate::twin::{ActuatorId, RoverBuild, StartState};
use mammoth_control::suspension::SuspensionConfig;
use mammoth_perception::{DepthCamera, Resolution};

/// The longest run a scenario may ask for (s): a day. Metrics and recordings grow with it.
pub const MAX_DURATION_S: f64 = 86_400.0;
/// The fastest a wheel can roll (m/s): the DXL-Pro's no-load speed on the 0.1 m wheel.
pub const MAX_WHEEL_SPEED_MPS: f64 = DXL_NO_LOAD_SPEED * 0.1;
/// The fastest yaw rate a request may ask for (deg/s): the wheels' top speed on the nearest a
/// contact comes to the body's centre with the hips folded, about 0.3 m.
pub const MAX_YAW_RATE_DPS: f64 = 66.0;
/// The fastest a hip can turn (deg/s): the DXL-Pro's no-load speed.
pub const MAX_HIP_RATE_DPS: f64 = DXL_NO_LOAD_SPEED * 180.0 / std::f64::consts::PI;
/// The longest a silence limit may be (s).
pub const MAX_TIMEOUT_S: f64 = 60.0;

/// What is wrong, in which field, and where in the file (a byte offset), if known.
#[derive(Debug)]
pub(crate) struct Bad {
    pub field: String,
    pub message: String,
    pub at: Option<usize>,
}

impl Bad {
    pub(crate) fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
            at: None,
        }
    }

    fn at<T>(mut self, spanned: &Spanned<T>) -> Self {
        self.at = self.at.or(Some(spanned.span().start));
        self
    }
}

pub(crate) type Checked<T> = Result<T, Bad>;

/// A bound as people read it: at most four decimals.
fn show(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// `value` if it is a number in `lo..=hi`, else an error naming `field` and its unit.
pub(crate) fn in_range(field: &str, value: f64, lo: f64, hi: f64, unit: &str) -> Checked<f64> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(value)
    } else {
        Err(Bad::new(
            field,
            format!(
                "{value} {unit} is not in {}..={} {unit}",
                show(lo),
                show(hi)
            ),
        ))
    }
}

/// `value` if it is a number in `(0, hi]`.
pub(crate) fn positive(field: &str, value: f64, hi: f64, unit: &str) -> Checked<f64> {
    if value.is_finite() && value > 0.0 && value <= hi {
        Ok(value)
    } else {
        Err(Bad::new(
            field,
            format!("{value} {unit} is not in (0, {}] {unit}", show(hi)),
        ))
    }
}

fn each<const N: usize>(
    field: &str,
    values: [f64; N],
    check: impl Fn(&str, f64) -> Checked<f64>,
) -> Checked<[f64; N]> {
    for (i, v) in values.iter().enumerate() {
        check(&format!("{field}[{i}]"), *v)?;
    }
    Ok(values)
}

fn deg4(d: [f64; LEG_COUNT]) -> [f64; LEG_COUNT] {
    d.map(f64::to_radians)
}

fn inside(field: &str, world: &World, p: [f64; 2]) -> Checked<[f64; 2]> {
    if p.iter().all(|v| v.is_finite()) && world.extent().contains(p[0], p[1]) {
        Ok(p)
    } else {
        Err(Bad::new(
            field,
            format!(
                "{p:?} is outside the world's extent (0..{}, 0..{} m)",
                world.size[0], world.size[1]
            ),
        ))
    }
}

fn hips(field: &str, g: &RoverGeometry, degrees: [f64; LEG_COUNT]) -> Checked<[f64; LEG_COUNT]> {
    let q = deg4(degrees);
    g.limits
        .check_hips(&q)
        .map_err(|o| Bad::new(field, o.to_string()))?;
    Ok(q)
}

fn standable(field: &str, g: &RoverGeometry, h: f64) -> Checked<f64> {
    match g.thigh_for_standing_height(h) {
        Some(_) => Ok(h),
        None => {
            let (lo, hi) = (
                g.standing_height(g.limits.thigh_min),
                g.standing_height(g.limits.thigh_max),
            );
            Err(Bad::new(
                field,
                format!("{h} m cannot be stood at (the thighs reach {lo:.3}..={hi:.3} m)"),
            ))
        }
    }
}

/// The run's duration (s).
pub(crate) fn duration(d: &Spanned<f64>) -> Checked<f64> {
    positive("duration_s", *d.get_ref(), MAX_DURATION_S, "s").map_err(|b| b.at(d))
}

/// The controller's settings over its defaults.
/// The controller's configuration; a plan task's estimator fuses the localisation as the rover's
/// did in ch. 7 unless the file says otherwise.
pub(crate) fn controller(
    file: Option<&Spanned<ControllerFile>>,
    task: &TaskSpec,
) -> Checked<ControllerConfig> {
    let mut c = ControllerConfig::default();
    if matches!(task, TaskSpec::Plan(_)) {
        c.estimator = EstimatorConfig::of(Fusion::RoverEkf);
    }
    let Some(spanned) = file else {
        return Ok(c);
    };
    let f = spanned.get_ref();
    let timeout =
        |name: &str, v: f64| positive(&format!("controller.{name}"), v, MAX_TIMEOUT_S, "s");
    let wrap = |r: Checked<()>| r.map_err(|b| b.at(spanned));
    wrap((|| -> Checked<()> {
        if let Some(t) = f.link_timeout_s {
            c.timeouts = mammoth_control::StreamTimeouts::all(timeout("link_timeout_s", t)?);
        }
        for (name, value, slot) in [
            (
                "rotary_timeout_s",
                f.rotary_timeout_s,
                &mut c.timeouts.rotary,
            ),
            (
                "linear_timeout_s",
                f.linear_timeout_s,
                &mut c.timeouts.linear,
            ),
            ("imu_timeout_s", f.imu_timeout_s, &mut c.timeouts.imu),
            (
                "localisation_timeout_s",
                f.localisation_timeout_s,
                &mut c.timeouts.localisation,
            ),
        ] {
            if let Some(v) = value {
                *slot = timeout(name, v)?;
            }
        }
        if let Some(b) = f.beta_min_deg {
            let b = in_range("controller.beta_min_deg", b, 0.0, 89.0, "deg")?;
            c.beta_min = b.to_radians();
        }
        if f.icp == Some(true) {
            c.mapping.icp = Some(mammoth_perception::IcpConfig::default());
        }
        if let Some(name) = &f.thigh_control {
            c.teleop.thigh_control = name
                .get_ref()
                .parse()
                .map_err(|m: String| Bad::new("controller.thigh_control", m).at(name))?;
        }
        if let Some(name) = &f.localisation_fusion {
            let fusion = Fusion::from_name(name.get_ref()).ok_or_else(|| {
                Bad::new(
                    "controller.localisation_fusion",
                    format!(
                        "no fusion `{}`: rover_ekf or odometry_weighted",
                        name.get_ref()
                    ),
                )
                .at(name)
            })?;
            c.estimator = EstimatorConfig::of(fusion);
        }
        Ok(())
    })())?;
    Ok(c)
}

/// The rover the `[rover]` table builds: MAMMOTH's units drawn from its seed at its spread,
/// units set outright over them, and its thighs' drive.
pub(crate) fn rover(file: Option<&Spanned<RoverFile>>) -> Checked<RoverBuild> {
    use crate::twin::actuators::units::{DEFAULT_UNITS_SEED, MAX_SPREAD, RoverUnits, UnitField};
    let mut build = RoverBuild::default();
    let Some(spanned) = file else {
        return Ok(build);
    };
    let f = spanned.get_ref();
    let wrap = |r: Checked<()>| r.map_err(|b| b.at(spanned));
    wrap((|| -> Checked<()> {
        let spread = match f.spread {
            Some(v) => in_range("rover.spread", v, 0.0, MAX_SPREAD, "")?,
            None => 1.0,
        };
        let seed = f.units_seed.unwrap_or(DEFAULT_UNITS_SEED);
        let radius = build.geometry.wheel_radius;
        build.units = RoverUnits::drawn(seed, spread, radius);
        if let Some(b) = f.thigh_backlash_mm {
            build.thigh_drive.backlash =
                in_range("rover.thigh_backlash_mm", b, 0.0, 5.0, "mm")? * 1e-3;
        }
        if let Some(k) = f.thigh_stiffness_n_per_um {
            build.thigh_drive.axial_stiffness =
                in_range("rover.thigh_stiffness_n_per_um", k, 1.0, 1000.0, "N/um")? * 1e6;
        }
        for (name, fields) in &f.units {
            let id = ActuatorId::from_name(name).ok_or_else(|| {
                Bad::new(
                    format!("rover.units.{name}"),
                    "not an actuator: leg1..leg4 _hip, _thigh, _steer or _wheel",
                )
            })?;
            for (key, value) in fields {
                let field = format!("rover.units.{name}.{key}");
                let known = UnitField::from_key(key).ok_or_else(|| {
                    let keys: Vec<&str> = UnitField::ALL.iter().map(|f| f.key()).collect();
                    Bad::new(&field, format!("unknown; a unit has {}", keys.join(", ")))
                })?;
                if !build.units.set(id, known, *value) {
                    return Err(Bad::new(&field, format!("a {name} has no {key}")));
                }
            }
        }
        build
            .units
            .check(radius)
            .map_err(|e| Bad::new(format!("rover.units.{}", e.field), e.message))
    })())?;
    Ok(build)
}

/// The start state on `world`.
pub(crate) fn start(
    s: &Spanned<StartFile>,
    world: &World,
    g: &RoverGeometry,
) -> Checked<StartState> {
    check_start(s.get_ref(), world, g).map_err(|b| b.at(s))
}

fn check_start(s: &StartFile, world: &World, g: &RoverGeometry) -> Checked<StartState> {
    let position = inside("start.position", world, s.position)?;
    let yaw = in_range("start.yaw_deg", s.yaw_deg, -360.0, 360.0, "deg")?;
    let pitch = in_range("start.pitch_deg", s.pitch_deg, -30.0, 30.0, "deg")?;
    let hips = hips("start.hips_deg", g, s.hips_deg)?;
    let steer = each("start.steer_deg", s.steer_deg, |f, v| {
        in_range(f, v, -360.0, 360.0, "deg")
    })?;
    let ground = world.height_at(position[0], position[1]);
    let (z, thighs) = match (s.thighs_deg, s.height_m) {
        (Some(_), Some(_)) => {
            return Err(Bad::new(
                "start.thighs_deg",
                "give thighs_deg or height_m, not both",
            ));
        }
        (Some(t), None) => {
            let t = deg4(t);
            g.limits
                .check_thighs(&t)
                .map_err(|o| Bad::new("start.thighs_deg", o.to_string()))?;
            // The lowest wheel touches the ground.
            let lowest = t.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            (ground + g.standing_height(lowest), Some(t))
        }
        (None, h) => {
            let h = standable("start.height_m", g, h.unwrap_or(0.7))?;
            (ground + h, None)
        }
    };
    Ok(StartState {
        pose: BodyPose::new(
            position[0],
            position[1],
            z,
            0.0,
            pitch.to_radians(),
            yaw.to_radians(),
        ),
        hips,
        thighs,
        steer: deg4(steer),
    })
}

fn raised(
    field: &str,
    leg: Option<usize>,
    thigh: Option<f64>,
    g: &RoverGeometry,
) -> Checked<Option<(usize, f64)>> {
    match (leg, thigh) {
        (None, None) => Ok(None),
        (Some(l), t) if (1..=LEG_COUNT).contains(&l) => {
            let q = t.map_or(g.limits.thigh_min, f64::to_radians);
            g.limits
                .check_thigh(l - 1, q)
                .map(|q| Some((l - 1, q)))
                .map_err(|o| Bad::new(format!("{field}.raised_thigh_deg"), format!("raised {o}")))
        }
        (Some(l), _) => Err(Bad::new(
            format!("{field}.raised_leg"),
            format!("there is no leg {l}: legs are numbered 1 to 4"),
        )),
        (None, Some(_)) => Err(Bad::new(
            format!("{field}.raised_thigh_deg"),
            "raised_thigh_deg needs raised_leg",
        )),
    }
}

/// The task, on `world`, within a run of `duration` s.
pub(crate) fn task(
    t: &Spanned<TaskFile>,
    world: &World,
    g: &RoverGeometry,
    duration: f64,
    scenario: &std::path::Path,
) -> Checked<TaskSpec> {
    check_task(t.get_ref(), world, g, duration, scenario).map_err(|b| b.at(t))
}

fn check_task(
    t: &TaskFile,
    world: &World,
    g: &RoverGeometry,
    duration: f64,
    scenario: &std::path::Path,
) -> Checked<TaskSpec> {
    let follower = FollowerConfig::default();
    match t {
        TaskFile::Plan(p) => super::check_plan::plan_task(p, world, g, scenario),
        TaskFile::Hold {} => Ok(TaskSpec::Hold),
        TaskFile::Teleop { timeline } => {
            let mut steps: Vec<TeleopStep> = Vec::new();
            for (i, s) in timeline.iter().enumerate() {
                let f = |field: &str| format!("task.timeline[{i}].{field}");
                let step = (|| -> Checked<TeleopStep> {
                    let at = in_range(&f("at_s"), s.at_s, 0.0, duration, "s")?;
                    if let Some(prev) = steps.last().map(|p| p.at)
                        && at < prev
                    {
                        return Err(Bad::new(f("at_s"), format!("{at} s comes before {prev} s")));
                    }
                    let v = each(&f("velocity_mps"), s.velocity_mps, |f, v| {
                        in_range(f, v, -MAX_WHEEL_SPEED_MPS, MAX_WHEEL_SPEED_MPS, "m/s")
                    })?;
                    if v[0].hypot(v[1]) > MAX_WHEEL_SPEED_MPS {
                        return Err(Bad::new(
                            f("velocity_mps"),
                            format!(
                                "{v:?} is faster than the wheels' {MAX_WHEEL_SPEED_MPS:.3} m/s"
                            ),
                        ));
                    }
                    let yaw_rate = in_range(
                        &f("yaw_rate_dps"),
                        s.yaw_rate_dps,
                        -MAX_YAW_RATE_DPS,
                        MAX_YAW_RATE_DPS,
                        "deg/s",
                    )?;
                    let hips = s.hips_deg.map(|h| hips(&f("hips_deg"), g, h)).transpose()?;
                    let hip_rate = match s.hip_rate_dps {
                        Some(r) => in_range(&f("hip_rate_dps"), r, 0.0, MAX_HIP_RATE_DPS, "deg/s")?
                            .to_radians(),
                        None => follower.max_hip_rate,
                    };
                    let height = s
                        .height_m
                        .map(|h| standable(&f("height_m"), g, h))
                        .transpose()?;
                    Ok(TeleopStep {
                        at,
                        velocity: v,
                        yaw_rate: yaw_rate.to_radians(),
                        hips,
                        hip_rate,
                        height,
                        raised: raised(
                            &format!("task.timeline[{i}]"),
                            s.raised_leg,
                            s.raised_thigh_deg,
                            g,
                        )?,
                    })
                })()?;
                steps.push(step);
            }
            if steps.is_empty() {
                return Err(Bad::new("task.timeline", "is empty"));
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
                let f = |field: &str| format!("task.waypoints[{i}].{field}");
                let waypoint = (|| -> Checked<Waypoint> {
                    let position = inside(&f("x"), world, [w.x, w.y])?;
                    Ok(Waypoint {
                        position,
                        height: standable(&f("height_m"), g, w.height_m)?,
                        yaw: in_range(&f("yaw_deg"), w.yaw_deg, -3600.0, 3600.0, "deg")?
                            .to_radians(),
                        hips: hips(&f("hips_deg"), g, w.hips_deg)?,
                        raised: raised(
                            &format!("task.waypoints[{i}]"),
                            w.raised_leg,
                            w.raised_thigh_deg,
                            g,
                        )?,
                    })
                })()?;
                out.push(waypoint);
            }
            if out.is_empty() {
                return Err(Bad::new("task.waypoints", "is empty"));
            }
            let max_speed = match max_speed_mps {
                Some(v) => positive("task.max_speed_mps", *v, MAX_WHEEL_SPEED_MPS, "m/s")?,
                None => follower.max_speed,
            };
            let max_yaw_rate = match max_yaw_rate_dps {
                Some(v) => {
                    positive("task.max_yaw_rate_dps", *v, MAX_YAW_RATE_DPS, "deg/s")?.to_radians()
                }
                None => follower.max_yaw_rate,
            };
            let epsilon = match epsilon {
                Some(e) => positive("task.epsilon", *e, 1.0, "(m and rad summed)")?,
                None => follower.epsilon,
            };
            Ok(TaskSpec::Waypoints {
                waypoints: out,
                max_speed,
                max_yaw_rate,
                epsilon,
            })
        }
        TaskFile::Rowing {
            direction_deg,
            cycles,
            distance_m,
            hip_rate_dps,
        } => {
            let psi = in_range("task.direction_deg", *direction_deg, -360.0, 360.0, "deg")?;
            let extent = mode_extent(*cycles, *distance_m)?;
            let rate = match hip_rate_dps {
                Some(r) => positive("task.hip_rate_dps", *r, MAX_HIP_RATE_DPS, "deg/s")?,
                None => rowing::HIP_RATE_MAX.to_degrees(),
            };
            Ok(TaskSpec::Mode(Box::new(MobilityMode::Rowing(Rowing::new(
                psi.to_radians(),
                rate.to_radians(),
                extent,
            )))))
        }
        TaskFile::Inchworming {
            direction_deg,
            cycles,
            distance_m,
            thigh_rate_mm_s,
        } => {
            let psi = in_range("task.direction_deg", *direction_deg, -360.0, 360.0, "deg")?;
            let extent = mode_extent(*cycles, *distance_m)?;
            let max_mm_s = mammoth_control::BALLSCREW_MAX_SPEED * 1e3;
            let rate = match thigh_rate_mm_s {
                Some(r) => positive("task.thigh_rate_mm_s", *r, max_mm_s, "mm/s")?,
                None => max_mm_s,
            };
            Ok(TaskSpec::Mode(Box::new(MobilityMode::Inchworming(
                Inchworming::new(psi.to_radians(), rate * 1e-3, extent),
            ))))
        }
        TaskFile::Suspension {
            velocity_mps,
            distance_m,
            lookahead_m,
            gain,
            start_after_m,
            articulated,
        } => {
            let velocity = in_range("task.velocity_mps", *velocity_mps, -0.3, 0.3, "m/s")?;
            if velocity == 0.0 {
                return Err(Bad::new("task.velocity_mps", "0 m/s drives nowhere"));
            }
            let distance = positive("task.distance_m", *distance_m, 100.0, "m")?;
            let lookahead = match lookahead_m {
                Some(d) => positive("task.lookahead_m", *d, 2.0, "m")?,
                None => SUSPENSION_LOOKAHEAD_M,
            };
            let gain = match gain {
                Some(k) => in_range("task.gain", *k, 0.0, 10.0, "1/s")?,
                None => SUSPENSION_GAIN,
            };
            let start_after = match start_after_m {
                Some(d) => in_range("task.start_after_m", *d, 0.0, distance, "m")?,
                None => 0.0,
            };
            Ok(TaskSpec::Suspension(SuspensionConfig {
                velocity,
                distance,
                lookahead,
                gain,
                start_after,
                articulated: articulated.unwrap_or(true),
            }))
        }
        TaskFile::Trial { number, t1, side_m } => {
            if !(1..=5).contains(number) {
                return Err(Bad::new(
                    "task.number",
                    format!("there is no trial {number}: 1 to 5"),
                ));
            }
            let t1 = inside("task.t1", world, *t1)?;
            let side = in_range("task.side_m", side_m.unwrap_or(1.0), 0.1, 10.0, "m")?;
            // The square T1, T1 + (side, 0), T1 + (side, -side), T1 + (0, -side) (sec. 5.1).
            for corner in [
                [t1[0] + side, t1[1]],
                [t1[0] + side, t1[1] - side],
                [t1[0], t1[1] - side],
            ] {
                inside("task.side_m", world, corner).map_err(|b| Bad {
                    message: format!("the trial's square reaches {corner:?}: {}", b.message),
                    ..b
                })?;
            }
            Ok(TaskSpec::Trial {
                number: *number,
                t1,
                side,
            })
        }
    }
}

/// A mode's `cycles` (a whole number from 1) or `distance_m`: exactly one.
/// d_look when a suspension task names none (m): trials 2 and 3 of sec. 5.3.
pub const SUSPENSION_LOOKAHEAD_M: f64 = 0.1;
/// K_r of eq. 4.41 when a suspension task names none (1/s). The thesis gives no value; 2/s
/// closes a height error in about half a second, ten control cycles, well inside the stability
/// of a 20 Hz loop and slower than the thighs' full rate needs for a few centimetres.
pub const SUSPENSION_GAIN: f64 = 2.0;

/// The RGB-D camera a scenario fits: its `[camera]` section, or the default camera when the
/// task is a suspension (which needs the map), or none.
pub(crate) fn camera(
    file: Option<&Spanned<CameraFile>>,
    task: &TaskSpec,
) -> Checked<Option<DepthCamera>> {
    let wanted = matches!(task, TaskSpec::Suspension(_));
    let Some(spanned) = file else {
        return Ok(wanted.then(DepthCamera::default));
    };
    let f = spanned.get_ref();
    (|| -> Checked<Option<DepthCamera>> {
        if f.enabled == Some(false) {
            return Ok(None);
        }
        let mut c = DepthCamera::default();
        if let Some([w, h]) = f.resolution {
            let side = |name: &str, v: f64, hi: f64| -> Checked<u16> {
                let v = in_range(name, v, 1.0, hi, "pixels")?;
                if v.fract() != 0.0 {
                    return Err(Bad::new(name, format!("{v} is not a whole number")));
                }
                Ok(v as u16)
            };
            c.resolution = Resolution {
                width: side("camera.resolution[0]", w, 640.0)?,
                height: side("camera.resolution[1]", h, 480.0)?,
            };
        }
        if let Some(n) = f.noise_scale {
            c.noise_scale = in_range("camera.noise_scale", n, 0.0, 100.0, "x")?;
        }
        Ok(Some(c))
    })()
    .map_err(|b| b.at(spanned))
}

/// The body sensors' noise: the modelled figures (`SensorNoise::default`) scaled by the
/// `[sensors]` section's factors.
pub(crate) fn sensors(
    file: Option<&Spanned<SensorsFile>>,
) -> Checked<crate::twin::sensors::SensorNoise> {
    let mut n = crate::twin::sensors::SensorNoise::default();
    let Some(spanned) = file else {
        return Ok(n);
    };
    let f = spanned.get_ref();
    (|| -> Checked<()> {
        if let Some(k) = f.localisation_noise_scale {
            let k = in_range("sensors.localisation_noise_scale", k, 0.0, 10.0, "x")?;
            n.localisation.marker *= k;
            n.localisation.tilt *= k;
        }
        if let Some(k) = f.imu_noise_scale {
            let k = in_range("sensors.imu_noise_scale", k, 0.0, 10.0, "x")?;
            n.imu_tilt *= k;
            n.imu_yaw *= k;
            n.gyro *= k;
            n.accelerometer *= k;
        }
        Ok(())
    })()
    .map_err(|b| b.at(spanned))?;
    Ok(n)
}

fn mode_extent(cycles: Option<f64>, distance: Option<f64>) -> Checked<Extent> {
    match (cycles, distance) {
        (Some(n), None) => {
            let n = in_range("task.cycles", n, 1.0, 10_000.0, "cycles")?;
            if n.fract() != 0.0 {
                return Err(Bad::new(
                    "task.cycles",
                    format!("{n} is not a whole number"),
                ));
            }
            Ok(Extent::Cycles(n as u32))
        }
        (None, Some(d)) => Ok(Extent::Distance(positive(
            "task.distance_m",
            d,
            100.0,
            "m",
        )?)),
        (Some(_), Some(_)) => Err(Bad::new(
            "task.cycles",
            "give cycles or distance_m, not both",
        )),
        (None, None) => Err(Bad::new("task.cycles", "give cycles or distance_m")),
    }
}

/// Fault `i`, within a run of `duration` s.
pub(crate) fn fault(i: usize, f: &Spanned<FaultFile>, duration: f64) -> Checked<Fault> {
    check_fault(f.get_ref(), duration)
        .map_err(|b| Bad {
            field: format!("faults[{i}].{}", b.field),
            ..b
        })
        .map_err(|b| b.at(f))
}

fn check_fault(f: &FaultFile, duration: f64) -> Checked<Fault> {
    let lasting = |v: f64| positive("duration_s", v, duration, "s");
    let (at, kind) = match f {
        FaultFile::Estop { at_s } => (*at_s, FaultKind::Estop),
        FaultFile::EstopRelease { at_s } => (*at_s, FaultKind::EstopRelease),
        FaultFile::ActuatorStuck { at_s, actuator: a }
        | FaultFile::ActuatorLimp { at_s, actuator: a } => {
            let id = ActuatorId::from_name(a).ok_or_else(|| {
                Bad::new(
                    "actuator",
                    format!(
                        "no actuator `{a}`: they are leg1_hip .. leg4_wheel (hip, thigh, steer, wheel)"
                    ),
                )
            })?;
            let kind = if matches!(f, FaultFile::ActuatorStuck { .. }) {
                FaultKind::ActuatorStuck(id)
            } else {
                FaultKind::ActuatorLimp(id)
            };
            (*at_s, kind)
        }
        FaultFile::SensorNoise { at_s, factor } => (
            *at_s,
            FaultKind::SensorNoise(in_range("factor", *factor, 0.0, 100.0, "x")?),
        ),
        FaultFile::LocalisationBias { at_s, x_m, y_m } => (
            *at_s,
            FaultKind::LocalisationBias([
                in_range("x_m", *x_m, -5.0, 5.0, "m")?,
                in_range("y_m", *y_m, -5.0, 5.0, "m")?,
            ]),
        ),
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
                "rgbd" => SensorStream::Rgbd,
                other => {
                    return Err(Bad::new(
                        "sensor",
                        format!("no sensor `{other}`: imu, localisation, rotary, linear or rgbd"),
                    ));
                }
            };
            (*at_s, FaultKind::SensorDropout(s, lasting(*duration_s)?))
        }
        FaultFile::PacketLoss {
            at_s,
            probability,
            jitter_s,
            duration_s,
        } => {
            let kind = FaultKind::PacketLoss {
                probability: in_range("probability", *probability, 0.0, 1.0, "")?,
                jitter: in_range("jitter_s", *jitter_s, 0.0, 10.0, "s")?,
                duration: duration_s.map(lasting).transpose()?,
            };
            (*at_s, kind)
        }
        FaultFile::LinkSilence { at_s, duration_s } => {
            (*at_s, FaultKind::LinkSilence(lasting(*duration_s)?))
        }
    };
    let at = in_range("at_s", at, 0.0, duration, "s")?;
    Ok(Fault { at, kind })
}
