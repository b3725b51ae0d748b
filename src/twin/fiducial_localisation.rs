//! The Mars Lab's localisation (sec. 3.2.4, 3.4, 7.1): an upward camera on the body's skirt sights
//! the surveyed ceiling fiducials ([`mammoth_world::Ceiling`]) and triangulates a 6-DOF pose,
//! "+-10 cm" in translation. What the thesis does not give is modelled as follows, each figure in
//! docs/parameters.md with its source:
//!
//! - the markers in view are those within [`HALF_FIELD_OF_VIEW`] of the camera's axis (the
//!   body's z axis), each detected with probability [`DETECTION`] times the ceiling's glare
//!   factor where it hangs;
//! - with fewer than [`MIN_MARKERS`] detected there is no fix (a dropout);
//! - a fix's horizontal error is a common term, the solution's tilt error times the distance to
//!   the ceiling, plus the mean of the detected markers' own errors (each `marker` m), so that it
//!   shrinks as 1/sqrt(n) with n markers and grows where fewer are seen; its yaw error is the
//!   markers' error over their spread; the fix reports both as its uncertainty;
//! - a fix is delivered [`LATENCY`] after the image it was solved from, stamped with the
//!   image's time.

use mammoth_control::messages::PoseSample;
use mammoth_kinematics::BodyPose;
use mammoth_world::Ceiling;
use nalgebra::Vector3;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// Half the camera's field of view (rad): 30 deg, assumed (the Blackfly's lens is not given).
pub const HALF_FIELD_OF_VIEW: f64 = 30.0 * std::f64::consts::PI / 180.0;
/// Probability that a marker in view is detected and identified (assumed).
pub const DETECTION: f64 = 0.95;
/// The fewest markers a fix is solved from: three points fix a 6-DOF pose (P3P).
pub const MIN_MARKERS: usize = 3;
/// Time from the image to the fix's arrival (s): exposure, the NUC's processing and the
/// network (assumed).
pub const LATENCY: f64 = 0.1;
/// The least spread of the markers a yaw is solved from (m), against a degenerate cluster.
const MIN_SPREAD: f64 = 0.1;

/// A fix's noise figures (standard deviations), scaled together by a sensor-noise fault.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FixNoise {
    /// One marker's horizontal position error in the solution (m): fitted so that a fix in the
    /// open lab is +-10 cm at 2 sigma (docs/localisation.md).
    pub marker: f64,
    /// The solution's tilt error (rad), which moves the fix by the ceiling distance times it:
    /// assumed 0.5 deg.
    pub tilt: f64,
}

impl Default for FixNoise {
    fn default() -> Self {
        Self {
            marker: 0.15,
            tilt: 0.5f64.to_radians(),
        }
    }
}

/// The markers of `ceiling` within the camera's field of view from `pose`, as (x, y).
pub fn markers_in_view<'a>(
    ceiling: &'a Ceiling,
    pose: &BodyPose,
) -> impl Iterator<Item = &'a [f64; 2]> + 'a {
    let axis = pose.rotation() * Vector3::z();
    let camera = pose.position;
    let cos_half = HALF_FIELD_OF_VIEW.cos();
    ceiling.markers.iter().filter(move |m| {
        let ray = Vector3::new(m[0] - camera.x, m[1] - camera.y, ceiling.height - camera.z);
        ray.z > 0.0 && ray.dot(&axis) >= cos_half * ray.norm()
    })
}

/// The reported standard deviations (position per axis in m, yaw in rad) of a fix solved from
/// `n` markers spread `spread` m (RMS about their centroid) at `distance` m from the camera.
pub fn fix_sigma(noise: &FixNoise, n: usize, spread: f64, distance: f64) -> (f64, f64) {
    let n = n.max(1) as f64;
    let position = ((noise.tilt * distance).powi(2) + noise.marker.powi(2) / n).sqrt();
    let yaw = noise.marker / (spread.max(MIN_SPREAD) * n.sqrt());
    (position, yaw)
}

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    rng.sample(StandardNormal)
}

