//! The rover's constants: Table 4.1 (link lengths, hip mounting angles, thigh triangle),
//! App. A.3 (masses) and sec. 3.1 (joint limits).

use crate::ThighTriangle;

/// Number of legs of the rover.
pub const LEG_COUNT: usize = 4;

/// Point masses of App. A.3 (kg), used for the centre of mass (eqs A.9-A.15).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassModel {
    /// Body box, at frame B (A.9).
    pub body: f64,
    /// One thigh, at d/2 along the upper thigh from U (A.10).
    pub thigh: f64,
    /// One ankle (steering housing), (L6 - L7)/2 below S (A.11).
    pub ankle: f64,
    /// One wheel, at its centre A (A.12).
    pub wheel: f64,
}

impl MassModel {
    /// Total mass of the rover (kg).
    pub fn total(&self) -> f64 {
        self.body + LEG_COUNT as f64 * (self.thigh + self.ankle + self.wheel)
    }
}

/// Joint limits (radians) of sec. 3.1: the hips' programmed limits and the thighs' hard stops.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lowest hip angle q_H.
    pub hip_min: f64,
    /// Highest hip angle q_H.
    pub hip_max: f64,
    /// Lowest upper-thigh angle q_U (wheel highest).
    pub thigh_min: f64,
    /// Highest upper-thigh angle q_U (wheel lowest).
    pub thigh_max: f64,
}

impl JointLimits {
    /// Whether a hip angle lies within its limits (inclusive).
    pub fn hip_within(&self, q_h: f64) -> bool {
        (self.hip_min..=self.hip_max).contains(&q_h)
    }

    /// Whether an upper-thigh angle lies within its limits (inclusive).
    pub fn thigh_within(&self, q_u: f64) -> bool {
        (self.thigh_min..=self.thigh_max).contains(&q_u)
    }

    /// Leg `leg`'s (0-based) hip angle, if within its limits.
    pub fn check_hip(&self, leg: usize, q_h: f64) -> Result<f64, OutOfLimits> {
        let (min, max) = (self.hip_min, self.hip_max);
        check("hip", leg, q_h, min, max)
    }

    /// Leg `leg`'s (0-based) upper-thigh angle, if within its limits.
    pub fn check_thigh(&self, leg: usize, q_u: f64) -> Result<f64, OutOfLimits> {
        let (min, max) = (self.thigh_min, self.thigh_max);
        check("thigh", leg, q_u, min, max)
    }

    /// Every hip angle within its limits, or the first that is not.
    pub fn check_hips(&self, hips: &[f64; LEG_COUNT]) -> Result<(), OutOfLimits> {
        (0..LEG_COUNT).try_for_each(|leg| self.check_hip(leg, hips[leg]).map(drop))
    }

    /// Every upper-thigh angle within its limits, or the first that is not.
    pub fn check_thighs(&self, thighs: &[f64; LEG_COUNT]) -> Result<(), OutOfLimits> {
        (0..LEG_COUNT).try_for_each(|leg| self.check_thigh(leg, thighs[leg]).map(drop))
    }
}

fn check(joint: &'static str, leg: usize, q: f64, min: f64, max: f64) -> Result<f64, OutOfLimits> {
    if (min..=max).contains(&q) {
        Ok(q)
    } else {
        Err(OutOfLimits {
            joint,
            leg,
            angle: q,
            min,
            max,
        })
    }
}

/// A joint angle outside its limits; it reads "hip 2 at 140.0 deg is outside -135..135 deg".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutOfLimits {
    /// `hip` or `thigh`.
    pub joint: &'static str,
    /// The leg, 0-based.
    pub leg: usize,
    /// The angle (rad).
    pub angle: f64,
    /// The lower limit (rad).
    pub min: f64,
    /// The upper limit (rad).
    pub max: f64,
}

impl std::fmt::Display for OutOfLimits {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} {} at {:.1} deg is outside {:.0}..{:.0} deg",
            self.joint,
            self.leg + 1,
            self.angle.to_degrees(),
            self.min.to_degrees(),
            self.max.to_degrees()
        )
    }
}

impl std::error::Error for OutOfLimits {}

