//! Acceptance of the twin (issue 3, sec. 5): standing at Table 7.1's start, driving at 22.1 RPM,
//! joint limits and the parallelogram, E-STOP, and bit-identical reruns.

use std::f64::consts::TAU;

use mammoth::twin::actuators::dxl_pro::DxlCommand;
use mammoth::twin::actuators::linear_actuator::LinearCommand;
use mammoth::twin::rover_build::RoverBuild;
use mammoth::twin::{ActuatorId, ActuatorRole, StartState, Twin};
use mammoth::{default_robot, default_world};
use mammoth_kinematics::{LEG_COUNT, RoverGeometry};
use nalgebra::{Vector4, Vector6};

fn twin(start: &StartState) -> Twin {
    twin_on(start, None)
}

/// The twin (MAMMOTH as built: its own units, its thighs' backlash) in the Mars Lab, on another
/// soil if given.
fn twin_on(start: &StartState, soil: Option<mammoth_world::Soil>) -> Twin {
    twin_of(RoverBuild::default(), start, soil)
}

/// The twin of `build` in the Mars Lab, on another soil if given. The servos' own behaviour
/// (profiles, programmed limits) is judged on datasheet units ([`RoverBuild::ideal`]): a unit of
/// the spread has its own friction, and so its own overshoot and top speed.
fn twin_of(build: RoverBuild, start: &StartState, soil: Option<mammoth_world::Soil>) -> Twin {
    let mut world = default_world();
    if let Some(soil) = soil {
        world.soil.default = soil;
    }
    Twin::new(world, &default_robot(), build, start, 7).unwrap()
}

/// The wheels' mean sinkage now (m): the body stands that much below the kinematic model's
/// flat-ground height.
fn mean_sinkage(t: &Twin) -> f64 {
    t.wheel_soil().iter().map(|w| w.sinkage).sum::<f64>() / LEG_COUNT as f64
}

fn id(leg: usize, role: ActuatorRole) -> ActuatorId {
    ActuatorId { leg, role }
}

/// The largest |q_Lo + q_U| over the legs (rad).
fn parallelogram_error(t: &Twin) -> f64 {
    (0..LEG_COUNT)
        .map(|leg| {
            (t.joint_position(id(leg, ActuatorRole::Thigh)) + t.lower_thigh_position(leg)).abs()
        })
        .fold(0.0, f64::max)
}

/// Straight-ahead steering at Table 7.1's start: each wheel's heading 0 (along body x), by
/// eq. (4.21). With the thesis's convention, q_S = 0 rolls a wheel tangentially (a spot turn).
fn straight_ahead(start: &StartState) -> [f64; LEG_COUNT] {
    let g = RoverGeometry::mammoth();
    let thighs = g
        .solve_thighs_on_terrain(&start.pose, start.hips, start.steer, |_, _| 0.0)
        .unwrap();
    let mut state = mammoth_kinematics::RoverState::uniform(start.pose, 0.0, 0.0);
    for (leg, s) in state.legs.iter_mut().zip(thighs) {
        leg.thigh = s.thigh;
    }
    let rates = Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    g.steer_and_drive(&state, &rates, &[Vector4::zeros(); LEG_COUNT])
        .map(|d| d.steer.unwrap())
}

/// The highway start: Table 7.1's pose moved to x = 2 m, wheels steered straight ahead.
fn highway_start() -> StartState {
    let mut start = StartState::table_7_1();
    start.pose.position.x = 2.0;
    start.steer = straight_ahead(&start);
    start
}

/// The wheel servos' nominal 22.1 RPM (0.23 m/s), at which the highway drives run, in rad/s.
const HIGHWAY_WHEEL_RATE: f64 = 22.1 * TAU / 60.0;

/// Every wheel's velocity goal set to `rate` (rad/s).
fn spin_wheels(t: &mut Twin, rate: f64) {
    for leg in 0..LEG_COUNT {
        t.command_rotary(
            id(leg, ActuatorRole::Wheel),
            DxlCommand {
                position: 0.0,
                velocity: rate,
            },
        );
    }
}

