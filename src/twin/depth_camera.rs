//! The RGB-D camera in the twin (sec. 3.2.4): the Xtion's pixel rays cast from the mast against
//! every collider of the world and of the rover (its own links occlude like anything else),
//! with the structured-light sensor's effects (`mammoth_perception::camera`): axial depth noise,
//! depth quantisation, lateral noise and missing returns at depth edges, nothing returned outside
//! 0.8-3.5 m or at grazing incidence.

use mammoth_perception::{DepthCamera, DepthCloud, MastMount};
use nalgebra::{Isometry3, Point3, Vector3};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use rapier3d_f64::math::Vector;
use rapier3d_f64::parry::bounding_volume::Aabb;
use rapier3d_f64::parry::query::Ray;

use crate::twin::Twin;
use crate::twin::rapier_rover::{from_vector, to_vector};

/// The camera on the twin's mast.
#[derive(Clone, Debug)]
pub struct TwinCamera {
    camera: DepthCamera,
    mount: MastMount,
    /// Pixel rays in the optical frame, z = 1.
    rays: Vec<Vector3<f64>>,
    frames: u32,
}

impl TwinCamera {
    /// A camera with these optics at `mount`.
    pub fn new(camera: DepthCamera, mount: MastMount) -> Self {
        Self {
            rays: camera.pixel_rays(),
            camera,
            mount,
            frames: 0,
        }
    }

    /// Its model.
    pub fn camera(&self) -> &DepthCamera {
        &self.camera
    }

    /// Where it sits.
    pub fn mount(&self) -> &MastMount {
        &self.mount
    }

    /// One frame of the twin as it is now, numbered from 1.
    ///
    /// Each pixel's ray is cast with parry3d against every collider whose bounding box can
    /// cover that pixel: each collider's box is projected into the image once per frame, and
    /// only the pixels inside its projection cast against it, keeping the nearest hit; a box
    /// outside the view frustum (the legs at hips 0) costs nothing. That is rapier's ray query
    /// over the same colliders, culled by the image instead of by its tree: through the query
    /// pipeline a ray took about 1 us, mostly in the rover's cylinders.
    pub fn capture(&mut self, twin: &Twin, rng: &mut ChaCha8Rng) -> DepthCloud {
        self.frames = self.frames.wrapping_add(1).max(1);
        let sensor = self.mount.world_from_sensor(&twin.body_pose());
        let to_sensor = sensor.inverse();
        let origin = to_vector(&sensor.translation.vector);
        let rotation = sensor.rotation;
        let c = self.camera;
        let (w, h) = (
            usize::from(c.resolution.width),
            usize::from(c.resolution.height),
        );
        let (fx, fy) = c.focal_lengths();
        let (cx, cy) = (0.5 * w as f64, 0.5 * h as f64);
        // A ray of unit z reaches depth d at distance d |ray|: cast only as far as the range.
        let rays: Vec<Ray> = self
            .rays
            .iter()
            .map(|r| Ray::new(origin, to_vector(&(rotation * (r / r.norm())))))
            .collect();
        let mut best: Vec<f64> = self.rays.iter().map(|r| c.max_depth * r.norm()).collect();
        let mut normals: Vec<Option<Vector>> = vec![None; rays.len()];
        for (_, collider) in twin.physics().colliders.iter() {
            let aabb = collider.compute_aabb();
            let Some((u0, u1, v0, v1)) =
                image_bounds(&aabb, &to_sensor, (fx, fy), (cx, cy), (w, h), c.max_depth)
            else {
                continue;
            };
            let (shape, pose) = (collider.shape(), collider.position());
            for v in v0..v1 {
                for u in u0..u1 {
                    let i = v * w + u;
                    if let Some(hit) = shape.cast_ray_and_get_normal(pose, &rays[i], best[i], true)
                    {
                        best[i] = hit.time_of_impact;
                        normals[i] = Some(hit.normal);
                    }
                }
            }
        }
        // Each pixel's depth and incidence, where its ray hit something.
        let hits: Vec<Option<(f64, f64)>> = normals
            .iter()
            .enumerate()
            .map(|(i, n)| {
                let n = (*n)?;
                let depth = best[i] / self.rays[i].norm();
                let incidence = from_vector(n)
                    .dot(&from_vector(rays[i].dir))
                    .abs()
                    .clamp(0.0, 1.0)
                    .acos();
                Some((depth, incidence))
            })
            .collect();
        let structured = c.noise_scale > 0.0;
        let edge_dropout = c.edge_dropout();
        let optics = c.optics();
        let mut points = Vec::with_capacity(hits.len());
        for (i, hit) in hits.iter().enumerate() {
            let Some((depth, incidence)) = *hit else {
                continue;
            };
            if !c.returns(depth, incidence) {
                continue;
            }
            let n: f64 = rng.sample(StandardNormal);
            if structured {
                // Beside a depth edge (a neighbour along the baseline nearer or farther by the
                // edge's jump; one that hit nothing within range is no surface to shadow) the
                // pattern is shadowed.
                let (u, v) = (i % w, i / w);
                let edge = [u.checked_sub(1), (u + 1 < w).then_some(u + 1)]
                    .into_iter()
                    .flatten()
                    .any(|un| {
                        hits[v * w + un]
                            .is_some_and(|(d, _)| (d - depth).abs() > c.edge_jump * d.min(depth))
                    });
                if edge && rng.random::<f64>() < edge_dropout {
                    continue;
                }
            }
            let z = depth + c.depth_sigma(depth, incidence) * n;
            let p = if structured {
                let z = optics.quantise(z);
                let s = optics.lateral_sigma(z, incidence);
                let (dx, dy): (f64, f64) = (rng.sample(StandardNormal), rng.sample(StandardNormal));
                let r = &self.rays[i];
                Vector3::new(r.x * z + s * dx, r.y * z + s * dy, z)
            } else {
                self.rays[i] * z
            };
            points.push([p.x as f32, p.y as f32, p.z as f32]);
        }
        DepthCloud {
            frame_id: self.frames,
            stamp: twin.time(),
            points,
        }
    }
}

