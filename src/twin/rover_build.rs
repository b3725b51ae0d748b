//! The twin's physical rover: what the URDF needs beyond the kinematic model (masses split over
//! links, solid shapes for inertia and collision, actuator limits).

use mammoth_kinematics::RoverGeometry;

use crate::twin::actuators::thigh_drive::ThighDrive;
use crate::twin::actuators::units::{DEFAULT_UNITS_SEED, RoverUnits};

pub use mammoth_control::{BALLSCREW_MAX_SPEED, DXL_NO_LOAD_SPEED};

/// Maximum load of the thigh ballscrew (sec. 3.1.1), N.
pub const BALLSCREW_MAX_FORCE: f64 = 1500.0;

/// A solid block of the model: its mass, where its centre of mass sits in its link's frame, and
/// the box or cylinder that gives its inertia and collision shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkSolid {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass (and of the shape) in the link frame (m).
    pub center: [f64; 3],
    /// The shape.
    pub shape: SolidShape,
}

/// A solid's shape, axis-aligned in its link frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SolidShape {
    /// A box of full extents [x, y, z] (m).
    Box([f64; 3]),
    /// A cylinder along the link's z-axis.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length (m).
        length: f64,
    },
}

impl LinkSolid {
    /// Principal moments of inertia about the centre, along the link axes (kg m^2).
    pub fn inertia(&self) -> [f64; 3] {
        let m = self.mass;
        match self.shape {
            SolidShape::Box([x, y, z]) => [
                m * (y * y + z * z) / 12.0,
                m * (x * x + z * z) / 12.0,
                m * (x * x + y * y) / 12.0,
            ],
            SolidShape::Cylinder { radius, length } => {
                let side = m * (3.0 * radius * radius + length * length) / 12.0;
                [side, side, 0.5 * m * radius * radius]
            }
        }
    }
}

/// The rover as built for the twin. [`Default`] is MAMMOTH.
#[derive(Clone, Debug, PartialEq)]
pub struct RoverBuild {
    /// The kinematic model (Table 4.1, App. A.3).
    pub geometry: RoverGeometry,
    /// Width of the tyre (m). The thesis gives only the radius; 80 mm matches the foam-filled
    /// 200 mm tyres of Fig. 3.2 and gives two contact points across the tread on flat ground.
    pub wheel_width: f64,
    /// The C-bracket between hip and upper thigh joint, taken from the thigh's 10 kg of A.3.
    pub hip_bracket_mass: f64,
    /// The short link between the lower thigh joint and the steering axis, likewise.
    pub lower_thigh_mass: f64,
    /// Each actuator's own unit and each wheel's tyre.
    pub units: RoverUnits,
    /// The thighs' backlash and compliance between nut and joint.
    pub thigh_drive: ThighDrive,
}

/// MAMMOTH as built: its units drawn from [`DEFAULT_UNITS_SEED`] at the stated spreads, and its
/// thighs' backlash.
impl Default for RoverBuild {
    fn default() -> Self {
        let geometry = RoverGeometry::mammoth();
        let units = RoverUnits::drawn(DEFAULT_UNITS_SEED, 1.0, geometry.wheel_radius);
        Self {
            geometry,
            wheel_width: 0.08,
            hip_bracket_mass: 0.3,
            lower_thigh_mass: 0.3,
            units,
            thigh_drive: ThighDrive::default(),
        }
    }
}

impl RoverBuild {
    /// The rover of the kinematic model: identical, nominal units and no backlash.
    pub fn ideal() -> Self {
        let mut b = Self::default();
        b.units = RoverUnits::nominal(b.geometry.wheel_radius);
        b.thigh_drive = b.thigh_drive.without_backlash();
        b
    }

    /// The body box at frame B (A.9).
    pub fn body(&self) -> LinkSolid {
        LinkSolid {
            mass: self.geometry.masses.body,
            center: [0.0; 3],
            shape: SolidShape::Box(self.geometry.body_box),
        }
    }

    /// The C-bracket, in the hip link frame (origin on the hip axis, x towards the thigh joint).
    pub fn hip_bracket(&self) -> LinkSolid {
        let l3 = self.geometry.hip_to_thigh;
        LinkSolid {
            mass: self.hip_bracket_mass,
            center: [0.5 * l3, 0.0, 0.0],
            shape: SolidShape::Box([l3 + 0.04, 0.09, 0.10]),
        }
    }

