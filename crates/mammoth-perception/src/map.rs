//! The terrain map of sec. 4.5.2: depth points in the inertial frame, down-sampled to a voxel
//! grid (each voxel keeps the mean of the points that fell in it) and indexed by a k-d tree over
//! their horizontal positions (kiddo), so that the height below a wheel is the distance-weighted
//! mean of its k nearest voxels. Voxels farther than a radius from the rover are dropped, so the
//! map's memory is bounded however far the rover drives.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, DefaultHasher};
use std::num::NonZero;

use kiddo::{MutableKdTree, SquaredEuclidean};
use nalgebra::{Isometry3, Vector2};

use crate::cloud::DepthCloud;

/// The map's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapConfig {
    /// Voxel edge (m).
    pub voxel: f64,
    /// Voxels farther than this from the rover (horizontally) are dropped (m).
    pub radius: f64,
    /// Neighbours a height query weighs (the k of sec. 4.5.2).
    pub neighbours: usize,
    /// Neighbours farther than this from the query point are not used (m).
    pub reach: f64,
    /// Fewer neighbours than this within reach: the map does not know the height there.
    pub min_neighbours: usize,
}

impl Default for MapConfig {
    fn default() -> Self {
        Self {
            voxel: 0.02,
            radius: 4.0,
            neighbours: 8,
            reach: 0.08,
            min_neighbours: 4,
        }
    }
}

/// A height the map gives, with what it rests on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Height {
    /// Terrain height (m, inertial z).
    pub z: f64,
    /// Voxels it was weighed from.
    pub neighbours: usize,
}

/// Samples along a wheel's footprint in [`TerrainMap::wheel_support`]: every 2.5 cm on a
/// 0.1 m wheel, finer than the height query's 8 cm reach.
pub const WHEEL_SAMPLES: usize = 9;

type VoxelKey = (i32, i32, i32);

/// One voxel: the mean of its points, and where it sits in the tree.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Voxel {
    sum: [f64; 3],
    count: u32,
    /// The horizontal position it was indexed under: its first point's (fixed for its life).
    key_xy: [f64; 2],
    cell: VoxelKey,
    live: bool,
}

impl Voxel {
    fn mean(&self) -> [f64; 3] {
        let n = f64::from(self.count);
        [self.sum[0] / n, self.sum[1] / n, self.sum[2] / n]
    }
}

/// The map.
#[derive(Debug)]
pub struct TerrainMap {
    config: MapConfig,
    cells: HashMap<VoxelKey, u32, BuildHasherDefault<DefaultHasher>>,
    voxels: Vec<Voxel>,
    free: Vec<u32>,
    tree: MutableKdTree<f64, 2>,
    /// Points the tree refused (more coincident horizontal positions than a leaf holds).
    refused: u64,
    points_taken: u64,
}

impl Clone for TerrainMap {
    /// A copy with its own k-d tree (kiddo's mutable trees are not `Clone`): the live voxels
    /// indexed again in slot order, so the copy answers every query as the original does.
    fn clone(&self) -> Self {
        let mut tree = MutableKdTree::default();
        for (slot, v) in self.voxels.iter().enumerate().filter(|(_, v)| v.live) {
            tree.add(&v.key_xy, slot as u32)
                .expect("the original tree held the same points");
        }
        Self {
            config: self.config,
            cells: self.cells.clone(),
            voxels: self.voxels.clone(),
            free: self.free.clone(),
            tree,
            refused: self.refused,
            points_taken: self.points_taken,
        }
    }
}

impl TerrainMap {
    /// An empty map.
    pub fn new(config: MapConfig) -> Self {
        Self {
            config,
            cells: HashMap::default(),
            voxels: Vec::new(),
            free: Vec::new(),
            tree: MutableKdTree::default(),
            refused: 0,
            points_taken: 0,
        }
    }

    /// Its settings.
    pub fn config(&self) -> &MapConfig {
        &self.config
    }

    /// Voxels held.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether it holds nothing.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Points integrated so far.
    pub fn points_taken(&self) -> u64 {
        self.points_taken
    }

    /// Add a cloud seen from `world_from_sensor` (T_I^S).
    pub fn integrate(&mut self, cloud: &DepthCloud, world_from_sensor: &Isometry3<f64>) {
        for p in cloud.points_m() {
            let q = world_from_sensor * p;
            self.add_point([q.x, q.y, q.z]);
        }
    }

