//! What a suspension run measures (sec. 5.3), from the physics rather than the controller: how
//! long each wheel had no contact with the world in rapier's contact graph (every leg is meant
//! to stay down), the body's largest pitch and roll, each wheel's highest contact, and what
//! "crossed" means: each wheel's time with its contact on a block's top face (within 1 cm of the
//! top, inside its footprint), and whether it then came down beyond the far face. A wheel has
//! crossed when it rolled on the top for at least the time the task's speed takes over the
//! block's length, and came down; a wheel pressing the face, or rolling past beside the block,
//! has not. The body's largest distance from its line (through the start, along x_I) and its
//! largest heading change say whether the rover went over or around. The controller's terrain
//! map is held against the world's true surface: each 5 cm column's highest voxel against
//! [`mammoth_world::World::surface_at`] there (the median error is the map's datum, the RMSE about
//! it over every column the map has held, each at its latest), and the share of the columns the
//! wheels rolled over that it mapped.

use std::collections::{BTreeMap, HashMap, HashSet};

use mammoth_kinematics::LEG_COUNT;
use serde::Serialize;

use super::run_loop::CycleView;

/// A suspension run's measurements.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SuspensionMetrics {
    /// Seconds each wheel (`leg1`..`leg4`) touched nothing, and their sum (`total`).
    pub wheel_airborne_s: BTreeMap<String, f64>,
    /// Largest |pitch| (deg).
    pub pitch_max_deg: f64,
    /// Largest |roll| (deg).
    pub roll_max_deg: f64,
    /// Each wheel's highest contact point above the start's (m).
    pub contact_height_max_m: BTreeMap<String, f64>,
    /// Control cycles in which the suspension held at least one leg for want of map.
    pub unmapped_cycles: u64,
    /// Seconds each wheel's contact was on a block's top face.
    pub wheel_on_top_s: BTreeMap<String, f64>,
    /// Whether each wheel crossed a block (1) or not (0): on its top for the time the task's speed
    /// takes over its length, then down beyond its far face.
    pub wheel_crossed: BTreeMap<String, f64>,
    /// The body's largest distance from its line, through the start along x_I (m).
    pub line_offset_max_m: f64,
    /// The body's largest heading change from the start (deg).
    pub heading_change_max_deg: f64,
    /// The terrain map's vertical datum against the world's: the median of its 5 cm columns'
    /// height errors (m). The map's frame is the controller's track, its height set by the legs,
    /// so its zero need not be the world's.
    pub map_height_offset_m: Option<f64>,
    /// RMSE of the terrain map's height against the world's true surface, its datum aligned by
    /// that offset, over the 5 cm columns it has held, each at its latest (m); absent when
    /// nothing was mapped.
    pub map_height_rmse_m: Option<f64>,
    /// The share of the 5 cm columns the wheels touched the world in that the map held.
    pub map_coverage: f64,
    /// The map's track (the pose its clouds are placed at: odometry pulled to the fixes, refined
    /// by ICP when on) against the truth: the horizontal drift of its offset from the start's,
    /// at the end, per metre the body drove (m/m); absent without a map.
    pub track_drift_per_m: Option<f64>,
    /// The same drift's largest value over the run (m).
    pub track_drift_max_m: Option<f64>,
    /// The track's heading drift against the truth at the end (deg).
    pub track_yaw_drift_deg: Option<f64>,
}

