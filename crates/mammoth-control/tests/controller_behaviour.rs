#![allow(clippy::needless_range_loop)] // several per-leg arrays are indexed by leg
//! The controller on synthetic frames: steering and drive, the 45 deg drive hold, the link
//! timeout, the stability floor and the joint limits.

use mammoth_control::actuators::ActuatorRole;
use mammoth_control::controller::{Controller, ControllerConfig, StopReason, Stream, Task};
use mammoth_control::messages::{LinearSensor, RotarySensor, SensorFrame, rotary_index};
use mammoth_control::teleop::{HeightMode, HipGoal, TeleopInput};
use mammoth_kinematics::{BodyPose, LEG_COUNT, RoverGeometry, RoverState};

/// A frame of the rover standing at Table 7.1's start with every ankle at `steer`, sampled at
/// `t`.
fn frame(steer: [f64; LEG_COUNT], t: f64) -> SensorFrame {
    let g = RoverGeometry::mammoth();
    let pose = BodyPose::new(4.5, 4.0, 0.7, 0.0, 0.0, 0.0);
    let solved = g
        .solve_thighs_on_terrain(&pose, [0.0; 4], steer, |_, _| 0.0)
        .unwrap();
    let mut f = SensorFrame::default();
    for leg in 0..LEG_COUNT {
        for role in ActuatorRole::ROTARY {
            f.rotary[rotary_index(leg, role)] = RotarySensor {
                position: if role == ActuatorRole::Steer {
                    steer[leg]
                } else {
                    0.0
                },
                velocity: 0.0,
                mobility_stamp: t,
                temperature: 25.0,
                current: 0.1,
                voltage: 24.0,
                status_stamp: t,
            };
        }
        f.linear[leg] = LinearSensor {
            stroke: g.thigh_triangle.stroke_from_angle(solved[leg].thigh),
            current: 0.05,
            voltage: 24.0,
            force: 300.0,
            stamp: t,
        };
    }
    f.imu.stamp = t;
    f.localisation.position = [4.5, 4.0, 0.7];
    f.localisation.stamp = t;
    f
}

fn drive(velocity: [f64; 2], yaw_rate: f64) -> Task {
    Task::Teleop(TeleopInput {
        velocity,
        yaw_rate,
        hips: [HipGoal {
            position: 0.0,
            max_rate: 0.1,
        }; LEG_COUNT],
        height: HeightMode::Keep,
        raised: None,
    })
}

fn deg(d: f64) -> f64 {
    d.to_radians()
}

#[test]
fn forward_driving_steers_each_ankle_to_its_nearest_heading_and_drives_the_wheels() {
    // Ankles already at the straight-ahead angles of eq. (4.21), or their 180 deg twins.
    let steer = [deg(-45.0), deg(45.0), deg(-45.0), deg(45.0)];
    let mut c = Controller::new(RoverGeometry::mammoth(), ControllerConfig::default());
    c.set_task(drive([0.1, 0.0], 0.0), 0.0);
    let cmd = c.step(0.05, &frame(steer, 0.05)).unwrap();
    for leg in 0..LEG_COUNT {
        let s = cmd.rotary[rotary_index(leg, ActuatorRole::Steer)];
        assert!(
            (s.position - steer[leg]).abs() < deg(1.0),
            "leg {}: {}",
            leg + 1,
            s.position
        );
        assert!(
            (s.velocity - deg(60.0)).abs() < 1e-12,
            "the 60 deg/s ankle limit"
        );
        let w = cmd.rotary[rotary_index(leg, ActuatorRole::Wheel)].velocity;
        // 0.1 m/s over L7 = 0.1 m; legs 3-4 steer to the twins and drive backwards.
        let want = if leg < 2 { 1.0 } else { -1.0 };
        assert!((w - want).abs() < 1e-3, "leg {} wheel {w}", leg + 1);
    }
}

