//! urdf/mammoth.urdf: what it holds, that its frames are the kinematic model's over random
//! configurations, and that bad URDFs are refused with file and line.

use mammoth::twin::robot_description::RobotDescription;
use mammoth::twin::rover_build::RoverBuild;
use mammoth::twin::urdf_writer::urdf;
use mammoth_kinematics::{BodyPose, Frame, LEG_COUNT, LegJoints, RoverGeometry, RoverState, rot_z};
use nalgebra::Vector3;
use proptest::prelude::*;

const URDF_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/mammoth.urdf");

fn description() -> RobotDescription {
    RobotDescription::load(URDF_PATH).unwrap()
}

#[test]
fn the_committed_urdf_is_the_generated_one() {
    let committed = std::fs::read_to_string(URDF_PATH).unwrap();
    assert!(
        committed == urdf(&RoverBuild::default()),
        "urdf/mammoth.urdf is stale: run `cargo run --release -- urdf --out urdf/mammoth.urdf`"
    );
}

#[test]
fn it_has_the_sixteen_actuated_joints_and_the_mimicking_lower_thighs() {
    let d = description();
    assert_eq!(d.links.len(), 1 + 5 * LEG_COUNT);
    assert_eq!(d.joints.len(), 5 * LEG_COUNT);
    assert_eq!(d.links[0].name, "body");
    let g = RoverGeometry::mammoth();
    for i in 1..=LEG_COUNT {
        let joint = |n: &str| &d.joints[d.joint(&format!("leg{i}_{n}")).unwrap()];
        let hip = joint("hip");
        assert_eq!(hip.limits, Some((g.limits.hip_min, g.limits.hip_max)));
        assert_eq!(hip.effort, 65.0);
        let thigh = joint("thigh");
        assert_eq!(thigh.limits, Some((g.limits.thigh_min, g.limits.thigh_max)));
        let lower = joint("lower_thigh");
        assert_eq!(
            lower.mimic,
            Some((d.joint(&format!("leg{i}_thigh")).unwrap(), -1.0, 0.0))
        );
        for continuous in ["steer", "wheel"] {
            assert!(joint(continuous).limits.is_none());
        }
        // The wheel: a cylinder of radius 0.1 m about its joint axis.
        let wheel = &d.links[d.link(&format!("leg{i}_wheel")).unwrap()];
        assert!(matches!(
            wheel.collisions[0].1,
            mammoth::twin::robot_description::Solid::Cylinder { radius, .. } if radius == 0.1
        ));
    }
    let total: f64 = d.links.iter().map(|l| l.mass).sum();
    assert!((total - 75.0).abs() < 1e-9, "{total}");
}

/// The position of URDF joint `k` (by its name `leg{i}_{role}`) in state `s`.
fn joint_positions<'a>(
    d: &'a RobotDescription,
    s: &'a RoverState,
    wheel_angles: [f64; LEG_COUNT],
) -> impl Fn(usize) -> f64 + 'a {
    move |k| {
        let name = &d.joints[k].name;
        let leg: usize = name[3..4].parse::<usize>().unwrap() - 1;
        match &name[5..] {
            "hip" => s.legs[leg].hip,
            "thigh" => s.legs[leg].thigh,
            "steer" => s.legs[leg].steer,
            "wheel" => wheel_angles[leg],
            other => panic!("unexpected joint {other}"),
        }
    }
}

fn leg_joints() -> impl Strategy<Value = LegJoints> {
    (-135.0f64..135.0, -24.0f64..65.0, -180.0f64..180.0).prop_map(|(h, u, s)| LegJoints {
        hip: h.to_radians(),
        thigh: u.to_radians(),
        steer: s.to_radians(),
        contact_angle: 0.0,
    })
}

fn state() -> impl Strategy<Value = RoverState> {
    (
        (
            -5.0f64..5.0,
            -5.0f64..5.0,
            0.2f64..1.0,
            -0.5f64..0.5,
            -0.5f64..0.5,
            -3.1f64..3.1,
        ),
        [leg_joints(), leg_joints(), leg_joints(), leg_joints()],
        prop::array::uniform4(-10.0f64..10.0),
    )
        .prop_map(|((x, y, z, r, p, w), legs, _)| RoverState {
            pose: BodyPose::new(x, y, z, r, p, w),
            legs,
        })
}

