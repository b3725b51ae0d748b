//! Forward position kinematics: the inertial frames of every leg (eqs 4.1-4.7, A.1-A.3, A.16).

use std::f64::consts::FRAC_PI_2;

use crate::{DhRow, Frame, LEG_COUNT, LegJoints, RoverGeometry, RoverState};

/// The frames along one leg, each relative to the inertial frame I (Table 4.1, k = 6..11).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegFrames {
    /// H_i: hip frame; z is the hip axis.
    pub hip: Frame,
    /// U_i: upper thigh frame; z is the upper thigh joint axis.
    pub upper_thigh: Frame,
    /// Lo_i: lower thigh frame; x runs along the thigh.
    pub lower_thigh: Frame,
    /// S_i: steering frame; z is the steering axis, pointing down towards the wheel.
    pub steering: Frame,
    /// A_i: wheel frame at the wheel centre; z is the wheel axle.
    pub wheel: Frame,
    /// C_i: wheel-ground contact frame.
    pub contact: Frame,
}

impl LegFrames {
    /// The frames in chain order H, U, Lo, S, A, C with their thesis names.
    pub fn named(&self) -> [(&'static str, &Frame); 6] {
        [
            ("H", &self.hip),
            ("U", &self.upper_thigh),
            ("Lo", &self.lower_thigh),
            ("S", &self.steering),
            ("A", &self.wheel),
            ("C", &self.contact),
        ]
    }
}

/// All frames of the rover relative to I: the body B and each leg's chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoverFrames {
    /// B: the body frame.
    pub body: Frame,
    /// The legs' frames, indexed 0..4.
    pub legs: [LegFrames; LEG_COUNT],
}

impl RoverFrames {
    /// The contact points r_{C_i}^I of eq. (4.1).
    pub fn contact_points(&self) -> [nalgebra::Vector3<f64>; LEG_COUNT] {
        self.legs.map(|l| l.contact.position)
    }
}

impl RoverGeometry {
    /// The DH rows of leg `leg` (0-based) for frames H, U, Lo, S, A, C (Table 4.1, k = 6..11).
    pub fn dh_rows(&self, leg: usize, joints: &LegJoints) -> [DhRow; 6] {
        let row = |theta, d, a, alpha| DhRow { theta, d, a, alpha };
        [
            row(
                self.hip_mount_angles[leg],
                -self.hip_drop,
                self.body_to_hip,
                0.0,
            ),
            row(joints.hip, 0.0, self.hip_to_thigh, -FRAC_PI_2),
            row(joints.thigh, 0.0, self.thigh_length, 0.0),
            row(-joints.thigh, 0.0, self.thigh_to_steering, -FRAC_PI_2),
            row(
                joints.steer + FRAC_PI_2,
                self.steering_to_wheel,
                0.0,
                FRAC_PI_2,
            ),
            row(
                joints.contact_angle - FRAC_PI_2,
                0.0,
                -self.wheel_radius,
                0.0,
            ),
        ]
    }

    /// The frames of leg `leg` (0-based) given the body frame, by eqs (4.2)-(4.3) along the rows
    /// of [`RoverGeometry::dh_rows`].
    pub fn leg_frames(&self, body: &Frame, leg: usize, joints: &LegJoints) -> LegFrames {
        let [h, u] = self.hip_frames(body, leg, joints.hip);
        self.leg_frames_below(h, u, leg, joints)
    }

    /// H_i and U_i relative to I: the part of the chain that depends on the body and the hip
    /// only (not on q_U, the steering or the contact angle).
    pub fn hip_frames(&self, body: &Frame, leg: usize, hip: f64) -> [Frame; 2] {
        self.hip_frames_from_mount(body, &self.mount_frame(leg), leg, hip)
    }

    /// H_i relative to B (Table 4.1, k = 6): where leg `leg` is mounted, fixed by the geometry.
    pub fn mount_frame(&self, leg: usize) -> Frame {
        self.dh_rows(leg, &LegJoints::default())[0].frame()
    }

    /// [`RoverGeometry::hip_frames`] given leg `leg`'s [`RoverGeometry::mount_frame`], for
    /// callers that keep the four mounts rather than build them each time.
    pub fn hip_frames_from_mount(
        &self,
        body: &Frame,
        mount: &Frame,
        leg: usize,
        hip: f64,
    ) -> [Frame; 2] {
        let joints = LegJoints::new(hip, 0.0);
        let u = self.dh_rows(leg, &joints)[1];
        let hip = body.then(mount);
        let upper_thigh = hip.then(&u.frame());
        [hip, upper_thigh]
    }

    /// [`RoverGeometry::leg_frames`] given its H_i and U_i (from
    /// [`RoverGeometry::hip_frames`] for the same body and `joints.hip`), so that callers that
    /// already have them (the thigh solve) do not build them again.
    pub fn leg_frames_below(
        &self,
        hip: Frame,
        upper_thigh: Frame,
        leg: usize,
        joints: &LegJoints,
    ) -> LegFrames {
        let [lower_thigh, steering, wheel] = self.frames_to_wheel(&upper_thigh, leg, joints);
        let c = self.dh_rows(leg, joints)[5].frame();
        let contact = wheel.then(&c);
        LegFrames {
            hip,
            upper_thigh,
            lower_thigh,
            steering,
            wheel,
            contact,
        }
    }