#[test]
fn a_wheel_is_not_driven_while_its_ankle_has_45_deg_or_more_to_turn() {
    let mut c = Controller::new(RoverGeometry::mammoth(), ControllerConfig::default());
    c.set_task(drive([0.1, 0.0], 0.0), 0.0);
    // From these angles every ankle has 55 deg to go to its nearer straight-ahead heading.
    let start = [deg(10.0), deg(-10.0), deg(10.0), deg(-10.0)];
    let cmd = c.step(0.05, &frame(start, 0.05)).unwrap();
    for leg in 0..LEG_COUNT {
        assert_eq!(
            cmd.rotary[rotary_index(leg, ActuatorRole::Wheel)].velocity,
            0.0
        );
        let target = cmd.rotary[rotary_index(leg, ActuatorRole::Steer)].position;
        assert!(((target - start[leg]).abs() - deg(55.0)).abs() < deg(1.0));
    }
    // With 35 deg to go (the ankles at -10, 10, -10, 10 deg) the wheels are driven.
    let near = start.map(|s| -s);
    let cmd = c.step(0.06, &frame(near, 0.06)).unwrap();
    for leg in 0..LEG_COUNT {
        assert!(
            cmd.rotary[rotary_index(leg, ActuatorRole::Wheel)]
                .velocity
                .abs()
                > 0.5
        );
    }
    // A spot turn needs no steering from q_S = 0: the wheels roll at once.
    c.set_task(drive([0.0, 0.0], 0.1), 0.1);
    let cmd = c.step(0.1, &frame([0.0; 4], 0.1)).unwrap();
    for leg in 0..LEG_COUNT {
        let w = cmd.rotary[rotary_index(leg, ActuatorRole::Wheel)].velocity;
        assert!(w.abs() > 0.5, "leg {} wheel {w}", leg + 1);
    }
}

#[test]
fn silence_longer_than_the_timeout_stops_every_joint_within_one_cycle() {
    let steer = [deg(-45.0), deg(45.0), deg(-45.0), deg(45.0)];
    let mut c = Controller::new(RoverGeometry::mammoth(), ControllerConfig::default());
    c.set_task(drive([0.1, 0.0], 0.0), 0.0);
    let f = frame(steer, 1.0);
    assert!(c.step(1.0, &f).unwrap().rotary[2].velocity != 0.0);
    // Nothing new arrives; 0.45 s later it still drives, 0.55 s later it stops.
    assert!(c.status().stop.is_none());
    assert!(c.step(1.45, &f).unwrap().rotary[2].velocity != 0.0);
    let stopped = c.step(1.55, &f).unwrap();
    assert!(matches!(
        c.status().stop,
        Some(StopReason::LinkTimeout { silence, .. }) if silence > 0.5
    ));
    for leg in 0..LEG_COUNT {
        assert_eq!(
            stopped.rotary[rotary_index(leg, ActuatorRole::Wheel)].velocity,
            0.0
        );
        let steer_cmd = stopped.rotary[rotary_index(leg, ActuatorRole::Steer)];
        assert!(
            (steer_cmd.position - steer[leg]).abs() < 1e-9,
            "held where it is"
        );
    }
}

#[test]
fn a_live_imu_does_not_hide_a_dead_rotary_or_linear_stream() {
    let steer = [deg(-45.0), deg(45.0), deg(-45.0), deg(45.0)];
    for (dead, stream) in [("rotary", Stream::Rotary), ("linear", Stream::Linear)] {
        let mut c = Controller::new(RoverGeometry::mammoth(), ControllerConfig::default());
        c.set_task(drive([0.1, 0.0], 0.0), 0.0);
        let mut f = frame(steer, 1.0);
        assert!(c.step(1.0, &f).unwrap().rotary[2].velocity != 0.0);
        // The IMU and the localisation go on; the encoders (or the thighs) freeze at t = 1 s.
        let mut stop_at = None;
        for k in 1..=20 {
            let t = 1.0 + 0.05 * f64::from(k);
            f.imu.stamp = t;
            f.localisation.stamp = t;
            if dead == "rotary" {
                f.linear.iter_mut().for_each(|l| l.stamp = t);
            } else {
                f.rotary.iter_mut().for_each(|r| {
                    r.mobility_stamp = t;
                    r.status_stamp = t;
                });
            }
            let cmd = c.step(t, &f).unwrap();
            if let Some(StopReason::LinkTimeout { stream: s, .. }) = c.status().stop {
                assert_eq!(s, stream, "{dead}");
                assert!(
                    (0..LEG_COUNT).all(|leg| cmd.rotary[rotary_index(leg, ActuatorRole::Wheel)]
                        .velocity
                        == 0.0)
                );
                stop_at.get_or_insert(t);
            }
        }
        let at = stop_at.unwrap_or_else(|| panic!("a dead {dead} stream did not stop the rover"));
        assert!(
            (1.5..=1.55 + 1e-9).contains(&at),
            "{dead}: stopped at {at} s"
        );
    }
}

