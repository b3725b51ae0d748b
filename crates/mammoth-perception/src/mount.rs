//! Where the camera sits on the rover: on top of the mast, pitched 42 deg down from the body's
//! horizontal plane (sec. 3.2.4). The thesis gives the angle but not the mast's position; from
//! Fig. 3.6a the mast rises from the front half of the body's top plate, on its centre line, and
//! ends about half a metre above it: the camera is taken 0.25 m ahead of the body origin and
//! 0.60 m above it (the top plate is at 0.10 m). At hips 0 the front legs then lie outside the
//! field of view, as the thesis requires (a test of the twin's camera checks it).

use mammoth_kinematics::BodyPose;
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// The camera's pose on the body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MastMount {
    /// The optical centre in the body frame B (m).
    pub position: Vector3<f64>,
    /// Pitch of the optical axis below the body's x-y plane (rad), looking along +x_B.
    pub pitch_down: f64,
}

impl Default for MastMount {
    fn default() -> Self {
        Self {
            position: Vector3::new(0.25, 0.0, 0.60),
            pitch_down: 42f64.to_radians(),
        }
    }
}

impl MastMount {
    /// T_B^S: the optical frame (z along the axis, x right, y down) in the body frame.
    pub fn body_from_sensor(&self) -> Isometry3<f64> {
        let (s, c) = self.pitch_down.sin_cos();
        let forward = Vector3::new(c, 0.0, -s);
        let right = Vector3::new(0.0, -1.0, 0.0);
        let down = Vector3::new(-s, 0.0, -c);
        let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[right, down, forward]));
        Isometry3::from_parts(
            Translation3::from(self.position),
            UnitQuaternion::from_rotation_matrix(&r),
        )
    }

    /// T_I^S: the optical frame in the inertial frame with the body at `pose`.
    pub fn world_from_sensor(&self, pose: &BodyPose) -> Isometry3<f64> {
        body_isometry(pose) * self.body_from_sensor()
    }
}

/// T_I^B of a body pose (R_B^I of eq. A.16 and the position).
pub fn body_isometry(pose: &BodyPose) -> Isometry3<f64> {
    let r = Rotation3::from_matrix_unchecked(pose.rotation());
    Isometry3::from_parts(
        Translation3::from(pose.position),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_axis_looks_ahead_and_42_deg_down() {
        let m = MastMount::default();
        let t = m.body_from_sensor();
        let axis = t.rotation * Vector3::z();
        assert!((axis.z + 42f64.to_radians().sin()).abs() < 1e-12);
        assert!(axis.x > 0.0 && axis.y.abs() < 1e-12);
        // Image right is the rover's right (-y_B).
        assert!((t.rotation * Vector3::x() - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12);
        let pose = BodyPose::new(1.0, 2.0, 0.7, 0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let w = m.world_from_sensor(&pose);
        assert!((w.translation.vector - Vector3::new(1.0, 2.25, 1.3)).norm() < 1e-12);
    }
}
