//! The rover state estimate (sec. 3.3.2): joints from the encoders and potentiometers, attitude
//! from the IMU, and the body position from wheel odometry (eq. 4.20) fused with the ceiling
//! localisation (+-10 cm) by a Kalman filter per axis; yaw from the gyro corrected towards the
//! localisation's yaw.

use mammoth_kinematics::{
    BodyPose, ContactSet, LEG_COUNT, LegJoints, RoverFrames, RoverGeometry, RoverState,
    contact_jacobians, euler_rates_from_angular_velocity,
};
use nalgebra::{Vector3, Vector4, Vector6};

use crate::actuators::ActuatorRole;
use crate::messages::{SensorFrame, rotary_index};

/// Noise figures the filter trusts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimatorConfig {
    /// Standard deviation of a localisation fix per axis (m): +-10 cm at 2 sigma.
    pub localisation_sigma: f64,
    /// Random walk of odometry per axis (m/sqrt(s)).
    pub odometry_sigma: f64,
    /// Time constant of the yaw correction towards the localisation (s).
    pub yaw_time_constant: f64,
    /// Time constant of the thigh-rate filter (s).
    pub thigh_rate_time_constant: f64,
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        Self {
            localisation_sigma: crate::LOCALISATION_SIGMA,
            odometry_sigma: 0.01,
            yaw_time_constant: 5.0,
            thigh_rate_time_constant: 0.3,
        }
    }
}

/// A one-dimensional Kalman filter: a position predicted by a velocity and corrected by fixes.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Axis {
    value: f64,
    variance: f64,
}

impl Axis {
    fn predict(&mut self, rate: f64, dt: f64, sigma: f64) {
        self.value += rate * dt;
        self.variance += sigma * sigma * dt;
    }

    fn correct(&mut self, measured: f64, sigma: f64) {
        let r = sigma * sigma;
        let k = self.variance / (self.variance + r);
        self.value += k * (measured - self.value);
        self.variance *= 1.0 - k;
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
    yaw: f64,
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
            yaw: 0.0,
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
            self.yaw = loc.attitude[2];
            self.axes = Some(loc.position.map(|v| Axis {
                value: v,
                variance: self.config.localisation_sigma.powi(2),
            }));
        }
        if imu.stamp > self.last_imu && !first {
            let w = Vector3::from(imu.angular_rate);
            // Body rates to Euler rates (inverse of A.8), the gyro being in the body frame.
            let pose = BodyPose::new(0.0, 0.0, 0.0, roll, pitch, self.yaw);
            let omega = pose.rotation() * w;
            if let Some(rates) = euler_rates_from_angular_velocity(roll, pitch, &omega) {
                self.yaw = wrap(self.yaw + rates[2] * dt);
            }
        }
        self.last_imu = imu.stamp;
        let pose = BodyPose::new(0.0, 0.0, 0.0, roll, pitch, self.yaw);
        let mut state = RoverState { pose, legs };
        let frames = g.forward_kinematics(&state);
        let body_rates = self.odometry(&state, &frames, contacts, &wheel_rates, &leg_rates);
        let axes = self.axes.as_mut().expect("set above");
        for (k, axis) in axes.iter_mut().enumerate() {
            axis.predict(body_rates[k], dt, self.config.odometry_sigma);
        }
        if loc.stamp > self.last_localisation {
            for (k, axis) in axes.iter_mut().enumerate() {
                axis.correct(loc.position[k], self.config.localisation_sigma);
            }
            let gain = (1.0 / self.config.yaw_time_constant
                * (loc.stamp - self.last_localisation).min(1.0))
            .min(1.0);
            if !first {
                self.yaw = wrap(self.yaw + gain * wrap(loc.attitude[2] - self.yaw));
            }
            self.last_localisation = loc.stamp;
        }
        state.pose = BodyPose::new(
            axes[0].value,
            axes[1].value,
            axes[2].value,
            roll,
            pitch,
            self.yaw,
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
            a.predict(0.1, 0.1, 0.01);
            // Fixes alternate +-5 cm around the truth 0.1 t.
            let noise = if k % 2 == 0 { 0.05 } else { -0.05 };
            a.correct(0.1 * (t + 0.1) + noise, 0.05);
        }
        assert!((a.value - 2.0).abs() < 0.02, "{}", a.value);
        assert!(a.variance.sqrt() < 0.02);
    }

    #[test]
    fn wrap_keeps_angles_in_the_half_open_circle() {
        assert!((wrap(3.5 * std::f64::consts::PI) + 0.5 * std::f64::consts::PI).abs() < 1e-12);
        assert_eq!(wrap(0.25), 0.25);
    }
}
