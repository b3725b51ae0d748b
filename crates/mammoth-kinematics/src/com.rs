//! Centre of mass of the rover from the point-mass model of App. A.3 (eqs A.9-A.15).

use nalgebra::Vector3;

use crate::{LegFrames, RoverFrames, RoverGeometry};

/// Where each leg's point masses sit, in I (eqs A.10-A.12).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegMassPoints {
    /// r_thigh: d/2 along the thigh from U_i (A.10).
    pub thigh: Vector3<f64>,
    /// r_ankle: (L6 - L7)/2 down the steering axis from S_i (A.11).
    pub ankle: Vector3<f64>,
    /// r_wheel: the wheel centre A_i (A.12).
    pub wheel: Vector3<f64>,
}

impl RoverGeometry {
    /// The point-mass positions of one leg (eqs A.10-A.12).
    pub fn leg_mass_points(&self, leg: &LegFrames) -> LegMassPoints {
        let half_d = 0.5 * self.thigh_triangle.d;
        let ankle_offset = 0.5 * (self.steering_to_wheel - self.wheel_radius);
        LegMassPoints {
            thigh: leg.upper_thigh.position + leg.lower_thigh.x_axis() * half_d,
            ankle: leg.steering.position + leg.steering.z_axis() * ankle_offset,
            wheel: leg.wheel.position,
        }
    }

    /// r_CoM^I of eq. (A.15): the mass-weighted mean of the body (A.9) and leg points.
    pub fn centre_of_mass(&self, frames: &RoverFrames) -> Vector3<f64> {
        let m = &self.masses;
        let mut sum = frames.body.position * m.body;
        for leg in &frames.legs {
            let p = self.leg_mass_points(leg);
            sum += p.thigh * m.thigh + p.ankle * m.ankle + p.wheel * m.wheel;
        }
        sum / m.total()
    }
}
