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
/// The most any part's box reaches sideways from its link's axis (m): the ankle housing's
/// radius and the thigh's half-section, the wider of them.
pub(crate) const PART_HALF_SECTION: f64 = 0.045;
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
        hits_among(self.shapes.iter(), pose, shape)
    }

    /// Whether a box `shape` centred at `center` with orientation `rotation` hits anything.
    #[cfg(test)]
    fn box_hits(&self, center: &Vector3<f64>, rotation: &Matrix3<f64>, shape: &Cuboid) -> bool {
        let part = PartBox {
            center: *center,
            rotation,
            shape: *shape,
        };
        part.hits_among(self.shapes.iter())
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

    /// Whether the body box at body frame `body` hits anything: the same verdict as
    /// [`CollisionMap::rover_hits`] gives for the body, before any leg is posed.
    pub fn body_hits(&self, g: &RoverGeometry, body: &Frame) -> bool {
        body_box(g, body).hits_among(self.shapes.iter())
    }

    /// Which parts of the rover at `frames` hit something: the body (unless `with_body` is
    /// false, when it counts as clear), and the thigh, ankle or wheel of each leg.
    ///
    /// Only the obstacles whose bounding boxes meet the bounding box of all the parts' cubes
    /// (see [`PartBox::cube`]) can touch a part, so each part is tested against those alone:
    /// the same verdicts as testing every obstacle, with a fraction of the box tests.
    pub fn rover_hits(
        &self,
        g: &RoverGeometry,
        frames: &RoverFrames,
        with_body: bool,
    ) -> Collisions {
        let body = with_body.then(|| body_box(g, &frames.body));
        let leg = |leg| leg_boxes(g, frames, leg);
        let legs: [[PartBox<'_>; 3]; LEG_COUNT] = [leg(0), leg(1), leg(2), leg(3)];
        let bound = body
            .iter()
            .chain(legs.iter().flatten())
            .map(PartBox::cube)
            .reduce(|a, b| a.merged(&b))
            .expect("the legs have parts");
        let near: Vec<&MapShape> = self
            .shapes
            .iter()
            .filter(|m| m.aabb.intersects(&bound))
            .collect();
        let mut out = Collisions::default();
        if near.is_empty() {
            return out;
        }
        out.body = body.is_some_and(|b| b.hits_among(near.iter().copied()));
        for (leg, parts) in legs.iter().enumerate() {
            if parts.iter().any(|p| p.hits_among(near.iter().copied())) {
                out.legs |= 1 << leg;
            }
        }
        out
    }
}

/// Whether `shape` at `pose` hits any of `shapes`.
fn hits_among<'m>(
    mut shapes: impl Iterator<Item = &'m MapShape>,
    pose: &Pose,
    shape: &dyn Shape,
) -> bool {
    let aabb = shape.compute_aabb(pose);
    shapes.any(|m| {
        m.aabb.intersects(&aabb)
            && intersection_test(pose, shape, &m.pose, m.shape.as_ref())
                .map(|i| i.intersecting)
                .unwrap_or(true)
    })
}

/// One box of the rover, posed in I.
struct PartBox<'f> {
    center: Vector3<f64>,
    rotation: &'f Matrix3<f64>,
    shape: Cuboid,
}

impl PartBox<'_> {
    /// The cube of half-side |half-extents| about the box's centre, which contains the box and
    /// its bounding box. It is widened by a hair so that rounding in the box's own bounding box
    /// cannot leave it.
    fn cube(&self) -> Aabb {
        let (c, h) = (&self.center, self.shape.half_extents);
        let reach = (h.x * h.x + h.y * h.y + h.z * h.z).sqrt() * (1.0 + 1e-9) + 1e-12;
        Aabb::new(
            Vector::new(c.x - reach, c.y - reach, c.z - reach),
            Vector::new(c.x + reach, c.y + reach, c.z + reach),
        )
    }

    /// Whether the box hits any of `shapes`. When its cube meets none of their bounding boxes,
    /// neither does the box's, and the box is clear without being posed (the same verdict,
    /// cheaper).
    fn hits_among<'m>(&self, shapes: impl Iterator<Item = &'m MapShape> + Clone) -> bool {
        let cube = self.cube();
        shapes.clone().any(|m| m.aabb.intersects(&cube))
            && hits_among(shapes, &pose_of(&self.center, self.rotation), &self.shape)
    }
}

