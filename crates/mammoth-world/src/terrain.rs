//! The terrain: a flat floor with height-field patches (Gaussian mounds, craters) that blend into
//! it over a taper band, so that the floor can stay a cheap flat collider everywhere else.

use crate::Rect;

/// A Gaussian bump: `height * exp(-r^2 / (2 radius^2))`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mound {
    /// Centre [x, y] (m).
    pub center: [f64; 2],
    /// Standard deviation (m).
    pub radius: f64,
    /// Peak height (m); negative digs a hollow.
    pub height: f64,
}

/// A crater: a bowl of `depth` inside `radius` with a raised rim around it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crater {
    /// Centre [x, y] (m).
    pub center: [f64; 2],
    /// Rim radius (m).
    pub radius: f64,
    /// Depth below the floor at the centre (m).
    pub depth: f64,
    /// Height of the rim crest (m).
    pub rim_height: f64,
}

/// An incline up along +x: flat before `from_x`, rising at `angle` to `to_x`, level beyond.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ramp {
    /// Where it starts (m).
    pub from_x: f64,
    /// Where it ends (m).
    pub to_x: f64,
    /// Its angle (rad).
    pub angle: f64,
}

impl Ramp {
    fn height_at(&self, x: f64) -> f64 {
        self.angle.tan() * (x.clamp(self.from_x, self.to_x) - self.from_x)
    }
}

impl Mound {
    fn height_at(&self, x: f64, y: f64) -> f64 {
        let (dx, dy) = (x - self.center[0], y - self.center[1]);
        self.height * (-(dx * dx + dy * dy) / (2.0 * self.radius * self.radius)).exp()
    }
}

impl Crater {
    fn height_at(&self, x: f64, y: f64) -> f64 {
        let r = (x - self.center[0]).hypot(y - self.center[1]) / self.radius;
        // The bowl (1 - r^2)^2 meets the floor with zero slope at the rim; the rim is a Gaussian
        // ring of width 0.3 R.
        let bowl = if r < 1.0 {
            -self.depth * (1.0 - r * r).powi(2)
        } else {
            0.0
        };
        let w = 0.3;
        bowl + self.rim_height * (-((r - 1.0) / w).powi(2)).exp()
    }
}

/// A rectangle of the floor whose height comes from its features.
#[derive(Clone, Debug, PartialEq)]
pub struct TerrainPatch {
    /// Its name, for people.
    pub name: String,
    /// The area it covers.
    pub area: Rect,
    /// Width of the band inside its border over which it blends into the floor (m).
    pub taper: f64,
    /// Its mounds.
    pub mounds: Vec<Mound>,
    /// Its craters.
    pub craters: Vec<Crater>,
    /// Its inclines.
    pub ramps: Vec<Ramp>,
}

impl TerrainPatch {
    /// Height above the floor at (x, y); zero outside the patch.
    pub fn relief_at(&self, x: f64, y: f64) -> f64 {
        if !self.area.contains(x, y) {
            return 0.0;
        }
        let raw: f64 = self.mounds.iter().map(|m| m.height_at(x, y)).sum::<f64>()
            + self.craters.iter().map(|c| c.height_at(x, y)).sum::<f64>()
            + self.ramps.iter().map(|r| r.height_at(x)).sum::<f64>();
        raw * self.blend(x, y)
    }

    /// 0 on the border, 1 beyond the taper band, smoothstep in between.
    fn blend(&self, x: f64, y: f64) -> f64 {
        if self.taper <= 0.0 {
            return 1.0;
        }
        let a = &self.area;
        let edge = (x - a.min[0])
            .min(a.max[0] - x)
            .min(y - a.min[1])
            .min(a.max[1] - y);
        let t = (edge / self.taper).clamp(0.0, 1.0);
        t * t * (3.0 - 2.0 * t)
    }
}

/// The whole terrain.
#[derive(Clone, Debug, PartialEq)]
pub struct Terrain {
    /// Height of the flat floor (m).
    pub floor_height: f64,
    /// Height-field cell size of the patches (m).
    pub resolution: f64,
    /// Wheel-soil friction coefficient.
    pub friction: f64,
    /// Height-field patches (disjoint).
    pub patches: Vec<TerrainPatch>,
}

impl Terrain {
    /// The terrain height at (x, y) (m).
    pub fn height_at(&self, x: f64, y: f64) -> f64 {
        self.floor_height + self.patches.iter().map(|p| p.relief_at(x, y)).sum::<f64>()
    }

