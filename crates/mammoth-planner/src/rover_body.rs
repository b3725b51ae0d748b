//! The rover's collision model for planning: the body box, and per leg the upper thigh, the
//! ankle housing and the wheel (sizes as in the twin's URDF; ankle and wheel as the boxes around
//! their cylinders, which is conservative by at most 3 cm at the tyre's corners), posed by
//! forward kinematics and tested with parry3d against the world's obstacles and walls, inflated
//! by the map margin.

use mammoth_kinematics::{Frame, LEG_COUNT, RoverFrames, RoverGeometry};
use mammoth_world::World;
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::query::intersection_test;
use parry3d_f64::shape::{Cuboid, Cylinder, Shape, SharedShape};

/// Width of the upper thigh (parallelogram and actuator) across and along its plane (m).
const THIGH_SECTION: [f64; 2] = [0.09, 0.06];
/// Radius of the ankle (steering) housing (m).
const ANKLE_RADIUS: f64 = 0.045;
/// Width of the tyre (m).
const WHEEL_WIDTH: f64 = 0.08;

/// One obstacle of the map: pose, inflated shape and bounding box.
struct MapShape {
    pose: Pose,
    shape: SharedShape,
    aabb: Aabb,
}

/// The world's obstacles and walls as the planner sees them.
pub(crate) struct CollisionMap {
    shapes: Vec<MapShape>,
}

/// What collides in one configuration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Collisions {
    /// The body hits something.
    pub body: bool,
    /// Bit i: leg i (0-based) hits something.
    pub legs: u8,
}

