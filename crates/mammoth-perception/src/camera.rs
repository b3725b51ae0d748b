//! The RGB-D camera of sec. 3.2.4, an ASUS Xtion Pro Live, as a pinhole depth sensor with its
//! published specification (ASUS product sheet: depth 640 x 480 at 30 fps, field of view 58 deg
//! horizontal x 45 deg vertical, 0.8-3.5 m) and the axial noise model of Nguyen, Izadi and
//! Lovell (2012), "Modeling Kinect sensor noise for improved 3D reconstruction and tracking"
//! (3DIMPVT, eq. 4), measured on the PrimeSense PS1080 structured-light design the Xtion shares.
//!
//! Points are in the camera's optical frame (REP 103 `_optical`): z forward along the optical
//! axis, x right, y down. Depth is the z coordinate, as the sensor reports it.

use nalgebra::Vector3;

/// Pixels across and down.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Resolution {
    /// Columns.
    pub width: u16,
    /// Rows.
    pub height: u16,
}

impl Resolution {
    /// The sensor's full depth resolution.
    pub const VGA: Resolution = Resolution {
        width: 640,
        height: 480,
    };
    /// The twin's default: a quarter of VGA in each direction, 4,800 rays a frame, which keeps
    /// the camera's cost within a quarter of the twin's (BENCHMARKS.md) and still gives the
    /// map points 1-4 cm apart on the ground a frame.
    pub const DEFAULT: Resolution = Resolution {
        width: 80,
        height: 60,
    };

    /// Pixels in a frame.
    pub fn pixels(&self) -> usize {
        usize::from(self.width) * usize::from(self.height)
    }
}

/// The depth camera's optics, range, rate and noise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthCamera {
    /// Horizontal field of view (rad).
    pub fov_horizontal: f64,
    /// Vertical field of view (rad).
    pub fov_vertical: f64,
    /// Nearest depth returned (m).
    pub min_depth: f64,
    /// Farthest depth returned (m).
    pub max_depth: f64,
    /// Frame period (s).
    pub period: f64,
    /// Pixels.
    pub resolution: Resolution,
    /// Incidence angle between a ray and the surface normal beyond which no depth is returned
    /// (rad): structured light's pattern smears out at grazing angles. Nguyen et al. measured to
    /// about 70-80 deg; 80 deg is taken.
    pub max_incidence: f64,
    /// Scale of the noise model (1 = as published, 0 = exact depths).
    pub noise_scale: f64,
}

impl Default for DepthCamera {
    fn default() -> Self {
        Self::XTION_PRO_LIVE
    }
}

impl DepthCamera {
    /// The ASUS Xtion Pro Live at the twin's default resolution.
    pub const XTION_PRO_LIVE: DepthCamera = DepthCamera {
        fov_horizontal: 58.0 * std::f64::consts::PI / 180.0,
        fov_vertical: 45.0 * std::f64::consts::PI / 180.0,
        min_depth: 0.8,
        max_depth: 3.5,
        period: 1.0 / 30.0,
        resolution: Resolution::DEFAULT,
        max_incidence: 80.0 * std::f64::consts::PI / 180.0,
        noise_scale: 1.0,
    };

    /// Focal lengths (fx, fy) in pixels of the pinhole that spans the field of view.
    pub fn focal_lengths(&self) -> (f64, f64) {
        let r = self.resolution;
        (
            0.5 * f64::from(r.width) / (0.5 * self.fov_horizontal).tan(),
            0.5 * f64::from(r.height) / (0.5 * self.fov_vertical).tan(),
        )
    }

    /// The ray through the centre of each pixel, row by row, in the optical frame, scaled so
    /// that its z is 1 (a depth d is then the point d * ray).
    pub fn pixel_rays(&self) -> Vec<Vector3<f64>> {
        let (fx, fy) = self.focal_lengths();
        let r = self.resolution;
        let (cx, cy) = (0.5 * f64::from(r.width), 0.5 * f64::from(r.height));
        let mut rays = Vec::with_capacity(r.pixels());
        for v in 0..r.height {
            for u in 0..r.width {
                let x = (f64::from(u) + 0.5 - cx) / fx;
                let y = (f64::from(v) + 0.5 - cy) / fy;
                rays.push(Vector3::new(x, y, 1.0));
            }
        }
        rays
    }

    /// Whether a point in the optical frame lies inside the field of view.
    pub fn sees(&self, p: &Vector3<f64>) -> bool {
        p.z > 0.0
            && (p.x / p.z).abs() <= (0.5 * self.fov_horizontal).tan()
            && (p.y / p.z).abs() <= (0.5 * self.fov_vertical).tan()
    }

    /// The standard deviation of a depth reading (m) at depth `z` (m) on a surface seen at
    /// incidence `theta` (rad): Nguyen et al. (2012), eq. 4,
    /// sigma_z = 0.0012 + 0.0019 (z - 0.4)^2 + (0.0001 / sqrt(z)) theta^2 / (pi/2 - theta)^2,
    /// times [`DepthCamera::noise_scale`].
    pub fn depth_sigma(&self, z: f64, theta: f64) -> f64 {
        let grazing = theta.clamp(0.0, 1.5) / (std::f64::consts::FRAC_PI_2 - theta.clamp(0.0, 1.5));
        self.noise_scale
            * (0.0012 + 0.0019 * (z - 0.4).powi(2) + 0.0001 / z.max(1e-3).sqrt() * grazing.powi(2))
    }

    /// Whether a return at depth `z` (m) and incidence `theta` (rad) is reported at all.
    pub fn returns(&self, z: f64, theta: f64) -> bool {
        (self.min_depth..=self.max_depth).contains(&z) && theta <= self.max_incidence
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_corner_rays_span_the_field_of_view() {
        let c = DepthCamera {
            resolution: Resolution {
                width: 640,
                height: 480,
            },
            ..DepthCamera::default()
        };
        let rays = c.pixel_rays();
        assert_eq!(rays.len(), 640 * 480);
        // The outer edge of the first pixel is at half the field of view.
        let (fx, _) = c.focal_lengths();
        let edge = rays[0].x - 0.5 / fx;
        assert!((edge.atan() + 29f64.to_radians()).abs() < 1e-9);
        assert!(rays.iter().all(|r| c.sees(r)));
    }

    #[test]
    fn noise_grows_with_the_square_of_depth() {
        let c = DepthCamera::default();
        // Nguyen et al.'s figures: about 1.5 mm at 0.8 m, 2.8 mm at 1.3 m... 13 mm at 2.9 m.
        assert!((c.depth_sigma(0.8, 0.0) - 0.001504).abs() < 1e-6);
        assert!((c.depth_sigma(3.0, 0.0) - (0.0012 + 0.0019 * 2.6 * 2.6)).abs() < 1e-12);
        assert!(c.depth_sigma(2.0, 1.2) > c.depth_sigma(2.0, 0.3));
        assert!(!c.returns(0.7, 0.0) && !c.returns(3.6, 0.0) && c.returns(2.0, 0.5));
        assert!(!c.returns(2.0, 81f64.to_radians()));
    }
}