    /// The floor of `extent` not covered by a patch, as disjoint rectangles.
    pub fn flat_floor(&self, extent: &Rect) -> Vec<Rect> {
        let mut pieces = vec![*extent];
        for patch in &self.patches {
            pieces = pieces
                .iter()
                .flat_map(|r| r.subtract(&patch.area))
                .collect();
        }
        pieces
    }
}

/// Heights of a patch sampled on its grid: `heights[row][column]`, rows along +y and columns along
/// +x, `rows x columns` samples spaced `spacing` (m) from the patch's min corner to its max corner.
#[derive(Clone, Debug, PartialEq)]
pub struct HeightGrid {
    /// Samples along y.
    pub rows: usize,
    /// Samples along x.
    pub columns: usize,
    /// [dx, dy] between samples (m).
    pub spacing: [f64; 2],
    /// Heights (m), row-major.
    pub heights: Vec<f64>,
}

impl HeightGrid {
    /// Sample `patch` of `terrain` on a grid no coarser than the terrain resolution.
    pub fn sample(terrain: &Terrain, patch: &TerrainPatch) -> Self {
        let a = &patch.area;
        let (wx, wy) = (a.max[0] - a.min[0], a.max[1] - a.min[1]);
        let columns = (wx / terrain.resolution).ceil() as usize + 1;
        let rows = (wy / terrain.resolution).ceil() as usize + 1;
        let spacing = [wx / (columns - 1) as f64, wy / (rows - 1) as f64];
        let mut heights = Vec::with_capacity(rows * columns);
        for r in 0..rows {
            for c in 0..columns {
                let x = a.min[0] + c as f64 * spacing[0];
                let y = a.min[1] + r as f64 * spacing[1];
                heights.push(terrain.floor_height + patch.relief_at(x, y));
            }
        }
        Self {
            rows,
            columns,
            spacing,
            heights,
        }
    }

    /// The height sample at `row`, `column`.
    pub fn at(&self, row: usize, column: usize) -> f64 {
        self.heights[row * self.columns + column]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn patch() -> TerrainPatch {
        TerrainPatch {
            name: "p".into(),
            area: Rect {
                min: [0.0, 0.0],
                max: [4.0, 4.0],
            },
            taper: 0.5,
            mounds: vec![Mound {
                center: [2.0, 2.0],
                radius: 0.5,
                height: 0.2,
            }],
            craters: vec![],
            ramps: vec![],
        }
    }

    #[test]
    fn a_ramp_rises_at_its_angle_and_levels_off() {
        let r = Ramp {
            from_x: 1.0,
            to_x: 3.0,
            angle: 20f64.to_radians(),
        };
        let tan = 20f64.to_radians().tan();
        assert_eq!(r.height_at(0.5), 0.0);
        assert!((r.height_at(2.0) - tan).abs() < 1e-12);
        assert!((r.height_at(5.0) - 2.0 * tan).abs() < 1e-12);
    }

    #[test]
    fn a_patch_meets_the_floor_at_its_border() {
        let p = patch();
        assert!((p.relief_at(2.0, 2.0) - 0.2).abs() < 1e-12);
        assert_eq!(p.relief_at(0.0, 2.0), 0.0);
        assert_eq!(p.relief_at(-1.0, 2.0), 0.0);
        assert!(p.relief_at(0.1, 2.0) < p.relief_at(0.6, 2.0));
    }

    #[test]
    fn craters_dig_a_bowl_with_a_rim() {
        let c = Crater {
            center: [0.0, 0.0],
            radius: 1.0,
            depth: 0.3,
            rim_height: 0.05,
        };
        assert!((c.height_at(0.0, 0.0) + 0.3).abs() < 1e-3);
        assert!((c.height_at(1.0, 0.0) - 0.05).abs() < 1e-12);
        assert!(c.height_at(3.0, 0.0).abs() < 1e-9);
    }

    #[test]
    fn the_flat_floor_excludes_the_patches() {
        let terrain = Terrain {
            floor_height: 0.0,
            resolution: 0.1,
            friction: 0.8,
            patches: vec![patch()],
        };
        let extent = Rect {
            min: [-2.0, -1.0],
            max: [10.0, 7.0],
        };
        let floor = terrain.flat_floor(&extent);
        let area: f64 = floor.iter().map(Rect::area).sum();
        assert!((area - (extent.area() - 16.0)).abs() < 1e-9);
        assert!(
            floor
                .iter()
                .all(|r| r.intersection(&terrain.patches[0].area).is_none())
        );
        let grid = HeightGrid::sample(&terrain, &terrain.patches[0]);
        assert_eq!((grid.rows, grid.columns), (41, 41));
        assert!((grid.at(20, 20) - 0.2).abs() < 1e-12);
    }
}