/// The body box at body frame `body`.
fn body_box<'f>(g: &RoverGeometry, body: &'f Frame) -> PartBox<'f> {
    let half = g.body_box.map(|s| 0.5 * s);
    PartBox {
        center: body.position,
        rotation: &body.rotation,
        shape: Cuboid::new(Vector::new(half[0], half[1], half[2])),
    }
}

/// Leg `leg`'s wheel, ankle and thigh boxes, in that order: the wheel is the part nearest the
/// obstacles on the ground. Wheel and ankle are the boxes around their cylinders: box-box tests
/// (SAT) cost a fraction of GJK's.
fn leg_boxes<'f>(g: &RoverGeometry, frames: &'f RoverFrames, leg: usize) -> [PartBox<'f>; 3] {
    debug_assert!(leg < LEG_COUNT);
    let f = &frames.legs[leg];
    let r = g.wheel_radius;
    let wheel = PartBox {
        center: f.wheel.position,
        rotation: &f.wheel.rotation,
        shape: Cuboid::new(Vector::new(r, r, 0.5 * WHEEL_WIDTH)),
    };
    let ankle_len = g.steering_to_wheel - g.wheel_radius;
    let ankle = PartBox {
        center: f.steering.position + f.steering.z_axis() * (0.5 * ankle_len),
        rotation: &f.steering.rotation,
        shape: Cuboid::new(Vector::new(ANKLE_RADIUS, ANKLE_RADIUS, 0.5 * ankle_len)),
    };
    let thigh = PartBox {
        center: f.upper_thigh.position + f.upper_thigh.x_axis() * (0.5 * g.thigh_length),
        rotation: &f.upper_thigh.rotation,
        shape: Cuboid::new(Vector::new(
            0.5 * g.thigh_length,
            0.5 * THIGH_SECTION[0],
            0.5 * THIGH_SECTION[1],
        )),
    };
    [wheel, ankle, thigh]
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// Mars Lab Boxes' obstacles and walls, inflated by 10 cm as the planner has them.
    fn boxes_map() -> CollisionMap {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../worlds/mars_lab_boxes.toml"
        );
        CollisionMap::new(&World::load(path).expect("the Boxes world loads"), 0.1)
    }

    /// The cube prefilter never changes a verdict: boxes of the rover's part sizes, posed at
    /// random around and into Mars Lab Boxes' obstacles, get the same answer with and without it.
    #[test]
    fn the_cube_prefilter_gives_the_posed_test_s_verdict() {
        let map = boxes_map();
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

    /// Testing the body alone first changes no verdict: at random rover configurations in
    /// Mars Lab Boxes, `body_hits` agrees with `rover_hits`' body, and the legs' verdicts do
    /// not depend on whether the body is tested with them.
    #[test]
    fn the_body_alone_gets_the_whole_rover_test_s_verdicts() {
        use mammoth_kinematics::{BodyPose, LegJoints, RoverState};
        let map = boxes_map();
        let g = RoverGeometry::mammoth();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        let (mut body_hits, mut leg_hits) = (0, 0);
        for _ in 0..5_000 {
            let pose = BodyPose::new(
                rng.random_range(0.0..17.0),
                rng.random_range(0.0..7.0),
                rng.random_range(0.3..1.0),
                rng.random_range(-0.2..0.2),
                rng.random_range(-0.2..0.2),
                rng.random_range(-3.2..3.2),
            );
            let legs = [0; LEG_COUNT]
                .map(|_| LegJoints::new(rng.random_range(-1.5..1.5), rng.random_range(-0.8..0.8)));
            let frames = g.forward_kinematics(&RoverState { pose, legs });
            let whole = map.rover_hits(&g, &frames, true);
            assert_eq!(map.body_hits(&g, &frames.body), whole.body);
            assert_eq!(map.rover_hits(&g, &frames, false).legs, whole.legs);
            body_hits += usize::from(whole.body);
            leg_hits += usize::from(whole.legs != 0);
        }
        assert!(body_hits > 200, "{body_hits} body hits");
        assert!(leg_hits > 200, "{leg_hits} configurations with a leg hit");
    }
}