    /// Lo_i, S_i and A_i relative to I, from U_i: the chain of
    /// [`RoverGeometry::leg_frames_below`] short of the contact frame.
    pub fn frames_to_wheel(
        &self,
        upper_thigh: &Frame,
        leg: usize,
        joints: &LegJoints,
    ) -> [Frame; 3] {
        let [_, _, lo, s, a, _] = self.dh_rows(leg, joints);
        // The parallelogram: S turns by -q_U, so its sine and cosine are Lo's, one negated.
        debug_assert_eq!(s.theta.to_bits(), (-lo.theta).to_bits());
        let (sq, cq) = crate::frame::theta_sin_cos(lo.theta);
        let (lo, s) = (lo.frame_with((sq, cq)), s.frame_with((-sq, cq)));
        let lower_thigh = upper_thigh.then(&lo);
        let steering = lower_thigh.then(&s);
        let wheel = steering.then(&a.frame());
        [lower_thigh, steering, wheel]
    }

    /// The body frame B relative to I for a pose (Table 4.1, k = 1..5; eq. A.16).
    pub fn body_frame(&self, pose: &crate::BodyPose) -> Frame {
        Frame {
            position: pose.position,
            rotation: pose.rotation(),
        }
    }

    /// Forward position kinematics of the whole rover (eq. 4.1 and every intermediate frame).
    pub fn forward_kinematics(&self, state: &RoverState) -> RoverFrames {
        let body = self.body_frame(&state.pose);
        let legs = std::array::from_fn(|i| self.leg_frames(&body, i, &state.legs[i]));
        RoverFrames { body, legs }
    }

    /// The contact angle delta that puts C_i at the lowest point of wheel i with respect to the
    /// inertial vertical, given the wheel frame A_i (the contact on flat level ground). It is 0
    /// when the steering axis is vertical. Because the parallelogram keeps S_i parallel to H_i,
    /// it does not depend on q_U.
    pub fn lowest_point_contact_angle(&self, wheel: &Frame) -> f64 {
        // C - A = L7 (-sin(delta) x_A + cos(delta) y_A) (eq. A.2 rotated into I); its z is least
        // when (-sin, cos) points against (x_Az, y_Az).
        let (xz, yz) = (wheel.rotation[(2, 0)], wheel.rotation[(2, 1)]);
        if xz.hypot(yz) < 1e-12 {
            0.0
        } else {
            xz.atan2(-yz)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::BodyPose;

    fn deg(d: f64) -> f64 {
        d.to_radians()
    }

    #[test]
    fn a2_relative_positions_hold_for_leg_one() {
        let g = RoverGeometry::mammoth();
        let joints = LegJoints {
            hip: deg(20.0),
            thigh: deg(30.0),
            steer: deg(-40.0),
            contact_angle: deg(5.0),
        };
        let rows = g.dh_rows(0, &joints).map(|r| r.frame());
        let (qh, qu, d) = (joints.hip, joints.thigh, joints.contact_angle - FRAC_PI_2);
        let expected = [
            [
                g.body_to_hip * deg(45.0).cos(),
                g.body_to_hip * deg(45.0).sin(),
                -g.hip_drop,
            ],
            [g.hip_to_thigh * qh.cos(), g.hip_to_thigh * qh.sin(), 0.0],
            [g.thigh_length * qu.cos(), g.thigh_length * qu.sin(), 0.0],
            [
                g.thigh_to_steering * qu.cos(),
                -g.thigh_to_steering * qu.sin(),
                0.0,
            ],
            [0.0, 0.0, g.steering_to_wheel],
            [-g.wheel_radius * d.cos(), -g.wheel_radius * d.sin(), 0.0],
        ];
        for (frame, want) in rows.iter().zip(expected) {
            let want = nalgebra::Vector3::from(want);
            assert!(
                (frame.position - want).norm() < 1e-15,
                "{frame:?} vs {want:?}"
            );
        }
    }

    #[test]
    fn steering_axis_stays_parallel_to_the_hip_axis() {
        let g = RoverGeometry::mammoth();
        let pose = BodyPose::new(1.0, 2.0, 0.6, 0.1, -0.2, 0.7);
        let body = g.body_frame(&pose);
        for thigh in [deg(-24.0), deg(10.0), deg(65.0)] {
            let legs = g.leg_frames(&body, 2, &LegJoints::new(deg(50.0), thigh));
            // z_S points down the steering axis, opposite to z_H.
            assert!((legs.steering.z_axis() + legs.hip.z_axis()).norm() < 1e-12);
        }
    }

    #[test]
    fn lowest_point_contact_is_below_the_wheel_centre() {
        let g = RoverGeometry::mammoth();
        let pose = BodyPose::new(0.0, 0.0, 0.7, deg(12.0), deg(-8.0), deg(30.0));
        let body = g.body_frame(&pose);
        let mut joints = LegJoints::new(deg(30.0), deg(40.0));
        joints.steer = deg(25.0);
        let frames = g.leg_frames(&body, 1, &joints);
        joints.contact_angle = g.lowest_point_contact_angle(&frames.wheel);
        let best = g.leg_frames(&body, 1, &joints).contact.position.z;
        for step in [-0.01, 0.01] {
            let mut other = joints;
            other.contact_angle += step;
            assert!(g.leg_frames(&body, 1, &other).contact.position.z > best);
        }
    }
}