impl SuspensionMetrics {
    /// A scalar by criterion name: `wheel_airborne_s.legN` / `.total`, `pitch_max_deg`,
    /// `roll_max_deg`, `contact_height_max_m.legN`, `wheel_on_top_s.legN`, `wheel_crossed.legN`,
    /// `line_offset_max_m`, `heading_change_max_deg`, `map_height_rmse_m`, `map_height_offset_m`,
    /// `map_coverage`, `track_drift_per_m`, `track_drift_max_m`, `track_yaw_drift_deg`.
    pub fn value(&self, name: &str) -> Option<Option<f64>> {
        for (prefix, map) in [
            ("wheel_airborne_s.", &self.wheel_airborne_s),
            ("contact_height_max_m.", &self.contact_height_max_m),
            ("wheel_on_top_s.", &self.wheel_on_top_s),
            ("wheel_crossed.", &self.wheel_crossed),
        ] {
            if let Some(k) = name.strip_prefix(prefix) {
                return Some(map.get(k).copied());
            }
        }
        match name {
            "pitch_max_deg" => Some(Some(self.pitch_max_deg)),
            "roll_max_deg" => Some(Some(self.roll_max_deg)),
            "line_offset_max_m" => Some(Some(self.line_offset_max_m)),
            "map_height_rmse_m" => Some(self.map_height_rmse_m),
            "map_height_offset_m" => Some(self.map_height_offset_m),
            "map_coverage" => Some(Some(self.map_coverage)),
            "heading_change_max_deg" => Some(Some(self.heading_change_max_deg)),
            "wheel_airborne_s" => Some(self.wheel_airborne_s.get("total").copied()),
            "track_drift_per_m" => Some(self.track_drift_per_m),
            "track_drift_max_m" => Some(self.track_drift_max_m),
            "track_yaw_drift_deg" => Some(self.track_yaw_drift_deg),
            _ => None,
        }
    }
}

/// A block a wheel may cross: a box obstacle, its half extents and its top.
#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    /// The box.
    pub obstacle: mammoth_world::Obstacle,
    /// Half extents along its own x and y (m).
    pub half: [f64; 2],
    /// Its yaw (rad).
    pub yaw: f64,
    /// Its top above z = 0 (m).
    pub top: f64,
}

/// How near the top face (m) a contact counts as on it, and how far inside the footprint's edge
/// it may lie.
const ON_TOP: f64 = 0.01;

impl Block {
    /// The world's box obstacles as blocks.
    pub fn of_world(world: &mammoth_world::World) -> Vec<Block> {
        world
            .obstacles
            .iter()
            .filter_map(|o| match o.shape {
                mammoth_world::ObstacleShape::Box { size, yaw } => Some(Block {
                    obstacle: o.clone(),
                    half: [0.5 * size[0], 0.5 * size[1]],
                    yaw,
                    top: o.top(),
                }),
                _ => None,
            })
            .collect()
    }

    /// A point in the block's frame (x, y).
    fn local(&self, x: f64, y: f64) -> [f64; 2] {
        self.obstacle.local_xy(x, y)
    }

    /// Whether a contact at `p` is on the top face.
    pub fn on_top(&self, p: &nalgebra::Vector3<f64>) -> bool {
        let [lx, ly] = self.local(p.x, p.y);
        (p.z - self.top).abs() < ON_TOP
            && lx.abs() <= self.half[0] + ON_TOP
            && ly.abs() <= self.half[1] + ON_TOP
    }

    /// Whether a contact at `p` is below the top and beyond the far face along +x_I.
    pub fn beyond(&self, p: &nalgebra::Vector3<f64>) -> bool {
        let [lx, _] = self.local(p.x, p.y);
        p.z < self.top - 0.05 && lx > self.half[0]
    }

    /// The block's length along x_I (m).
    pub fn length_along_x(&self) -> f64 {
        let (s, c) = self.yaw.sin_cos();
        2.0 * (self.half[0] * c.abs() + self.half[1] * s.abs())
    }
}

/// Accumulates [`SuspensionMetrics`] cycle by cycle.
#[derive(Clone, Debug, Default)]
pub struct SuspensionMeter {
    last_time: Option<f64>,
    airborne: [f64; LEG_COUNT],
    pitch_max: f64,
    roll_max: f64,
    ground: Option<f64>,
    highest: [f64; LEG_COUNT],
    unmapped: u64,
    blocks: Vec<Block>,
    speed: f64,
    on_top: [Vec<f64>; LEG_COUNT],
    crossed: [bool; LEG_COUNT],
    start: Option<(f64, f64)>,
    line_offset_max: f64,
    heading_change_max: f64,
    world: Option<mammoth_world::World>,
    map_checked_at: Option<f64>,
    /// Ordered, so that the RMSE sums in the same order in every process (a `HashMap`'s order is
    /// seeded per process, and moved the RMSE's last bits between runs of the same seed).
    map_errors: BTreeMap<Column, f64>,
    wheel_columns: HashSet<Column>,
    /// The track's offset from the truth at its start (x, y, yaw), the latest drift from it
    /// (x, y, yaw), its largest horizontal size, and the truth's path length since.
    track: Option<TrackDrift>,
}

