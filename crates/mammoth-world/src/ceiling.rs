//! The localisation ceiling of a world (sec. 3.2.4, 3.4 and 7.1): the surveyed fiducial markers
//! that the rover's upward camera sights to triangulate its pose, and the regions where markers
//! in view are seen less often (a light's glare). The Mars Lab has 152 of them; their layout,
//! their height and the glare are not in the thesis (docs/localisation.md gives the choices).

use serde::Deserialize;

use crate::Rect;

/// Markers of the Mars Lab's ceiling (sec. 3.4: "a total of 152 distinct fiducial markers").
pub const MARS_LAB_MARKERS: usize = 152;
/// Rows and columns of the default layout: 19 x 8 = 152, spread over the world (assumed).
pub const MARS_LAB_GRID: [usize; 2] = [19, 8];
/// Height of the markers above the floor (m): assumed, a high-bay lab's ceiling.
pub const MARS_LAB_CEILING_HEIGHT: f64 = 4.0;
/// The most markers a ceiling may have.
pub const MAX_MARKERS: usize = 100_000;

/// A region of the ceiling where a marker is detected with a lower probability.
#[derive(Clone, Debug, PartialEq)]
pub struct Glare {
    /// Its name.
    pub name: String,
    /// Centre (x, y) of the disc it covers (m).
    pub center: [f64; 2],
    /// Radius of the disc (m).
    pub radius: f64,
    /// The factor on a marker's detection probability inside the disc, in [0, 1].
    pub detection: f64,
}

/// The fiducial markers over a world.
#[derive(Clone, Debug, PartialEq)]
pub struct Ceiling {
    /// Height of the markers above z = 0 (m).
    pub height: f64,
    /// Each marker's (x, y) (m).
    pub markers: Vec<[f64; 2]>,
    /// Regions of glare; where they overlap the first one counts.
    pub glare: Vec<Glare>,
}

impl Ceiling {
    /// `rows` x `columns` markers at `height`, each at the centre of its cell of `extent`.
    pub fn grid(extent: &Rect, [rows, columns]: [usize; 2], height: f64) -> Self {
        let (dx, dy) = (
            (extent.max[0] - extent.min[0]) / rows as f64,
            (extent.max[1] - extent.min[1]) / columns as f64,
        );
        let markers = (0..rows)
            .flat_map(|i| {
                (0..columns).map(move |j| {
                    [
                        extent.min[0] + (i as f64 + 0.5) * dx,
                        extent.min[1] + (j as f64 + 0.5) * dy,
                    ]
                })
            })
            .collect();
        Self {
            height,
            markers,
            glare: Vec::new(),
        }
    }

    /// The Mars Lab's ceiling laid over `extent`: [`MARS_LAB_GRID`] at
    /// [`MARS_LAB_CEILING_HEIGHT`], no glare.
    pub fn mars_lab(extent: &Rect) -> Self {
        Self::grid(extent, MARS_LAB_GRID, MARS_LAB_CEILING_HEIGHT)
    }

    /// The factor on the detection of a marker at (x, y): that of the first glare region
    /// holding it, else 1.
    pub fn detection_at(&self, x: f64, y: f64) -> f64 {
        self.glare
            .iter()
            .find(|g| (x - g.center[0]).hypot(y - g.center[1]) <= g.radius)
            .map_or(1.0, |g| g.detection)
    }
}

impl Ceiling {
    /// A `[ceiling]` table given apart from a world file (a scenario's ceiling in place of its
    /// world's) over the world's `extent`; errors as (field, what is wrong), the field starting
    /// `ceiling.`.
    pub fn from_table(table: toml::Value, extent: &Rect) -> Result<Ceiling, (String, String)> {
        let file = CeilingFile::deserialize(table)
            .map_err(|e| ("ceiling".to_string(), e.message().to_string()))?;
        file.ceiling(extent)
    }
}

/// The `[ceiling]` table of a world file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CeilingFile {
    /// Height of the markers (m).
    pub height_m: Option<f64>,
    /// Rows (along x) and columns (along y) of a grid over the world.
    pub grid: Option<[usize; 2]>,
    /// Explicit marker positions, in place of a grid.
    pub markers: Option<Vec<[f64; 2]>>,
    #[serde(default)]
    pub glare: Vec<GlareFile>,
}

/// A `[[ceiling.glare]]` entry.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct GlareFile {
    pub name: String,
    pub center: [f64; 2],
    pub radius_m: f64,
    pub detection: f64,
}

