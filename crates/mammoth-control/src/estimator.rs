//! The rover state estimate (sec. 3.3.2): joints from the encoders and potentiometers, attitude
//! from the IMU, and the body position and yaw from wheel odometry (eq. 4.20) and the gyro fused
//! with the ceiling localisation's fixes: a Kalman filter per axis, each fix weighted by the
//! uncertainty it reports and a late fix corrected as if it were current (robot_localization's
//! default, `smooth_lagged_data: false`). Its process noise is a [`Fusion`]: for plan following
//! the rover's robot_localization EKF (sec. 3.3.2), which trusts a fix far more than the
//! odometry, so that the estimate keeps the fixes' jitter (Fig. 7.7a's "jagged" path).

use mammoth_kinematics::{
    BodyPose, ContactSet, LEG_COUNT, LegJoints, RoverFrames, RoverGeometry, RoverState,
    contact_jacobians, euler_rates_from_angular_velocity,
};
use nalgebra::{Vector3, Vector4, Vector6};

use crate::actuators::ActuatorRole;
use crate::messages::{SensorFrame, rotary_index};

/// Which tuning the filter has: how far it trusts a fix against the odometry and the gyro.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fusion {
    /// The rover's plan-following fusion (ch. 7): robot_localization's EKF with its shipped
    /// process noise, which follows each fix closely and keeps its jitter.
    RoverEkf,
    /// Odometry and gyro weighted heavily, fixes only pulling slowly: where the thesis had no
    /// fused localisation in the loop (sec. 5.1-5.3: an operator judging the targets,
    /// open-loop manoeuvres, the RGB-D sensor's odometry), this stands in for what they had.
    OdometryWeighted,
}

impl Fusion {
    /// Its name in scenario files: `rover_ekf` or `odometry_weighted`.
    pub fn name(self) -> &'static str {
        match self {
            Self::RoverEkf => "rover_ekf",
            Self::OdometryWeighted => "odometry_weighted",
        }
    }

    /// The fusion of that name.
    pub fn from_name(name: &str) -> Option<Self> {
        [Self::RoverEkf, Self::OdometryWeighted]
            .into_iter()
            .find(|f| f.name() == name)
    }
}

/// Noise figures the filter trusts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimatorConfig {
    /// Process noise of x and y (m^2/s).
    pub position_process_noise: f64,
    /// Process noise of z (m^2/s).
    pub height_process_noise: f64,
    /// Process noise of yaw (rad^2/s).
    pub yaw_process_noise: f64,
    /// Time constant of the thigh-rate filter (s).
    pub thigh_rate_time_constant: f64,
}

impl EstimatorConfig {
    /// The tuning of `fusion`:
    ///
    /// - [`Fusion::RoverEkf`]: robot_localization's `params/ekf.yaml` defaults, 0.05 m^2/s for x
    ///   and y, 0.06 for z and 0.06 rad^2/s for yaw (the rover's own values are not in the
    ///   thesis);
    /// - [`Fusion::OdometryWeighted`]: odometry drifting 1 cm/sqrt(s) (assumed) and yaw as the
    ///   VN-200's gyro drifts, its 0.003 rad/s noise at 50 Hz: 4.2e-4 rad/sqrt(s).
    pub fn of(fusion: Fusion) -> Self {
        let (position, height, yaw) = match fusion {
            Fusion::RoverEkf => (0.05, 0.06, 0.06),
            Fusion::OdometryWeighted => (1e-4, 1e-4, 0.003f64.powi(2) * 0.02),
        };
        Self {
            position_process_noise: position,
            height_process_noise: height,
            yaw_process_noise: yaw,
            thigh_rate_time_constant: 0.3,
        }
    }
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        Self::of(Fusion::OdometryWeighted)
    }
}

/// The least uncertainty a fix may claim (m or rad), against a zero in a packet.
const MIN_FIX_SIGMA: f64 = 1e-3;

/// A one-dimensional Kalman filter: a position predicted by a velocity and corrected by fixes.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Axis {
    value: f64,
    variance: f64,
}

impl Axis {
    /// Move by `rate` for `dt` s, the variance growing by `process_noise` (per s) times `dt`.
    fn predict(&mut self, rate: f64, dt: f64, process_noise: f64) {
        self.value += rate * dt;
        self.variance += process_noise * dt;
    }

    /// Correct towards `measured`, of standard deviation `sigma`; `innovation` gives the
    /// difference (for an angle, wrapped).
    fn correct_with(&mut self, measured: f64, sigma: f64, innovation: impl Fn(f64, f64) -> f64) {
        let r = sigma.max(MIN_FIX_SIGMA).powi(2);
        let k = self.variance / (self.variance + r);
        self.value += k * innovation(measured, self.value);
        self.variance *= 1.0 - k;
    }

    fn correct(&mut self, measured: f64, sigma: f64) {
        self.correct_with(measured, sigma, |m, v| m - v);
    }
}