#[test]
fn below_the_stability_floor_motion_stops() {
    let steer = [deg(-45.0), deg(45.0), deg(-45.0), deg(45.0)];
    let config = ControllerConfig {
        beta_min: deg(60.0), // the start stance has 52.8 deg
        ..ControllerConfig::default()
    };
    let mut c = Controller::new(RoverGeometry::mammoth(), config);
    c.set_task(drive([0.1, 0.0], 0.0), 0.0);
    let cmd = c.step(0.05, &frame(steer, 0.05)).unwrap();
    assert!(
        matches!(c.status().stop, Some(StopReason::Stability(b)) if (b.to_degrees() - 52.8).abs() < 0.5)
    );
    for leg in 0..LEG_COUNT {
        assert_eq!(
            cmd.rotary[rotary_index(leg, ActuatorRole::Wheel)].velocity,
            0.0
        );
    }
}

#[test]
fn a_leg_raised_below_the_stability_floor_is_held_where_it_is() {
    // With the hips at 0 the centre of mass sits on the diagonal between legs 1 and 3: lifting
    // leg 4 leaves beta at about 0, below the 3 deg floor, so the thigh must not go on rising.
    let steer = [deg(-45.0), deg(45.0), deg(-45.0), deg(45.0)];
    let mut c = Controller::new(RoverGeometry::mammoth(), ControllerConfig::default());
    let mut input = match drive([0.0, 0.0], 0.0) {
        Task::Teleop(i) => i,
        _ => unreachable!(),
    };
    input.raised = Some((3, deg(-20.0)));
    c.set_task(Task::Teleop(input), 0.0);
    let f = frame(steer, 0.05);
    let cmd = c.step(0.05, &f).unwrap();
    assert!(
        matches!(c.status().stop, Some(StopReason::Stability(b)) if b.to_degrees() < 3.0),
        "{:?}",
        c.status().stop
    );
    let held = f.linear[3].stroke;
    assert!(
        (cmd.linear[3].stroke - held).abs() < 1e-3,
        "leg 4's thigh commanded to {} mm from {} mm",
        cmd.linear[3].stroke * 1e3,
        held * 1e3
    );
}

#[test]
fn no_command_goes_past_a_joint_limit() {
    let g = RoverGeometry::mammoth();
    let mut c = Controller::new(g.clone(), ControllerConfig::default());
    c.set_task(
        Task::Teleop(TeleopInput {
            velocity: [0.0; 2],
            yaw_rate: 0.0,
            hips: [HipGoal {
                position: deg(200.0),
                max_rate: 10.0,
            }; LEG_COUNT],
            height: HeightMode::Hold(5.0),
            raised: None,
        }),
        0.0,
    );
    let cmd = c.step(0.05, &frame([0.0; 4], 0.05)).unwrap();
    let t = &g.thigh_triangle;
    for leg in 0..LEG_COUNT {
        let hip = cmd.rotary[rotary_index(leg, ActuatorRole::Hip)];
        assert!(hip.position <= g.limits.hip_max + 1e-12);
        let l = cmd.linear[leg];
        assert!(l.stroke <= t.stroke_from_angle(g.limits.thigh_max) + 1e-12);
        assert!(l.speed <= 0.0112 + 1e-12);
    }
    let _ = RoverState::default();
}