impl CeilingFile {
    /// The ceiling over `extent`, or (field, what is wrong).
    pub(crate) fn ceiling(&self, extent: &Rect) -> Result<Ceiling, (String, String)> {
        let height = self.height_m.unwrap_or(MARS_LAB_CEILING_HEIGHT);
        if !(height.is_finite() && height > 0.0 && height <= crate::world::MAX_HEIGHT) {
            return Err((
                "ceiling.height_m".into(),
                format!(
                    "{height} m is not a height in (0, {}] m",
                    crate::world::MAX_HEIGHT
                ),
            ));
        }
        let mut ceiling = match (&self.grid, &self.markers) {
            (Some(_), Some(_)) => {
                return Err((
                    "ceiling.markers".into(),
                    "give either `grid` or `markers`, not both".into(),
                ));
            }
            (_, Some(markers)) => {
                if markers.is_empty() || markers.len() > MAX_MARKERS {
                    return Err((
                        "ceiling.markers".into(),
                        format!("{} markers; 1 to {MAX_MARKERS}", markers.len()),
                    ));
                }
                if let Some(k) = markers
                    .iter()
                    .position(|m| !m.iter().all(|v| v.is_finite()))
                {
                    return Err((format!("ceiling.markers[{k}]"), "not finite".into()));
                }
                Ceiling {
                    height,
                    markers: markers.clone(),
                    glare: Vec::new(),
                }
            }
            (grid, None) => {
                let grid = grid.unwrap_or(MARS_LAB_GRID);
                if grid.contains(&0) || grid[0].saturating_mul(grid[1]) > MAX_MARKERS {
                    return Err((
                        "ceiling.grid".into(),
                        format!(
                            "{} x {} markers; each count at least 1 and at most {MAX_MARKERS} in all",
                            grid[0], grid[1]
                        ),
                    ));
                }
                Ceiling::grid(extent, grid, height)
            }
        };
        for (i, g) in self.glare.iter().enumerate() {
            let field = format!("ceiling.glare[{i}]");
            if !g.center.iter().all(|v| v.is_finite()) || !extent.contains(g.center[0], g.center[1])
            {
                return Err((
                    format!("{field}.center"),
                    format!("glare \"{}\": the centre must lie in the world", g.name),
                ));
            }
            if !(g.radius_m.is_finite() && g.radius_m > 0.0) {
                return Err((format!("{field}.radius_m"), "must be > 0".into()));
            }
            if !(0.0..=1.0).contains(&g.detection) {
                return Err((format!("{field}.detection"), "must be in 0..=1".into()));
            }
            ceiling.glare.push(Glare {
                name: g.name.clone(),
                center: g.center,
                radius: g.radius_m,
                detection: g.detection,
            });
        }
        Ok(ceiling)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lab() -> Rect {
        Rect {
            min: [0.0, 0.0],
            max: [17.8, 7.0],
        }
    }

    #[test]
    fn the_mars_lab_has_its_152_markers_inside_the_lab() {
        let c = Ceiling::mars_lab(&lab());
        assert_eq!(c.markers.len(), MARS_LAB_MARKERS);
        assert!(c.markers.iter().all(|m| lab().contains(m[0], m[1])));
        assert_eq!(c.detection_at(5.0, 3.0), 1.0);
    }

    #[test]
    fn glare_lowers_detection_inside_its_disc_only() {
        let file: CeilingFile = toml::from_str(
            "[[glare]]\nname = \"lamp\"\ncenter = [9.0, 4.0]\nradius_m = 1.0\ndetection = 0.2\n",
        )
        .unwrap();
        let c = file.ceiling(&lab()).unwrap();
        assert_eq!(c.detection_at(9.5, 4.0), 0.2);
        assert_eq!(c.detection_at(10.5, 4.0), 1.0);
    }

    #[test]
    fn bad_fields_are_named() {
        let bad = |text: &str| {
            let file: CeilingFile = toml::from_str(text).unwrap();
            file.ceiling(&lab()).unwrap_err().0
        };
        assert_eq!(bad("height_m = -1.0"), "ceiling.height_m");
        assert_eq!(bad("grid = [0, 8]"), "ceiling.grid");
        assert_eq!(
            bad("grid = [2, 2]\nmarkers = [[1.0, 1.0]]"),
            "ceiling.markers"
        );
        assert_eq!(bad("markers = []"), "ceiling.markers");
        let glare = |c: &str, r: f64, d: f64| {
            format!("[[glare]]\nname = \"g\"\ncenter = {c}\nradius_m = {r}\ndetection = {d}\n")
        };
        assert_eq!(
            bad(&glare("[30.0, 1.0]", 1.0, 0.5)),
            "ceiling.glare[0].center"
        );
        assert_eq!(
            bad(&glare("[3.0, 1.0]", 0.0, 0.5)),
            "ceiling.glare[0].radius_m"
        );
        assert_eq!(
            bad(&glare("[3.0, 1.0]", 1.0, 1.5)),
            "ceiling.glare[0].detection"
        );
    }
}