/// The pixel rectangle [u0, u1) x [v0, v1) that a world box can cover, seen from the sensor at
/// `to_sensor` (T_S^I): `None` when the box lies wholly outside one plane of the view frustum
/// (beside, above, below, behind or beyond `max_depth`); the whole image when it is in view but
/// reaches behind the camera; otherwise the hull of its projected corners.
fn image_bounds(
    aabb: &Aabb,
    to_sensor: &Isometry3<f64>,
    (fx, fy): (f64, f64),
    (cx, cy): (f64, f64),
    (w, h): (usize, usize),
    max_depth: f64,
) -> Option<(usize, usize, usize, usize)> {
    let (lo, hi) = (from_vector(aabb.mins), from_vector(aabb.maxs));
    let corners: [Point3<f64>; 8] = std::array::from_fn(|k| {
        to_sensor
            * Point3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            )
    });
    // The frustum's half-widths at unit depth (pixel edges included).
    let (tx, ty) = (cx / fx, cy / fy);
    let outside = |inside: &dyn Fn(&Point3<f64>) -> bool| !corners.iter().any(inside);
    if outside(&|p| p.x + tx * p.z >= 0.0)
        || outside(&|p| tx * p.z - p.x >= 0.0)
        || outside(&|p| p.y + ty * p.z >= 0.0)
        || outside(&|p| ty * p.z - p.y >= 0.0)
        || outside(&|p| p.z > 0.0)
        || outside(&|p| p.z <= max_depth)
    {
        return None;
    }
    if corners.iter().any(|p| p.z <= 1e-3) {
        return Some((0, w, 0, h));
    }
    let (mut umin, mut umax, mut vmin, mut vmax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in &corners {
        let (u, v) = (fx * p.x / p.z + cx, fy * p.y / p.z + cy);
        umin = umin.min(u);
        umax = umax.max(u);
        vmin = vmin.min(v);
        vmax = vmax.max(v);
    }
    // The box is convex and in front: its image lies within its corners' hull.
    let clamp = |x: f64, n: usize| x.clamp(0.0, n as f64) as usize;
    let (u0, u1) = (clamp(umin.floor(), w), clamp(umax.ceil() + 1.0, w));
    let (v0, v1) = (clamp(vmin.floor(), h), clamp(vmax.ceil() + 1.0, h));
    (u0 < u1 && v0 < v1).then_some((u0, u1, v0, v1))
}
