//! Property tests over random configurations within the joint limits: the RKP Jacobians against
//! central finite differences of the forward kinematics, orthonormal rotations, and odometry
//! (eq. 4.20) recovering the body rate that generated the contact velocities.

use mammoth_kinematics::{
    BodyPose, ContactRows, ContactSet, LEG_COUNT, LegFrames, LegJoints, LegPoint, RoverGeometry,
    RoverState, body_rates_from_contacts, contact_jacobians, point_velocity, unskew,
};
use nalgebra::{Matrix3, Vector3, Vector4, Vector6};
use proptest::prelude::*;

fn leg_joints() -> impl Strategy<Value = LegJoints> {
    (
        -135.0f64..135.0,
        -24.0f64..65.0,
        -180.0f64..180.0,
        -30.0f64..30.0,
    )
        .prop_map(|(h, u, s, d)| LegJoints {
            hip: h.to_radians(),
            thigh: u.to_radians(),
            steer: s.to_radians(),
            contact_angle: d.to_radians(),
        })
}

fn rover_state() -> impl Strategy<Value = RoverState> {
    (
        (-5.0f64..5.0, -5.0f64..5.0, 0.2f64..1.0),
        (-30.0f64..30.0, -30.0f64..30.0, -180.0f64..180.0),
        [leg_joints(), leg_joints(), leg_joints(), leg_joints()],
    )
        .prop_map(|((x, y, z), (r, p, w), legs)| RoverState {
            pose: BodyPose::new(x, y, z, r.to_radians(), p.to_radians(), w.to_radians()),
            legs,
        })
}

fn rates() -> impl Strategy<Value = Vector6<f64>> {
    [
        -1.0f64..1.0,
        -1.0..1.0,
        -1.0..1.0,
        -1.0..1.0,
        -1.0..1.0,
        -1.0..1.0,
    ]
    .prop_map(|v| Vector6::from_column_slice(&v))
}

fn leg_rates() -> impl Strategy<Value = [Vector4<f64>; LEG_COUNT]> {
    prop::array::uniform4([-1.0f64..1.0, -1.0..1.0, -1.0..1.0, -1.0..1.0])
        .prop_map(|a| a.map(|v| Vector4::from_column_slice(&v)))
}

/// The state with generalised coordinate `column` of leg `leg` moved by `h`.
fn perturbed(state: &RoverState, leg: usize, column: usize, h: f64) -> RoverState {
    let mut s = *state;
    let mut p = s.pose.to_array();
    match column {
        0..=5 => p[column] += h,
        6 => s.legs[leg].hip += h,
        7 => s.legs[leg].thigh += h,
        8 => s.legs[leg].steer += h,
        _ => s.legs[leg].contact_angle += h,
    }
    s.pose = BodyPose::from_array(p);
    s
}

fn leg_point(frames: &LegFrames, point: LegPoint) -> (Vector3<f64>, Matrix3<f64>) {
    let f = match point {
        LegPoint::Contact => frames.contact,
        LegPoint::Steering => frames.steering,
    };
    (f.position, f.rotation)
}

