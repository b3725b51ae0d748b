//! The RGB-D camera of sec. 3.2.4, an ASUS Xtion Pro Live, as a pinhole depth sensor with its
//! published specification (ASUS product sheet: depth 640 x 480 at 30 fps, field of view 58 deg
//! horizontal x 45 deg vertical, 0.8-3.5 m) and the axial noise model of Nguyen, Izadi and
//! Lovell (2012), "Modeling Kinect sensor noise for improved 3D reconstruction and tracking"
//! (3DIMPVT, eq. 4), measured on the PrimeSense PS1080 structured-light design the Xtion shares.
//!
//! The structured-light sensor's other effects, which the twin applies where the noise model
//! is on ([`DepthCamera::noise_scale`] above 0):
//! - Depth quantisation: depth is triangulated from a disparity measured in steps of 1/8
//!   pixel against the projector's 7.5 cm baseline (Khoshelham and Elberink (2012), "Accuracy
//!   and resolution of Kinect depth data for indoor mapping applications", Sensors 12, sec. 2-3,
//!   the PS1080 design the Xtion shares), so depths come in steps of z^2 / (8 f b): 3 mm at 1 m,
//!   26 mm at 3 m ([`DepthCamera::quantise`]).
//! - Lateral noise: a point's image position scatters by Nguyen et al.'s (2012) eq. 3,
//!   sigma_L = 0.8 + 0.035 theta / (pi/2 - theta) pixels of the VGA image
//!   ([`DepthCamera::lateral_sigma`]).
//! - Missing returns at depth edges: the projector and the camera see a foreground edge from
//!   7.5 cm apart, so a band of pixels along every depth discontinuity has no pattern and no
//!   depth (Khoshelham and Elberink (2012) sec. 4; Mallick, Das and Majumdar (2014), "Characterizations
//!   of noise in Kinect depth images: a review", IEEE Sensors J. 14, sec. III-A). The band is
//!   taken as 2 VGA pixels (assumed), so a coarser twin pixel beside an edge returns nothing
//!   with the band's share of its width ([`DepthCamera::edge_dropout`]).
//! - Missing returns at grazing incidence: [`DepthCamera::max_incidence`].
//!
//! Missing returns on dark surfaces (the pattern's infrared absorbed) are not modelled: the
//! twin's worlds carry no surface reflectance.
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
    /// Scale of the noise model (1 = as published, 0 = exact depths, and none of the
    /// structured-light effects).
    pub noise_scale: f64,
    /// The projector-to-camera baseline the depth is triangulated over (m).
    pub baseline: f64,
    /// The disparity's step (pixels of the VGA image).
    pub disparity_step: f64,
    /// The band along a depth edge with no return (pixels of the VGA image).
    pub edge_band: f64,
    /// A depth change between neighbouring pixels above this share of the nearer depth is an
    /// edge.
    pub edge_jump: f64,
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
        baseline: 0.075,
        disparity_step: 0.125,
        edge_band: 2.0,
        // Assumed: a 5 % jump is 5 cm at 1 m, well above the 3-26 mm depth steps.
        edge_jump: 0.05,
    };

    /// The focal length (pixels) of the full VGA image, which the disparity, the lateral noise and
    /// the edge band are measured in.
    pub fn vga_focal_length(&self) -> f64 {
        0.5 * f64::from(Resolution::VGA.width) / (0.5 * self.fov_horizontal).tan()
    }

    /// Depth `z` (m) as the sensor reports it: triangulated from the disparity f b / z rounded to
    /// its step (Khoshelham and Elberink 2012, eq. 5 and sec. 3).
    pub fn quantise(&self, z: f64) -> f64 {
        self.optics().quantise(z)
    }

    /// The standard deviation of a point's position across the image (m) at depth `z` (m) and
    /// incidence `theta` (rad): Nguyen et al. (2012), eq. 3, in VGA pixels at that depth, times
    /// [`DepthCamera::noise_scale`].
    pub fn lateral_sigma(&self, z: f64, theta: f64) -> f64 {
        self.optics().lateral_sigma(z, theta)
    }

    /// The quantisation and the lateral noise with the VGA focal length worked out once (a
    /// frame's thousands of points each need both).
    pub fn optics(&self) -> StructuredLight {
        let focal = self.vga_focal_length();
        StructuredLight {
            focal,
            focal_baseline: focal * self.baseline,
            disparity_step: self.disparity_step,
            noise_scale: self.noise_scale,
        }
    }

    /// The chance that a pixel of this camera beside a depth edge returns nothing: the edge
    /// band's share of the pixel's width in VGA pixels (1 at VGA and finer bands).
    pub fn edge_dropout(&self) -> f64 {
        let vga_per_pixel = f64::from(Resolution::VGA.width) / f64::from(self.resolution.width);
        (self.edge_band / vga_per_pixel.max(1.0)).clamp(0.0, 1.0)
    }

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

/// [`DepthCamera::quantise`] and [`DepthCamera::lateral_sigma`] for one camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StructuredLight {
    focal: f64,
    focal_baseline: f64,
    disparity_step: f64,
    noise_scale: f64,
}

impl StructuredLight {
    /// See [`DepthCamera::quantise`].
    pub fn quantise(&self, z: f64) -> f64 {
        let fb = self.focal_baseline;
        if self.disparity_step <= 0.0 || z <= 0.0 || fb <= 0.0 {
            return z;
        }
        let d = (fb / z / self.disparity_step).round().max(1.0) * self.disparity_step;
        fb / d
    }

    /// See [`DepthCamera::lateral_sigma`].
    pub fn lateral_sigma(&self, z: f64, theta: f64) -> f64 {
        let t = theta.clamp(0.0, 1.5);
        let pixels = 0.8 + 0.035 * t / (std::f64::consts::FRAC_PI_2 - t);
        self.noise_scale * pixels * z / self.focal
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

    #[test]
    fn depth_comes_in_disparity_steps_that_grow_with_the_square_of_depth() {
        let c = DepthCamera::default();
        // f = 320 / tan(29 deg) = 577.3 px; f b = 43.3 px m; a step of 1/8 px is z^2 / 346 m.
        for z in [1.0, 2.0, 3.0] {
            let step = c.quantise(z + 0.5 * z * z / 346.4) - c.quantise(z - 0.5 * z * z / 346.4);
            assert!(
                (step.abs() - z * z / 346.4).abs() < 0.1 * z * z / 346.4,
                "{z}: {step}"
            );
            assert!((c.quantise(z) - z).abs() <= 0.5 * z * z / 346.4 + 1e-12);
        }
        // Lateral: 0.8 px at normal incidence, 1.4 mm at 1 m; more at grazing angles.
        assert!((c.lateral_sigma(1.0, 0.0) - 0.8 / 577.35).abs() < 1e-5);
        assert!(c.lateral_sigma(1.0, 1.4) > 1.3 * c.lateral_sigma(1.0, 0.0));
        // The 2-pixel edge band covers a quarter of an 80-wide image's pixels (8 VGA each).
        assert!((c.edge_dropout() - 0.25).abs() < 1e-12);
    }
}