    /// Add one point in the inertial frame (m).
    pub fn add_point(&mut self, p: [f64; 3]) {
        if !p.iter().all(|v| v.is_finite()) {
            return;
        }
        self.points_taken += 1;
        let v = self.config.voxel;
        let cell = (
            (p[0] / v).floor() as i32,
            (p[1] / v).floor() as i32,
            (p[2] / v).floor() as i32,
        );
        if let Some(&slot) = self.cells.get(&cell) {
            let vox = &mut self.voxels[slot as usize];
            for (s, x) in vox.sum.iter_mut().zip(p) {
                *s += x;
            }
            vox.count += 1;
            return;
        }
        let slot = match self.free.pop() {
            Some(s) => s,
            None => {
                self.voxels.push(Voxel {
                    sum: [0.0; 3],
                    count: 0,
                    key_xy: [0.0; 2],
                    cell,
                    live: false,
                });
                (self.voxels.len() - 1) as u32
            }
        };
        let key_xy = [p[0], p[1]];
        if self.tree.add(&key_xy, slot).is_err() {
            self.refused += 1;
            self.free.push(slot);
            return;
        }
        self.voxels[slot as usize] = Voxel {
            sum: p,
            count: 1,
            key_xy,
            cell,
            live: true,
        };
        self.cells.insert(cell, slot);
    }

    /// Drop every voxel farther than the map's radius from `centre` (horizontal, m).
    pub fn prune(&mut self, centre: Vector2<f64>) {
        let r2 = self.config.radius * self.config.radius;
        for slot in 0..self.voxels.len() {
            let v = self.voxels[slot];
            if !v.live {
                continue;
            }
            let d = Vector2::new(v.key_xy[0], v.key_xy[1]) - centre;
            if d.norm_squared() > r2 {
                self.tree.remove(&v.key_xy, slot as u32);
                self.cells.remove(&v.cell);
                self.voxels[slot].live = false;
                self.free.push(slot as u32);
            }
        }
    }

    /// The terrain height at horizontal position `xy` (m): the mean height of the points of the
    /// k nearest voxels within reach, each weighted by the inverse of its voxel's distance (plus
    /// a voxel, so that a voxel right at the point does not take all the weight). `None` when fewer than
    /// the configured minimum lie within reach: the map does not know.
    pub fn height_at(&self, xy: Vector2<f64>) -> Option<Height> {
        let k = NonZero::new(self.config.neighbours.max(1)).expect("at least one");
        let found = self
            .tree
            .query(&[xy.x, xy.y])
            .nearest_n::<SquaredEuclidean<f64>>(k)
            .execute();
        let reach2 = self.config.reach * self.config.reach;
        let (mut weight, mut z, mut n) = (0.0, 0.0, 0);
        for hit in found.iter().filter(|h| h.distance <= reach2) {
            let vox = &self.voxels[hit.item as usize];
            // Each point weighs by its voxel's distance: a voxel stands for `count` points.
            let w = f64::from(vox.count) / (hit.distance.sqrt() + self.config.voxel);
            z += w * vox.mean()[2];
            weight += w;
            n += 1;
        }
        (n >= self.config.min_neighbours && weight > 0.0).then(|| Height {
            z: z / weight,
            neighbours: n,
        })
    }

    /// The height of the lowest point of a wheel of `radius` (m) resting on the map with its
    /// centre above `xy`, rolling along the unit vector `heading`: sec. 4.5.1's distance between
    /// the wheel's surface and the terrain's, taken along the wheel's circle. The terrain is
    /// sampled by [`TerrainMap::height_at`] at [`WHEEL_SAMPLES`] points along the wheel's
    /// footprint, each lowered by the circle's rise above its lowest point there, and the
    /// highest is the one the wheel rests on. On smooth ground this is the height right below;
    /// a step within a radius ahead lifts it before the tyre touches the step's face, as a rigid
    /// wheel is lifted. `None` when the map knows fewer than half of the samples, or not the one
    /// right below.
    pub fn wheel_support(
        &self,
        xy: Vector2<f64>,
        heading: Vector2<f64>,
        radius: f64,
    ) -> Option<Height> {
        let half = (WHEEL_SAMPLES / 2) as f64;
        let mut known = 0;
        let mut below = None;
        let mut support: Option<Height> = None;
        for i in 0..WHEEL_SAMPLES {
            let along = radius * (i as f64 - half) / half;
            let Some(h) = self.height_at(xy + along * heading) else {
                continue;
            };
            known += 1;
            if i == WHEEL_SAMPLES / 2 {
                below = Some(h);
            }
            let rise = radius - (radius * radius - along * along).max(0.0).sqrt();
            let z = h.z - rise;
            if support.is_none_or(|s| z > s.z) {
                support = Some(Height { z, ..h });
            }
        }
        below?;
        (2 * known >= WHEEL_SAMPLES).then_some(support).flatten()
    }

