//! Rigid frames and the Denavit-Hartenberg rows that relate them (eqs 4.2-4.7, 4.17).

use nalgebra::{Matrix3, Vector3, Vector6};

/// A coordinate frame: its origin and orientation relative to a parent (usually I).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// r: the origin of the frame in the parent frame (m).
    pub position: Vector3<f64>,
    /// R: rotation from this frame to the parent frame (its columns are this frame's axes).
    pub rotation: Matrix3<f64>,
}

impl Frame {
    /// The parent frame itself.
    pub fn identity() -> Self {
        Self {
            position: Vector3::zeros(),
            rotation: Matrix3::identity(),
        }
    }

    /// This frame's child, given the child relative to this frame: eqs (4.2) and (4.3),
    /// r_n^{k-1} = r_k^{k-1} + R_k^{k-1} r_n^k and R_n^{k-1} = R_k^{k-1} R_n^k.
    pub fn then(&self, child: &Frame) -> Frame {
        Frame {
            position: self.position + self.rotation * child.position,
            rotation: self.rotation * child.rotation,
        }
    }

    /// The x-axis of the frame, in the parent frame.
    pub fn x_axis(&self) -> Vector3<f64> {
        self.rotation.column(0).into_owned()
    }

    /// The y-axis of the frame, in the parent frame.
    pub fn y_axis(&self) -> Vector3<f64> {
        self.rotation.column(1).into_owned()
    }

    /// The z-axis of the frame, in the parent frame.
    pub fn z_axis(&self) -> Vector3<f64> {
        self.rotation.column(2).into_owned()
    }
}

/// One row of standard DH parameters (Table 4.1): frame k relative to frame k-1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DhRow {
    /// theta_dh: rotation about z_{k-1} (rad).
    pub theta: f64,
    /// d_dh: translation along z_{k-1} (m).
    pub d: f64,
    /// a_dh: translation along the rotated x-axis (m).
    pub a: f64,
    /// alpha_dh: rotation about the new x-axis (rad).
    pub alpha: f64,
}

impl DhRow {
    /// The frame this row describes, relative to its parent: position by eq. (4.6) and the
    /// standard DH rotation Rz(theta) Rx(alpha) of eq. (4.7) (without its misprinted transpose,
    /// see FACTS.md errata).
    pub fn frame(&self) -> Frame {
        self.frame_with(theta_sin_cos(self.theta))
    }

    /// [`DhRow::frame`] given sin and cos of theta, for a row whose theta is another row's
    /// negated (the parallelogram's -q_U): sine is odd and cosine even, to the bit.
    pub(crate) fn frame_with(&self, (st, ct): (f64, f64)) -> Frame {
        let (sa, ca) = exact_sin_cos(self.alpha);
        Frame {
            position: Vector3::new(self.a * ct, self.a * st, self.d),
            rotation: Matrix3::new(
                ct,
                -st * ca,
                st * sa, //
                st,
                ct * ca,
                -ct * sa, //
                0.0,
                sa,
                ca,
            ),
        }
    }

    /// d_k^{k-1} of eq. (4.17): the velocity (linear, angular) of frame k relative to frame k-1,
    /// expressed in k-1, per unit rate of theta.
    pub fn rate_vector(&self) -> Vector6<f64> {
        let (st, ct) = self.theta.sin_cos();
        Vector6::new(-self.a * st, self.a * ct, 0.0, 0.0, 0.0, 1.0)
    }
}

/// `theta.sin_cos()`, looked up for the angles that are most often exactly 0 or +-90 deg (a
/// DH row whose joint is at zero, a straight steering, a zero contact angle, a level body's roll
/// and pitch) instead of computed. The values are `sin_cos`'s own, to the bit (a test pins them),
/// so frames and rotations do not change.
pub(crate) fn theta_sin_cos(theta: f64) -> (f64, f64) {
    use std::f64::consts::FRAC_PI_2;
    /// `FRAC_PI_2.cos()`: pi/2 is not exact in binary, so its cosine is not 0.
    const COS_FRAC_PI_2: f64 = 6.123233995736766e-17;
    if theta.to_bits() == 0 {
        (0.0, 1.0)
    } else if theta == FRAC_PI_2 {
        (1.0, COS_FRAC_PI_2)
    } else if theta == -FRAC_PI_2 {
        (-1.0, COS_FRAC_PI_2)
    } else {
        theta.sin_cos()
    }
}

