//! The path follower of sec. 3.3.2 on an ideal rover that moves exactly as it is asked: the
//! saturation keeps the motion's shape, epsilon ends the path, and a path whose first waypoint
//! is passed within the lookahead but not within epsilon is still followed to its end.

use mammoth_control::estimator::Estimate;
use mammoth_control::path_follower::{FollowerConfig, PathFollower, Waypoint};
use mammoth_control::teleop::{HeightMode, TeleopInput};
use mammoth_kinematics::{BodyPose, LEG_COUNT, RoverState};
use nalgebra::{Vector4, Vector6};

fn estimate(x: f64, y: f64, yaw: f64, clearance: f64) -> Estimate {
    Estimate {
        state: RoverState::uniform(BodyPose::new(x, y, 0.7, 0.0, 0.0, yaw), 0.0, 0.5),
        leg_rates: [Vector4::zeros(); LEG_COUNT],
        wheel_rates: [0.0; LEG_COUNT],
        body_rates: Vector6::zeros(),
        clearance,
        thigh_forces: [0.0; LEG_COUNT],
        position_sigma: 0.05,
        yaw_sigma: 0.02,
        time: 0.0,
    }
}

fn waypoint(x: f64, y: f64, yaw_deg: f64) -> Waypoint {
    Waypoint {
        position: [x, y],
        height: 0.7,
        yaw: yaw_deg.to_radians(),
        hips: [0.0; LEG_COUNT],
        raised: None,
    }
}

fn config() -> FollowerConfig {
    FollowerConfig {
        max_speed: 0.1,
        max_yaw_rate: 5f64.to_radians(),
        ..FollowerConfig::default()
    }
}

/// Move the ideal rover by one request for `dt`.
fn integrate(e: &mut Estimate, input: &TeleopInput, dt: f64) {
    let p = &mut e.state.pose;
    p.position.x += input.velocity[0] * dt;
    p.position.y += input.velocity[1] * dt;
    p.yaw += input.yaw_rate * dt;
    if let HeightMode::Hold(z) = input.height {
        e.clearance = z;
    }
    for (leg, goal) in e.state.legs.iter_mut().zip(&input.hips) {
        let step = goal.max_rate * dt;
        leg.hip += (goal.position - leg.hip).clamp(-step, step);
    }
}

#[test]
fn the_largest_rate_saturates_and_the_others_scale_with_it() {
    let mut follower = PathFollower::new(vec![waypoint(3.0, 4.0, 30.0)], config());
    let input = follower.step(&estimate(0.0, 0.0, 0.0, 0.7), 0.05).unwrap();
    let speed = input.velocity[0].hypot(input.velocity[1]);
    // Errors: 5 m of translation (P gain 1: 5 m/s) and 30 deg of yaw (0.52 rad/s); the speed
    // is the worst offender (50x its limit) and sets the factor.
    assert!((speed - 0.1).abs() < 1e-12, "{speed}");
    assert!((input.velocity[1] / input.velocity[0] - 4.0 / 3.0).abs() < 1e-12);
    let expected_yaw_rate = 30f64.to_radians() / 50.0;
    assert!((input.yaw_rate - expected_yaw_rate).abs() < 1e-12);
}

#[test]
fn a_waypoint_within_epsilon_is_reached_and_the_path_ends() {
    let mut follower = PathFollower::new(vec![waypoint(1.0, 1.0, 0.0)], config());
    assert!(
        follower
            .step(&estimate(1.0, 0.93, 0.0, 0.7), 0.05)
            .is_some()
    );
    assert!(!follower.done());
    assert!(
        follower
            .step(&estimate(1.0, 0.98, 0.01, 0.69), 0.05)
            .is_none(),
        "0.02 m + 0.01 rad + 0.01 m is within epsilon 0.05"
    );
    assert!(follower.done());
}

#[test]
fn a_waypoint_passed_within_the_lookahead_does_not_hold_the_rover_back() {
    // Sideways with a yaw change after a straight leg: the rover turns towards the second
    // waypoint's yaw while still short of the first by more than epsilon.
    let path = vec![waypoint(0.4, 0.0, 0.0), waypoint(0.4, 0.3, 10.0)];
    let mut follower = PathFollower::new(path, config());
    let mut e = estimate(0.0, 0.0, 0.0, 0.7);
    let dt = 0.05;
    let mut t = 0.0;
    while let Some(input) = follower.step(&e, dt) {
        integrate(&mut e, &input, dt);
        t += dt;
        assert!(t < 30.0, "not done after 30 s: at {:?}", e.state.pose);
    }
    let p = &e.state.pose;
    let error = (p.position.x - 0.4).hypot(p.position.y - 0.3) + (p.yaw - 10f64.to_radians()).abs();
    assert!(error < 0.05, "{error}");
    // 0.7 m at 0.1 m/s with the slow-down of the P gain near the end.
    assert!(t < 15.0, "{t} s");
}

#[test]
fn a_leg_is_set_down_where_the_plan_sets_it_down_before_the_path_goes_on() {
    // Leg 3 lifted at (0, 0), carried to (0.3, 0), set down there, then on to (0.6, 0). The set
    // down at (0.3, 0) has the same pose as the waypoint after it, so without the stance gate
    // the follower counts that one as nearer and goes on with the wheel still in the air.
    let raised = |x: f64, q: f64| Waypoint {
        raised: Some((2, q)),
        ..waypoint(x, 0.0, 0.0)
    };
    let path = vec![
        waypoint(0.0, 0.0, 0.0),
        raised(0.0, -0.4),
        raised(0.3, -0.4),
        raised(0.3, 0.5),
        waypoint(0.3, 0.0, 0.0),
        waypoint(0.6, 0.0, 0.0),
    ];
    let mut follower = PathFollower::new(path, config());
    let mut e = estimate(0.0, 0.0, 0.0, 0.7);
    let mut lowered_at = None;
    let mut past_set_down_with_leg_up = false;
    let mut thigh_when_moving = None;
    for k in 0..4000 {
        let Some(input) = follower.step(&e, 0.05) else {
            break;
        };
        integrate(&mut e, &input, 0.05);
        if e.state.pose.position.x > 0.05 {
            thigh_when_moving.get_or_insert(e.state.legs[2].thigh);
        }
        // The raised thigh moves towards its goal at 0.2 rad/s; a leg on the ground sits at 0.5.
        let thigh = &mut e.state.legs[2].thigh;
        match input.raised {
            Some((2, goal)) => *thigh += (goal - *thigh).clamp(-0.01, 0.01),
            _ => {
                if (*thigh - 0.5).abs() > 0.015 {
                    past_set_down_with_leg_up = true;
                }
                lowered_at.get_or_insert(k);
            }
        }
    }
    assert!(follower.done());
    assert!(lowered_at.is_some());
    let lifted = thigh_when_moving.unwrap();
    assert!(
        lifted < -0.35,
        "the body moved with the thigh at {lifted} rad"
    );
    assert!(
        !past_set_down_with_leg_up,
        "the follower let the leg down unfinished"
    );
    assert!((e.state.pose.position.x - 0.6).abs() < 0.05);
}