fn turned(f: &Frame, angle: f64) -> Frame {
    f.then(&Frame {
        position: Vector3::zeros(),
        rotation: rot_z(angle),
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn every_link_frame_is_the_kinematic_models(s in state(), wheel_angles in prop::array::uniform4(-10.0f64..10.0)) {
        let d = description();
        let g = RoverGeometry::mammoth();
        let frames = g.forward_kinematics(&s);
        let links = d.link_frames(&frames.body, joint_positions(&d, &s, wheel_angles));
        for leg in 0..LEG_COUNT {
            let f = &frames.legs[leg];
            let j = &s.legs[leg];
            let expected = [
                ("hip", turned(&f.hip, j.hip)),
                ("thigh", turned(&f.upper_thigh, j.thigh)),
                ("lower_thigh", turned(&f.lower_thigh, -j.thigh)),
                ("ankle", turned(&f.steering, j.steer)),
                ("wheel", turned(&f.wheel, wheel_angles[leg])),
            ];
            for (name, want) in expected {
                let got = &links[d.link(&format!("leg{}_{name}", leg + 1)).unwrap()];
                prop_assert!((got.position - want.position).norm() < 1e-6, "leg {} {name}", leg + 1);
                prop_assert!((got.rotation - want.rotation).norm() < 1e-9, "leg {} {name}", leg + 1);
            }
        }
    }

    #[test]
    fn the_urdf_centre_of_mass_is_the_a3_models_within_3_mm(s in state()) {
        let d = description();
        let g = RoverGeometry::mammoth();
        let frames = g.forward_kinematics(&s);
        let links = d.link_frames(&frames.body, joint_positions(&d, &s, [0.0; LEG_COUNT]));
        let mut sum = Vector3::zeros();
        for (l, f) in d.links.iter().zip(&links) {
            sum += f.then(&l.inertial_frame).position * l.mass;
        }
        let urdf_com = sum / 75.0;
        // The hip bracket and lower-thigh link take 0.6 kg of A.3's thigh point mass.
        prop_assert!((urdf_com - g.centre_of_mass(&frames)).norm() < 3e-3);
    }
}

fn refused(text: &str) -> String {
    RobotDescription::from_str(text, "urdf/bad.urdf")
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_urdfs_are_refused_with_file_and_line() {
    let good = urdf(&RoverBuild::default());
    let not_xml = refused("<robot name=\"x\"><link name=\"a\">");
    assert!(not_xml.starts_with("urdf/bad.urdf"), "{not_xml}");

    let massless = refused(&good.replacen("<mass value=\"15\"/>", "<mass value=\"0\"/>", 1));
    assert!(
        massless.starts_with("urdf/bad.urdf:5:") && massless.contains("`body`"),
        "{massless}"
    );

    let orphan = refused(&good.replacen(
        "<parent link=\"leg2_ankle\"/>",
        "<parent link=\"leg9_ankle\"/>",
        1,
    ));
    assert!(
        orphan.contains("leg2_wheel") && orphan.contains("leg9_ankle"),
        "{orphan}"
    );
    let line = orphan.split(':').nth(1).unwrap().parse::<usize>().unwrap();
    assert!(
        good.lines()
            .nth(line - 1)
            .unwrap()
            .contains("joint name=\"leg2_wheel\"")
    );

    let bad_mimic =
        refused(&good.replacen("mimic joint=\"leg3_thigh\"", "mimic joint=\"leg3_knee\"", 1));
    assert!(bad_mimic.contains("leg3_knee"), "{bad_mimic}");

    let missing = RobotDescription::load("urdf/none.urdf")
        .unwrap_err()
        .to_string();
    assert!(
        missing.starts_with("urdf/none.urdf: cannot read"),
        "{missing}"
    );
}
