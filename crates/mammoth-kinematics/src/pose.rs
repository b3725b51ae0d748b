//! The body pose p = (x, y, z, roll, pitch, yaw) with the thesis's XYZ Euler convention
//! (Table 4.1, App. A.4) and the Euler-rate map of App. A.2.

use nalgebra::{Matrix3, Vector3};

/// The 6-DOF body pose p of sec. 4.1: the position of frame B in I (m) and the XYZ Euler
/// angles roll phi, pitch theta, yaw psi (rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyPose {
    /// Position of frame B relative to I, in I (m).
    pub position: Vector3<f64>,
    /// phi (rad).
    pub roll: f64,
    /// theta (rad).
    pub pitch: f64,
    /// psi (rad).
    pub yaw: f64,
}

impl Default for BodyPose {
    fn default() -> Self {
        Self::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    }
}

impl BodyPose {
    /// A pose from its six components (m, rad).
    pub fn new(x: f64, y: f64, z: f64, roll: f64, pitch: f64, yaw: f64) -> Self {
        Self {
            position: Vector3::new(x, y, z),
            roll,
            pitch,
            yaw,
        }
    }

    /// A pose from p = [x, y, z, roll, pitch, yaw].
    pub fn from_array(p: [f64; 6]) -> Self {
        Self::new(p[0], p[1], p[2], p[3], p[4], p[5])
    }

    /// p = [x, y, z, roll, pitch, yaw].
    pub fn to_array(&self) -> [f64; 6] {
        [
            self.position.x,
            self.position.y,
            self.position.z,
            self.roll,
            self.pitch,
            self.yaw,
        ]
    }

    /// R_B^I = Rx(roll) Ry(pitch) Rz(yaw), eq. (A.16).
    pub fn rotation(&self) -> Matrix3<f64> {
        rot_x(self.roll) * rot_y(self.pitch) * rot_z(self.yaw)
    }

    /// The rotation of the intermediate frame B_b, Rx(roll) (Table 4.1, k = 3).
    pub fn roll_rotation(&self) -> Matrix3<f64> {
        rot_x(self.roll)
    }

    /// The rotation of the intermediate frame B_c, Rx(roll) Ry(pitch) (Table 4.1, k = 4).
    pub fn roll_pitch_rotation(&self) -> Matrix3<f64> {
        rot_x(self.roll) * rot_y(self.pitch)
    }

    /// Roll, pitch and yaw (XYZ convention) of a rotation matrix, the inverse of eq. (A.16);
    /// pitch lies in [-pi/2, pi/2].
    pub fn angles_from_rotation(r: &Matrix3<f64>) -> (f64, f64, f64) {
        // From (A.16): r13 = s(theta), r23 = -c(theta)s(phi), r33 = c(phi)c(theta),
        // r12 = -c(theta)s(psi), r11 = c(psi)c(theta).
        let pitch = r[(0, 2)].clamp(-1.0, 1.0).asin();
        let roll = (-r[(1, 2)]).atan2(r[(2, 2)]);
        let yaw = (-r[(0, 1)]).atan2(r[(0, 0)]);
        (roll, pitch, yaw)
    }
}

/// Rotation about x by `a` (rad).
pub fn rot_x(a: f64) -> Matrix3<f64> {
    let (s, c) = crate::frame::theta_sin_cos(a);
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// Rotation about y by `a` (rad).
pub fn rot_y(a: f64) -> Matrix3<f64> {
    let (s, c) = crate::frame::theta_sin_cos(a);
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// Rotation about z by `a` (rad).
pub fn rot_z(a: f64) -> Matrix3<f64> {
    let (s, c) = crate::frame::theta_sin_cos(a);
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Xi of eq. (A.8): maps the Euler rates (roll, pitch, yaw rates) to the body's angular velocity
/// omega_B^I expressed in I.
pub fn euler_rate_matrix(roll: f64, pitch: f64) -> Matrix3<f64> {
    let (sp, cp) = roll.sin_cos();
    let (st, ct) = pitch.sin_cos();
    Matrix3::new(1.0, 0.0, st, 0.0, cp, -sp * ct, 0.0, sp, cp * ct)
}

/// The Euler rates that give the angular velocity `omega` (in I), the inverse of eq. (A.8);
/// `None` at the pitch = +-90 degree singularity of the XYZ convention (App. A.4).
pub fn euler_rates_from_angular_velocity(
    roll: f64,
    pitch: f64,
    omega: &Vector3<f64>,
) -> Option<Vector3<f64>> {
    if pitch.cos().abs() < 1e-9 {
        return None;
    }
    euler_rate_matrix(roll, pitch)
        .try_inverse()
        .map(|inv| inv * omega)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a16_closed_form_matches_the_product() {
        let (phi, theta, psi): (f64, f64, f64) = (0.2, -0.4, 1.3);
        let (c, s) = (f64::cos, f64::sin);
        let expected = Matrix3::new(
            c(psi) * c(theta),
            -c(theta) * s(psi),
            s(theta),
            c(phi) * s(psi) + c(psi) * s(phi) * s(theta),
            c(phi) * c(psi) - s(phi) * s(psi) * s(theta),
            -c(theta) * s(phi),
            s(phi) * s(psi) - c(phi) * c(psi) * s(theta),
            c(psi) * s(phi) + c(phi) * s(psi) * s(theta),
            c(phi) * c(theta),
        );
        let r = BodyPose::new(0.0, 0.0, 0.0, phi, theta, psi).rotation();
        assert!((r - expected).norm() < 1e-15);
    }

    #[test]
    fn angles_round_trip_through_the_rotation() {
        let pose = BodyPose::new(0.0, 0.0, 0.0, 0.3, -0.2, 2.5);
        let (r, p, y) = BodyPose::angles_from_rotation(&pose.rotation());
        assert!((r - 0.3).abs() < 1e-12 && (p + 0.2).abs() < 1e-12 && (y - 2.5).abs() < 1e-12);
    }

    #[test]
    fn euler_rates_round_trip_and_refuse_the_singularity() {
        let w = Vector3::new(0.1, -0.2, 0.3);
        let rates = euler_rates_from_angular_velocity(0.3, 0.4, &w).unwrap();
        assert!((euler_rate_matrix(0.3, 0.4) * rates - w).norm() < 1e-14);
        assert!(euler_rates_from_angular_velocity(0.0, std::f64::consts::FRAC_PI_2, &w).is_none());
    }
}
