//! A validated world: loading, checking, and the collision shapes that make it.

use std::path::{Path, PathBuf};

use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::shape::SharedShape;
use parry3d_f64::utils::Array2;

use crate::ceiling::Ceiling;
use crate::file::{ObstacleFile, WorldFile};
use crate::soil::{SoilFile, SoilMap};
use crate::{
    Crater, HeightGrid, Mound, Obstacle, ObstacleShape, PlanningSetup, Ramp, Rect, Terrain,
    TerrainPatch, WorldError,
};

/// A named area of the ground (the highway, the mounds, ...).
#[derive(Clone, Debug, PartialEq)]
pub struct Region {
    /// Its name.
    pub name: String,
    /// Its extent.
    pub area: Rect,
}

/// Walls around the world's extent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Walls {
    /// Height above the floor (m).
    pub height: f64,
    /// Thickness (m), outside the extent.
    pub thickness: f64,
}

/// What a collision shape of the world is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapeRole {
    /// A flat piece of floor (its top at the floor height).
    Floor,
    /// A height-field terrain patch.
    Terrain,
    /// A wall.
    Wall,
    /// An obstacle.
    Obstacle,
}

/// A collision shape placed in the world.
#[derive(Clone)]
pub struct PlacedShape {
    /// Name of the part of the world it comes from.
    pub name: String,
    /// What it is.
    pub role: ShapeRole,
    /// Its pose in the world frame (z up).
    pub pose: Pose,
    /// Its shape.
    pub shape: SharedShape,
}

/// A world: terrain, walls, regions and obstacles. Load it with [`World::load`] or
/// [`World::from_toml`]; every value is checked.
#[derive(Clone, Debug, PartialEq)]
pub struct World {
    /// Its name.
    pub name: String,
    /// What it is.
    pub description: String,
    /// Its extent from the origin: x from 0 to `size[0]`, y from 0 to `size[1]` (m).
    pub size: [f64; 2],
    /// The terrain.
    pub terrain: Terrain,
    /// Walls around the extent, if any.
    pub walls: Option<Walls>,
    /// Named regions.
    pub regions: Vec<Region>,
    /// Obstacles.
    pub obstacles: Vec<Obstacle>,
    /// The planning problem posed in this world, if any.
    pub planning: Option<PlanningSetup>,
    /// The soil under the wheels (rigid where the file has no `[soil]`).
    pub soil: SoilMap,
    /// The localisation's fiducial markers (the Mars Lab's layout where the file has no
    /// `[ceiling]`).
    pub ceiling: Ceiling,
    /// The file it came from.
    pub source: PathBuf,
}

/// The largest extent of a world (m): a kilometre.
pub const MAX_EXTENT: f64 = 1000.0;
/// The largest height of anything in a world (m).
pub const MAX_HEIGHT: f64 = 100.0;
/// The most height-field cells of one terrain patch: 4 million (2000 x 2000, 32 MB).
pub const MAX_PATCH_CELLS: f64 = 4.0e6;

fn positive(value: f64) -> bool {
    value.is_finite() && value > 0.0
}

fn non_negative(value: f64) -> bool {
    value.is_finite() && value >= 0.0
}

fn finite<const N: usize>(values: &[f64; N]) -> bool {
    values.iter().all(|v| v.is_finite())
}

