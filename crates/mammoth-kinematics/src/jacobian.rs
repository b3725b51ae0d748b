//! Velocity kinematics by recursive kinematic propagation (eqs 4.13-4.19, A.4-A.7).
//!
//! The RKP recursion (4.15) unrolled (A.4) gives one column per joint rate:
//! `[R d_lin + (R d_ang) x r ; R d_ang]`, where `R` is the rotation from frame k-1 to I,
//! `d` is the joint's rate vector d_k^{k-1} (Table 4.1 / eq. 4.17) and `r` is the leaf's position
//! relative to frame k in I (the `-[r]x` term of 4.15, with r from A.5). The rotated d vectors
//! are read off the forward kinematics' frames, so no trigonometry is repeated.

use nalgebra::{DMatrix, Matrix6, SMatrix, Vector3, Vector6};

use crate::{ContactSet, Frame, LEG_COUNT, RoverFrames, RoverGeometry, RoverState};

/// A 6 x 10 leg Jacobian: rows (v_x, v_y, v_z, w_x, w_y, w_z) in I; columns
/// [`JACOBIAN_COLUMNS`].
pub type LegJacobian = SMatrix<f64, 6, 10>;

/// The articulation Jacobian Q of one leg: 6 x 4 over (q_H, q_U, q_S, delta).
pub type ArticulationJacobian = SMatrix<f64, 6, 4>;

/// Names of the ten columns of a [`LegJacobian`]: the pose rates p-dot then gamma_i-dot. The
/// q_u column includes the coupled lower thigh joint (q_Lo-dot = -q_U-dot).
pub const JACOBIAN_COLUMNS: [&str; 10] = [
    "x", "y", "z", "roll", "pitch", "yaw", "q_h", "q_u", "q_s", "delta",
];

/// Which frame of a leg a Jacobian maps to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LegPoint {
    /// The wheel-ground contact frame C_i (eq. 4.13).
    Contact,
    /// The steering frame S_i (needed by eq. 4.22).
    Steering,
}

/// One RKP column for the joint that turns frame k about z_{k-1}: `parent` is frame k-1 and
/// `origin` frame k, both in I, and `leaf` the leaf frame's origin.
///
/// With d_k^{k-1} = [z x r_k^{k-1}; z] (eq. 4.17, as `-a sin, a cos, 0` is z x (a cos, a sin, d)),
/// R_{k-1} d = [w x (r_k - r_{k-1}); w] with w = z_{k-1} in I, and the `-[r]x` term of (4.15)
/// adds w x (r_leaf - r_k).
fn rkp_column(parent: &Frame, origin: &Vector3<f64>, leaf: &Vector3<f64>) -> Vector6<f64> {
    let w = parent.z_axis();
    rkp_axis_column(&w, &(origin - parent.position), origin, leaf)
}

/// One RKP column for a rotation axis `w` (in I) whose joint moves frame k's origin by
/// `w x offset`, plus the leaf's lever arm about frame k's origin.
fn rkp_axis_column(
    w: &Vector3<f64>,
    offset: &Vector3<f64>,
    origin: &Vector3<f64>,
    leaf: &Vector3<f64>,
) -> Vector6<f64> {
    let lin = w.cross(offset) + w.cross(&(leaf - origin));
    Vector6::new(lin.x, lin.y, lin.z, w.x, w.y, w.z)
}

impl RoverGeometry {
    /// J^I of a leg point (6 x 10), from frames already computed by forward kinematics.
    pub fn leg_jacobian(
        &self,
        state: &RoverState,
        frames: &RoverFrames,
        leg: usize,
        point: LegPoint,
    ) -> LegJacobian {
        let f = &frames.legs[leg];
        let leaf = match point {
            LegPoint::Contact => f.contact.position,
            LegPoint::Steering => f.steering.position,
        };
        let mut j = LegJacobian::zeros();
        pose_columns(state, &frames.body, &leaf, &mut j);
        // Row U (theta = q_H) turns U about z_H.
        j.set_column(6, &rkp_column(&f.hip, &f.upper_thigh.position, &leaf));
        // Row Lo (theta = q_U, rate q_U-dot) and row S (theta = -q_U, rate -q_U-dot).
        let q_u = rkp_column(&f.upper_thigh, &f.lower_thigh.position, &leaf)
            - rkp_column(&f.lower_thigh, &f.steering.position, &leaf);
        j.set_column(7, &q_u);
        if point == LegPoint::Contact {
            // Row A (theta = q_S + 90 deg) and row C (theta = delta - 90 deg).
            j.set_column(8, &rkp_column(&f.steering, &f.wheel.position, &leaf));
            j.set_column(9, &rkp_column(&f.wheel, &f.contact.position, &leaf));
        }
        j
    }

