//! What the face publishes, built from the twin and the controller: the joint states, the links'
//! transforms, odometry from the estimator and from the twin's truth, the IMU, the depth cloud
//! and the actuators' power. Pure functions of their inputs, so they are tested without DDS.

use mammoth_control::estimator::Estimate;
use mammoth_control::messages::ImuSample;
use mammoth_kinematics::{BodyPose, Frame, LEG_COUNT, euler_rate_matrix};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

use super::messages::{
    Covariance6, Float64MultiArray, Header, Imu, JointState, MultiArrayDimension, MultiArrayLayout,
    Odometry, Pose, PoseWithCovariance, Quaternion, TransformStamped, Twist, TwistWithCovariance,
};
use crate::twin::sensors::SensorNoise;
use crate::twin::{ActuatorId, ActuatorRole, RobotDescription, Twin};

/// The base link: the URDF's root link, the body frame B.
pub const BASE_FRAME: &str = "body";
/// The estimator's fixed frame (REP 105's odom).
pub const ODOM_FRAME: &str = "odom";
/// The twin's world frame, the Mars Lab's I, root of the ground-truth tree.
pub const WORLD_FRAME: &str = "world";
/// The body as the twin truly has it, a child of [`WORLD_FRAME`].
pub const TRUTH_FRAME: &str = "ground_truth/body";
/// The RGB-D camera's optical frame (z along the axis, x right, y down: REP 103's `_optical`).
pub const CAMERA_FRAME: &str = "camera_depth_optical_frame";

/// The movable joints of the URDF the face reports, in the URDF's order: per leg the hip, the
/// thigh, the parallelogram's passive lower thigh, the steering and the wheel.
pub fn joint_names() -> Vec<String> {
    (0..LEG_COUNT)
        .flat_map(|leg| {
            ["hip", "thigh", "lower_thigh", "steer", "wheel"].map(|j| format!("leg{}_{j}", leg + 1))
        })
        .collect()
}

/// The joint states at time `t` (s): the twin's joint positions and speeds, and each joint's
/// effort from its actuator model (N m): a servo's output torque; for a thigh the ballscrew's
/// axial load times ds/dq_U (virtual work through the triangle of app. A.5); 0 for the passive
/// lower thigh.
pub fn joint_state(twin: &Twin, t: f64) -> JointState {
    let g = &twin.build().geometry;
    let mut state = JointState {
        header: Header::new(t, ""),
        name: joint_names(),
        ..JointState::default()
    };
    for leg in 0..LEG_COUNT {
        for role in [ActuatorRole::Hip, ActuatorRole::Thigh] {
            let id = ActuatorId::new(leg, role);
            let q = twin.joint_position(id);
            state.position.push(q);
            state.velocity.push(twin.joint_velocity(id));
            state.effort.push(match twin.servo(id) {
                Some(servo) => servo.torque(),
                None => twin.thigh_load(leg) * g.thigh_triangle.stroke_per_radian(q),
            });
        }
        state.position.push(twin.lower_thigh_position(leg));
        state.velocity.push(twin.lower_thigh_velocity(leg));
        state.effort.push(0.0);
        for role in [ActuatorRole::Steer, ActuatorRole::Wheel] {
            let id = ActuatorId::new(leg, role);
            state.position.push(twin.joint_position(id));
            state.velocity.push(twin.joint_velocity(id));
            state
                .effort
                .push(twin.servo(id).map_or(0.0, |s| s.torque()));
        }
    }
    state
}

/// A frame of the kinematics crate as an isometry.
fn isometry(f: &Frame) -> Isometry3<f64> {
    let r = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(&f.rotation));
    Isometry3::from_parts(Translation3::from(f.position), r)
}

/// One transform, `child` in `parent` at `t` (s).
pub fn transform(t: f64, parent: &str, child: &str, iso: &Isometry3<f64>) -> TransformStamped {
    TransformStamped {
        header: Header::new(t, parent),
        child_frame_id: child.to_owned(),
        transform: iso.into(),
    }
}