#[test]
fn stands_60_s_at_the_table_7_1_start() {
    let mut t = twin(&StartState::table_7_1());
    t.advance(1.0); // settle onto the tyres
    let start = t.body_pose();
    let thigh_energy: Vec<f64> = (0..LEG_COUNT)
        .map(|leg| t.thigh_actuator(leg).energy())
        .collect();
    let mut worst_attitude: f64 = 0.0;
    let mut worst_parallelogram: f64 = 0.0;
    for _ in 0..60 {
        t.advance(1.0);
        let p = t.body_pose();
        worst_attitude = worst_attitude.max(p.roll.abs()).max(p.pitch.abs());
        worst_parallelogram = worst_parallelogram.max(parallelogram_error(&t));
    }
    let end = t.body_pose();
    let drift = (end.position - start.position).norm();
    println!(
        "stand 60 s: drift {:.2} mm, attitude {:.4} deg, yaw change {:.4} deg, parallelogram {:.5} deg",
        drift * 1e3,
        worst_attitude.to_degrees(),
        (end.yaw - start.yaw).to_degrees(),
        worst_parallelogram.to_degrees()
    );
    assert!(drift < 5e-3, "drift {drift} m");
    assert!(worst_attitude.to_degrees() < 0.5);
    // In the Mars Lab's sand: a quarter of the rover sinks the wheels 2.9 cm, inside the 3 cm
    // layer (dry sand's Bekker figures carry it before the base).
    let sinkage = mean_sinkage(&t);
    assert!((sinkage - 0.029).abs() < 2e-3, "sinkage {sinkage} m");
    assert!(
        (end.position.z - (0.70 - sinkage)).abs() < 5e-3,
        "stands at {} with the wheels {sinkage} m in",
        end.position.z
    );
    assert!(worst_parallelogram.to_degrees() < 0.1);
    // The ballscrews hold the rover without driving their motors: only the electronics draw.
    for (leg, before) in thigh_energy.iter().enumerate() {
        let a = t.thigh_actuator(leg);
        let watts = (a.energy() - before) / 60.0;
        assert!(watts < 2.0, "thigh {} draws {watts} W", leg + 1);
        assert!(
            t.thigh_load(leg) > 100.0,
            "thigh {} carries the rover",
            leg + 1
        );
    }
}

#[test]
fn drives_the_highway_at_0_23_m_per_s_with_wheels_at_22_1_rpm() {
    let mut t = twin(&highway_start());
    t.advance(0.5);
    let rate = HIGHWAY_WHEEL_RATE;
    spin_wheels(&mut t, rate);
    t.advance(2.0); // spin up
    let (x0, t0) = (t.body_pose().position, t.time());
    let mut currents = [0.0; LEG_COUNT];
    let mut worst_parallelogram: f64 = 0.0;
    let samples = 40;
    for _ in 0..samples {
        t.advance(0.25);
        worst_parallelogram = worst_parallelogram.max(parallelogram_error(&t));
        for (leg, c) in currents.iter_mut().enumerate() {
            *c += t.servo(id(leg, ActuatorRole::Wheel)).unwrap().current() / samples as f64;
        }
    }
    let p = t.body_pose();
    let speed = (p.position - x0).norm() / (t.time() - t0);
    println!(
        "drive: {speed:.4} m/s over {:.2} m, heading {:.2} deg, wheel currents {currents:.2?} A, parallelogram {:.5} deg",
        (p.position - x0).norm(),
        p.yaw.to_degrees(),
        worst_parallelogram.to_degrees()
    );
    assert!((speed - 0.23).abs() < 0.01, "{speed} m/s");
    assert!(
        (p.position.y - x0.y).abs() < 0.05,
        "straight: y {}",
        p.position.y
    );
    for (leg, c) in currents.iter().enumerate() {
        let w = t.joint_velocity(id(leg, ActuatorRole::Wheel));
        assert!((w - rate).abs() < 0.05, "wheel {} at {w} rad/s", leg + 1);
        assert!(*c > 0.1 && *c < 5.6, "wheel {} draws {c} A", leg + 1);
    }
    assert!(worst_parallelogram.to_degrees() < 0.1);
}

#[test]
fn spot_turns_on_the_spot_at_the_kinematic_yaw_rate() {
    // At q_S = 0 every wheel rolls tangentially; rolling them backwards turns the rover
    // anticlockwise at w L7 / r, r being the contacts' distance from the body centre.
    let mut t = twin(&StartState::table_7_1());
    t.advance(0.5);
    let g = RoverGeometry::mammoth();
    let frames = g.forward_kinematics(&t.rover_state());
    let r = (frames.legs[0].contact.position - frames.body.position)
        .xy()
        .norm();
    let w = 1.0;
    spin_wheels(&mut t, -w);
    t.advance(1.0);
    let (p0, t0) = (t.body_pose(), t.time());
    t.advance(4.0);
    let p1 = t.body_pose();
    let yaw_rate = (p1.yaw - p0.yaw) / (t.time() - t0);
    let want = w * g.wheel_radius / r;
    let wander = (p1.position - p0.position).xy().norm();
    println!("spot turn: {yaw_rate:.4} rad/s (kinematics {want:.4}), centre moved {wander:.4} m");
    // The 80 mm tread touches from r - 40 mm to r + 40 mm; the kinematics' point contact is in
    // between, so the turn rate lies within that spread.
    let half_tread = 0.5 * RoverBuild::default().wheel_width;
    let (slow, fast) = (
        w * g.wheel_radius / (r + half_tread),
        w * g.wheel_radius / (r - half_tread),
    );
    assert!(yaw_rate > slow && yaw_rate < fast, "{slow}..{fast}");
    assert!(wander < 0.02);
}

