//! Golden values from the thesis (FACTS.md), with the tolerance each number deserves.

use mammoth_kinematics::{
    BodyPose, ContactSet, KinematicsError, LEG_COUNT, LegJoints, RoverGeometry, RoverState,
    Unreachable,
};
use nalgebra::{Vector4, Vector6};

fn deg(d: f64) -> f64 {
    d.to_radians()
}

/// Table 7.1's start: (4.5, 4.0, 0.7) m, yaw 0, hips 0, thighs solved for flat ground.
fn table_7_1_start(g: &RoverGeometry) -> RoverState {
    let pose = BodyPose::new(4.5, 4.0, 0.7, 0.0, 0.0, 0.0);
    let solved = g
        .solve_thighs_on_terrain(&pose, [0.0; 4], [0.0; 4], |_, _| 0.0)
        .unwrap();
    let mut state = RoverState::uniform(pose, 0.0, 0.0);
    for (leg, s) in state.legs.iter_mut().zip(solved) {
        leg.thigh = s.thigh;
    }
    state
}

#[test]
fn sec_5_1_stroke_pairs_within_one_millimetre() {
    let t = RoverGeometry::mammoth().thigh_triangle;
    for (angle, stroke_mm) in [
        (30.0, 80.0),
        (22.0, 70.0),
        (-19.0, 10.0),
        (45.0, 95.0),
        (-25.0, 0.0),
    ] {
        let got = t.stroke_from_angle(deg(angle)) * 1e3;
        assert!(
            (got - stroke_mm).abs() < 1.0,
            "q_U {angle} deg: {got:.2} mm, want {stroke_mm}"
        );
        let back = t.angle_from_stroke(stroke_mm * 1e-3).unwrap().to_degrees();
        // 1 mm of stroke is about 0.9 deg of thigh near these angles.
        assert!(
            (back - angle).abs() < 1.0,
            "{stroke_mm} mm: {back:.2} deg, want {angle}"
        );
    }
}

#[test]
fn body_height_on_flat_ground_matches_facts() {
    let g = RoverGeometry::mammoth();
    for (thigh, height) in [(-24.0, 0.228), (43.5, 0.700), (65.0, 0.795)] {
        let state = RoverState::uniform(BodyPose::default(), 0.0, deg(thigh));
        let frames = g.forward_kinematics(&state);
        for leg in &frames.legs {
            let h = -leg.contact.position.z;
            assert!(
                (h - height).abs() < 1e-3,
                "q_U {thigh}: height {h:.4}, want {height}"
            );
        }
    }
}

#[test]
fn start_stance_solves_to_43_5_deg_with_contacts_0_614_m_out() {
    let g = RoverGeometry::mammoth();
    let state = table_7_1_start(&g);
    let frames = g.forward_kinematics(&state);
    for (i, leg) in state.legs.iter().enumerate() {
        assert!(
            (leg.thigh.to_degrees() - 43.5).abs() < 0.1,
            "{}",
            leg.thigh.to_degrees()
        );
        let c = frames.legs[i].contact.position - state.pose.position;
        assert!(
            (c.x.abs() - 0.614).abs() < 1e-3 && (c.y.abs() - 0.614).abs() < 1e-3,
            "{c}"
        );
        assert!((frames.legs[i].contact.position.z).abs() < 1e-9);
    }
}

#[test]
fn beta_at_the_table_7_1_start_is_52_8_deg() {
    let g = RoverGeometry::mammoth();
    let eval = g.evaluate(&table_7_1_start(&g), ContactSet::ALL);
    let s = eval.stability.unwrap();
    assert!(
        (s.beta.to_degrees() - 52.8).abs() < 0.1,
        "{}",
        s.beta.to_degrees()
    );
    // Symmetric stance: all four edges equal.
    for e in s.edges() {
        assert!((e.eta - s.beta).abs() < 1e-9);
    }
}

#[test]
fn beta_goes_negative_when_the_mass_leaves_a_three_leg_polygon() {
    let g = RoverGeometry::mammoth();
    // Legs 1-3 down; leg 4 lifted to q_U min moves its mass outward beyond the 1-3 diagonal.
    let mut state = table_7_1_start(&g);
    state.legs[3].thigh = g.limits.thigh_min;
    let contacts = ContactSet::from_leg_numbers(&[1, 2, 3]).unwrap();
    let frames = g.forward_kinematics(&state);
    let s = g.stability(&frames, contacts).unwrap();
    assert!(s.beta < 0.0, "beta {}", s.beta.to_degrees());
    let tipping: Vec<_> = s.edges().iter().filter(|e| e.eta < 0.0).collect();
    assert_eq!(tipping.len(), 1);
    assert_eq!(
        (tipping[0].from_leg, tipping[0].to_leg),
        (2, 0),
        "the 3 -> 1 diagonal"
    );

    // Pushing the centre of mass further out makes it worse.
    let com = g.centre_of_mass(&frames);
    let out = com + nalgebra::Vector3::new(0.1, -0.1, 0.0);
    let worse = g.stability_with_com(&frames, contacts, &out).unwrap();
    assert!(worse.beta < s.beta);

    // The sec. 5.1 trial 5 stance (hips -90, 0, 90, 0; leg 4 raised) is stable on three wheels.
    let mut trial5 = state;
    for (leg, hip) in trial5.legs.iter_mut().zip([-90.0, 0.0, 90.0, 0.0]) {
        leg.hip = deg(hip);
        leg.thigh = deg(22.0);
    }
    trial5.legs[3].thigh = g.limits.thigh_min;
    trial5.pose.position.z = 0.0;
    let frames = g.forward_kinematics(&trial5);
    let s = g.stability(&frames, contacts).unwrap();
    assert!(s.beta > deg(5.0), "trial 5 beta {}", s.beta.to_degrees());
}

