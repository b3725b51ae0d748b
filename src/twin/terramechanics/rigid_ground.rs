//! How a wheel grips rigid ground (the `rigid` soil, obstacles and walls): the shear of the
//! contact, in place of the solver's rigid Coulomb friction.
//!
//! Rigid friction holds a wheel exactly where it stands until the tangential force reaches
//! mu N, so four wheels on the ground close a stiff loop through the legs, and any mismatch
//! between the servos' goals (a hip goal a quantum off, a settling rover) is fought by the
//! servos' integrators up to the friction limit: the twin standing on friction 0.8 spent 189 W,
//! most of it in the hips, and 75 W on friction 0.3, which no real rover on sand does. Soil
//! shears instead: the shear stress grows with the shear displacement j as
//! tau = tau_max (1 - exp(-j / K)) (Janosi and Hanamoto, 1961; J. Y. Wong, *Theory of Ground
//! Vehicles*, 4th ed., 2008, sec. 2.4), K being the soil's shear deformation modulus. Here each
//! wheel carries its contact's shear displacement as state:
//!
//! - j grows with the slip velocity of the wheel's material point at the contact (zero while the
//!   wheel rolls without slipping),
//! - relaxes as the wheel rolls, over the contact patch length L, as new soil enters the patch
//!   (the first-order lag of a tyre's relaxation length),
//! - stops growing beyond 4 K, where the soil slides at 98 % of mu N,
//! - and pushes back with mu N (1 - exp(-|j| / K)) against it, plus a damping on the slip
//!   velocity, the whole capped at mu N.
//!
//! A wheel rolling through sand also compacts it: the soil's reaction leans back against the
//! motion by c_rr N (Wong 2008, sec. 2.7). It acts through the axle, so the grip at the contact
//! must balance it and the drive pays c_rr N r in torque.
//!
//! The normal force is the solver's (the previous step's normal impulse over the step).

use nalgebra::Vector3;

/// The soil's shear deformation modulus K (m): 1-2.5 cm for sands (Wong 2008, Table 2.4's sand
/// and sandy loam); the Mars Lab's thin sand over a hard base is taken at the low end.
pub const SHEAR_MODULUS: f64 = 0.01;

/// The contact patch length L (m) over which the shear relaxes as the wheel rolls: the chord of
/// a 0.1 m wheel sunk 1 cm, 2 sqrt(2 r z - z^2).
pub const PATCH_LENGTH: f64 = 0.087;

/// The rolling resistance coefficient c_rr of a rigid wheel on sand: 0.1-0.3 for wheels on sand
/// (Wong 2008, Table 1.1's "sand" row for tyres), the low end for the lab's thin layer over a
/// hard base.
pub const ROLLING_RESISTANCE: f64 = 0.1;

/// Below this speed over the ground (m/s) the rolling resistance fades out smoothly (tanh), so a
/// wheel at rest is not pushed either way.
const ROLLING_SPEED: f64 = 0.005;

/// Damping of the slip velocity, as a fraction of critical for the quarter of the rover's mass a
/// wheel carries on the initial shear stiffness mu N / K.
pub const DAMPING_RATIO: f64 = 0.7;

/// The share of the rover's weight behind one wheel (kg).
const MASS_PER_WHEEL: f64 = 75.0 / 4.0;

/// One wheel's shear state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WheelShear {
    /// The shear displacement j in the ground's tangent plane (m).
    pub displacement: Vector3<f64>,
}

/// One wheel's contact with the ground in a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoilContact {
    /// The ground's normal, into the wheel (unit).
    pub normal: Vector3<f64>,
    /// The normal force (N).
    pub load: f64,
    /// The soil's friction coefficient mu.
    pub friction: f64,
    /// The velocity of the wheel's material point at the contact (m/s).
    pub slip: Vector3<f64>,
    /// The velocity at which the wheel rolls over the ground (m/s): the wheel centre's velocity
    /// along its rolling direction (the tangent plane's line across the axle); sliding sideways
    /// is the shear's business.
    pub rolling: Vector3<f64>,
}

/// The soil's forces on a wheel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SoilForce {
    /// The shear grip, at the contact point (N).
    pub grip: Vector3<f64>,
    /// The rolling resistance, through the axle (N).
    pub resistance: Vector3<f64>,
}

