//! The body sensors of sec. 3.2.4: the VN-200 IMU and the ceiling-fiducial localisation.
//! Rates are not in the thesis: 50 Hz for the IMU and 10 Hz for the localisation are chosen.

use mammoth_control::messages::{ImuSample, PoseSample};
use mammoth_kinematics::BodyPose;
use nalgebra::Vector3;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::twin::Twin;
use crate::twin::physics_world::GRAVITY;

pub use mammoth_control::protocol::{IMU_PERIOD, LOCALISATION_PERIOD};

/// Noise of the sensors (standard deviations).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorNoise {
    /// IMU roll and pitch (rad).
    pub imu_tilt: f64,
    /// IMU yaw (rad).
    pub imu_yaw: f64,
    /// Gyro (rad/s).
    pub gyro: f64,
    /// Accelerometer (m/s^2).
    pub accelerometer: f64,
    /// Localisation translation per axis (m): +-10 cm is 2 sigma.
    pub localisation: f64,
    /// Localisation attitude (rad).
    pub localisation_angle: f64,
}

impl Default for SensorNoise {
    fn default() -> Self {
        Self {
            imu_tilt: 0.1f64.to_radians(),
            imu_yaw: 1.0f64.to_radians(),
            gyro: 0.003,
            accelerometer: 0.02,
            localisation: mammoth_control::LOCALISATION_SIGMA,
            localisation_angle: 1.0f64.to_radians(),
        }
    }
}

/// The body sensors, sampling the twin's true state.
#[derive(Clone, Debug)]
pub struct BodySensors {
    /// Their noise; scale it with [`BodySensors::scale_noise`].
    pub noise: SensorNoise,
    /// Added to every localisation fix's x and y (m): zero but for a `localisation_bias`
    /// fault.
    pub localisation_bias: [f64; 2],
    last_velocity: Option<(f64, Vector3<f64>)>,
}

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    rng.sample(StandardNormal)
}

impl BodySensors {
    /// Sensors with the given noise.
    pub fn new(noise: SensorNoise) -> Self {
        Self {
            noise,
            localisation_bias: [0.0; 2],
            last_velocity: None,
        }
    }

    /// Multiply every noise figure by `factor` (a sensor-noise fault).
    pub fn scale_noise(&mut self, factor: f64) {
        let n = &mut self.noise;
        for v in [
            &mut n.imu_tilt,
            &mut n.imu_yaw,
            &mut n.gyro,
            &mut n.accelerometer,
            &mut n.localisation,
            &mut n.localisation_angle,
        ] {
            *v *= factor;
        }
    }

    /// An IMU sample of the twin now.
    pub fn imu(&mut self, twin: &Twin, rng: &mut ChaCha8Rng) -> ImuSample {
        let n = self.noise;
        let pose = twin.body_pose();
        let r = pose.rotation();
        let (v, w) = twin.body_velocity();
        let t = twin.time();
        let a = match self.last_velocity {
            Some((t0, v0)) if t > t0 => (v - v0) / (t - t0),
            _ => Vector3::zeros(),
        };
        self.last_velocity = Some((t, v));
        let specific = r.transpose() * (a + Vector3::new(0.0, 0.0, GRAVITY));
        let body_rate = r.transpose() * w;
        let mut s = ImuSample {
            attitude: [
                pose.roll + n.imu_tilt * normal(rng),
                pose.pitch + n.imu_tilt * normal(rng),
                pose.yaw + n.imu_yaw * normal(rng),
            ],
            angular_rate: [0.0; 3],
            acceleration: [0.0; 3],
            stamp: t,
        };
        for k in 0..3 {
            s.angular_rate[k] = body_rate[k] + n.gyro * normal(rng);
            s.acceleration[k] = specific[k] + n.accelerometer * normal(rng);
        }
        s
    }

    /// A localisation fix of the twin now.
    pub fn localisation(&self, twin: &Twin, rng: &mut ChaCha8Rng) -> PoseSample {
        let n = self.noise;
        let BodyPose {
            position,
            roll,
            pitch,
            yaw,
        } = twin.body_pose();
        PoseSample {
            position: [0, 1, 2].map(|k| {
                let bias = self.localisation_bias.get(k).copied().unwrap_or(0.0);
                position[k] + bias + n.localisation * normal(rng)
            }),
            attitude: [roll, pitch, yaw].map(|a| a + n.localisation_angle * normal(rng)),
            stamp: twin.time(),
        }
    }
}