#[test]
fn mobility_is_10_on_four_wheels_and_11_with_a_leg_lifted() {
    let g = RoverGeometry::mammoth();
    let state = table_7_1_start(&g);
    let four = g.mobility(&state, ContactSet::ALL);
    assert_eq!((four.rank, four.m_r), (32, 10));
    for leg in 0..LEG_COUNT {
        let three = g.mobility(&state, ContactSet::all_but(leg));
        assert_eq!((three.rank, three.m_r), (31, 11), "leg {} lifted", leg + 1);
    }
    // Not an accident of the symmetric stance.
    let mut odd = state;
    odd.pose = BodyPose::new(1.0, -2.0, 0.6, deg(5.0), deg(-3.0), deg(40.0));
    for (leg, (h, u)) in
        odd.legs
            .iter_mut()
            .zip([(10.0, 30.0), (-40.0, 50.0), (80.0, 0.0), (5.0, 60.0)])
    {
        *leg = LegJoints::new(deg(h), deg(u));
    }
    assert_eq!(g.mobility(&odd, ContactSet::ALL).m_r, 10);
}

/// Steering angles (deg) and wheel rates (rad/s) for body rates p-dot with the joints still.
fn steer_for(g: &RoverGeometry, body_rates: Vector6<f64>) -> [(f64, f64); LEG_COUNT] {
    let state = table_7_1_start(g);
    let drive = g.steer_and_drive(&state, &body_rates, &[Vector4::zeros(); LEG_COUNT]);
    drive.map(|d| (d.steer.unwrap().to_degrees(), d.wheel_rate))
}

fn same_angle(a: f64, b: f64) -> bool {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d) < 1e-9
}

#[test]
fn steering_for_forward_sideways_and_spot_turn() {
    let g = RoverGeometry::mammoth();
    let v = 0.1;
    let cases = [
        (
            "forward",
            Vector6::new(v, 0.0, 0.0, 0.0, 0.0, 0.0),
            [-45.0, 45.0, 135.0, -135.0],
        ),
        (
            "sideways",
            Vector6::new(0.0, v, 0.0, 0.0, 0.0, 0.0),
            [-135.0, -45.0, 45.0, 135.0],
        ),
        (
            "spot turn",
            Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.2),
            [180.0; 4],
        ),
    ];
    for (name, rates, want) in cases {
        for (leg, ((steer, wheel), w)) in steer_for(&g, rates).into_iter().zip(want).enumerate() {
            assert!(
                same_angle(steer, w),
                "{name}: leg {} steers {steer}, want {w}",
                leg + 1
            );
            assert!(
                wheel > 0.0,
                "{name}: the steering rolls each wheel forwards"
            );
        }
    }
    // A spot turn rolls each wheel at yaw rate x contact radius / L7.
    let state = table_7_1_start(&g);
    let frames = g.forward_kinematics(&state);
    let spin = steer_for(&g, Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.2));
    for (leg, (_, wheel)) in spin.into_iter().enumerate() {
        let radius = (frames.legs[leg].contact.position - state.pose.position)
            .xy()
            .norm();
        assert!(
            (wheel - 0.2 * radius / g.wheel_radius).abs() < 1e-9,
            "{wheel}"
        );
    }
}

#[test]
fn driving_0_23_m_per_s_turns_the_wheels_at_22_1_rpm() {
    let g = RoverGeometry::mammoth();
    for (_, wheel) in steer_for(&g, Vector6::new(0.23, 0.0, 0.0, 0.0, 0.0, 0.0)) {
        let rpm = wheel * 60.0 / std::f64::consts::TAU;
        assert!((rpm - 22.1).abs() < 0.2, "{rpm} RPM");
    }
}

#[test]
fn thigh_solve_reports_unreachable_terrain() {
    let g = RoverGeometry::mammoth();
    let pose = BodyPose::new(0.0, 0.0, 0.7, 0.0, 0.0, 0.0);
    let err = |h: f64| {
        g.solve_thigh_on_terrain(&pose, 0, 0.0, 0.0, |_, _| h)
            .unwrap_err()
    };
    // Body 0.7 m up reaches ground from 0.7 - 0.795 to 0.7 - 0.228 below it.
    assert_eq!(
        err(0.6),
        KinematicsError::ThighUnreachable {
            leg: 0,
            reason: Unreachable::TerrainTooHigh
        }
    );
    assert_eq!(
        err(-0.2),
        KinematicsError::ThighUnreachable {
            leg: 0,
            reason: Unreachable::TerrainTooLow
        }
    );
    // The closed form (A.21) agrees with the terrain solve on flat ground.
    let closed = g
        .thigh_for_contact_height(&pose, 1, deg(30.0), 0.0, 0.05)
        .unwrap();
    let solved = g
        .solve_thigh_on_terrain(&pose, 1, deg(30.0), 0.0, |_, _| 0.05)
        .unwrap();
    assert!((closed - solved.thigh).abs() < 1e-10);
    assert!(g.thigh_for_contact_height(&pose, 1, 0.0, 0.0, 0.6).is_err());
}