fn check_against_finite_differences(state: &RoverState, point: LegPoint) {
    let g = RoverGeometry::mammoth();
    let frames = g.forward_kinematics(state);
    let h = 1e-6;
    for leg in 0..LEG_COUNT {
        let j = g.leg_jacobian(state, &frames, leg, point);
        let (_, r0) = leg_point(&frames.legs[leg], point);
        for column in 0..10 {
            let plus = g.forward_kinematics(&perturbed(state, leg, column, h));
            let minus = g.forward_kinematics(&perturbed(state, leg, column, -h));
            let (p_plus, r_plus) = leg_point(&plus.legs[leg], point);
            let (p_minus, r_minus) = leg_point(&minus.legs[leg], point);
            let linear = (p_plus - p_minus) / (2.0 * h);
            let angular = unskew(&((r_plus - r_minus) * r0.transpose())) / (2.0 * h);
            let col = j.column(column);
            let lin_err = (col.fixed_rows::<3>(0) - linear).norm();
            let ang_err = (col.fixed_rows::<3>(3) - angular).norm();
            assert!(
                lin_err < 1e-7 && ang_err < 1e-7,
                "{point:?} leg {} column {column}: linear error {lin_err:e}, angular error {ang_err:e}",
                leg + 1
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn contact_jacobian_matches_finite_differences(state in rover_state()) {
        check_against_finite_differences(&state, LegPoint::Contact);
    }

    #[test]
    fn steering_jacobian_matches_finite_differences(state in rover_state()) {
        check_against_finite_differences(&state, LegPoint::Steering);
    }

    #[test]
    fn every_frame_rotation_is_orthonormal(state in rover_state()) {
        let frames = RoverGeometry::mammoth().forward_kinematics(&state);
        let mut rotations = vec![frames.body.rotation];
        for leg in &frames.legs {
            rotations.extend(leg.named().iter().map(|(_, f)| f.rotation));
        }
        for r in rotations {
            prop_assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-12);
            prop_assert!((r.determinant() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn odometry_recovers_the_body_rate(
        state in rover_state(),
        body_rates in rates(),
        leg_rates in leg_rates(),
        lifted in 0usize..5,
    ) {
        let g = RoverGeometry::mammoth();
        let frames = g.forward_kinematics(&state);
        let jacobians = contact_jacobians(&g, &state, &frames);
        let velocities = std::array::from_fn(|leg| {
            point_velocity(&jacobians[leg], &body_rates, &leg_rates[leg])
        });
        let contacts = if lifted < LEG_COUNT { ContactSet::all_but(lifted) } else { ContactSet::ALL };
        for rows in [ContactRows::Full, ContactRows::Translational] {
            let recovered =
                body_rates_from_contacts(&jacobians, contacts, &velocities, &leg_rates, rows)
                    .unwrap();
            prop_assert!(
                (recovered - body_rates).norm() < 1e-8,
                "{rows:?} with legs {contacts}: {recovered} vs {body_rates}"
            );
        }
    }

    #[test]
    fn thigh_solve_puts_the_wheel_on_a_height_field(
        state in rover_state(),
        amplitude in 0.0f64..0.08,
        wavelength in 0.8f64..3.0,
    ) {
        let g = RoverGeometry::mammoth();
        let terrain = |x: f64, y: f64| {
            amplitude * (x * std::f64::consts::TAU / wavelength).sin() * (0.7 * y).cos()
        };
        for leg in 0..LEG_COUNT {
            let joints = state.legs[leg];
            match g.solve_thigh_on_terrain(&state.pose, leg, joints.hip, joints.steer, terrain) {
                Ok(sol) => {
                    prop_assert!(g.limits.thigh_within(sol.thigh));
                    prop_assert!((sol.contact.z - terrain(sol.contact.x, sol.contact.y)).abs() < 1e-9);
                    // The solution is the forward kinematics' contact point.
                    let mut s = state;
                    s.legs[leg].thigh = sol.thigh;
                    s.legs[leg].contact_angle = sol.contact_angle;
                    let c = g.forward_kinematics(&s).legs[leg].contact.position;
                    prop_assert!((c - sol.contact).norm() < 1e-12);
                }
                Err(e) => {
                    // Unreachable must be true at both limits, in the direction claimed.
                    let sweep = g.thigh_sweep(&state.pose, leg, joints.hip, joints.steer);
                    let gap = |q: f64| {
                        let c = sweep.contact(q);
                        c.z - terrain(c.x, c.y)
                    };
                    let lo = gap(g.limits.thigh_min);
                    let hi = gap(g.limits.thigh_max);
                    prop_assert!(lo < 0.0 || hi > 0.0, "{e}: gaps {lo} {hi}");
                }
            }
        }
    }
}
