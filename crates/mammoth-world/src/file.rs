//! The TOML layout of a world file (serde, unknown fields rejected). Lengths in metres, angles
//! in degrees where the name says `_deg`.

use serde::Deserialize;
use toml::Spanned;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct WorldFile {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Extent of the world from the origin: [x, y] (m).
    pub size: [f64; 2],
    pub terrain: TerrainFile,
    #[serde(default)]
    pub walls: Option<WallsFile>,
    #[serde(default)]
    pub regions: Vec<Spanned<RegionFile>>,
    #[serde(default)]
    pub obstacles: Vec<Spanned<ObstacleFile>>,
    #[serde(default)]
    pub planning: Option<Spanned<crate::planning::PlanningFile>>,
    #[serde(default)]
    pub soil: Option<Spanned<crate::soil::SoilFile>>,
    #[serde(default)]
    pub ceiling: Option<Spanned<crate::ceiling::CeilingFile>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TerrainFile {
    /// Height of the flat floor (m).
    #[serde(default)]
    pub floor_height: f64,
    /// Height-field cell size in the patches (m).
    pub resolution: f64,
    /// Wheel-soil friction coefficient of the terrain.
    pub friction: f64,
    #[serde(default)]
    pub patches: Vec<Spanned<PatchFile>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PatchFile {
    pub name: String,
    pub min: [f64; 2],
    pub max: [f64; 2],
    /// Width of the band over which the patch blends into the floor (m).
    #[serde(default = "default_taper")]
    pub taper: f64,
    #[serde(default)]
    pub mounds: Vec<MoundFile>,
    #[serde(default)]
    pub craters: Vec<CraterFile>,
    #[serde(default)]
    pub ramps: Vec<RampFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RampFile {
    /// Where the incline starts and ends along x (m).
    pub from_x: f64,
    pub to_x: f64,
    /// Its angle up along +x (deg).
    pub angle_deg: f64,
}

fn default_taper() -> f64 {
    0.3
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MoundFile {
    pub center: [f64; 2],
    /// Standard deviation of the Gaussian bump (m).
    pub radius: f64,
    /// Peak height (m); negative digs a hollow.
    pub height: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CraterFile {
    pub center: [f64; 2],
    /// Radius of the rim (m).
    pub radius: f64,
    /// Depth of the bowl below the surrounding floor (m).
    pub depth: f64,
    /// Height of the raised rim (m).
    #[serde(default)]
    pub rim_height: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct WallsFile {
    pub height: f64,
    pub thickness: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RegionFile {
    pub name: String,
    pub min: [f64; 2],
    pub max: [f64; 2],
}

#[derive(Debug, Deserialize)]
#[serde(tag = "shape", rename_all = "lowercase", deny_unknown_fields)]
pub(crate) enum ObstacleFile {
    Box {
        name: String,
        center: [f64; 3],
        size: [f64; 3],
        #[serde(default)]
        yaw_deg: f64,
    },
    Cylinder {
        name: String,
        center: [f64; 3],
        radius: f64,
        height: f64,
    },
    Sphere {
        name: String,
        center: [f64; 3],
        radius: f64,
    },
}
