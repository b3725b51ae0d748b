//! The thigh's drive between the ballscrew's nut and the parallelogram: backlash and compliance.
//!
//! The thesis names "thigh backlash" among the causes of its discrepancies (sec. 5.2.2, 5.2.4)
//! without sizing it; the sizes here are assumptions, each with its reason in
//! docs/parameters.md.
//!
//! - Backlash: the screw's axial play and the clearances of the actuator's two clevis pins and
//!   the parallelogram's four corner pins (steel shafts in reamed holes, sec. 3.1.1), taken
//!   together as one dead zone of `backlash` in the stroke the joint sees. Inside it the nut
//!   transmits nothing: a leg that touches down or lifts off crosses it, and a nut that reverses
//!   moves that far before a joint held by friction follows.
//! - Compliance: screw, nut, bearing, pins and structure in series as one axial spring, seen at
//!   the joint through the triangle's lever (A.20): `K_q = k_axial (ds/dq)^2`.

/// Backlash and compliance of one thigh's drive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThighDrive {
    /// The dead zone in the transmitted stroke, its full width (m).
    pub backlash: f64,
    /// Axial stiffness of the drive in series (N/m).
    pub axial_stiffness: f64,
}

/// MAMMOTH's dead zone (m): a rolled ballscrew's 0.1 mm axial play, plus 0.05 mm of clearance at
/// each of the actuator's two clevis pins and the parallelogram's four corner pins referred to
/// the diagonal (assumed).
pub const THIGH_BACKLASH: f64 = 0.4e-3;
/// MAMMOTH's axial drive stiffness (N/m): screw shaft, nut, support bearing, pins and the
/// aluminium parallelogram in series (assumed, docs/parameters.md).
pub const THIGH_AXIAL_STIFFNESS: f64 = 2.0e7;

impl Default for ThighDrive {
    fn default() -> Self {
        Self {
            backlash: THIGH_BACKLASH,
            axial_stiffness: THIGH_AXIAL_STIFFNESS,
        }
    }
}

/// How the drive holds the joint in a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Engagement {
    /// Inside the dead zone: no force.
    Free,
    /// Pressed against one side: the spring's rest stroke (m), `nut -/+ backlash/2`.
    Engaged {
        /// The rest stroke of the engaged side (m).
        rest: f64,
    },
}

impl ThighDrive {
    /// No backlash, the given stiffness.
    pub fn without_backlash(self) -> Self {
        Self {
            backlash: 0.0,
            ..self
        }
    }

    /// How a nut at stroke `nut` holds a joint whose ends are `joint` apart (m): compressed
    /// against the low side (`joint < nut - backlash/2`), stretched against the high side, or
    /// free between them.
    pub fn engagement(&self, nut: f64, joint: f64) -> Engagement {
        let half = 0.5 * self.backlash;
        if joint <= nut - half {
            Engagement::Engaged { rest: nut - half }
        } else if joint >= nut + half {
            Engagement::Engaged { rest: nut + half }
        } else {
            Engagement::Free
        }
    }

    /// The axial force on the actuator (N, positive compressing) for a nut at `nut` and a joint
    /// at `joint` (m).
    pub fn force(&self, nut: f64, joint: f64) -> f64 {
        match self.engagement(nut, joint) {
            Engagement::Free => 0.0,
            Engagement::Engaged { rest } => self.axial_stiffness * (rest - joint),
        }
    }

    /// The torsional stiffness at the joint (N m/rad) where the triangle's lever is `lever`
    /// (m of stroke per rad).
    pub fn joint_stiffness(&self, lever: f64) -> f64 {
        self.axial_stiffness * lever * lever
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A joint held by friction `friction` (N) in its pins, moved quasi-statically through the
    /// drive by a nut that goes out 2 mm and back `back` (m): where the joint was when the nut
    /// turned, and where it is at the end.
    fn reversal(drive: &ThighDrive, back: f64) -> (f64, f64) {
        let friction = 30.0;
        let half = 0.5 * drive.backlash;
        let mut joint = 0.0f64;
        let follow = |nut: f64, joint: &mut f64| {
            // The spring pushes the joint towards the nut; it moves once the push beats the pins.
            let push = drive.force(nut, *joint);
            if push > friction {
                *joint = nut - half - friction / drive.axial_stiffness;
            } else if push < -friction {
                *joint = nut + half + friction / drive.axial_stiffness;
            }
        };
        let steps = 2000;
        for k in 0..=steps {
            follow(0.002 * k as f64 / steps as f64, &mut joint);
        }
        let turned = joint;
        for k in 0..=steps {
            follow(0.002 - back * k as f64 / steps as f64, &mut joint);
        }
        (joint, turned)
    }

    #[test]
    fn a_reversing_nut_moves_through_the_dead_zone_before_the_joint_follows() {
        let drive = ThighDrive::default();
        // The nut (the motor) turns at once; the joint stays where it was for 0.4 mm of it.
        let (joint, turned) = reversal(&drive, 0.3e-3);
        assert!((joint - turned).abs() < 0.02e-3, "{joint} {turned}");
        let (joint, turned) = reversal(&drive, 0.8e-3);
        let followed = turned - joint;
        assert!(
            (followed - 0.4e-3).abs() < 0.05e-3,
            "0.8 mm of nut back moves the joint 0.4 mm: {followed}"
        );
        // Without backlash the joint follows the nut at once.
        let (joint, turned) = reversal(&drive.without_backlash(), 0.3e-3);
        assert!(
            (turned - joint - 0.3e-3).abs() < 0.05e-3,
            "{joint} {turned}"
        );
    }

    #[test]
    fn engagement_sides_and_force_signs() {
        let d = ThighDrive::default();
        assert_eq!(d.engagement(0.05, 0.05), Engagement::Free);
        assert!(d.force(0.05, 0.0497) > 0.0, "compressed");
        assert!(d.force(0.05, 0.0503) < 0.0, "stretched");
        assert_eq!(d.force(0.05, 0.0501), 0.0);
        assert!((d.joint_stiffness(0.058) - 2.0e7 * 0.058 * 0.058).abs() < 1e-6);
    }
}