impl World {
    /// Load and check a world file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, WorldError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|e| WorldError::new(path, format!("cannot read the world file: {e}")))?;
        Self::from_toml(&text, path)
    }

    /// Parse and check world text; `path` names it in errors.
    pub fn from_toml(text: &str, path: impl AsRef<Path>) -> Result<Self, WorldError> {
        let path = path.as_ref();
        let file: WorldFile = toml::from_str(text).map_err(|e| {
            WorldError::new(path, e.message().to_string()).at(text, e.span().map(|s| s.start))
        })?;
        Self::check(file, text, path)
    }

    fn check(file: WorldFile, text: &str, path: &Path) -> Result<Self, WorldError> {
        let err = |field: String, offset: Option<usize>, msg: String| {
            WorldError::new(path, msg).field(field).at(text, offset)
        };
        if !file.size.iter().all(|&s| positive(s) && s <= MAX_EXTENT) {
            return Err(err(
                "size".into(),
                None,
                format!("both extents must be in (0, {MAX_EXTENT}] m"),
            ));
        }
        let extent = Rect {
            min: [0.0, 0.0],
            max: file.size,
        };
        let t = &file.terrain;
        if !positive(t.resolution) || t.resolution > 1.0 {
            return Err(err(
                "terrain.resolution".into(),
                None,
                format!("{} m is not a cell size in (0, 1] m", t.resolution),
            ));
        }
        if !non_negative(t.friction) || t.friction > 5.0 {
            return Err(err(
                "terrain.friction".into(),
                None,
                "must be in 0..=5".into(),
            ));
        }
        if !(t.floor_height.is_finite() && t.floor_height.abs() <= MAX_HEIGHT) {
            return Err(err(
                "terrain.floor_height".into(),
                None,
                format!("must be within ±{MAX_HEIGHT} m"),
            ));
        }
        let mut patches: Vec<TerrainPatch> = Vec::new();
        for (i, spanned) in t.patches.iter().enumerate() {
            let at = Some(spanned.span().start);
            let p = spanned.get_ref();
            let field = format!("terrain.patches[{i}]");
            let area = Rect {
                min: p.min,
                max: p.max,
            };
            if !finite(&p.min) || !finite(&p.max) || p.max[0] <= p.min[0] || p.max[1] <= p.min[1] {
                return Err(err(
                    field,
                    at,
                    format!("patch \"{}\": min must be below max", p.name),
                ));
            }
            if !extent.contains(p.min[0], p.min[1]) || !extent.contains(p.max[0], p.max[1]) {
                return Err(err(
                    field,
                    at,
                    format!(
                        "patch \"{}\" reaches outside the world's extent {:?}",
                        p.name, file.size
                    ),
                ));
            }
            let cells = ((p.max[0] - p.min[0]) / t.resolution).ceil()
                * ((p.max[1] - p.min[1]) / t.resolution).ceil();
            if cells > MAX_PATCH_CELLS {
                return Err(err(
                    field,
                    at,
                    format!(
                        "patch \"{}\" is {cells:.0} cells at {} m; at most {MAX_PATCH_CELLS:.0} (a coarser terrain.resolution or a smaller patch)",
                        p.name, t.resolution
                    ),
                ));
            }
            if !non_negative(p.taper) || p.taper > MAX_EXTENT {
                return Err(err(field + ".taper", at, "must be >= 0".into()));
            }
            if let Some(other) = patches
                .iter()
                .find(|o| o.area.intersection(&area).is_some())
            {
                return Err(err(
                    field,
                    at,
                    format!("patch \"{}\" overlaps patch \"{}\"", p.name, other.name),
                ));
            }
            let mut mounds = Vec::new();
            for (k, m) in p.mounds.iter().enumerate() {
                let ok = finite(&m.center)
                    && positive(m.radius)
                    && m.radius <= MAX_EXTENT
                    && m.height.is_finite()
                    && m.height.abs() <= MAX_HEIGHT;
                if !ok {
                    return Err(err(
                        format!("{field}.mounds[{k}]"),
                        at,
                        "needs a finite centre and height and a positive radius".into(),
                    ));
                }
                mounds.push(Mound {
                    center: m.center,
                    radius: m.radius,
                    height: m.height,
                });
            }
            let mut craters = Vec::new();
            for (k, c) in p.craters.iter().enumerate() {
                let ok = finite(&c.center)
                    && positive(c.radius)
                    && c.radius <= MAX_EXTENT
                    && non_negative(c.depth)
                    && c.depth <= MAX_HEIGHT
                    && c.rim_height.is_finite()
                    && c.rim_height.abs() <= MAX_HEIGHT;
                if !ok {
                    return Err(err(
                        format!("{field}.craters[{k}]"),
                        at,
                        "needs a finite centre, a positive radius and a depth >= 0".into(),
                    ));
                }
                craters.push(Crater {
                    center: c.center,
                    radius: c.radius,
                    depth: c.depth,
                    rim_height: c.rim_height,
                });
            }
            let mut ramps = Vec::new();
            for (k, r) in p.ramps.iter().enumerate() {
                let ok = r.from_x.is_finite()
                    && r.to_x.is_finite()
                    && r.to_x > r.from_x
                    && r.angle_deg.is_finite()
                    && r.angle_deg.abs() < 60.0
                    && (r.to_x - r.from_x) * r.angle_deg.to_radians().tan().abs() <= MAX_HEIGHT;
                if !ok {
                    return Err(err(
                        format!("{field}.ramps[{k}]"),
                        at,
                        "needs from_x < to_x and an angle within ±60 deg".into(),
                    ));
                }
                ramps.push(Ramp {
                    from_x: r.from_x,
                    to_x: r.to_x,
                    angle: r.angle_deg.to_radians(),
                });
            }
            patches.push(TerrainPatch {
                name: p.name.clone(),
                area,
                taper: p.taper,
                mounds,
                craters,
                ramps,
            });
        }
        let walls = match &file.walls {
            Some(w)
                if !(positive(w.height)
                    && w.height <= MAX_HEIGHT
                    && positive(w.thickness)
                    && w.thickness <= MAX_EXTENT) =>
            {
                return Err(err(
                    "walls".into(),
                    None,
                    format!(
                        "height and thickness must be positive (height at most {MAX_HEIGHT} m)"
                    ),
                ));
            }
            Some(w) => Some(Walls {
                height: w.height,
                thickness: w.thickness,
            }),
            None => None,
        };
        let mut regions = Vec::new();
        for (i, spanned) in file.regions.iter().enumerate() {
            let r = spanned.get_ref();
            if !finite(&r.min) || !finite(&r.max) || r.max[0] <= r.min[0] || r.max[1] <= r.min[1] {
                return Err(err(
                    format!("regions[{i}]"),
                    Some(spanned.span().start),
                    format!("region \"{}\": min must be below max", r.name),
                ));
            }
            regions.push(Region {
                name: r.name.clone(),
                area: Rect {
                    min: r.min,
                    max: r.max,
                },
            });
        }
        let mut obstacles = Vec::new();
        for (i, spanned) in file.obstacles.iter().enumerate() {
            let at = Some(spanned.span().start);
            let field = format!("obstacles[{i}]");
            let (name, center, shape) = match spanned.get_ref() {
                ObstacleFile::Box {
                    name,
                    center,
                    size,
                    yaw_deg,
                } => {
                    let ok = size.iter().all(|s| positive(*s) && *s <= 2.0 * MAX_EXTENT)
                        && yaw_deg.is_finite()
                        && yaw_deg.abs() <= 360.0;
                    if !ok {
                        return Err(err(
                            field + ".size",
                            at,
                            format!("box \"{name}\": every extent must be positive"),
                        ));
                    }
                    let yaw = yaw_deg.to_radians();
                    (name, center, ObstacleShape::Box { size: *size, yaw })
                }
                ObstacleFile::Cylinder {
                    name,
                    center,
                    radius,
                    height,
                } => {
                    if !positive(*radius)
                        || *radius > MAX_EXTENT
                        || !positive(*height)
                        || *height > 2.0 * MAX_EXTENT
                    {
                        return Err(err(
                            field,
                            at,
                            format!("cylinder \"{name}\": radius and height must be positive"),
                        ));
                    }
                    let shape = ObstacleShape::Cylinder {
                        radius: *radius,
                        height: *height,
                    };
                    (name, center, shape)
                }
                ObstacleFile::Sphere {
                    name,
                    center,
                    radius,
                } => {
                    if !positive(*radius) || *radius > MAX_EXTENT {
                        return Err(err(
                            field + ".radius",
                            at,
                            format!("sphere \"{name}\": radius must be positive"),
                        ));
                    }
                    (name, center, ObstacleShape::Sphere { radius: *radius })
                }
            };
            if !finite(center) || center[2].abs() > MAX_HEIGHT {
                return Err(err(
                    format!("obstacles[{i}].center"),
                    at,
                    format!("must be finite, z within ±{MAX_HEIGHT} m"),
                ));
            }
            if !extent.contains(center[0], center[1]) {
                return Err(err(
                    format!("obstacles[{i}].center"),
                    at,
                    format!("\"{name}\" lies outside the world's extent {:?}", file.size),
                ));
            }
            obstacles.push(Obstacle {
                name: name.clone(),
                center: *center,
                shape,
            });
        }
        let planning = match &file.planning {
            Some(spanned) => Some(
                spanned
                    .get_ref()
                    .check(file.size)
                    .map_err(|(field, msg)| err(field, Some(spanned.span().start), msg))?,
            ),
            None => None,
        };
        let soil = match &file.soil {
            Some(spanned) => soil_map(spanned, &extent)
                .map_err(|(field, msg)| err(field, Some(spanned.span().start), msg))?,
            None => SoilMap::default(),
        };
        let ceiling = match &file.ceiling {
            Some(spanned) => spanned
                .get_ref()
                .ceiling(&extent)
                .map_err(|(field, msg)| err(field, Some(spanned.span().start), msg))?,
            None => Ceiling::mars_lab(&extent),
        };
        Ok(World {
            soil,
            ceiling,
            planning,
            name: file.name,
            description: file.description,
            size: file.size,
            terrain: Terrain {
                floor_height: t.floor_height,
                resolution: t.resolution,
                friction: t.friction,
                patches,
            },
            walls,
            regions,
            obstacles,
            source: path.to_path_buf(),
        })
    }

    /// The terrain's upward unit normal at (x, y), obstacles aside, from central differences
    /// over a centimetre.
    pub fn normal_at(&self, x: f64, y: f64) -> [f64; 3] {
        let h = 0.005;
        let dx = (self.height_at(x + h, y) - self.height_at(x - h, y)) / (2.0 * h);
        let dy = (self.height_at(x, y + h) - self.height_at(x, y - h)) / (2.0 * h);
        let norm = (dx * dx + dy * dy + 1.0).sqrt();
        [-dx / norm, -dy / norm, 1.0 / norm]
    }

    /// The world's extent.
    pub fn extent(&self) -> Rect {
        Rect {
            min: [0.0, 0.0],
            max: self.size,
        }
    }

    /// The terrain height at (x, y), obstacles aside (m).
    pub fn height_at(&self, x: f64, y: f64) -> f64 {
        self.terrain.height_at(x, y)
    }

    /// The world's true surface at (x, y): the terrain, or the top of an obstacle standing on it
    /// there, whichever is higher (m).
    pub fn surface_at(&self, x: f64, y: f64) -> f64 {
        self.obstacles
            .iter()
            .filter_map(|o| o.surface_at(x, y))
            .fold(self.height_at(x, y), f64::max)
    }

    /// The region of the given name.
    pub fn region(&self, name: &str) -> Option<&Region> {
        self.regions.iter().find(|r| r.name == name)
    }

    /// The walls as boxes (centre, size), outside the extent.
    pub fn wall_boxes(&self) -> Vec<([f64; 3], [f64; 3])> {
        let Some(w) = self.walls else {
            return Vec::new();
        };
        let (sx, sy, t) = (self.size[0], self.size[1], w.thickness);
        let z = self.terrain.floor_height + 0.5 * w.height;
        vec![
            ([0.5 * sx, -0.5 * t, z], [sx + 2.0 * t, t, w.height]),
            ([0.5 * sx, sy + 0.5 * t, z], [sx + 2.0 * t, t, w.height]),
            ([-0.5 * t, 0.5 * sy, z], [t, sy, w.height]),
            ([sx + 0.5 * t, 0.5 * sy, z], [t, sy, w.height]),
        ]
    }

    /// Every collision shape of the world: the flat floor (boxes 0.5 m deep), the height-field
    /// patches, the walls and the obstacles inflated by `obstacle_margin` (m).
    pub fn collision_shapes(&self, obstacle_margin: f64) -> Vec<PlacedShape> {
        let mut out = Vec::new();
        let depth = 0.5;
        for (i, r) in self.terrain.flat_floor(&self.extent()).iter().enumerate() {
            let c = r.center();
            let half = [0.5 * (r.max[0] - r.min[0]), 0.5 * (r.max[1] - r.min[1])];
            out.push(PlacedShape {
                name: format!("floor {i}"),
                role: ShapeRole::Floor,
                pose: Pose::from_translation(Vector::new(
                    c[0],
                    c[1],
                    self.terrain.floor_height - 0.5 * depth,
                )),
                shape: SharedShape::cuboid(half[0], half[1], 0.5 * depth),
            });
        }
        for patch in &self.terrain.patches {
            let (pose, shape) = patch_heightfield(&self.terrain, patch);
            out.push(PlacedShape {
                name: patch.name.clone(),
                role: ShapeRole::Terrain,
                pose,
                shape,
            });
        }
        for (i, (c, s)) in self.wall_boxes().into_iter().enumerate() {
            out.push(PlacedShape {
                name: format!("wall {i}"),
                role: ShapeRole::Wall,
                pose: Pose::from_translation(Vector::new(c[0], c[1], c[2])),
                shape: SharedShape::cuboid(0.5 * s[0], 0.5 * s[1], 0.5 * s[2]),
            });
        }
        for o in &self.obstacles {
            out.push(PlacedShape {
                name: o.name.clone(),
                role: ShapeRole::Obstacle,
                pose: o.pose(),
                shape: o.shape(obstacle_margin),
            });
        }
        out
    }
}