/// Every URDF joint's child link in its parent link at `t` (s), from the twin's link poses: the
/// tree a robot_state_publisher would give, so rviz2 needs none.
pub fn link_transforms(
    description: &RobotDescription,
    twin: &Twin,
    t: f64,
) -> Vec<TransformStamped> {
    let frames: Vec<Isometry3<f64>> = twin.link_frames().iter().map(isometry).collect();
    description
        .joints
        .iter()
        .map(|j| {
            let relative = frames[j.parent].inv_mul(&frames[j.child]);
            transform(
                t,
                &description.links[j.parent].name,
                &description.links[j.child].name,
                &relative,
            )
        })
        .collect()
}

/// The body's pose as an isometry (eq. A.16).
pub fn pose_isometry(pose: &BodyPose) -> Isometry3<f64> {
    isometry(&Frame {
        position: pose.position,
        rotation: pose.rotation(),
    })
}

/// A body velocity in the body frame: `velocity` (m/s) and `omega` (rad/s) given in I, turned
/// by the body's rotation `r`.
fn body_twist(r: &Matrix3<f64>, velocity: &Vector3<f64>, omega: &Vector3<f64>) -> Twist {
    Twist {
        linear: (r.transpose() * velocity).into(),
        angular: (r.transpose() * omega).into(),
    }
}

/// The estimator's odometry at `t` (s): the pose in [`ODOM_FRAME`] with its position and yaw
/// sigmas and the IMU's tilt noise, the twist in the body frame from its body rates (Euler rates
/// to omega by eq. A.8).
pub fn estimated_odometry(estimate: &Estimate, noise: &SensorNoise, t: f64) -> Odometry {
    let pose = &estimate.state.pose;
    let iso = pose_isometry(pose);
    let rates = &estimate.body_rates;
    let v = Vector3::new(rates[0], rates[1], rates[2]);
    let omega =
        euler_rate_matrix(pose.roll, pose.pitch) * Vector3::new(rates[3], rates[4], rates[5]);
    let s2 = estimate.position_sigma.powi(2);
    let t2 = noise.imu_tilt.powi(2);
    let y2 = estimate.yaw_sigma.powi(2);
    Odometry {
        header: Header::new(t, ODOM_FRAME),
        child_frame_id: BASE_FRAME.to_owned(),
        pose: PoseWithCovariance {
            pose: Pose {
                position: iso.translation.vector.into(),
                orientation: iso.rotation.into(),
            },
            covariance: Covariance6::diagonal([s2, s2, s2, t2, t2, y2]),
        },
        twist: TwistWithCovariance {
            twist: body_twist(&pose.rotation(), &v, &omega),
            covariance: Covariance6::default(),
        },
    }
}

/// The twin's true body pose and velocity at `t` (s), in [`WORLD_FRAME`], exact (zero
/// covariance).
pub fn true_odometry(twin: &Twin, t: f64) -> Odometry {
    let pose = twin.body_pose();
    let iso = pose_isometry(&pose);
    let (v, omega) = twin.body_velocity();
    Odometry {
        header: Header::new(t, WORLD_FRAME),
        child_frame_id: TRUTH_FRAME.to_owned(),
        pose: PoseWithCovariance {
            pose: Pose {
                position: iso.translation.vector.into(),
                orientation: iso.rotation.into(),
            },
            covariance: Covariance6::default(),
        },
        twist: TwistWithCovariance {
            twist: body_twist(&pose.rotation(), &v, &omega),
            covariance: Covariance6::default(),
        },
    }
}

/// The odometry's pose as a transform (parent: its header's frame, child: its child frame).
pub fn odometry_transform(odometry: &Odometry) -> TransformStamped {
    let p = &odometry.pose.pose;
    TransformStamped {
        header: odometry.header.clone(),
        child_frame_id: odometry.child_frame_id.clone(),
        transform: super::messages::Transform {
            translation: p.position,
            rotation: p.orientation,
        },
    }
}

