//! The body sensors of sec. 3.2.4: the VN-200 IMU and the ceiling-fiducial localisation
//! ([`crate::twin::fiducial_localisation`]). Rates are not in the thesis: 50 Hz for the IMU and
//! 10 Hz for the localisation are chosen.

use mammoth_control::messages::{ImuSample, PoseSample};
use nalgebra::Vector3;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::twin::Twin;
use crate::twin::fiducial_localisation::{self, FixNoise};
use crate::twin::physics_world::GRAVITY;

pub use crate::twin::fiducial_localisation::LATENCY;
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
    /// The fiducial localisation's errors.
    pub localisation: FixNoise,
}

impl Default for SensorNoise {
    fn default() -> Self {
        Self {
            imu_tilt: 0.1f64.to_radians(),
            imu_yaw: 1.0f64.to_radians(),
            gyro: 0.003,
            accelerometer: 0.02,
            localisation: FixNoise::default(),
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
            &mut n.localisation.marker,
            &mut n.localisation.tilt,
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

    /// The localisation fix solved from an image of the ceiling taken now, if enough markers
    /// are seen; it is to be delivered [`LATENCY`] later.
    pub fn localisation(&self, twin: &Twin, rng: &mut ChaCha8Rng) -> Option<PoseSample> {
        fiducial_localisation::fix(
            &twin.world().ceiling,
            &self.noise.localisation,
            &twin.body_pose(),
            self.localisation_bias,
            twin.time(),
            rng,
        )
    }
}