    /// The upper thigh (parallelogram and actuator): the rest of A.3's 10 kg, its centre d/2 along
    /// the thigh (A.10).
    pub fn thigh(&self) -> LinkSolid {
        let g = &self.geometry;
        LinkSolid {
            mass: g.masses.thigh - self.hip_bracket_mass - self.lower_thigh_mass,
            center: [0.5 * g.thigh_triangle.d, 0.0, 0.0],
            shape: SolidShape::Box([g.thigh_length, 0.09, 0.06]),
        }
    }

    /// The lower thigh link, from Lo to the steering axis.
    pub fn lower_thigh(&self) -> LinkSolid {
        let l5 = self.geometry.thigh_to_steering;
        LinkSolid {
            mass: self.lower_thigh_mass,
            center: [0.5 * l5, 0.0, 0.0],
            shape: SolidShape::Box([l5 + 0.03, 0.09, 0.06]),
        }
    }

    /// The ankle (steering housing), from S down to the top of the tyre; its centre
    /// (L6 - L7)/2 below S (A.11).
    pub fn ankle(&self) -> LinkSolid {
        let g = &self.geometry;
        let length = g.steering_to_wheel - g.wheel_radius;
        LinkSolid {
            mass: g.masses.ankle,
            center: [0.0, 0.0, 0.5 * length],
            shape: SolidShape::Cylinder {
                radius: 0.045,
                length,
            },
        }
    }

    /// The wheel at A (A.12), its axle along the link's z.
    pub fn wheel(&self) -> LinkSolid {
        LinkSolid {
            mass: self.geometry.masses.wheel,
            center: [0.0; 3],
            shape: SolidShape::Cylinder {
                radius: self.geometry.wheel_radius,
                length: self.wheel_width,
            },
        }
    }

    /// The largest torque (N m) the thigh ballscrew can put on the upper thigh joint over its
    /// range: 1500 N times the longest lever dq_Th/dq_U (at q_U min).
    pub fn thigh_max_torque(&self) -> f64 {
        let g = &self.geometry;
        g.thigh_triangle
            .torque_from_force(g.limits.thigh_min, BALLSCREW_MAX_FORCE)
    }

    /// The fastest upper-thigh rate (rad/s) of the ballscrew at full speed (at q_U max, where the
    /// lever is shortest).
    pub fn thigh_max_rate(&self) -> f64 {
        let g = &self.geometry;
        BALLSCREW_MAX_SPEED / g.thigh_triangle.stroke_per_radian(g.limits.thigh_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_leg_still_weighs_15_kg_and_the_rover_75() {
        let b = RoverBuild::default();
        let leg = [
            b.hip_bracket(),
            b.thigh(),
            b.lower_thigh(),
            b.ankle(),
            b.wheel(),
        ];
        let leg_mass: f64 = leg.iter().map(|s| s.mass).sum();
        assert!((leg_mass - 15.0).abs() < 1e-12);
        assert!((b.body().mass + 4.0 * leg_mass - 75.0).abs() < 1e-12);
    }

    #[test]
    fn solid_inertias_are_those_of_boxes_and_cylinders() {
        let wheel = RoverBuild::default().wheel().inertia();
        assert!((wheel[2] - 0.0125).abs() < 1e-12);
        let cube = LinkSolid {
            mass: 6.0,
            center: [0.0; 3],
            shape: SolidShape::Box([1.0; 3]),
        };
        assert_eq!(cube.inertia(), [1.0; 3]);
    }

    #[test]
    fn ballscrew_limits_follow_the_triangle() {
        let b = RoverBuild::default();
        // 1500 N on 89.6 mm/rad at -24 deg, 11.2 mm/s over 29.4 mm/rad at 65 deg.
        assert!(
            (b.thigh_max_torque() - 134.4).abs() < 0.5,
            "{}",
            b.thigh_max_torque()
        );
        assert!(
            (b.thigh_max_rate() - 0.3816).abs() < 2e-3,
            "{}",
            b.thigh_max_rate()
        );
    }
}
