//! Inverse velocity kinematics / odometry (eq. 4.20):
//! `p-dot = P_full^+ (v_C - Q_C gamma-dot)` for any set of legs in contact.

use nalgebra::{DVector, Vector3, Vector4, Vector6};

use crate::{
    ContactSet, KinematicsError, LEG_COUNT, LegJacobian, RoverFrames, RoverGeometry,
    StackedJacobian,
};

/// Which rows of each contact's velocity take part in the solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ContactRows {
    /// All six rows (linear and angular), as eq. (4.20) is written.
    Full,
    /// The three translational rows only: what wheel encoders measure.
    Translational,
}

impl ContactRows {
    fn count(self) -> usize {
        match self {
            Self::Full => 6,
            Self::Translational => 3,
        }
    }
}

/// Solve eq. (4.20) for the body rates p-dot = (x, y, z, roll, pitch, yaw rates).
///
/// `jacobians` are the four legs' contact Jacobians, `contact_velocities` the measured or
/// commanded (v_C, w_C) of each leg (only legs in `contacts` are read) and `leg_rates` each leg's
/// gamma-dot = (q_H, q_U, q_S, delta rates). The Moore-Penrose pseudo-inverse gives the least-squares
/// body rate when the contacts over-determine it.
pub fn body_rates_from_contacts(
    jacobians: &[LegJacobian; LEG_COUNT],
    contacts: ContactSet,
    contact_velocities: &[Vector6<f64>; LEG_COUNT],
    leg_rates: &[Vector4<f64>; LEG_COUNT],
    rows: ContactRows,
) -> Result<Vector6<f64>, KinematicsError> {
    if contacts.is_empty() {
        return Err(KinematicsError::TooFewContacts {
            count: 0,
            needed: 1,
        });
    }
    let stacked = StackedJacobian::new(jacobians, contacts);
    let gamma_dot = DVector::from_iterator(
        4 * LEG_COUNT,
        leg_rates.iter().flat_map(|g| g.iter().copied()),
    );
    let v_c = DVector::from_iterator(
        6 * contacts.len(),
        contacts
            .iter()
            .flat_map(|leg| contact_velocities[leg].iter().copied()),
    );
    let rhs = v_c - &stacked.q_full * gamma_dot;
    let keep = rows.count();
    let selected: Vec<usize> = (0..contacts.len())
        .flat_map(|k| (0..keep).map(move |r| 6 * k + r))
        .collect();
    let p = stacked.p_full.select_rows(selected.iter());
    let rhs = rhs.select_rows(selected.iter());
    let svd = p.svd(true, true);
    let solution: DVector<f64> = svd.solve(&rhs, 1e-12).map_err(KinematicsError::Singular)?;
    Ok(Vector6::from_iterator(solution.iter().copied()))
}

impl RoverGeometry {
    /// The linear velocity of leg `leg`'s contact point when its wheel turns at `wheel_rate`
    /// (rad/s) without slip: `L7 q_A'-dot y_C` (the inverse of eq. 4.23).
    pub fn rolling_contact_velocity(
        &self,
        frames: &RoverFrames,
        leg: usize,
        wheel_rate: f64,
    ) -> Vector3<f64> {
        frames.legs[leg].contact.y_axis() * (self.wheel_radius * wheel_rate)
    }

    /// Wheel odometry: the body rates from the wheel rates and joint rates of the legs in
    /// contact, assuming rolling without slip (eq. 4.20 on the translational rows).
    pub fn wheel_odometry(
        &self,
        frames: &RoverFrames,
        jacobians: &[LegJacobian; LEG_COUNT],
        contacts: ContactSet,
        wheel_rates: &[f64; LEG_COUNT],
        leg_rates: &[Vector4<f64>; LEG_COUNT],
    ) -> Result<Vector6<f64>, KinematicsError> {
        let velocities = std::array::from_fn(|leg| {
            let v = self.rolling_contact_velocity(frames, leg, wheel_rates[leg]);
            Vector6::new(v.x, v.y, v.z, 0.0, 0.0, 0.0)
        });
        body_rates_from_contacts(
            jacobians,
            contacts,
            &velocities,
            leg_rates,
            ContactRows::Translational,
        )
    }
}