/// A 3 x 3 diagonal covariance of `sigma` on every axis (row-major).
fn diagonal3(sigma: [f64; 3]) -> [f64; 9] {
    let mut c = [0.0; 9];
    for (i, s) in sigma.into_iter().enumerate() {
        c[4 * i] = s * s;
    }
    c
}

/// The IMU's sample (its stamp, body frame), with the sensor's noise as covariances.
pub fn imu(sample: &ImuSample, noise: &SensorNoise) -> Imu {
    let [roll, pitch, yaw] = sample.attitude;
    let q = pose_isometry(&BodyPose::new(0.0, 0.0, 0.0, roll, pitch, yaw)).rotation;
    Imu {
        header: Header::new(sample.stamp, BASE_FRAME),
        orientation: Quaternion::from(q),
        orientation_covariance: diagonal3([noise.imu_tilt, noise.imu_tilt, noise.imu_yaw]),
        angular_velocity: sample.angular_rate.into(),
        angular_velocity_covariance: diagonal3([noise.gyro; 3]),
        linear_acceleration: sample.acceleration.into(),
        linear_acceleration_covariance: diagonal3([noise.accelerometer; 3]),
    }
}

/// The names of the 16 actuators, in the order of [`actuator_power`]'s rows.
pub fn actuator_names() -> Vec<String> {
    ActuatorId::ALL.iter().map(ActuatorId::name).collect()
}

