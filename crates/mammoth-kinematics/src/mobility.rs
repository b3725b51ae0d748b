//! Mobility analysis (sec. 4.3.3, eqs 4.24-4.25): `m_r = dim(q-dot) - rank(Omega)`.
//!
//! q-dot stacks the four contacts' rates v_C (24), the pose rates p-dot (6) and, per leg, the
//! rates of (q_H, q_U, delta) (12): the 42 variables of sec. 4.3.3. Steering is left out, as the
//! thesis does: it is the non-holonomic part and does not move the contact point. Omega holds:
//! - the 24 rows of eq. (4.24), `[I, -P_full, -Q_C] q-dot = 0` (no slip);
//! - for each leg in contact, `v_{C_i,z} = 0`: the wheel stays on the ground;
//! - for each leg, the contact-angle condition: in contact, the contact frame does not turn about
//!   the wheel axle (`z_A . w_{C_i} = 0`, flat ground with zero contact angle as sec. 4.3.3
//!   assumes); lifted, C_i is fixed to the wheel (`delta-dot = 0`).
//!
//! With four wheels down the rank is 32 and m_r = 10 (p-dot and the four hip rates); lifting a
//! leg removes one row and frees its q_U: m_r = 11.

use nalgebra::DMatrix;

use crate::{ContactSet, LEG_COUNT, RoverGeometry, RoverState, contact_jacobians, split_jacobian};

/// Number of variables in q-dot (sec. 4.3.3).
pub const MOBILITY_VARIABLES: usize = 6 * LEG_COUNT + 6 + 3 * LEG_COUNT;

/// The result of the mobility analysis.
#[derive(Clone, Debug, PartialEq)]
pub struct Mobility {
    /// Omega of eq. (4.24) with the contact rows appended.
    pub omega: DMatrix<f64>,
    /// rank(Omega).
    pub rank: usize,
    /// m_r of eq. (4.25).
    pub m_r: usize,
}

impl RoverGeometry {
    /// Build Omega for `state` with the legs in `contacts` on the ground, and its m_r.
    pub fn mobility(&self, state: &RoverState, contacts: ContactSet) -> Mobility {
        let frames = self.forward_kinematics(state);
        let jacobians = contact_jacobians(self, state, &frames);
        let rows = 6 * LEG_COUNT + contacts.len() + LEG_COUNT;
        let mut omega = DMatrix::zeros(rows, MOBILITY_VARIABLES);
        let pose_col = 6 * LEG_COUNT;
        let joint_col = |leg: usize, k: usize| pose_col + 6 + 3 * leg + k;
        for leg in 0..LEG_COUNT {
            let (p, q) = split_jacobian(&jacobians[leg]);
            for r in 0..6 {
                let row = 6 * leg + r;
                omega[(row, row)] = 1.0;
                for c in 0..6 {
                    omega[(row, pose_col + c)] = -p[(r, c)];
                }
                // Q columns (q_H, q_U, q_S, delta); q_S is left out (see the module docs).
                for (k, qc) in [0usize, 1, 3].into_iter().enumerate() {
                    omega[(row, joint_col(leg, k))] = -q[(r, qc)];
                }
            }
        }
        let mut row = 6 * LEG_COUNT;
        for leg in contacts.iter() {
            omega[(row, 6 * leg + 2)] = 1.0;
            row += 1;
        }
        for leg in 0..LEG_COUNT {
            if contacts.contains(leg) {
                let axle = frames.legs[leg].wheel.z_axis();
                for k in 0..3 {
                    omega[(row, 6 * leg + 3 + k)] = axle[k];
                }
            } else {
                omega[(row, joint_col(leg, 2))] = 1.0;
            }
            row += 1;
        }
        let rank = omega.rank(1e-9 * omega.norm().max(1.0));
        Mobility {
            m_r: MOBILITY_VARIABLES - rank,
            rank,
            omega,
        }
    }
}
