//! What crosses the hardware boundary: the [`SensorFrame`] the controller reads and the
//! [`ActuatorCommands`] it writes. SI units and radians; each part carries the time it was
//! sampled (`f64::NEG_INFINITY` until the first sample arrives).

use std::sync::Arc;

pub use crate::actuators::{LINEAR_COUNT, ROTARY_COUNT, rotary_index, rotary_name};
pub use mammoth_perception::DepthCloud;

/// A time before anything was received.
pub const NEVER: f64 = f64::NEG_INFINITY;

/// One DXL-Pro's readings: the mobility read (position, velocity) and the status read
/// (temperature, current, voltage) arrive separately, each with its own time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RotarySensor {
    /// Absolute encoder position (rad, multi-turn).
    pub position: f64,
    /// Velocity (rad/s).
    pub velocity: f64,
    /// Time of the mobility read (s).
    pub mobility_stamp: f64,
    /// Temperature (degC).
    pub temperature: f64,
    /// Current (A).
    pub current: f64,
    /// Input voltage (V).
    pub voltage: f64,
    /// Time of the status read (s).
    pub status_stamp: f64,
}

impl Default for RotarySensor {
    fn default() -> Self {
        Self {
            position: 0.0,
            velocity: 0.0,
            mobility_stamp: NEVER,
            temperature: 0.0,
            current: 0.0,
            voltage: 0.0,
            status_stamp: NEVER,
        }
    }
}

/// One thigh actuator's broadcast.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearSensor {
    /// Stroke from the potentiometer (m).
    pub stroke: f64,
    /// Current (A).
    pub current: f64,
    /// Supply voltage (V).
    pub voltage: f64,
    /// Load-cell axial force, positive compressing (N).
    pub force: f64,
    /// Time of the broadcast (s).
    pub stamp: f64,
}

impl Default for LinearSensor {
    fn default() -> Self {
        Self {
            stroke: 0.0,
            current: 0.0,
            voltage: 0.0,
            force: 0.0,
            stamp: NEVER,
        }
    }
}

/// The IMU (VN-200): attitude, body rates and specific force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImuSample {
    /// Roll, pitch, yaw (rad), the XYZ convention of App. A.4.
    pub attitude: [f64; 3],
    /// Angular rate in the body frame (rad/s).
    pub angular_rate: [f64; 3],
    /// Specific force (acceleration minus gravity) in the body frame (m/s^2).
    pub acceleration: [f64; 3],
    /// Sample time (s).
    pub stamp: f64,
}

impl Default for ImuSample {
    fn default() -> Self {
        Self {
            attitude: [0.0; 3],
            angular_rate: [0.0; 3],
            acceleration: [0.0; 3],
            stamp: NEVER,
        }
    }
}

/// The ceiling-fiducial localisation: a 6-DOF pose, about +-10 cm in translation, with the
/// uncertainty its solver reports (as a ROS pose's covariance carries it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseSample {
    /// Position of frame B in I (m).
    pub position: [f64; 3],
    /// Roll, pitch, yaw (rad).
    pub attitude: [f64; 3],
    /// Reported standard deviation of each coordinate of the position (m).
    pub position_sigma: f64,
    /// Reported standard deviation of the yaw (rad).
    pub yaw_sigma: f64,
    /// Sample time (s): when the camera took the image the fix was solved from.
    pub stamp: f64,
}

impl Default for PoseSample {
    fn default() -> Self {
        Self {
            position: [0.0; 3],
            attitude: [0.0; 3],
            position_sigma: crate::LOCALISATION_SIGMA,
            yaw_sigma: crate::LOCALISATION_YAW_SIGMA,
            stamp: NEVER,
        }
    }
}

/// Everything the controller knows of the hardware at one moment: the latest of each reading.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SensorFrame {
    /// The 12 DXL-Pro units (slot order: [`crate::actuators`]).
    pub rotary: [RotarySensor; ROTARY_COUNT],
    /// The 4 thigh actuators.
    pub linear: [LinearSensor; LINEAR_COUNT],
    /// The IMU.
    pub imu: ImuSample,
    /// The localisation.
    pub localisation: PoseSample,
    /// The RGB-D camera's latest complete frame (shared: frames are large and change at 30 Hz),
    /// once one has come.
    pub depth: Option<Arc<DepthCloud>>,
}

impl SensorFrame {
    /// The time of the newest reading in the frame.
    pub fn newest(&self) -> f64 {
        let rotary = self
            .rotary
            .iter()
            .map(|r| r.mobility_stamp.max(r.status_stamp));
        let linear = self.linear.iter().map(|l| l.stamp);
        rotary
            .chain(linear)
            .chain([self.imu.stamp, self.localisation.stamp])
            .fold(NEVER, f64::max)
    }

    /// Whether every part has been received at least once.
    pub fn complete(&self) -> bool {
        self.rotary
            .iter()
            .all(|r| r.mobility_stamp > NEVER && r.status_stamp > NEVER)
            && self.linear.iter().all(|l| l.stamp > NEVER)
            && self.imu.stamp > NEVER
            && self.localisation.stamp > NEVER
    }
}

/// A goal for one DXL-Pro: position and velocity (in velocity mode, the wheels, only the
/// velocity counts; in extended position mode the velocity caps the speed).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RotaryCommand {
    /// Goal position (rad).
    pub position: f64,
    /// Goal velocity (rad/s).
    pub velocity: f64,
}

/// A goal for one thigh actuator: the stroke to reach and the speed to do it at.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LinearActuatorCommand {
    /// Goal stroke (m).
    pub stroke: f64,
    /// Speed cap (m/s); 0 means full speed.
    pub speed: f64,
}

/// Everything the controller writes in one cycle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ActuatorCommands {
    /// The 12 DXL-Pro units (slot order: [`crate::actuators`]).
    pub rotary: [RotaryCommand; ROTARY_COUNT],
    /// The 4 thigh actuators.
    pub linear: [LinearActuatorCommand; LINEAR_COUNT],
}

impl ActuatorCommands {
    /// Whether every value is finite (nothing else may be sent).
    pub fn is_finite(&self) -> bool {
        self.rotary
            .iter()
            .all(|c| c.position.is_finite() && c.velocity.is_finite())
            && self
                .linear
                .iter()
                .all(|c| c.stroke.is_finite() && c.speed.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fresh_frame_is_incomplete_and_has_no_time() {
        let f = SensorFrame::default();
        assert!(!f.complete());
        assert_eq!(f.newest(), NEVER);
    }
}
