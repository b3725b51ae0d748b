//! Frame-to-frame registration by point-to-point ICP (eq. 4.46): the rigid transform that takes
//! the previous cloud's points u_j onto their nearest neighbours z_j in the current cloud,
//! minimising sum_j w_j |T u_j - z_j|^2, solved in closed form each iteration (the SVD solution
//! of Arun, Huang and Blostein 1987). Correspondences come from a k-d tree (kiddo) of the current
//! cloud; pairs farther apart than a gate are left out. Written here rather than taken from a
//! crate: no maintained Rust ICP crate builds on nalgebra 0.35 without a point-cloud framework.

use std::num::NonZero;

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// ICP's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IcpConfig {
    /// Points of the previous cloud used (evenly picked) per registration.
    pub points: usize,
    /// Iterations at most.
    pub iterations: usize,
    /// Pairs farther apart than this are not correspondences (m).
    pub gate: f64,
    /// Stop when an iteration moves the estimate less than this (m, and rad).
    pub tolerance: f64,
}

impl Default for IcpConfig {
    fn default() -> Self {
        Self {
            points: 400,
            iterations: 15,
            gate: 0.05,
            tolerance: 1e-5,
        }
    }
}

/// What a registration found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Registration {
    /// T taking previous-frame points into the current frame.
    pub transform: Isometry3<f64>,
    /// Correspondences in the last iteration.
    pub pairs: usize,
    /// Root mean square distance of those pairs (m).
    pub rms: f64,
    /// Iterations run.
    pub iterations: usize,
}

/// Register `previous` onto `current` starting from `initial` (T taking previous-frame points
/// into the current frame). `None` when fewer than 10 pairs fall within the gate.
pub fn register(
    previous: &[Vector3<f64>],
    current: &[Vector3<f64>],
    initial: Isometry3<f64>,
    config: &IcpConfig,
) -> Option<Registration> {
    if previous.is_empty() || current.len() < 10 {
        return None;
    }
    let entries: Vec<[f64; 3]> = current.iter().map(|p| [p.x, p.y, p.z]).collect();
    let tree: ImmutableKdTree<f64, 3> = ImmutableKdTree::new_from_slice(&entries).ok()?;
    let stride = previous.len().div_ceil(config.points.max(1));
    let sources: Vec<Point3<f64>> = previous
        .iter()
        .step_by(stride)
        .map(|v| Point3::from(*v))
        .collect();
    let gate2 = config.gate * config.gate;
    let one = NonZero::new(1).expect("one");
    let mut t = initial;
    let mut last = None;
    for iteration in 1..=config.iterations.max(1) {
        let mut pairs: Vec<(Vector3<f64>, Vector3<f64>)> = Vec::with_capacity(sources.len());
        for s in &sources {
            let p = t * s;
            let hit = tree
                .query(&[p.x, p.y, p.z])
                .nearest_n::<SquaredEuclidean<f64>>(one)
                .execute();
            if let Some(h) = hit.first()
                && h.distance <= gate2
            {
                pairs.push((p.coords, current[h.item as usize]));
            }
        }
        if pairs.len() < 10 {
            return None;
        }
        let n = pairs.len() as f64;
        let cp = pairs.iter().map(|(p, _)| p).sum::<Vector3<f64>>() / n;
        let cz = pairs.iter().map(|(_, z)| z).sum::<Vector3<f64>>() / n;
        let mut h = Matrix3::zeros();
        for (p, z) in &pairs {
            h += (p - cp) * (z - cz).transpose();
        }
        let svd = h.svd(true, true);
        let (u, v_t) = (svd.u?, svd.v_t?);
        let mut d = Matrix3::identity();
        if (v_t.transpose() * u.transpose()).determinant() < 0.0 {
            d[(2, 2)] = -1.0;
        }
        let r = v_t.transpose() * d * u.transpose();
        let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
        let translation = cz - rotation * cp;
        let step = Isometry3::from_parts(Translation3::from(translation), rotation);
        t = step * t;
        let rms = (pairs
            .iter()
            .map(|(p, z)| (step * Point3::from(*p) - Point3::from(*z)).norm_squared())
            .sum::<f64>()
            / n)
            .sqrt();
        last = Some(Registration {
            transform: t,
            pairs: pairs.len(),
            rms,
            iterations: iteration,
        });
        if translation.norm() < config.tolerance && rotation.angle() < config.tolerance {
            break;
        }
    }
    last
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A bumpy patch of ground (features in every direction, so the fit is well posed).
    fn ground() -> Vec<Vector3<f64>> {
        let mut out = Vec::new();
        for i in 0..60 {
            for j in 0..60 {
                let (x, y) = (0.03 * f64::from(i), 0.03 * f64::from(j));
                let z = 0.08 * (4.0 * x).sin() * (3.0 * y).cos() + 0.03 * (9.0 * x + 2.0 * y).sin();
                out.push(Vector3::new(x, y, z));
            }
        }
        out
    }

    /// `points` moved by `truth`, registered from the identity with `config`.
    fn registered(
        points: &[Vector3<f64>],
        truth: &Isometry3<f64>,
        config: &IcpConfig,
    ) -> Registration {
        let current: Vec<Vector3<f64>> = points
            .iter()
            .map(|p| (truth * Point3::from(*p)).coords)
            .collect();
        register(points, &current, Isometry3::identity(), config).expect("registers")
    }

    #[test]
    fn a_small_motion_is_recovered() {
        let truth = Isometry3::new(
            Vector3::new(0.02, -0.01, 0.005),
            Vector3::new(0.0, 0.01, 0.02),
        );
        let config = IcpConfig {
            iterations: 50,
            ..IcpConfig::default()
        };
        let r = registered(&ground(), &truth, &config);
        let err = truth.inverse() * r.transform;
        assert!(err.translation.vector.norm() < 2e-3, "{err:?}");
        assert!(err.rotation.angle() < 2e-3);
    }

    #[test]
    fn on_flat_ground_it_finds_the_height_and_not_the_motion_along_it() {
        // The Mars Lab's sand seen by depth alone: a plane with millimetres of relief. Point to
        // point ICP pins z (and roll and pitch); along the plane its nearest neighbours are as
        // near wherever it stops, so of a 2 cm move along x it recovers a fraction: what the
        // rover's RGB-D odometry took from the colour image's FAST features (sec. 4.5.2), the
        // twin's depth-only clouds do not have (issue 40's measured track drift).
        let previous: Vec<Vector3<f64>> = (0..3600)
            .map(|k| {
                let (x, y) = (0.03 * f64::from(k % 60), 0.03 * f64::from(k / 60));
                Vector3::new(x, y, 0.002 * (40.0 * x).sin() * (35.0 * y).cos())
            })
            .collect();
        let truth = Isometry3::translation(0.02, 0.0, 0.01);
        let r = registered(&previous, &truth, &IcpConfig::default());
        let t = r.transform.translation.vector;
        assert!((t.z - 0.01).abs() < 1e-3, "height {t:?}");
        assert!(t.x < 0.01, "along the plane {t:?}");
    }
}