/// The map's track against the truth.
#[derive(Clone, Copy, Debug)]
struct TrackDrift {
    start: (f64, f64, f64),
    latest: (f64, f64, f64),
    max: f64,
    distance: f64,
    last_truth: (f64, f64),
}

/// A 5 cm column of the ground, by its integer coordinates.
type Column = (i64, i64);

/// The columns' edge (m).
const COLUMN: f64 = 0.05;
/// How often the map is held against the world (s of simulated time): every 5 s, a check of
/// its 200,000 voxels each second took 7 % of a suspension run (perf).
const MAP_CHECK_PERIOD: f64 = 5.0;

fn column(x: f64, y: f64) -> Column {
    ((x / COLUMN).floor() as i64, (y / COLUMN).floor() as i64)
}

impl SuspensionMeter {
    /// A meter for a drive at `speed` (m/s) in `world`.
    pub fn new(world: &mammoth_world::World, speed: f64) -> Self {
        let blocks = Block::of_world(world);
        Self {
            on_top: std::array::from_fn(|_| vec![0.0; blocks.len()]),
            blocks,
            speed,
            world: Some(world.clone()),
            ..Self::default()
        }
    }

    /// The map's vertical datum against the world's: the median of its columns' errors (m).
    fn map_offset(&self) -> Option<f64> {
        let mut v: Vec<f64> = self.map_errors.values().copied().collect();
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied()
    }

    /// Hold the map, when there is one, against the world's surface: each column's highest voxel.
    fn check_map(&mut self, view: &CycleView) {
        let (Some(world), Some(mapper)) = (&self.world, view.controller.mapper()) else {
            return;
        };
        let mut tops: HashMap<Column, f64> = HashMap::new();
        for [x, y, z] in mapper.map().points() {
            let top = tops.entry(column(x, y)).or_insert(f64::NEG_INFINITY);
            *top = top.max(z);
        }
        for (c, z) in tops {
            let (x, y) = ((c.0 as f64 + 0.5) * COLUMN, (c.1 as f64 + 0.5) * COLUMN);
            self.map_errors.insert(c, z - world.surface_at(x, y));
        }
    }