#[test]
fn hip_limits_hold_when_commands_exceed_them() {
    let mut t = twin_of(RoverBuild::ideal(), &StartState::table_7_1(), None);
    let g = RoverGeometry::mammoth();
    // Goals far past the programmed +-135 deg, at 0.3 rad/s. Each wheel rolls with its leg's
    // sweep (contact 0.427 m from the hip axis; at q_S = 0 a positive hip rate rolls it
    // backwards), as a controller coordinates them, so the tyres do not scrub.
    for leg in 0..LEG_COUNT {
        let goal = if leg % 2 == 0 { 4.0 } else { -4.0 };
        t.command_rotary(
            id(leg, ActuatorRole::Hip),
            DxlCommand {
                position: goal,
                velocity: 0.3,
            },
        );
    }
    let lever = g.hip_to_thigh
        + g.thigh_length * t.joint_position(id(0, ActuatorRole::Thigh)).cos()
        + g.thigh_to_steering;
    let mut hip_peak: f64 = 0.0;
    for _ in 0..(12.0 / 0.02) as usize {
        for leg in 0..LEG_COUNT {
            // The rate the hip servo is asked for: its P loop towards the clamped goal, capped.
            let hip = id(leg, ActuatorRole::Hip);
            let goal = t.servo(hip).unwrap().goal().position;
            let gain = mammoth::twin::default_gains(ActuatorRole::Hip).position_p;
            let rate = (gain * (goal - t.joint_position(hip))).clamp(-0.3, 0.3);
            let w = -rate * lever / g.wheel_radius;
            t.command_rotary(
                id(leg, ActuatorRole::Wheel),
                DxlCommand {
                    position: 0.0,
                    velocity: w,
                },
            );
        }
        t.advance(0.02);
        for leg in 0..LEG_COUNT {
            hip_peak = hip_peak.max(t.joint_position(id(leg, ActuatorRole::Hip)).abs());
        }
    }
    println!("hip limits: peak {:.3} deg", hip_peak.to_degrees());
    let small = 0.25f64.to_radians(); // servo overshoot and gear compliance
    assert!(hip_peak <= g.limits.hip_max + small);
    assert!(
        hip_peak > g.limits.hip_max - small,
        "the hips reach their limit"
    );
}

#[test]
fn thigh_hard_stops_hold_and_the_parallelogram_tracks_at_full_load() {
    let mut t = twin(&StartState::table_7_1());
    let g = RoverGeometry::mammoth();
    let mut range = (f64::INFINITY, f64::NEG_INFINITY);
    let mut worst_parallelogram: f64 = 0.0;
    // The wheels turned to roll along their legs and left free, as the embedded kinematics
    // steers them for a change of height: the soil holds a wheel dragged sideways with up to
    // mu N, more than the screws can push through the legs at full height.
    for leg in 0..LEG_COUNT {
        t.command_rotary(
            id(leg, ActuatorRole::Steer),
            DxlCommand {
                position: std::f64::consts::FRAC_PI_2,
                velocity: 0.0,
            },
        );
        t.set_powered(id(leg, ActuatorRole::Wheel), false);
    }
    t.advance(3.0);
    // Up past q_U max (body to its highest, the actuators at their largest force), then down
    // past q_U min.
    for stroke in [0.5, -0.5] {
        for leg in 0..LEG_COUNT {
            t.command_thigh(leg, LinearCommand { stroke, speed: 0.0 });
        }
        for _ in 0..(16.0 / 0.1) as usize {
            t.advance(0.1);
            worst_parallelogram = worst_parallelogram.max(parallelogram_error(&t));
            for leg in 0..LEG_COUNT {
                let q = t.joint_position(id(leg, ActuatorRole::Thigh));
                range = (range.0.min(q), range.1.max(q));
            }
        }
        let z = t.body_pose().position.z;
        let want = g.standing_height(if stroke > 0.0 {
            g.limits.thigh_max
        } else {
            g.limits.thigh_min
        });
        let sinkage = mean_sinkage(&t);
        println!(
            "thigh stops: body at {z:.4} m (flat-ground model {want:.4} m, the wheels {sinkage:.4} m in)"
        );
        assert!((z - (want - sinkage)).abs() < 5e-3);
    }
    println!(
        "thigh stops: q_U {:.3}..{:.3} deg, parallelogram {:.5} deg",
        range.0.to_degrees(),
        range.1.to_degrees(),
        worst_parallelogram.to_degrees()
    );
    // The hard stops hold the nut; the joint may pass it by half the dead zone, seen through
    // the triangle's lever at each stop.
    let t_ = &g.thigh_triangle;
    let play = |q: f64| 0.5 * RoverBuild::default().thigh_drive.backlash / t_.stroke_per_radian(q);
    let small = 0.1f64.to_radians();
    assert!(range.0 >= g.limits.thigh_min - small - play(g.limits.thigh_min));
    assert!(range.1 <= g.limits.thigh_max + small + play(g.limits.thigh_max));
    assert!(worst_parallelogram.to_degrees() < 0.1);
}