    /// The contact Jacobian J_{C_i}^I of eq. (4.13) for leg `leg` (0-based).
    pub fn contact_jacobian(&self, state: &RoverState, leg: usize) -> LegJacobian {
        let frames = self.forward_kinematics(state);
        self.leg_jacobian(state, &frames, leg, LegPoint::Contact)
    }

    /// The steering-frame Jacobian J_{S_i}^I used by eq. (4.22); its q_s and delta columns are
    /// zero because S_i sits above those joints.
    pub fn steering_jacobian(&self, state: &RoverState, leg: usize) -> LegJacobian {
        let frames = self.forward_kinematics(state);
        self.leg_jacobian(state, &frames, leg, LegPoint::Steering)
    }
}

/// The six pose columns (Table 4.1, k = 2..5): the translations of B_a (d = unit vectors), then
/// roll about x_{B_a} = x_I, pitch about y_{B_b} = Rx(roll) y, yaw about z_{B_c} = z_B, all
/// through B's origin (the d vectors of B_b, B_c, B have no linear part).
fn pose_columns(state: &RoverState, body: &Frame, leaf: &Vector3<f64>, j: &mut LegJacobian) {
    for axis in 0..3 {
        j[(axis, axis)] = 1.0;
    }
    let (s, c) = state.pose.roll.sin_cos();
    let axes = [Vector3::x(), Vector3::new(0.0, c, s), body.z_axis()];
    for (k, w) in axes.iter().enumerate() {
        j.set_column(
            3 + k,
            &rkp_axis_column(w, &Vector3::zeros(), &body.position, leaf),
        );
    }
}

/// The split of eq. (4.18): the workspace Jacobian P (6 x 6) and the articulation Jacobian
/// Q_{C_i}^I (6 x 4).
pub fn split_jacobian(j: &LegJacobian) -> (Matrix6<f64>, ArticulationJacobian) {
    (
        j.fixed_columns::<6>(0).into_owned(),
        j.fixed_columns::<4>(6).into_owned(),
    )
}

/// The stacked full model of eq. (4.19) for the legs in `contacts`:
/// `v_C = P_full p-dot + Q_C gamma-dot`, with 6 rows per leg in contact and gamma-dot holding
/// all four legs' (q_H, q_U, q_S, delta) rates (16 columns).
#[derive(Clone, Debug, PartialEq)]
pub struct StackedJacobian {
    /// The legs stacked, in order.
    pub contacts: ContactSet,
    /// P_full: (6 m) x 6.
    pub p_full: DMatrix<f64>,
    /// Q_C^I: (6 m) x 16, block diagonal by leg.
    pub q_full: DMatrix<f64>,
}

impl StackedJacobian {
    /// Stack the legs' Jacobians (eq. 4.19).
    pub fn new(jacobians: &[LegJacobian; LEG_COUNT], contacts: ContactSet) -> Self {
        let m = contacts.len();
        let mut p_full = DMatrix::zeros(6 * m, 6);
        let mut q_full = DMatrix::zeros(6 * m, 4 * LEG_COUNT);
        for (row, leg) in contacts.iter().enumerate() {
            let (p, q) = split_jacobian(&jacobians[leg]);
            p_full.view_mut((6 * row, 0), (6, 6)).copy_from(&p);
            q_full.view_mut((6 * row, 4 * leg), (6, 4)).copy_from(&q);
        }
        Self {
            contacts,
            p_full,
            q_full,
        }
    }
}

/// The contact Jacobians of all four legs from one set of frames.
pub fn contact_jacobians(
    geometry: &RoverGeometry,
    state: &RoverState,
    frames: &RoverFrames,
) -> [LegJacobian; LEG_COUNT] {
    std::array::from_fn(|i| geometry.leg_jacobian(state, frames, i, LegPoint::Contact))
}

/// The velocity of a leg point, `J [p-dot; gamma_i-dot]` (eq. 4.13 without slip).
pub fn point_velocity(
    j: &LegJacobian,
    body_rates: &Vector6<f64>,
    leg_rates: &nalgebra::Vector4<f64>,
) -> Vector6<f64> {
    let (p, q) = split_jacobian(j);
    p * body_rates + q * leg_rates
}