/// A patch as a parry height field (which is y-up, rows along z and columns along x), turned
/// +90 deg about x so that its heights point along world z; rows are reversed because the turn
/// sends local +z to world -y.
fn patch_heightfield(terrain: &Terrain, patch: &TerrainPatch) -> (Pose, SharedShape) {
    let grid = HeightGrid::sample(terrain, patch);
    let (rows, cols) = (grid.rows, grid.columns);
    let mut data = Vec::with_capacity(rows * cols);
    // Column-major: for each column (x), every row (local z, i.e. world y from max to min).
    for c in 0..cols {
        for r in (0..rows).rev() {
            data.push(grid.at(r, c));
        }
    }
    let a = &patch.area;
    let scale = Vector::new(a.max[0] - a.min[0], 1.0, a.max[1] - a.min[1]);
    let center = a.center();
    let pose = Pose::from_parts(
        Vector::new(center[0], center[1], 0.0),
        Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2),
    );
    (
        pose,
        SharedShape::heightfield(Array2::new(rows, cols, data), scale),
    )
}

impl SoilMap {
    /// A `[soil]` table given apart from a world file (a scenario's soil in place of its
    /// world's), checked against the world's `extent`; errors as (field, what is wrong), the
    /// field starting `soil.`.
    pub fn from_table(table: toml::Value, extent: &Rect) -> Result<SoilMap, (String, String)> {
        // Through text, which carries the regions' spans.
        let text = toml::to_string(&table).map_err(|e| ("soil".to_string(), e.to_string()))?;
        let file: SoilFile = toml::from_str(&text)
            .map_err(|e: toml::de::Error| ("soil".to_string(), e.message().to_string()))?;
        soil_map_of(&file, extent)
    }
}

