//! The scenario features the shipped scenarios do not exercise: the waypoint task, and the
//! faults other than the E-STOP and the link's (an actuator stuck or limp, the E-STOP released,
//! sensor noise and dropout), each with an effect the run must show.

use mammoth::scenario::Scenario;
use mammoth::scenario::{CycleView, Observer, RunOptions, RunResult, run};

const DRIVE: &str = r#"
name = "fault_test"
seed = 3
duration_s = 16.0

[start]
position = [1.5, 4.0]
height_m = 0.7

[task]
kind = "teleop"
timeline = [{ at_s = 0.0, velocity_mps = [0.2314, 0.0] }]
"#;

fn run_text(text: &str, observers: &mut [&mut dyn Observer]) -> RunResult {
    let scenario = Scenario::from_toml(text, "fault_test.toml").unwrap();
    run(&scenario, &RunOptions::default(), observers).unwrap()
}

fn drive_with(faults: &str) -> RunResult {
    run_text(&format!("{DRIVE}{faults}"), &mut [])
}

#[test]
fn the_waypoint_task_reaches_its_goal() {
    let result = run_text(
        r#"
name = "waypoints"
duration_s = 40.0
stop_when_done = true
criteria = ["task_done >= 1", "final_position_error_m < 0.05", "beta_min_deg > 40"]

[start]
position = [2.0, 4.0]
height_m = 0.7

[task]
kind = "waypoints"
max_speed_mps = 0.1
max_yaw_rate_dps = 5.0
waypoints = [
  { x = 2.4, y = 4.0, height_m = 0.7 },
  { x = 2.4, y = 4.3, yaw_deg = 10, height_m = 0.68 },
]
"#,
        &mut [],
    );
    assert!(
        result.pass,
        "{:#?} {:#?}",
        result.criteria, result.metrics.final_pose
    );
    assert!((result.metrics.final_pose.yaw - 10.0).abs() < 3.0);
}

#[test]
fn a_stuck_wheel_drags_and_a_limp_wheel_stops_drawing_power() {
    let free = drive_with("");
    let stuck = drive_with(
        "[[faults]]\nkind = \"actuator_stuck\"\nat_s = 4.0\nactuator = \"leg1_wheel\"\n",
    );
    let limp =
        drive_with("[[faults]]\nkind = \"actuator_limp\"\nat_s = 4.0\nactuator = \"leg1_wheel\"\n");
    let (d_free, d_stuck, d_limp) = (
        free.metrics.distance_m,
        stuck.metrics.distance_m,
        limp.metrics.distance_m,
    );
    let yaw = |r: &RunResult| r.metrics.final_pose.yaw.abs();
    let wheel1 = |r: &RunResult| r.metrics.energy_j["leg1_wheel"];
    eprintln!(
        "distance free {d_free:.3} stuck {d_stuck:.3} limp {d_limp:.3}; yaw free {:.2} stuck {:.2}; \
         leg1 wheel energy free {:.1} limp {:.1} J",
        yaw(&free),
        yaw(&stuck),
        wheel1(&free),
        wheel1(&limp)
    );
    // A seized wheel is dragged: the rover goes less far and turns off its line.
    assert!(d_stuck < 0.9 * d_free, "{d_stuck} vs {d_free}");
    assert!(yaw(&stuck) > yaw(&free) + 1.0);
    // An unpowered wheel rolls along with the others and draws nothing once limp.
    assert!(d_limp > 0.8 * d_free, "{d_limp} vs {d_free}");
    assert!(wheel1(&limp) < 0.5 * wheel1(&free));
}

#[test]
fn after_the_estop_is_released_the_rover_drives_on() {
    let held = drive_with("[[faults]]\nkind = \"estop\"\nat_s = 4.0\n");
    let released = drive_with(
        "[[faults]]\nkind = \"estop\"\nat_s = 4.0\n[[faults]]\nkind = \"estop_release\"\nat_s = 8.0\n",
    );
    eprintln!(
        "distance held {:.3} released {:.3}; final speed {:.3} {:.3}",
        held.metrics.distance_m,
        released.metrics.distance_m,
        held.metrics.speed_final_mps,
        released.metrics.speed_final_mps
    );
    assert!(held.metrics.speed_final_mps < 0.005);
    assert!(released.metrics.speed_final_mps > 0.2);
    assert!(released.metrics.distance_m > held.metrics.distance_m + 1.0);
}

/// The localisation fixes the controller received, with the true body position at each.
#[derive(Default)]
struct Fixes {
    last_stamp: f64,
    /// (stamp, horizontal error to the truth in m)
    fixes: Vec<(f64, f64)>,
}

impl Observer for Fixes {
    fn cycle(&mut self, view: &CycleView) {
        let fix = &view.frame.localisation;
        if fix.stamp > self.last_stamp {
            self.last_stamp = fix.stamp;
            let truth = view.twin.expect("in-process").body_pose().position;
            let error =
                ((fix.position[0] - truth.x).powi(2) + (fix.position[1] - truth.y).powi(2)).sqrt();
            self.fixes.push((fix.stamp, error));
        }
    }
}

#[test]
fn sensor_dropout_stops_fixes_and_sensor_noise_scales_their_error() {
    let mut fixes = Fixes::default();
    run_text(
        r#"
name = "sensors"
seed = 5
duration_s = 40.0

[start]
position = [4.5, 4.0]
height_m = 0.7

[task]
kind = "hold"

[[faults]]
kind = "sensor_dropout"
at_s = 5.0
sensor = "localisation"
duration_s = 3.0

[[faults]]
kind = "sensor_noise"
at_s = 10.0
factor = 4.0
"#,
        &mut [&mut fixes],
    );
    let in_window = |a: f64, b: f64| fixes.fixes.iter().filter(move |(t, _)| *t > a && *t < b);
    assert_eq!(
        in_window(5.1, 8.0).count(),
        0,
        "fixes arrived during the dropout"
    );
    assert!(in_window(8.5, 10.0).count() >= 10, "fixes did not resume");
    let rms = |a: f64, b: f64| {
        let e: Vec<f64> = in_window(a, b).map(|(_, e)| e * e).collect();
        (e.iter().sum::<f64>() / e.len() as f64).sqrt()
    };
    let (before, after) = (rms(0.0, 5.0), rms(10.0, 40.0));
    eprintln!("localisation rms error before {before:.4} m, after x4 noise {after:.4} m");
    assert!(after > 2.5 * before && after < 6.0 * before);
}

#[test]
fn beta_min_is_judged_on_the_wheels_in_contact_in_the_physics_not_the_assumed_ones() {
    // Leg 4's wheel starts 25 cm up (its thigh at the -24 deg stop) while the controller, holding,
    // assumes all four down. On three wheels the centre of mass sits on the 1-3 diagonal, so the
    // rover has no margin until wheel 4 comes down; the assumed four-wheel polygon would claim
    // over 40 deg.
    let r = run_text(
        r#"
name = "tripod_start"
duration_s = 3.0

[start]
position = [4.5, 4.0]
thighs_deg = [43.5, 43.5, 43.5, -24.0]

[task]
kind = "hold"
"#,
        &mut [],
    );
    println!("beta min {:.2} deg", r.metrics.beta_min_deg);
    assert!(r.metrics.beta_min_deg < 10.0, "{}", r.metrics.beta_min_deg);
}