/// The fix solved from an image taken at `pose` at time `stamp`, or `None` where fewer than
/// [`MIN_MARKERS`] markers are detected. `bias` is added to x and y (a mis-surveyed map).
pub fn fix(
    ceiling: &Ceiling,
    noise: &FixNoise,
    pose: &BodyPose,
    bias: [f64; 2],
    stamp: f64,
    rng: &mut ChaCha8Rng,
) -> Option<PoseSample> {
    let mut detected: Vec<[f64; 2]> = Vec::new();
    for m in markers_in_view(ceiling, pose) {
        let p = DETECTION * ceiling.detection_at(m[0], m[1]);
        if rng.random::<f64>() < p {
            detected.push(*m);
        }
    }
    let n = detected.len();
    if n < MIN_MARKERS {
        return None;
    }
    let centroid = detected
        .iter()
        .fold([0.0; 2], |c, m| [c[0] + m[0], c[1] + m[1]]);
    let centroid = centroid.map(|c| c / n as f64);
    let spread = (detected
        .iter()
        .map(|m| (m[0] - centroid[0]).powi(2) + (m[1] - centroid[1]).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt();
    let distance = ceiling.height - pose.position.z;
    let (position_sigma, yaw_sigma) = fix_sigma(noise, n, spread, distance);
    let markers = noise.marker / (n as f64).sqrt();
    let p = pose.position;
    let position = [p.x, p.y, p.z].map(|v| v + markers * normal(rng));
    // The tilt error moves x and y together with the roll and pitch it puts in the solution.
    let (tilt_x, tilt_y) = (noise.tilt * normal(rng), noise.tilt * normal(rng));
    Some(PoseSample {
        position: [
            position[0] + bias[0] + distance * tilt_y,
            position[1] + bias[1] - distance * tilt_x,
            position[2],
        ],
        attitude: [
            pose.roll + tilt_x,
            pose.pitch + tilt_y,
            pose.yaw + yaw_sigma * normal(rng),
        ],
        position_sigma,
        yaw_sigma,
        stamp,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use mammoth_world::Rect;
    use rand::SeedableRng;

    fn lab() -> Ceiling {
        Ceiling::mars_lab(&Rect {
            min: [0.0, 0.0],
            max: [17.8, 7.0],
        })
    }

    fn at(x: f64, y: f64) -> BodyPose {
        BodyPose::new(x, y, 0.7, 0.0, 0.0, 0.0)
    }

    #[test]
    fn a_dozen_markers_are_in_view_in_the_open_lab_and_the_fix_is_ten_centimetres() {
        let c = lab();
        let n = markers_in_view(&c, &at(8.9, 3.5)).count();
        assert!((10..=16).contains(&n), "{n} in view");
        // The fitted figure: +-10 cm at 2 sigma with the markers detected on average.
        let (sigma, yaw) = fix_sigma(
            &FixNoise::default(),
            (n as f64 * DETECTION) as usize,
            1.1,
            3.3,
        );
        assert!((0.045..0.056).contains(&sigma), "{sigma}");
        assert!(
            (0.5f64.to_radians()..3f64.to_radians()).contains(&yaw),
            "{yaw}"
        );
    }

    #[test]
    fn the_fix_scatters_as_it_reports_and_tilting_moves_the_view() {
        let c = lab();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let pose = at(8.9, 3.5);
        let fixes: Vec<PoseSample> = (0..2000)
            .filter_map(|k| {
                fix(
                    &c,
                    &FixNoise::default(),
                    &pose,
                    [0.0; 2],
                    k as f64,
                    &mut rng,
                )
            })
            .collect();
        assert!(fixes.len() > 1990, "{} fixes", fixes.len());
        let rms = (fixes
            .iter()
            .map(|f| (f.position[0] - 8.9).powi(2))
            .sum::<f64>()
            / fixes.len() as f64)
            .sqrt();
        let reported = fixes.iter().map(|f| f.position_sigma).sum::<f64>() / fixes.len() as f64;
        assert!(
            (rms / reported - 1.0).abs() < 0.1,
            "{rms} against {reported}"
        );
        // Pitched 20 deg nose-up the camera looks 1.2 m behind the body.
        let tilted = BodyPose::new(8.9, 3.5, 0.7, 0.0, -20f64.to_radians(), 0.0);
        let mean_x = |p: &BodyPose| {
            let v: Vec<_> = markers_in_view(&c, p).collect();
            v.iter().map(|m| m[0]).sum::<f64>() / v.len() as f64
        };
        assert!(mean_x(&tilted) - mean_x(&pose) < -0.8);
    }

    #[test]
    fn glare_thins_the_markers_until_fixes_drop_out_and_the_rest_are_worse() {
        let mut c = lab();
        c.glare.push(mammoth_world::Glare {
            name: "lamp".into(),
            center: [8.9, 3.5],
            radius: 2.5,
            detection: 0.25,
        });
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let fixes: Vec<PoseSample> = (0..1000)
            .filter_map(|k| {
                fix(
                    &c,
                    &FixNoise::default(),
                    &at(8.9, 3.5),
                    [0.0; 2],
                    k as f64,
                    &mut rng,
                )
            })
            .collect();
        // About three markers detected of the dozen in view: two images in five give no fix.
        assert!((520..650).contains(&fixes.len()), "{} fixes", fixes.len());
        let reported = fixes.iter().map(|f| f.position_sigma).sum::<f64>() / fixes.len() as f64;
        assert!(reported > 0.07, "{reported}");
    }

    #[test]
    fn no_fix_from_below_the_camera() {
        let mut c = lab();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut fixed = |c: &Ceiling| {
            fix(
                c,
                &FixNoise::default(),
                &at(8.9, 3.5),
                [0.0; 2],
                0.0,
                &mut rng,
            )
            .is_some()
        };
        assert!(fixed(&c));
        // Markers below the camera are not in view.
        c.height = 0.5;
        assert!(!fixed(&c));
    }
}