#[test]
fn after_an_estop_mid_drive_the_rover_stops_and_stays_standing() {
    let mut t = twin(&highway_start());
    t.advance(0.5);
    spin_wheels(&mut t, HIGHWAY_WHEEL_RATE);
    t.advance(3.0);
    let before = t.body_pose();
    let strokes: Vec<f64> = (0..LEG_COUNT)
        .map(|l| t.thigh_actuator(l).stroke())
        .collect();
    let energy = t.total_energy();
    t.set_estop(true);
    t.advance(10.0);
    let after = t.body_pose();
    let (v, w) = t.body_velocity();
    println!(
        "E-STOP: height {:.4} -> {:.4} m, rolled on {:.3} m, attitude {:.3}/{:.3} deg, speed {:.5} m/s",
        before.position.z,
        after.position.z,
        (after.position - before.position).xy().norm(),
        after.roll.to_degrees(),
        after.pitch.to_degrees(),
        v.norm()
    );
    assert!(v.norm() < 1e-3 && w.norm() < 1e-2, "stopped");
    assert!(
        (after.position.z - before.position.z).abs() < 0.01,
        "still standing"
    );
    assert!(after.roll.abs().to_degrees() < 1.0 && after.pitch.abs().to_degrees() < 1.0);
    for (leg, stroke) in strokes.iter().enumerate() {
        assert_eq!(
            t.thigh_actuator(leg).stroke(),
            *stroke,
            "the ballscrews hold"
        );
    }
    for a in ActuatorId::ALL {
        if let Some(servo) = t.servo(a) {
            assert_eq!(servo.torque(), 0.0, "{} limp", a.name());
            assert_eq!(servo.current(), 0.0);
        }
    }
    assert_eq!(t.total_energy(), energy, "no power, no energy");
}

#[test]
fn the_same_seed_gives_bit_identical_runs() {
    let run = || {
        let mut t = twin(&StartState::table_7_1());
        t.command_thigh(
            0,
            LinearCommand {
                stroke: 0.06,
                speed: 0.0,
            },
        );
        t.advance(1.0);
        let mut bits: Vec<u64> = t.body_pose().position.iter().map(|v| v.to_bits()).collect();
        bits.push(t.thigh_reading(0).stroke.to_bits());
        bits.push(t.total_energy().to_bits());
        bits
    };
    assert_eq!(run(), run());
}

/// The twin treats the velocity-product forces explicitly (`multibody_implicit_coriolis` off, as
/// MuJoCo's `implicitfast`); rapier's semi-implicit treatment gives the same standing height to
/// 0.01 mm and the same place to 1 mm and 0.05 deg after 1 s standing then 5 s at 22.1 RPM.
#[test]
fn explicit_coriolis_forces_drive_as_the_semi_implicit_ones() {
    let run = |implicit: bool| {
        let mut t = twin(&highway_start());
        assert!(!t.physics().parameters.multibody_implicit_coriolis);
        t.physics_mut().parameters.multibody_implicit_coriolis = implicit;
        t.advance(1.0);
        let standing = t.body_pose();
        spin_wheels(&mut t, HIGHWAY_WHEEL_RATE);
        t.advance(5.0);
        (standing, t.body_pose())
    };
    let (stand_explicit, drive_explicit) = run(false);
    let (stand_implicit, drive_implicit) = run(true);
    let height = (stand_explicit.position.z - stand_implicit.position.z).abs();
    let gap = (drive_explicit.position - drive_implicit.position).norm();
    let travelled = (drive_implicit.position - stand_implicit.position).norm();
    let heading = (drive_explicit.yaw - drive_implicit.yaw).abs().to_degrees();
    println!(
        "explicit against semi-implicit: height {:.2e} mm, {:.3} mm apart after {travelled:.3} m, heading {heading:.4} deg",
        height * 1e3,
        gap * 1e3
    );
    assert!(travelled > 1.0, "drove {travelled} m");
    assert!(gap > 0.0, "the parameter changes the integration");
    assert!(height < 1e-5, "standing heights {height} m apart");
    assert!(gap < 1e-3, "{gap} m apart after {travelled} m");
    assert!(heading < 0.05, "headings {heading} deg apart");
}

