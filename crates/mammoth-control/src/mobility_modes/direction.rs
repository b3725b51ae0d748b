//! The direction of travel of the alternative mobility modes (sec. 4.4): the frame I' whose x
//! axis points along psi, the quadrant index zeta (eq. 4.26), the leg permutation V^zeta
//! (eq. 4.27) and the offset iota (eq. 4.30).

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

use mammoth_kinematics::LEG_COUNT;
use nalgebra::Vector3;

/// A direction of travel psi, with the body's yaw it is taken against.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TravelDirection {
    /// psi_I^I': the direction of travel in the inertial frame (rad).
    pub psi: f64,
    /// The body's yaw the leg angles are laid out against (rad): the thesis takes the body
    /// aligned with I, so the permutation and offset use psi - yaw.
    pub body_yaw: f64,
}

impl TravelDirection {
    /// Travel along `psi` (rad) with the body at yaw `body_yaw` (rad).
    pub fn new(psi: f64, body_yaw: f64) -> Self {
        Self { psi, body_yaw }
    }

    /// psi relative to the body, wrapped into [-pi, pi) (rad).
    pub fn relative(&self) -> f64 {
        crate::estimator::wrap(self.psi - self.body_yaw)
    }

    /// x_I' in the inertial frame: (cos psi, sin psi, 0); a row of R_I^I'.
    pub fn axis(&self) -> Vector3<f64> {
        Vector3::new(self.psi.cos(), self.psi.sin(), 0.0)
    }

    /// The quadrant index zeta = floor((psi + pi/4) / (pi/2)) (eq. 4.26 with its brackets), of
    /// the direction relative to the body: -2..=2.
    pub fn zeta(&self) -> i32 {
        ((self.relative() + FRAC_PI_4) / FRAC_PI_2).floor() as i32
    }

    /// The offset iota = mod(psi + pi/4, pi/2) - pi/4 (eq. 4.30), in [-pi/4, pi/4).
    pub fn iota(&self) -> f64 {
        (self.relative() + FRAC_PI_4).rem_euclid(FRAC_PI_2) - FRAC_PI_4
    }

    /// `u = V^zeta u'` (eq. 4.27). V moves each entry one leg on (u_1 = u'_4, u_2 = u'_1, ...),
    /// and V^4 = I, so a negative zeta is V^(zeta mod 4): eq. 4.29's case `V^-zeta` for
    /// zeta < 0 would give psi = -90 deg the legs of +90 deg.
    pub fn permute<T: Copy>(&self, base: [T; LEG_COUNT]) -> [T; LEG_COUNT] {
        let shift = self.zeta().rem_euclid(LEG_COUNT as i32) as usize;
        std::array::from_fn(|i| base[(i + LEG_COUNT - shift) % LEG_COUNT])
    }

    /// Hip angles from a base vector (rad): `V^zeta q' + iota` (eqs 4.29, 4.35).
    pub fn hips(&self, base: [f64; LEG_COUNT]) -> [f64; LEG_COUNT] {
        let iota = self.iota();
        self.permute(base).map(|q| q + iota)
    }

    /// The legs' roles, `e = V^zeta e'` with e' = (1, 2, 3, 4) as 0-based indices: leg i plays
    /// the part of leg `e[i]` in travel along the body's +x, as the hip vectors permute (leg 2
    /// takes leg 1's base angle when zeta = 1).
    pub fn roles(&self) -> [usize; LEG_COUNT] {
        self.permute([0, 1, 2, 3])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn deg(d: f64) -> f64 {
        d.to_radians()
    }

    #[test]
    fn each_quadrant_has_its_zeta_iota_and_permutation() {
        // (psi deg, zeta, iota deg, roles)
        let cases = [
            (0.0, 0, 0.0, [0, 1, 2, 3]),
            (30.0, 0, 30.0, [0, 1, 2, 3]),
            (60.0, 1, -30.0, [3, 0, 1, 2]),
            (90.0, 1, 0.0, [3, 0, 1, 2]),
            (180.0, 2, 0.0, [2, 3, 0, 1]),
            (-90.0, -1, 0.0, [1, 2, 3, 0]),
            (-150.0, -2, 30.0, [2, 3, 0, 1]),
            (-50.0, -1, 40.0, [1, 2, 3, 0]),
        ];
        for (psi, zeta, iota, roles) in cases {
            let d = TravelDirection::new(deg(psi), 0.0);
            assert_eq!(d.zeta(), zeta, "zeta at {psi}");
            assert!((d.iota() - deg(iota)).abs() < 1e-12, "iota at {psi}");
            assert_eq!(d.roles(), roles, "roles at {psi}");
        }
    }

    #[test]
    fn the_permutation_is_v_to_the_zeta() {
        let d = TravelDirection::new(deg(90.0), 0.0);
        // V (1 0 0 0)' = (0 1 0 0)': the first row of V is (0 0 0 1).
        assert_eq!(d.permute([1, 2, 3, 4]), [4, 1, 2, 3]);
        // psi relative to a yawed body.
        let d = TravelDirection::new(deg(100.0), deg(100.0));
        assert_eq!(d.zeta(), 0);
        assert!(d.iota().abs() < 1e-12);
    }
}