/// What the estimator knows of the rover.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Pose and joints (contact angles 0).
    pub state: RoverState,
    /// Each leg's (q_H, q_U, q_S, delta) rates.
    pub leg_rates: [Vector4<f64>; LEG_COUNT],
    /// Each wheel's rate (rad/s).
    pub wheel_rates: [f64; LEG_COUNT],
    /// Body rates p-dot from odometry.
    pub body_rates: Vector6<f64>,
    /// The body's height above the plane of its contacts, from the joints (m).
    pub clearance: f64,
    /// Each thigh's load-cell force, positive compressing (N), as last read.
    pub thigh_forces: [f64; LEG_COUNT],
    /// Standard deviation of the horizontal position estimate (m).
    pub position_sigma: f64,
    /// Standard deviation of the yaw estimate (rad).
    pub yaw_sigma: f64,
    /// Time of the estimate (s).
    pub time: f64,
}

/// The body's height above the plane of its contacts (m): the negated mean height of the
/// contacts `contacts` below the body origin, in `frames` computed with the body at the origin.
pub fn clearance(frames: &RoverFrames, contacts: ContactSet) -> f64 {
    let n = contacts.len().max(1) as f64;
    -contacts
        .iter()
        .map(|leg| frames.legs[leg].contact.position.z)
        .sum::<f64>()
        / n
}

/// The estimator.
#[derive(Clone, Debug)]
pub struct Estimator {
    geometry: RoverGeometry,
    config: EstimatorConfig,
    axes: Option<[Axis; 3]>,
    yaw: Axis,
    last_time: f64,
    last_localisation: f64,
    last_imu: f64,
    last_strokes: [(f64, f64); LEG_COUNT],
    thigh_rates: [f64; LEG_COUNT],
    estimate: Option<Estimate>,
}

/// A into (-pi, pi].
pub fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(std::f64::consts::TAU);
    if w > std::f64::consts::PI {
        w - std::f64::consts::TAU
    } else {
        w
    }
}

impl Estimator {
    /// An estimator that waits for its first complete frame.
    pub fn new(geometry: RoverGeometry, config: EstimatorConfig) -> Self {
        Self {
            geometry,
            config,
            axes: None,
            yaw: Axis {
                value: 0.0,
                variance: 0.0,
            },
            last_time: f64::NEG_INFINITY,
            last_localisation: f64::NEG_INFINITY,
            last_imu: f64::NEG_INFINITY,
            last_strokes: [(f64::NEG_INFINITY, 0.0); LEG_COUNT],
            thigh_rates: [0.0; LEG_COUNT],
            estimate: None,
        }
    }

    /// The latest estimate, once the first complete frame has arrived.
    pub fn estimate(&self) -> Option<&Estimate> {
        self.estimate.as_ref()
    }

    /// Fold in the frame at time `now` with the legs in `contacts` on the ground.
    pub fn update(
        &mut self,
        now: f64,
        frame: &SensorFrame,
        contacts: ContactSet,
    ) -> Option<&Estimate> {
        if !frame.complete() {
            return None;
        }
        let g = &self.geometry;
        let t = &g.thigh_triangle;
        let (lo, hi) = g.thigh_stroke_range();
        // Joints.
        let mut legs = [LegJoints::default(); LEG_COUNT];
        let mut leg_rates = [Vector4::zeros(); LEG_COUNT];
        let mut wheel_rates = [0.0; LEG_COUNT];
        for leg in 0..LEG_COUNT {
            let r = |role| frame.rotary[rotary_index(leg, role)];
            let lin = frame.linear[leg];
            let thigh = t
                .angle_from_stroke(lin.stroke.clamp(lo, hi))
                .unwrap_or(g.limits.thigh_min);
            let (t_prev, q_prev) = self.last_strokes[leg];
            if lin.stamp > t_prev {
                if t_prev.is_finite() {
                    let raw = (thigh - q_prev) / (lin.stamp - t_prev);
                    let a = ((lin.stamp - t_prev) / self.config.thigh_rate_time_constant).min(1.0);
                    self.thigh_rates[leg] += a * (raw - self.thigh_rates[leg]);
                }
                self.last_strokes[leg] = (lin.stamp, thigh);
            }
            legs[leg] = LegJoints {
                hip: r(ActuatorRole::Hip).position,
                thigh,
                steer: r(ActuatorRole::Steer).position,
                contact_angle: 0.0,
            };
            leg_rates[leg] = Vector4::new(
                r(ActuatorRole::Hip).velocity,
                self.thigh_rates[leg],
                r(ActuatorRole::Steer).velocity,
                0.0,
            );
            wheel_rates[leg] = r(ActuatorRole::Wheel).velocity;
        }
        // Attitude from the IMU; yaw from the gyro, pulled towards the localisation.
        let imu = &frame.imu;
        let (roll, pitch) = (imu.attitude[0], imu.attitude[1]);
        let loc = &frame.localisation;
        let dt = if self.last_time.is_finite() {
            (now - self.last_time).max(0.0)
        } else {
            0.0
        };
        let first = self.axes.is_none();
        if first {
            self.yaw = Axis {
                value: loc.attitude[2],
                variance: loc.yaw_sigma.max(MIN_FIX_SIGMA).powi(2),
            };
            self.axes = Some(loc.position.map(|v| Axis {
                value: v,
                variance: loc.position_sigma.max(MIN_FIX_SIGMA).powi(2),
            }));
        }
        let c = self.config;
        if imu.stamp > self.last_imu && !first {
            let w = Vector3::from(imu.angular_rate);
            // Body rates to Euler rates (inverse of A.8), the gyro being in the body frame.
            let pose = BodyPose::new(0.0, 0.0, 0.0, roll, pitch, self.yaw.value);
            let omega = pose.rotation() * w;
            if let Some(rates) = euler_rates_from_angular_velocity(roll, pitch, &omega) {
                self.yaw.predict(rates[2], dt, c.yaw_process_noise);
                self.yaw.value = wrap(self.yaw.value);
            }
        }
        self.last_imu = imu.stamp;
        let pose = BodyPose::new(0.0, 0.0, 0.0, roll, pitch, self.yaw.value);
        let mut state = RoverState { pose, legs };
        let frames = g.forward_kinematics(&state);
        let body_rates = self.odometry(&state, &frames, contacts, &wheel_rates, &leg_rates);
        let axes = self.axes.as_mut().expect("set above");
        let noise = [
            c.position_process_noise,
            c.position_process_noise,
            c.height_process_noise,
        ];
        for (k, axis) in axes.iter_mut().enumerate() {
            axis.predict(body_rates[k], dt, noise[k]);
        }
        if loc.stamp > self.last_localisation {
            if !first {
                for (k, axis) in axes.iter_mut().enumerate() {
                    axis.correct(loc.position[k], loc.position_sigma);
                }
                self.yaw
                    .correct_with(loc.attitude[2], loc.yaw_sigma, |m, v| wrap(m - v));
                self.yaw.value = wrap(self.yaw.value);
            }
            self.last_localisation = loc.stamp;
        }
        state.pose = BodyPose::new(
            axes[0].value,
            axes[1].value,
            axes[2].value,
            roll,
            pitch,
            self.yaw.value,
        );
        let clearance = clearance(&frames, contacts);
        self.last_time = now;
        self.estimate = Some(Estimate {
            state,
            leg_rates,
            wheel_rates,
            body_rates,
            clearance,
            thigh_forces: std::array::from_fn(|leg| frame.linear[leg].force),
            position_sigma: axes[0].variance.sqrt(),
            yaw_sigma: self.yaw.variance.sqrt(),
            time: now,
        });
        self.estimate.as_ref()
    }