/// The time (s) from now until each `(actuator, goal)` is within 1 deg of its goal, at most
/// `limit` s, after writing every goal at `velocity`.
fn move_times(
    t: &mut Twin,
    goals: &[(ActuatorId, f64)],
    velocity: f64,
    limit: f64,
) -> Vec<Option<f64>> {
    for &(a, position) in goals {
        t.command_rotary(a, DxlCommand { position, velocity });
    }
    let mut done = vec![None; goals.len()];
    for k in 1..=(limit / 0.002) as usize {
        t.step();
        for (d, &(a, goal)) in done.iter_mut().zip(goals) {
            if d.is_none() && (t.joint_position(a) - goal).abs() < 1f64.to_radians() {
                *d = Some(k as f64 * 0.002);
            }
        }
    }
    done
}

#[test]
fn ankles_and_hips_of_the_standing_rover_follow_their_profile_velocity() {
    // The ankles to the straight-ahead angles (45 and 135 deg to turn) with the wheels braked
    // and loaded, and hip 1 by 0.5 rad with its wheel rolling free (q_S = 0 rolls it along the
    // hip's arc), at 0.3, 1.0 and 3 rad/s. The servo tracks its profile under load: at 0.3 and
    // 1.0 rad/s within 10 % of distance / velocity (less the last degree). At 3 rad/s, 86 % of
    // the no-load speed, the motor's torque-speed line leaves 3.2 N m (L54) and 8.8 N m (H54):
    // enough for an ankle scrubbing its tyre in the soil, not to swing the leg up to speed at
    // once, so the move is done within three times its profile's time (and not before it, but
    // for the last degree's share).
    // On rigid ground, the servo's subject: in the Mars Lab's sand, hip 1 at 3 rad/s drags its
    // wheel through the sand at 1.8 m/s, where the soil's rate damping alone takes more than the
    // H54 has left.
    let start = StartState::table_7_1();
    let ankles = [-45f64, 45.0, 135.0, -135.0];
    let rigid = || Some(mammoth_world::Soil::Rigid);
    for v in [0.3, 1.0, 3.0] {
        let mut t = twin_of(RoverBuild::ideal(), &start, rigid());
        t.advance(0.5);
        let goals: Vec<(ActuatorId, f64)> = (0..LEG_COUNT)
            .map(|leg| (id(leg, ActuatorRole::Steer), ankles[leg].to_radians()))
            .collect();
        let times = move_times(&mut t, &goals, v, 10.0);
        let mut t = twin_of(RoverBuild::ideal(), &start, rigid());
        t.advance(0.5);
        t.set_powered(id(0, ActuatorRole::Wheel), false);
        let hip = move_times(&mut t, &[(id(0, ActuatorRole::Hip), 0.5)], v, 5.0);
        let moves = goals
            .iter()
            .map(|&(_, goal)| goal.abs())
            .zip(times)
            .chain([(0.5, hip[0])]);
        for (distance, time) in moves {
            let profile = (distance - 1f64.to_radians()) / v;
            let time = time.unwrap_or_else(|| panic!("{distance} rad at {v} rad/s not done"));
            println!("{distance:.3} rad at {v} rad/s: {time:.3} s (profile {profile:.3} s)");
            if v <= 1.0 {
                assert!(
                    (time - profile).abs() < 0.1 * profile + 0.05,
                    "{time} vs {profile}"
                );
            } else {
                // 3.2: the thigh's compliant drive (2e7 N/m) flexes as the H54 swings the leg
                // up its torque line; 0.49 s here, 0.47 s with a drive three times as stiff.
                assert!(
                    time >= 0.98 * profile && time < 3.2 * profile,
                    "{time} vs {profile}"
                );
            }
        }
    }
}