fn pose_of(position: &Vector3<f64>, rotation: &Matrix3<f64>) -> Pose {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*rotation));
    Pose::from_parts(
        Vector::new(position.x, position.y, position.z),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

impl CollisionMap {
    /// Obstacles and walls of `world`, inflated by `margin` (m). The floor and the terrain are
    /// not obstacles: the thigh solve puts the wheels on them.
    pub fn new(world: &World, margin: f64) -> Self {
        let mut shapes: Vec<MapShape> = world
            .obstacles
            .iter()
            .map(|o| {
                let pose = o.pose();
                let shape = o.shape(margin);
                let aabb = shape.compute_aabb(&pose);
                MapShape { pose, shape, aabb }
            })
            .collect();
        for (c, s) in world.wall_boxes() {
            let pose = Pose::from_translation(Vector::new(c[0], c[1], c[2]));
            let shape = SharedShape::cuboid(
                0.5 * s[0] + margin,
                0.5 * s[1] + margin,
                0.5 * s[2] + margin,
            );
            let aabb = shape.compute_aabb(&pose);
            shapes.push(MapShape { pose, shape, aabb });
        }
        Self { shapes }
    }

    fn hits(&self, pose: &Pose, shape: &dyn Shape) -> bool {
        let aabb = shape.compute_aabb(pose);
        self.shapes.iter().any(|m| {
            m.aabb.intersects(&aabb)
                && intersection_test(pose, shape, &m.pose, m.shape.as_ref())
                    .map(|i| i.intersecting)
                    .unwrap_or(true)
        })
    }

    /// Whether a box `shape` centred at `center` with orientation `rotation` hits anything.
    ///
    /// The box lies within the cube of half-side |half-extents| about its centre, which
    /// contains its bounding box; when that cube meets no obstacle's bounding box, neither does
    /// the box's, and the box is clear without being posed (the same verdict, cheaper). The
    /// cube is widened by a hair so that rounding in the box's own bounding box cannot leave it.
    fn box_hits(&self, center: &Vector3<f64>, rotation: &Matrix3<f64>, shape: &Cuboid) -> bool {
        let h = shape.half_extents;
        let reach = (h.x * h.x + h.y * h.y + h.z * h.z).sqrt() * (1.0 + 1e-9) + 1e-12;
        let cube = Aabb::new(
            Vector::new(center.x - reach, center.y - reach, center.z - reach),
            Vector::new(center.x + reach, center.y + reach, center.z + reach),
        );
        self.shapes.iter().any(|m| m.aabb.intersects(&cube))
            && self.hits(&pose_of(center, rotation), shape)
    }

    /// Whether a body of half-extents `half` at `frame` hits anything.
    pub fn body_hits(&self, frame: &Frame, half: [f64; 3]) -> bool {
        let shape = Cuboid::new(Vector::new(half[0], half[1], half[2]));
        self.box_hits(&frame.position, &frame.rotation, &shape)
    }

    /// Whether an upright cylinder (the body without legs, Fig. 6.1a) at `center` hits
    /// anything.
    pub fn upright_cylinder_hits(&self, center: [f64; 3], radius: f64, height: f64) -> bool {
        let pose = Pose::from_parts(
            Vector::new(center[0], center[1], center[2]),
            Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2),
        );
        self.hits(&pose, &Cylinder::new(0.5 * height, radius))
    }

    /// Which parts of the rover at `frames` hit something.
    pub fn rover_hits(
        &self,
        g: &RoverGeometry,
        frames: &RoverFrames,
        legs: impl Iterator<Item = usize>,
    ) -> Collisions {
        let half = g.body_box.map(|s| 0.5 * s);
        let mut out = Collisions {
            body: self.body_hits(&frames.body, half),
            legs: 0,
        };
        for leg in legs {
            if self.leg_hits(g, frames, leg) {
                out.legs |= 1 << leg;
            }
        }
        out
    }

    /// Whether leg `leg`'s thigh, ankle or wheel hits something.
    pub fn leg_hits(&self, g: &RoverGeometry, frames: &RoverFrames, leg: usize) -> bool {
        debug_assert!(leg < LEG_COUNT);
        let f = &frames.legs[leg];
        // Wheel first: it is the part nearest the obstacles on the ground. Wheel and ankle are
        // the boxes around their cylinders: box-box tests (SAT) cost a fraction of GJK's.
        let r = g.wheel_radius;
        let wheel = Cuboid::new(Vector::new(r, r, 0.5 * WHEEL_WIDTH));
        if self.box_hits(&f.wheel.position, &f.wheel.rotation, &wheel) {
            return true;
        }
        let ankle_len = g.steering_to_wheel - g.wheel_radius;
        let ankle = Cuboid::new(Vector::new(ANKLE_RADIUS, ANKLE_RADIUS, 0.5 * ankle_len));
        let ankle_center = f.steering.position + f.steering.z_axis() * (0.5 * ankle_len);
        if self.box_hits(&ankle_center, &f.steering.rotation, &ankle) {
            return true;
        }
        let thigh = Cuboid::new(Vector::new(
            0.5 * g.thigh_length,
            0.5 * THIGH_SECTION[0],
            0.5 * THIGH_SECTION[1],
        ));
        let thigh_center = f.upper_thigh.position + f.upper_thigh.x_axis() * (0.5 * g.thigh_length);
        self.box_hits(&thigh_center, &f.upper_thigh.rotation, &thigh)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// The cube prefilter never changes a verdict: boxes of the rover's part sizes, posed at
    /// random around and into Mars Lab Boxes' obstacles, get the same answer with and without it.
    #[test]
    fn the_cube_prefilter_gives_the_posed_test_s_verdict() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../worlds/mars_lab_boxes.toml"
        );
        let world = World::load(path).expect("the Boxes world loads");
        let map = CollisionMap::new(&world, 0.1);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let shapes = [
            Cuboid::new(Vector::new(0.1, 0.1, 0.04)),
            Cuboid::new(Vector::new(0.045, 0.045, 0.08)),
            Cuboid::new(Vector::new(0.2, 0.045, 0.03)),
            Cuboid::new(Vector::new(0.4, 0.3, 0.1)),
        ];
        let (mut hits, mut near_misses) = (0, 0);
        for i in 0..20_000 {
            let center = Vector3::new(
                rng.random_range(0.0..17.0),
                rng.random_range(0.0..7.0),
                rng.random_range(0.0..1.0),
            );
            let axis = Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let angle = rng.random_range(-3.2..3.2);
            let rotation = *Rotation3::new(axis.normalize() * angle).matrix();
            let shape = &shapes[i % shapes.len()];
            let posed = map.hits(&pose_of(&center, &rotation), shape);
            assert_eq!(map.box_hits(&center, &rotation, shape), posed);
            if posed {
                hits += 1;
            } else if map.shapes.iter().any(|m| {
                m.aabb
                    .intersects(&shape.compute_aabb(&pose_of(&center, &rotation)))
            }) {
                near_misses += 1;
            }
        }
        // Both verdicts and boxes that pass the bounding-box test but miss were exercised.
        assert!(hits > 1000, "{hits} hits");
        assert!(near_misses > 100, "{near_misses} near misses");
    }
}