    /// Wheel odometry: eq. (4.20) on the translational rows of the legs in contact; zero when
    /// too few legs touch.
    fn odometry(
        &self,
        state: &RoverState,
        frames: &RoverFrames,
        contacts: ContactSet,
        wheel_rates: &[f64; LEG_COUNT],
        leg_rates: &[Vector4<f64>; LEG_COUNT],
    ) -> Vector6<f64> {
        if contacts.len() < 2 {
            return Vector6::zeros();
        }
        let jacobians = contact_jacobians(&self.geometry, state, frames);
        self.geometry
            .wheel_odometry(frames, &jacobians, contacts, wheel_rates, leg_rates)
            .unwrap_or_else(|_| Vector6::zeros())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_filter_averages_fixes_and_follows_the_odometry() {
        let mut a = Axis {
            value: 0.0,
            variance: 0.0025,
        };
        for k in 0..200 {
            let t = k as f64 * 0.1;
            a.predict(0.1, 0.1, 1e-4);
            // Fixes alternate +-5 cm around the truth 0.1 t.
            let noise = if k % 2 == 0 { 0.05 } else { -0.05 };
            a.correct(0.1 * (t + 0.1) + noise, 0.05);
        }
        assert!((a.value - 2.0).abs() < 0.02, "{}", a.value);
        assert!(a.variance.sqrt() < 0.02);
    }

    /// The rover's fusion keeps much of the fixes' scatter (Fig. 7.7a's jagged path); with the
    /// odometry weighted, the ablation, the same fixes barely move the estimate. Fixes alternate
    /// +-5 cm about a standing rover at 10 Hz.
    #[test]
    fn the_rovers_fusion_keeps_the_fixes_jitter_and_the_odometry_weighted_one_does_not() {
        let swing = |fusion: Fusion| {
            let q = EstimatorConfig::of(fusion).position_process_noise;
            let mut a = Axis {
                value: 0.0,
                variance: 0.0025,
            };
            let mut largest = 0.0f64;
            for k in 0..3000 {
                a.predict(0.0, 0.1, q);
                a.correct(if k % 2 == 0 { 0.05 } else { -0.05 }, 0.05);
                if k >= 1000 {
                    largest = largest.max(a.value.abs());
                }
            }
            largest
        };
        let (rover, weighted) = (swing(Fusion::RoverEkf), swing(Fusion::OdometryWeighted));
        assert!(rover > 0.02, "{rover}");
        assert!(weighted < 0.005, "{weighted}");
    }

    #[test]
    fn wrap_keeps_angles_in_the_half_open_circle() {
        assert!((wrap(3.5 * std::f64::consts::PI) + 0.5 * std::f64::consts::PI).abs() < 1e-12);
        assert_eq!(wrap(0.25), 0.25);
    }
}