    /// Account for one cycle.
    pub fn observe(&mut self, view: &CycleView) {
        let dt = self.last_time.map_or(0.0, |t| (view.time - t).max(0.0));
        self.last_time = Some(view.time);
        let pose = view.state.pose;
        self.pitch_max = self.pitch_max.max(pose.pitch.abs().to_degrees());
        self.roll_max = self.roll_max.max(pose.roll.abs().to_degrees());
        let (y0, yaw0) = *self.start.get_or_insert((pose.position.y, pose.yaw));
        self.line_offset_max = self.line_offset_max.max((pose.position.y - y0).abs());
        let turned = mammoth_control::estimator::wrap(pose.yaw - yaw0).abs();
        self.heading_change_max = self.heading_change_max.max(turned.to_degrees());
        if let Some(s) = view.controller.status().suspension
            && s.legs
                .iter()
                .any(|l| l.held && (l.terrain.is_none() || l.look.is_none()))
            && s.phase == mammoth_control::suspension::SuspensionPhase::Active
        {
            self.unmapped += 1;
        }
        if let Some(body) = view.controller.mapper().and_then(|m| m.body()) {
            let offset = (
                body.position.x - pose.position.x,
                body.position.y - pose.position.y,
                body.yaw - pose.yaw,
            );
            let truth = (pose.position.x, pose.position.y);
            let d = self.track.get_or_insert(TrackDrift {
                start: offset,
                latest: (0.0, 0.0, 0.0),
                max: 0.0,
                distance: 0.0,
                last_truth: truth,
            });
            d.distance += (truth.0 - d.last_truth.0).hypot(truth.1 - d.last_truth.1);
            d.last_truth = truth;
            d.latest = (
                offset.0 - d.start.0,
                offset.1 - d.start.1,
                mammoth_control::estimator::wrap(offset.2 - d.start.2),
            );
            d.max = d.max.max(d.latest.0.hypot(d.latest.1));
        }
        if self
            .map_checked_at
            .is_none_or(|t| view.time - t >= MAP_CHECK_PERIOD)
        {
            self.map_checked_at = Some(view.time);
            self.check_map(view);
        }
        let Some(twin) = view.twin else {
            return;
        };
        for (leg, points) in twin.wheel_contacts().iter().enumerate() {
            let touching: Vec<_> = points
                .iter()
                .filter(|(_, impulse)| *impulse > 0.0)
                .collect();
            if touching.is_empty() {
                self.airborne[leg] += dt;
                continue;
            }
            for (p, _) in &touching {
                self.wheel_columns.insert(column(p.x, p.y));
            }
            let z = touching.iter().map(|(p, _)| p.z).fold(f64::MIN, f64::max);
            let ground = *self.ground.get_or_insert(z);
            self.highest[leg] = self.highest[leg].max(z - ground);
            for (b, block) in self.blocks.iter().enumerate() {
                if touching.iter().any(|(p, _)| block.on_top(p)) {
                    self.on_top[leg][b] += dt;
                }
                let rolled_across = self.on_top[leg][b] * self.speed >= block.length_along_x();
                if rolled_across && touching.iter().any(|(p, _)| block.beyond(p)) {
                    self.crossed[leg] = true;
                }
            }
        }
    }

    /// The measurements.
    pub fn finish(&self) -> SuspensionMetrics {
        let name = |leg: usize| format!("leg{}", leg + 1);
        let mut wheel_airborne_s: BTreeMap<String, f64> = (0..LEG_COUNT)
            .map(|l| (name(l), self.airborne[l]))
            .collect();
        wheel_airborne_s.insert("total".into(), self.airborne.iter().sum());
        SuspensionMetrics {
            wheel_airborne_s,
            pitch_max_deg: self.pitch_max,
            roll_max_deg: self.roll_max,
            contact_height_max_m: (0..LEG_COUNT).map(|l| (name(l), self.highest[l])).collect(),
            unmapped_cycles: self.unmapped,
            wheel_on_top_s: (0..LEG_COUNT)
                .map(|l| (name(l), self.on_top[l].iter().sum()))
                .collect(),
            wheel_crossed: (0..LEG_COUNT)
                .map(|l| (name(l), if self.crossed[l] { 1.0 } else { 0.0 }))
                .collect(),
            line_offset_max_m: self.line_offset_max,
            heading_change_max_deg: self.heading_change_max,
            map_height_offset_m: self.map_offset(),
            map_height_rmse_m: self.map_offset().map(|offset| {
                let n = self.map_errors.len() as f64;
                let sq: f64 = self.map_errors.values().map(|e| (e - offset).powi(2)).sum();
                (sq / n).sqrt()
            }),
            map_coverage: if self.wheel_columns.is_empty() {
                0.0
            } else {
                let mapped = self
                    .wheel_columns
                    .iter()
                    .filter(|c| self.map_errors.contains_key(c))
                    .count();
                mapped as f64 / self.wheel_columns.len() as f64
            },
            track_drift_per_m: self
                .track
                .map(|d| d.latest.0.hypot(d.latest.1) / d.distance.max(1e-9)),
            track_drift_max_m: self.track.map(|d| d.max),
            track_yaw_drift_deg: self.track.map(|d| d.latest.2.to_degrees()),
        }
    }
}
