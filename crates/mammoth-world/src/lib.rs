//! World files of the MAMMOTH twin and planner: one TOML format for both.
//!
//! A [`World`] has an extent (x along the long axis, z up), a [`Terrain`] (a flat floor with
//! height-field [`TerrainPatch`]es of Gaussian mounds and craters), optional walls, named
//! [`Region`]s and [`Obstacle`]s (boxes, cylinders, spheres). [`World::collision_shapes`] gives the
//! parry3d shapes that make it, for the physics world and for the planner's collision checks. An
//! optional `[planning]` section ([`PlanningSetup`]) poses a planning problem in the world.
//! Loading rejects unknown fields and bad values with an error naming the file, line and field.
//!
//! ```
//! use mammoth_world::World;
//!
//! let world = World::from_toml(
//!     r#"
//!     name = "flat"
//!     size = [4.0, 3.0]
//!     [terrain]
//!     resolution = 0.05
//!     friction = 0.8
//!     [[obstacles]]
//!     shape = "box"
//!     name = "step"
//!     center = [2.0, 1.5, 0.075]
//!     size = [0.3, 1.0, 0.15]
//!     "#,
//!     "flat.toml",
//! )?;
//! assert_eq!(world.height_at(1.0, 1.0), 0.0);
//! assert_eq!(world.collision_shapes(0.0).len(), 2); // the floor and the step
//! # Ok::<(), mammoth_world::WorldError>(())
//! ```

mod ceiling;
mod error;
mod file;
mod obstacle;
mod planning;
mod rect;
mod soil;
mod terrain;
mod world;

pub use ceiling::{
    Ceiling, Glare, MARS_LAB_CEILING_HEIGHT, MARS_LAB_GRID, MARS_LAB_MARKERS, MAX_MARKERS,
};
pub use error::WorldError;
pub use obstacle::{Obstacle, ObstacleShape};
pub use planning::{MAX_SAMPLES, MAX_TIME_LIMIT_S, PlanningPose, PlanningSetup};
pub use rect::Rect;
pub use soil::{SOIL_PRESETS, Soil, SoilMap, SoilParameters};
pub use terrain::{Crater, HeightGrid, Mound, Ramp, Terrain, TerrainPatch};
pub use world::{PlacedShape, Region, ShapeRole, Walls, World};

/// Re-exported so that users of the shapes need no separate dependency.
pub use parry3d_f64 as parry;