/// sin and cos, exact for the alphas of Table 4.1 (0 and +-90 deg), where `sin_cos` would leave
/// cos(pi/2) = 6e-17.
fn exact_sin_cos(a: f64) -> (f64, f64) {
    use std::f64::consts::FRAC_PI_2;
    if a == 0.0 {
        (0.0, 1.0)
    } else if a == FRAC_PI_2 {
        (1.0, 0.0)
    } else if a == -FRAC_PI_2 {
        (-1.0, 0.0)
    } else {
        a.sin_cos()
    }
}

/// `[u]x`: the skew-symmetric matrix of `u`, so that `skew(u) * v == u.cross(v)` (sec. 4.1).
pub fn skew(u: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -u.z, u.y, u.z, 0.0, -u.x, -u.y, u.x, 0.0)
}

/// The inverse of [`skew`]: the vector of the skew-symmetric part of `m`.
pub fn unskew(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (m[(2, 1)] - m[(1, 2)]),
        0.5 * (m[(0, 2)] - m[(2, 0)]),
        0.5 * (m[(1, 0)] - m[(0, 1)]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The looked-up thetas are sin_cos's values to the bit, and sin_cos of a negated angle is
    /// the negated sine and the same cosine (what `frame_with` relies on for -q_U).
    #[test]
    fn theta_sin_cos_is_sin_cos_to_the_bit() {
        use std::f64::consts::FRAC_PI_2;
        let bits = |(s, c): (f64, f64)| (s.to_bits(), c.to_bits());
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        let mut angles = vec![0.0, -0.0, FRAC_PI_2, -FRAC_PI_2, 1e-300, -1e-300];
        for _ in 0..100_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            angles.push((x as f64 / u64::MAX as f64) * 8.0 - 4.0);
        }
        for t in angles {
            assert_eq!(bits(theta_sin_cos(t)), bits(t.sin_cos()), "theta {t}");
            let (s, c) = t.sin_cos();
            assert_eq!(bits((-t).sin_cos()), bits((-s, c)), "theta {t}");
        }
    }

    #[test]
    fn dh_rotation_is_rz_then_rx() {
        let row = DhRow {
            theta: 0.3,
            d: 0.1,
            a: 0.2,
            alpha: -0.7,
        };
        let rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), 0.3);
        let rx = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), -0.7);
        let expected = (rz * rx).into_inner();
        assert!((row.frame().rotation - expected).norm() < 1e-15);
    }

    #[test]
    fn rate_vector_is_z_cross_the_row_translation() {
        // Eq. (4.17) is z x r_k^{k-1} (eq. 4.6), which the Jacobian reads off the frames.
        let row = DhRow {
            theta: 1.1,
            d: -0.3,
            a: 0.4,
            alpha: std::f64::consts::FRAC_PI_2,
        };
        let d = row.rate_vector();
        let expected = Vector3::z().cross(&row.frame().position);
        assert!((d.fixed_rows::<3>(0) - expected).norm() < 1e-15);
        assert_eq!(d.fixed_rows::<3>(3).into_owned(), Vector3::z());
    }

    #[test]
    fn quarter_turn_alphas_are_exact() {
        let row = DhRow {
            theta: 0.0,
            d: 0.0,
            a: 0.0,
            alpha: -std::f64::consts::FRAC_PI_2,
        };
        let r = row.frame().rotation;
        assert_eq!(
            r,
            Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0)
        );
    }

    #[test]
    fn skew_matches_cross_product_and_unskew_inverts_it() {
        let u = Vector3::new(0.3, -1.2, 2.0);
        let v = Vector3::new(-0.5, 0.25, 4.0);
        assert!((skew(&u) * v - u.cross(&v)).norm() < 1e-15);
        assert!((unskew(&skew(&u)) - u).norm() < 1e-15);
    }
}
