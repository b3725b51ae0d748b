//! The rover as built (issue: thigh backlash and compliance, unit-to-unit spread, the rover's own
//! thigh control): its units seeded, its thighs' dead zone seen in the twin, and the rover's
//! control beside the synchronising reference it did not have.

use crate::common;
use mammoth::scenario::{RunOptions, Scenario, run};
use mammoth::twin::actuators::linear_actuator::LinearCommand;
use mammoth::twin::{ActuatorId, ActuatorRole, RoverBuild, StartState, Twin};
use mammoth::{default_robot, default_world};

/// A 12 s drive of the highway by the rover of `rover` (a `[rover]` table's lines).
fn drive(dir: &std::path::Path, name: &str, rover: &str) -> Scenario {
    let text = format!(
        "name = \"{name}\"\nduration_s = 12.0\n[rover]\n{rover}\n[start]\nposition = [2.5, 4.0]\n\
         [task]\nkind = \"teleop\"\ntimeline = [{{ at_s = 1.0, velocity_mps = [0.2, 0.0] }}]\n"
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// Two seeds are two rovers, one seed is one rover to the bit: their units differ, and so does
/// where they drive to; and `spread = 0` is the rover of identical datasheet units.
#[test]
fn two_seeds_are_two_rovers_and_one_seed_is_one_rover_to_the_bit() {
    let dir = common::temp_dir("rover", "seeds");
    let a = drive(&dir, "a", "units_seed = 4");
    let b = drive(&dir, "b", "units_seed = 4");
    let c = drive(&dir, "c", "units_seed = 5");
    let ideal = drive(&dir, "ideal", "spread = 0.0");
    assert_eq!(a.rover.units, b.rover.units);
    assert_ne!(a.rover.units, c.rover.units);
    assert_eq!(ideal.rover.units, RoverBuild::ideal().units);
    let options = RunOptions::default();
    let [ra, rb, rc] = [&a, &b, &c].map(|s| run(s, &options, &mut []).unwrap().metrics);
    let bits = |m: &mammoth::scenario::Metrics| {
        let p = &m.final_pose;
        [p.x, p.y, p.z, p.yaw, m.energy_j_total].map(f64::to_bits)
    };
    assert_eq!(bits(&ra), bits(&rb), "one seed, one rover");
    assert_ne!(bits(&ra), bits(&rc), "another seed, another rover");
    // Each tyre its own radius: the wheels of seed 5 roll the body another distance.
    assert!((ra.final_pose.x - rc.final_pose.x).abs() > 1e-4);
    std::fs::remove_dir_all(&dir).ok();
}

/// A thigh's goal reversed: the nut (the motor) turns at once, the joint crosses the dead zone.
/// Standing, the wheel's load holds the joint on the compressed side, half the backlash short of
/// the nut; lifted, the hanging leg pulls it half the backlash past. Without backlash the joint
/// stays with the nut, but for the drive's compliance under each load.
#[test]
fn a_reversing_thigh_goal_shows_the_dead_zone_in_the_joint_and_none_in_the_motor() {
    let offsets = |build: RoverBuild| {
        let backlash = build.thigh_drive.backlash;
        let mut t = Twin::new(
            default_world(),
            &default_robot(),
            build,
            &StartState::table_7_1(),
            1,
        )
        .unwrap();
        let g = t.build().geometry.clone();
        let tri = g.thigh_triangle;
        let id = ActuatorId::new(0, ActuatorRole::Thigh);
        let offset =
            |t: &Twin| tri.stroke_from_angle(t.joint_position(id)) - t.thigh_actuator(0).stroke();
        t.advance(2.0);
        let standing = offset(&t);
        // Up 25 mm (the wheel off the ground), then back down.
        let nut = t.thigh_actuator(0).stroke();
        t.command_thigh(
            0,
            LinearCommand {
                stroke: nut - 0.025,
                speed: 0.0,
            },
        );
        t.advance(4.0);
        let hanging = offset(&t);
        let lifted = t.thigh_load(0) < 0.0;
        let up_nut = t.thigh_actuator(0).stroke();
        t.command_thigh(
            0,
            LinearCommand {
                stroke: nut,
                speed: 0.0,
            },
        );
        // The first millimetre back: the nut turns at once.
        t.advance(0.15);
        let turned = t.thigh_actuator(0).stroke() - up_nut;
        (standing, hanging, lifted, turned, backlash)
    };
    let (standing, hanging, lifted, turned, backlash) = offsets(RoverBuild::default());
    println!(
        "as built: joint - nut {:.3} mm standing, {:.3} mm hanging; nut back {:.2} mm in 0.15 s",
        standing * 1e3,
        hanging * 1e3,
        turned * 1e3
    );
    assert!(lifted, "the leg hangs from its thigh");
    assert!(turned > 0.5e-3, "the motor reverses at once: {turned} m");
    let crossed = hanging - standing;
    assert!(
        (crossed - backlash).abs() < 0.1e-3,
        "the joint crosses the {backlash} m dead zone: {crossed} m"
    );
    let (standing, hanging, _, _, _) = offsets(RoverBuild::ideal());
    let crossed = hanging - standing;
    assert!(
        crossed.abs() < 0.1e-3,
        "without backlash only the compliance: {crossed} m"
    );
}

/// Bad `[rover]` values exit 2 naming the file and the field.
#[test]
fn a_units_value_out_of_range_exits_2_naming_the_field() {
    let dir = common::temp_dir("rover", "bad");
    let cases = [
        (
            "[rover.units.leg2_hip]\ntorque_constant_nm_per_a = 9.9\n",
            "rover.units.leg2_hip.torque_constant_nm_per_a",
        ),
        (
            "[rover.units.leg3_thigh]\npot_offset_mm = 7.0\n",
            "rover.units.leg3_thigh.pot_offset_mm",
        ),
        (
            "[rover.units.leg1_hip]\npot_gain = 1.0\n",
            "rover.units.leg1_hip.pot_gain",
        ),
        (
            "[rover.units.leg5_hip]\ngear_friction_nm = 1.0\n",
            "rover.units.leg5_hip",
        ),
        ("[rover]\nspread = 4.0\n", "rover.spread"),
        (
            "[rover]\nthigh_backlash_mm = -0.1\n",
            "rover.thigh_backlash_mm",
        ),
        (
            "[controller]\nthigh_control = \"fast\"\n",
            "controller.thigh_control",
        ),
    ];
    for (i, (table, field)) in cases.iter().enumerate() {
        let path = dir.join(format!("r{i}.toml"));
        let text = format!(
            "name = \"r\"\nduration_s = 1.0\n{table}[start]\nposition = [2.0, 2.0]\n\
             [task]\nkind = \"hold\"\n"
        );
        std::fs::write(&path, &text).unwrap();
        let out = common::mammoth(&["run", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{text}: {err}");
        assert!(
            err.contains(&format!("r{i}.toml")) && err.contains(field),
            "{text}: {err}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
