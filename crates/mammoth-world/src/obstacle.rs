//! Obstacles placed in a world: boxes (blocks, steps, walls), upright cylinders and spheres
//! (rocks), with their parry3d shapes.

use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::shape::SharedShape;

/// The geometry of an obstacle, in its own frame (z up, centred).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ObstacleShape {
    /// A box of `size` [x, y, z] (m), turned `yaw` (rad) about z.
    Box {
        /// Full extents [x, y, z] (m).
        size: [f64; 3],
        /// Rotation about the vertical (rad).
        yaw: f64,
    },
    /// An upright cylinder.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Height (m).
        height: f64,
    },
    /// A sphere (a rock, usually partly buried).
    Sphere {
        /// Radius (m).
        radius: f64,
    },
}

/// One obstacle.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// Its name, for people.
    pub name: String,
    /// Centre [x, y, z] (m).
    pub center: [f64; 3],
    /// Its geometry.
    pub shape: ObstacleShape,
}

impl Obstacle {
    /// The obstacle's pose in the world.
    pub fn pose(&self) -> Pose {
        let t = Vector::new(self.center[0], self.center[1], self.center[2]);
        let r = match self.shape {
            ObstacleShape::Box { yaw, .. } => Rotation::from_rotation_z(yaw),
            // parry's cylinders stand along y; turn them upright.
            ObstacleShape::Cylinder { .. } => {
                Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2)
            }
            ObstacleShape::Sphere { .. } => Rotation::IDENTITY,
        };
        Pose::from_parts(t, r)
    }

    /// The obstacle's shape, inflated by `margin` (m) on every side (planner maps inflate
    /// obstacles by 10 cm).
    pub fn shape(&self, margin: f64) -> SharedShape {
        match self.shape {
            ObstacleShape::Box { size, .. } => SharedShape::cuboid(
                0.5 * size[0] + margin,
                0.5 * size[1] + margin,
                0.5 * size[2] + margin,
            ),
            ObstacleShape::Cylinder { radius, height } => {
                SharedShape::cylinder(0.5 * height + margin, radius + margin)
            }
            ObstacleShape::Sphere { radius } => SharedShape::ball(radius + margin),
        }
    }

    /// The height of the obstacle's upper surface at (x, y), if (x, y) lies under it (m): a box's
    /// or cylinder's top inside its footprint, a sphere's cap.
    pub fn surface_at(&self, x: f64, y: f64) -> Option<f64> {
        let (dx, dy) = (x - self.center[0], y - self.center[1]);
        match self.shape {
            ObstacleShape::Box { size, .. } => {
                let [lx, ly] = self.local_xy(x, y);
                (lx.abs() <= 0.5 * size[0] && ly.abs() <= 0.5 * size[1]).then(|| self.top())
            }
            ObstacleShape::Cylinder { radius, .. } => (dx.hypot(dy) <= radius).then(|| self.top()),
            ObstacleShape::Sphere { radius } => {
                let r2 = radius * radius - dx * dx - dy * dy;
                (r2 >= 0.0).then(|| self.center[2] + r2.sqrt())
            }
        }
    }

    /// (x, y) in the obstacle's own horizontal frame: from its centre, turned by a box's yaw.
    pub fn local_xy(&self, x: f64, y: f64) -> [f64; 2] {
        let (dx, dy) = (x - self.center[0], y - self.center[1]);
        let yaw = match self.shape {
            ObstacleShape::Box { yaw, .. } => yaw,
            _ => 0.0,
        };
        let (s, c) = yaw.sin_cos();
        [c * dx + s * dy, -s * dx + c * dy]
    }

    /// Top of the obstacle above z = 0 (m).
    pub fn top(&self) -> f64 {
        self.center[2]
            + match self.shape {
                ObstacleShape::Box { size, .. } => 0.5 * size[2],
                ObstacleShape::Cylinder { height, .. } => 0.5 * height,
                ObstacleShape::Sphere { radius } => radius,
            }
    }
}