impl WheelShear {
    /// The soil's forces on the wheel (N) at `contact` over a step of `dt` (s), the state
    /// advanced; with no contact the soil lets go.
    pub fn force(&mut self, contact: Option<&SoilContact>, dt: f64) -> SoilForce {
        let Some(c) = contact.filter(|c| c.load > 0.0 && c.friction > 0.0) else {
            self.displacement = Vector3::zeros();
            return SoilForce::default();
        };
        let n = c.normal;
        let tangential = |v: Vector3<f64>| v - n * n.dot(&v);
        let slip = tangential(c.slip);
        let mut j = tangential(self.displacement) + slip * dt;
        // The patch renews as the wheel rolls (implicit, so any speed is stable).
        let rolling = tangential(c.rolling);
        let speed = rolling.norm();
        j /= 1.0 + speed * dt / PATCH_LENGTH;
        let j_max = 4.0 * SHEAR_MODULUS;
        let size = j.norm();
        if size > j_max {
            j *= j_max / size;
        }
        self.displacement = j;
        let limit = c.friction * c.load;
        let size = j.norm();
        let shear = if size > 0.0 {
            -j * (limit * (1.0 - (-size / SHEAR_MODULUS).exp()) / size)
        } else {
            Vector3::zeros()
        };
        let stiffness = limit / SHEAR_MODULUS;
        let damping = 2.0 * DAMPING_RATIO * (stiffness * MASS_PER_WHEEL).sqrt();
        let f = shear - slip * damping;
        let size = f.norm();
        let grip = if size > limit { f * (limit / size) } else { f };
        let resistance = if speed > 0.0 {
            -rolling * (ROLLING_RESISTANCE * c.load * (speed / ROLLING_SPEED).tanh() / speed)
        } else {
            Vector3::zeros()
        };
        SoilForce { grip, resistance }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn contact(slip: Vector3<f64>, rolling: f64) -> SoilContact {
        let rolling = Vector3::new(rolling, 0.0, 0.0);
        SoilContact {
            normal: Vector3::z(),
            load: 200.0,
            friction: 0.8,
            slip,
            rolling,
        }
    }

    #[test]
    fn the_shear_stress_follows_janosi_and_saturates_at_mu_n() {
        let mut w = WheelShear::default();
        // Creep 1 cm at 1 mm/s: the spring part is mu N (1 - e^-1) = 101 N, damping adds a little.
        let c = contact(Vector3::new(0.001, 0.0, 0.0), 0.0);
        let mut f = Vector3::zeros();
        for _ in 0..5000 {
            f = w.force(Some(&c), 0.002).grip;
        }
        assert!((w.displacement.x - 0.01).abs() < 1e-9);
        let damping = 2.0 * DAMPING_RATIO * (160.0 / SHEAR_MODULUS * MASS_PER_WHEEL).sqrt();
        let expected = 160.0 * (1.0 - (-1.0f64).exp()) + 0.001 * damping;
        assert!((-f.x - expected).abs() < 1e-6, "{f}");
        assert_eq!(f.z, 0.0);
        // Sliding on: j stops at 4 K and the force at mu N.
        let c = contact(Vector3::new(0.05, 0.0, 0.0), 0.0);
        for _ in 0..1000 {
            f = w.force(Some(&c), 0.002).grip;
        }
        assert!((w.displacement.norm() - 4.0 * SHEAR_MODULUS).abs() < 1e-12);
        assert!((f.norm() - 160.0).abs() < 1e-9);
        // Lifted: the soil lets go.
        assert_eq!(w.force(None, 0.002), SoilForce::default());
        assert_eq!(w.displacement, Vector3::zeros());
    }

    #[test]
    fn rolling_relaxes_the_shear_over_the_patch_length() {
        let mut w = WheelShear {
            displacement: Vector3::new(0.01, 0.0, 0.0),
        };
        // Rolling 1 patch length without slip takes j down by about e, and the soil resists
        // the rolling with c_rr N.
        let c = contact(Vector3::zeros(), 0.1);
        let steps = (PATCH_LENGTH / 0.1 / 0.002).round() as usize;
        let mut f = SoilForce::default();
        for _ in 0..steps {
            f = w.force(Some(&c), 0.002);
        }
        let left = w.displacement.x / 0.01;
        assert!((left - (-1.0f64).exp()).abs() < 0.01, "{left}");
        let shear = -160.0 * (1.0 - (-w.displacement.x / SHEAR_MODULUS).exp());
        assert!((f.grip.x - shear).abs() < 1e-9, "{f:?}");
        let resistance = -ROLLING_RESISTANCE * 200.0 * (0.1 / ROLLING_SPEED).tanh();
        assert!((f.resistance.x - resistance).abs() < 1e-9, "{f:?}");
        // Standing, it holds.
        let c = contact(Vector3::zeros(), 0.0);
        let before = w.displacement;
        w.force(Some(&c), 0.002);
        assert_eq!(w.displacement, before);
    }
}