    /// Every voxel's mean point (m), for a viewer.
    pub fn points(&self) -> impl Iterator<Item = [f64; 3]> + '_ {
        self.voxels.iter().filter(|v| v.live).map(Voxel::mean)
    }

    /// Points the k-d tree refused (see [`TerrainMap::add_point`]); 0 in practice.
    pub fn refused(&self) -> u64 {
        self.refused
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use rand_distr::StandardNormal;

    fn surface(x: f64, y: f64) -> f64 {
        0.1 * (1.3 * x).sin() + 0.05 * (0.7 * y).cos()
    }

    #[test]
    fn a_known_surface_comes_back_to_within_the_noise() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut map = TerrainMap::new(MapConfig::default());
        let sigma = 0.005;
        for _ in 0..60_000 {
            let x: f64 = rng.random_range(0.0..2.0);
            let y: f64 = rng.random_range(0.0..2.0);
            let n: f64 = rng.sample(StandardNormal);
            map.add_point([x, y, surface(x, y) + sigma * n]);
        }
        let mut worst: f64 = 0.0;
        for i in 1..20 {
            for j in 1..20 {
                let (x, y) = (0.1 * f64::from(i), 0.1 * f64::from(j));
                let h = map.height_at(Vector2::new(x, y)).expect("mapped");
                worst = worst.max((h.z - surface(x, y)).abs());
            }
        }
        // The voxel means average ~4 points each and the query 8 voxels: well under sigma,
        // plus the surface's curvature over the 8 cm reach.
        assert!(worst < sigma, "worst error {worst}");
        assert_eq!(map.refused(), 0);
    }

    #[test]
    fn a_wheel_rests_on_the_step_ahead_before_its_contact_reaches_it() {
        // Flat ground at 0 for x < 1, a 0.15 m step beyond, mapped densely.
        let mut map = TerrainMap::new(MapConfig::default());
        for i in 0..200 {
            for j in 0..20 {
                let x = 0.01 * f64::from(i) + 0.005;
                map.add_point([x, 0.01 * f64::from(j), if x < 1.0 { 0.0 } else { 0.15 }]);
            }
        }
        let support = |x: f64| {
            map.wheel_support(Vector2::new(x, 0.1), Vector2::new(1.0, 0.0), 0.1)
                .expect("mapped")
                .z
        };
        // Far from the step: the ground below.
        assert!(support(0.5).abs() < 1e-9);
        // On the step: its top.
        assert!((support(1.5) - 0.15).abs() < 1e-9);
        // 5 cm short of the face the tyre's circle already meets the step, less the 8 cm
        // blur of the height query at the edge: higher than the ground, and rising.
        let (near, nearer) = (support(0.95), support(0.97));
        assert!(
            near > 0.05 && nearer > near && nearer < 0.15,
            "{near} {nearer}"
        );
        // The same wheel rolled backwards sees the same step behind it.
        let back = map
            .wheel_support(Vector2::new(0.95, 0.1), Vector2::new(-1.0, 0.0), 0.1)
            .expect("mapped");
        assert!((back.z - near).abs() < 1e-9);
        // Beyond the mapped ground it is unknown.
        assert!(
            map.wheel_support(Vector2::new(2.5, 0.1), Vector2::new(1.0, 0.0), 0.1)
                .is_none()
        );
    }

    #[test]
    fn an_unseen_place_is_flagged_and_far_voxels_are_dropped() {
        let mut map = TerrainMap::new(MapConfig::default());
        for i in 0..100 {
            for j in 0..100 {
                map.add_point([
                    0.01 * f64::from(i) + 1e-4 * f64::from(j),
                    0.01 * f64::from(j),
                    0.2,
                ]);
            }
        }
        let h = map.height_at(Vector2::new(0.5, 0.5)).expect("mapped");
        assert!((h.z - 0.2).abs() < 1e-9 && h.neighbours == 8);
        assert!(map.height_at(Vector2::new(1.5, 0.5)).is_none());
        let before = map.len();
        map.prune(Vector2::new(-3.5, 0.5));
        assert!(map.len() < before && !map.is_empty());
        assert!(map.height_at(Vector2::new(0.9, 0.5)).is_none());
        assert!(map.height_at(Vector2::new(0.1, 0.5)).is_some());
    }
}
