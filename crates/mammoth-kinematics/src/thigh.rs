//! The thigh's linear-actuator triangle: stroke <-> upper-thigh angle (App. A.5, eqs A.17-A.20).

use std::f64::consts::FRAC_PI_2;

use crate::KinematicsError;

/// The triangle of App. A.5 formed by the ballscrew actuator across the parallelogram (m):
/// `(c + q_Th)^2 = a^2 + b^2 - 2ab cos(q_U + 90 deg)` (A.17).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThighTriangle {
    /// a: 90.0 mm (Table 4.1).
    pub a: f64,
    /// b: 282.4 mm, fitted to the five stroke/angle pairs of sec. 5.1 (FACTS.md).
    pub b: f64,
    /// c: 257.0 mm, the retracted actuator length (Table 4.1).
    pub c: f64,
    /// d: 337.5 mm, used for the thigh's centre of mass (A.10).
    pub d: f64,
}

impl ThighTriangle {
    /// The MAMMOTH thigh of Table 4.1 and FACTS.md.
    pub fn mammoth() -> Self {
        Self {
            a: 0.090,
            b: 0.2824,
            c: 0.257,
            d: 0.3375,
        }
    }

    /// |actuator| = sqrt(a^2 + b^2 - 2ab cos(q_U + 90 deg)): the pin-to-pin length.
    fn actuator_length(&self, q_u: f64) -> f64 {
        let (a, b) = (self.a, self.b);
        (a * a + b * b - 2.0 * a * b * (q_u + FRAC_PI_2).cos()).sqrt()
    }

    /// q_Th, the actuator stroke (m) at upper-thigh angle `q_u` (rad): eq. (A.18).
    pub fn stroke_from_angle(&self, q_u: f64) -> f64 {
        self.actuator_length(q_u) - self.c
    }

    /// q_U (rad) for a stroke `stroke` (m): A.18 inverted,
    /// `q_U = acos((a^2 + b^2 - (c + q_Th)^2) / 2ab) - 90 deg`
    /// (A.17 as printed has its signs tangled, see FACTS.md).
    pub fn angle_from_stroke(&self, stroke: f64) -> Result<f64, KinematicsError> {
        let (a, b) = (self.a, self.b);
        let len = self.c + stroke;
        let cos = (a * a + b * b - len * len) / (2.0 * a * b);
        if len <= 0.0 || !(-1.0..=1.0).contains(&cos) || !stroke.is_finite() {
            return Err(KinematicsError::StrokeOutOfRange { stroke });
        }
        Ok(cos.acos() - FRAC_PI_2)
    }

    /// d q_Th / d q_U (m/rad) at `q_u`: `ab sin(q_U + 90 deg) / sqrt(...)`.
    ///
    /// This is eq. (A.19) without its stray factor 2: the derivative of the square root halves
    /// the 2ab of the law of cosines (the finite-difference test pins it).
    pub fn stroke_per_radian(&self, q_u: f64) -> f64 {
        self.a * self.b * (q_u + FRAC_PI_2).sin() / self.actuator_length(q_u)
    }

    /// q_Th-dot (m/s) for an upper-thigh rate `q_u_rate` (rad/s) at `q_u`: eq. (A.19).
    pub fn stroke_rate(&self, q_u: f64, q_u_rate: f64) -> f64 {
        self.stroke_per_radian(q_u) * q_u_rate
    }

    /// q_U-dot (rad/s) for a stroke rate (m/s) at `q_u`: eq. (A.20).
    pub fn angle_rate(&self, q_u: f64, stroke_rate: f64) -> f64 {
        stroke_rate / self.stroke_per_radian(q_u)
    }

    /// The torque about the upper thigh joint (N m) from an actuator force (N, positive pushing
    /// the stroke out), by virtual work through the same triangle: tau = F dq_Th/dq_U.
    pub fn torque_from_force(&self, q_u: f64, force: f64) -> f64 {
        force * self.stroke_per_radian(q_u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stroke_and_angle_round_trip() {
        let t = ThighTriangle::mammoth();
        for deg in [-24.0f64, -5.0, 10.0, 43.5, 65.0] {
            let q = deg.to_radians();
            let back = t.angle_from_stroke(t.stroke_from_angle(q)).unwrap();
            assert!((back - q).abs() < 1e-12, "{deg}");
        }
    }

    #[test]
    fn a19_matches_a_central_difference() {
        let t = ThighTriangle::mammoth();
        for deg in [-20.0f64, 0.0, 30.0, 60.0] {
            let q = deg.to_radians();
            let h = 1e-6;
            let fd = (t.stroke_from_angle(q + h) - t.stroke_from_angle(q - h)) / (2.0 * h);
            assert!((t.stroke_per_radian(q) - fd).abs() < 1e-9, "{deg}");
            let rate = t.stroke_rate(q, 0.1);
            assert!((t.angle_rate(q, rate) - 0.1).abs() < 1e-12);
        }
    }

    #[test]
    fn impossible_strokes_are_refused() {
        let t = ThighTriangle::mammoth();
        assert!(t.angle_from_stroke(1.0).is_err());
        assert!(t.angle_from_stroke(-0.5).is_err());
        assert!(t.angle_from_stroke(f64::NAN).is_err());
    }
}