/// The electrical power (W) and energy so far (J) of each actuator: a 16 x 2 array, row-major,
/// rows in [`actuator_names`]'s order (`leg1_hip` ... `leg4_wheel`), labelled in its layout.
/// `energy` is [`Twin::energy_by_actuator`] now, `before` the same `dt` (s) earlier: the power is
/// the mean over that span of the integrated current times voltage (eq. 5.1's integrand).
pub fn actuator_power(energy: &[(String, f64)], before: &[f64], dt: f64) -> Float64MultiArray {
    let data = energy
        .iter()
        .zip(before)
        .flat_map(|((_, e), e0)| [if dt > 0.0 { (e - e0) / dt } else { 0.0 }, *e])
        .collect();
    let n = energy.len() as u32;
    Float64MultiArray {
        layout: MultiArrayLayout {
            dim: vec![
                MultiArrayDimension {
                    label: "actuator".into(),
                    size: n,
                    stride: 2 * n,
                },
                MultiArrayDimension {
                    label: "power_w,energy_j".into(),
                    size: 2,
                    stride: 2,
                },
            ],
            data_offset: 0,
        },
        data,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::twin::{RoverBuild, StartState};

    fn twin() -> Twin {
        let mut twin = Twin::new(
            crate::default_world(),
            &crate::default_robot(),
            RoverBuild::default(),
            &StartState::table_7_1(),
            1,
        )
        .unwrap();
        twin.advance(0.2);
        twin
    }

    #[test]
    fn joint_states_name_every_movable_urdf_joint_with_the_twins_positions() {
        let description = crate::default_robot();
        let twin = twin();
        let js = joint_state(&twin, 0.2);
        let mut movable: Vec<&str> = description
            .joints
            .iter()
            .filter(|j| j.kind != crate::twin::robot_description::JointKind::Fixed)
            .map(|j| j.name.as_str())
            .collect();
        let mut named: Vec<&str> = js.name.iter().map(String::as_str).collect();
        movable.sort_unstable();
        named.sort_unstable();
        assert_eq!(named, movable);
        assert_eq!(js.position.len(), js.name.len());
        assert_eq!(js.velocity.len(), js.name.len());
        assert_eq!(js.effort.len(), js.name.len());
        let at = |n: &str| js.position[js.name.iter().position(|x| x == n).unwrap()];
        let thigh = twin.joint_position(ActuatorId::new(2, ActuatorRole::Thigh));
        assert_eq!(at("leg3_thigh"), thigh);
        // The parallelogram: q_Lo = -q_U.
        assert!((at("leg3_lower_thigh") + thigh).abs() < 1e-3);
        // Standing, the thighs carry the weight: torques, not zero. (Which thighs: four wheels
        // are one too many, and with the drives' backlash the load settles on a diagonal pair.)
        let carried = (1..=4)
            .map(|leg| {
                let name = format!("leg{leg}_thigh");
                js.effort[js.name.iter().position(|x| *x == name).unwrap()]
            })
            .filter(|e| e.abs() > 10.0)
            .count();
        assert!(carried >= 2, "{:?}", js.effort);
    }

    #[test]
    fn the_link_transforms_compose_back_to_the_twins_link_poses() {
        let description = crate::default_robot();
        let twin = twin();
        let frames = twin.link_frames();
        let transforms = link_transforms(&description, &twin, 0.2);
        assert_eq!(transforms.len(), description.joints.len());
        let iso = |t: &TransformStamped| {
            let (p, q) = (t.transform.translation, t.transform.rotation);
            Isometry3::from_parts(
                Translation3::new(p.x, p.y, p.z),
                UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z)),
            )
        };
        // Walking the tree from the body's true pose reaches every link's true pose.
        let mut world = vec![None; frames.len()];
        world[0] = Some(isometry(&frames[0]));
        for (j, t) in description.joints.iter().zip(&transforms) {
            assert_eq!(t.header.frame_id, description.links[j.parent].name);
            assert_eq!(t.child_frame_id, description.links[j.child].name);
            world[j.child] = Some(world[j.parent].unwrap() * iso(t));
        }
        for (got, want) in world.iter().zip(&frames) {
            let got = got.unwrap();
            assert!((got.translation.vector - want.position).norm() < 1e-9);
            assert!((got.rotation.to_rotation_matrix().matrix() - want.rotation).norm() < 1e-9);
        }
    }

    #[test]
    fn odometry_turns_world_rates_into_the_body_frame() {
        let pose = BodyPose::new(1.0, 2.0, 0.7, 0.0, 0.0, 90f64.to_radians());
        let mut e = Estimate {
            state: mammoth_kinematics::RoverState::uniform(pose, 0.0, 0.75),
            leg_rates: [nalgebra::Vector4::zeros(); LEG_COUNT],
            wheel_rates: [0.0; LEG_COUNT],
            body_rates: nalgebra::Vector6::zeros(),
            clearance: 0.7,
            thigh_forces: [0.0; LEG_COUNT],
            position_sigma: 0.05,
            yaw_sigma: 0.02,
            time: 3.0,
        };
        // Moving along +y of I at 0.1 m/s, turning at 0.2 rad/s.
        e.body_rates[1] = 0.1;
        e.body_rates[5] = 0.2;
        let o = estimated_odometry(&e, &SensorNoise::default(), 3.0);
        let tw = o.twist.twist;
        assert!((tw.linear.x - 0.1).abs() < 1e-12 && tw.linear.y.abs() < 1e-12);
        assert!((tw.angular.z - 0.2).abs() < 1e-12);
        let q = o.pose.pose.orientation;
        assert!((q.z - 0.5f64.sqrt()).abs() < 1e-12 && (q.w - 0.5f64.sqrt()).abs() < 1e-12);
        assert!((o.pose.covariance.0[0] - 0.0025).abs() < 1e-15);
        assert_eq!(
            (o.header.frame_id.as_str(), o.child_frame_id.as_str()),
            ("odom", "body")
        );
    }

    #[test]
    fn actuator_power_is_the_energys_rate_in_a_labelled_16_by_2_array() {
        let energy: Vec<(String, f64)> = actuator_names()
            .into_iter()
            .enumerate()
            .map(|(i, n)| (n, 10.0 + i as f64))
            .collect();
        let before: Vec<f64> = (0..16).map(|i| 5.0 + i as f64).collect();
        let a = actuator_power(&energy, &before, 0.25);
        assert_eq!(a.data.len(), 32);
        assert_eq!(&a.data[..4], &[20.0, 10.0, 20.0, 11.0]);
        assert_eq!(a.layout.dim[0].size, 16);
        assert_eq!(a.layout.dim[1].label, "power_w,energy_j");
        assert_eq!(actuator_names()[0], "leg1_hip");
    }
}