/// Everything that describes one rover's geometry and mass; [`Default`] is the MAMMOTH rover of
/// Table 4.1, App. A.3 and sec. 3.1. Lengths in metres, angles in radians.
///
/// Legs are indexed 0..4 in code and numbered 1..4 counter-clockwise from front left wherever a
/// person sees them.
#[derive(Clone, Debug, PartialEq)]
pub struct RoverGeometry {
    /// chi_i: the angle of each hip mount about z_B (Table 4.1).
    pub hip_mount_angles: [f64; LEG_COUNT],
    /// L1: body centre to hip axis, in the body xy-plane.
    pub body_to_hip: f64,
    /// L2: hip frame below the body frame (DH d = -L2).
    pub hip_drop: f64,
    /// L3: hip axis to upper thigh joint.
    pub hip_to_thigh: f64,
    /// L4: upper to lower thigh joint (parallelogram long side).
    pub thigh_length: f64,
    /// L5: lower thigh joint to steering axis.
    pub thigh_to_steering: f64,
    /// L6: steering frame S to wheel centre A, along the steering axis.
    pub steering_to_wheel: f64,
    /// L7: wheel radius (wheel centre to contact point).
    pub wheel_radius: f64,
    /// The thigh linear-actuator triangle (App. A.5).
    pub thigh_triangle: ThighTriangle,
    /// Size of the body box (x, y, z), centred on frame B (sec. 3.1.2).
    pub body_box: [f64; 3],
    /// Point masses (App. A.3).
    pub masses: MassModel,
    /// Joint limits (sec. 3.1).
    pub limits: JointLimits,
}

impl Default for RoverGeometry {
    fn default() -> Self {
        Self::mammoth()
    }
}

impl RoverGeometry {
    /// The MAMMOTH rover: Table 4.1, App. A.3, sec. 3.1 (b of the thigh triangle from FACTS.md).
    pub fn mammoth() -> Self {
        let deg = f64::to_radians;
        Self {
            hip_mount_angles: [deg(45.0), deg(135.0), deg(-135.0), deg(-45.0)],
            body_to_hip: 0.442,
            hip_drop: 0.065,
            hip_to_thigh: 0.0635,
            thigh_length: 0.4315,
            thigh_to_steering: 0.0502,
            steering_to_wheel: 0.2385,
            wheel_radius: 0.100,
            thigh_triangle: ThighTriangle::mammoth(),
            body_box: [0.65, 0.65, 0.20],
            masses: MassModel {
                body: 15.0,
                thigh: 10.0,
                ankle: 2.5,
                wheel: 2.5,
            },
            limits: JointLimits {
                hip_min: deg(-135.0),
                hip_max: deg(135.0),
                thigh_min: deg(-24.0),
                thigh_max: deg(65.0),
            },
        }
    }

    /// The thigh actuator's stroke q_Th (m) at the upper thigh's two limits (eq. A.18): the
    /// range between the ballscrew's hard stops.
    pub fn thigh_stroke_range(&self) -> (f64, f64) {
        let t = &self.thigh_triangle;
        (
            t.stroke_from_angle(self.limits.thigh_min),
            t.stroke_from_angle(self.limits.thigh_max),
        )
    }

    /// Height of the body frame above flat ground with the body level and every wheel down at
    /// upper-thigh angle `q_u` (the hips do not matter): L2 + L4 sin q_U + L6 + L7.
    pub fn standing_height(&self, q_u: f64) -> f64 {
        self.hip_drop + self.thigh_length * q_u.sin() + self.steering_to_wheel + self.wheel_radius
    }

    /// The upper-thigh angle that stands the level body at `height` above flat ground, if the
    /// thighs can reach it (inverse of [`RoverGeometry::standing_height`]).
    pub fn thigh_for_standing_height(&self, height: f64) -> Option<f64> {
        let s = (height - self.hip_drop - self.steering_to_wheel - self.wheel_radius)
            / self.thigh_length;
        let q = s.clamp(-1.0, 1.0).asin();
        ((-1.0..=1.0).contains(&s) && self.limits.thigh_within(q)).then_some(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_joint_past_its_limits_is_named_with_the_limits() {
        let l = RoverGeometry::mammoth().limits;
        assert!(l.check_hips(&[0.0, 1.0, -2.0, 2.35]).is_ok());
        let e = l
            .check_hips(&[0.0, 140f64.to_radians(), 0.0, 0.0])
            .unwrap_err();
        assert_eq!(e.to_string(), "hip 2 at 140.0 deg is outside -135..135 deg");
        let e = l.check_thigh(3, (-25f64).to_radians()).unwrap_err();
        assert_eq!(e.to_string(), "thigh 4 at -25.0 deg is outside -24..65 deg");
        assert_eq!(l.check_thigh(0, l.thigh_min), Ok(l.thigh_min));
    }

    #[test]
    fn a3_masses_total_75_kg() {
        assert_eq!(RoverGeometry::mammoth().masses.total(), 75.0);
    }

    #[test]
    fn standing_height_round_trips() {
        let g = RoverGeometry::mammoth();
        let q = 0.5;
        let h = g.standing_height(q);
        assert!((g.thigh_for_standing_height(h).unwrap() - q).abs() < 1e-12);
        assert!(g.thigh_for_standing_height(2.0).is_none());
        assert!(g.thigh_for_standing_height(0.1).is_none());
    }
}
