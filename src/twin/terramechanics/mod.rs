//! The wheels' ground: deformable soil ([`wheel_soil`], with the ruts of [`rut_grid`]) or rigid
//! ground ([`rigid_ground`]), as the world's [`mammoth_world::SoilMap`] says at each wheel.

pub mod contact_filter;
pub mod rigid_ground;
pub mod rut_grid;
pub mod wheel_rig;
pub mod wheel_soil;

pub use contact_filter::SoilContactFilter;
pub use rut_grid::RutGrid;
pub use wheel_soil::{GroundPlane, Tyre, WheelMotion, WheelSoil, WheelSoilForce};
