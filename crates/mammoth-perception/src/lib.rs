//! The MAMMOTH rover's terrain perception (sec. 4.5.2), on board: it knows nothing of physics
//! engines or viewers.
//!
//! - [`DepthCamera`]: the ASUS Xtion Pro Live's optics, range, rate and depth noise; the twin
//!   casts its rays, and the controller uses the same model to know what it is looking at.
//! - [`MastMount`]: where the camera sits on the body (the mast, 42 deg down, sec. 3.2.4).
//! - [`DepthCloud`]: one frame of points in the optical frame, as it crosses the link.
//! - [`TerrainMap`]: a voxel-down-sampled map indexed by a k-d tree, with the distance-weighted
//!   k-nearest-neighbour height query of sec. 4.5.2 and the height a wheel rests at; [`Mapper`] places clouds in it by a local
//!   track of odometry and IMU, optionally refined by frame-to-frame point-to-point ICP
//!   ([`icp`], eq. 4.46).
//!
//! ```
//! use mammoth_perception::{DepthCloud, Mapper, MapperConfig};
//! use mammoth_kinematics::BodyPose;
//! use nalgebra::Vector2;
//!
//! let mut mapper = Mapper::new(MapperConfig::default());
//! // A flat patch 1.6 m along the optical axis of a camera looking straight down.
//! let points = (0..400)
//!     .map(|i| [0.01 * (i % 20) as f32 - 0.1, 0.01 * (i / 20) as f32 - 0.1, 1.6])
//!     .collect();
//! let cloud = DepthCloud { frame_id: 1, stamp: 0.0, points };
//! let looking_down = BodyPose::new(0.0, 0.0, 1.0, 0.0, -48f64.to_radians(), 0.0);
//! let attitude = [looking_down.roll, looking_down.pitch, looking_down.yaw];
//! mapper.advance(0.0, nalgebra::Vector3::zeros(), attitude, &looking_down);
//! mapper.update(&cloud);
//! assert!(mapper.map().len() > 50);
//! let _ = mapper.map().height_at(Vector2::new(0.0, 0.0));
//! ```

pub mod camera;
pub mod cloud;
pub mod icp;
pub mod map;
pub mod mapper;
pub mod mount;

pub use camera::{DepthCamera, Resolution, StructuredLight};
pub use cloud::DepthCloud;
pub use icp::{IcpConfig, Registration, register};
pub use map::{Height, MapConfig, TerrainMap, WHEEL_SAMPLES};
pub use mapper::{Mapper, MapperConfig};
pub use mount::{MastMount, body_isometry};
