//! One depth frame as it crosses the hardware boundary.

use nalgebra::Point3;

/// The points of one depth frame in the camera's optical frame (m), with the frame's number and
/// the time it was sampled (s). Pixels with no return are left out.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DepthCloud {
    /// The sensor's frame counter.
    pub frame_id: u32,
    /// Sample time (s).
    pub stamp: f64,
    /// The points, in the optical frame (m).
    pub points: Vec<[f32; 3]>,
}

impl DepthCloud {
    /// Its points in double precision (optical frame, m).
    pub fn points_m(&self) -> impl Iterator<Item = Point3<f64>> + '_ {
        self.points
            .iter()
            .map(|p| Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])))
    }
}