/// The `[soil]` table as a map, or (field, what is wrong).
fn soil_map(spanned: &toml::Spanned<SoilFile>, extent: &Rect) -> Result<SoilMap, (String, String)> {
    soil_map_of(spanned.get_ref(), extent)
}

fn soil_map_of(file: &SoilFile, extent: &Rect) -> Result<SoilMap, (String, String)> {
    if let Some(key) = file.unknown.keys().next() {
        return Err((format!("soil.{key}"), "unknown field".into()));
    }
    let default = file
        .fields
        .soil()
        .map_err(|(f, m)| (format!("soil.{f}"), m))?;
    let mut regions = Vec::new();
    for (i, r) in file.regions.iter().enumerate() {
        let r = r.get_ref();
        let field = format!("soil.regions[{i}]");
        if let Some(key) = r.unknown.keys().next() {
            return Err((format!("{field}.{key}"), "unknown field".into()));
        }
        let area = Rect {
            min: r.min,
            max: r.max,
        };
        if !finite(&r.min) || !finite(&r.max) || r.max[0] <= r.min[0] || r.max[1] <= r.min[1] {
            return Err((
                field,
                format!("soil region \"{}\": min must be below max", r.name),
            ));
        }
        if area.intersection(extent).is_none() {
            return Err((
                field,
                format!("soil region \"{}\" lies outside the world", r.name),
            ));
        }
        let soil = r
            .fields
            .soil()
            .map_err(|(f, m)| (format!("{field}.{f}"), m))?;
        regions.push((r.name.clone(), area, soil));
    }
    Ok(SoilMap { default, regions })
}
