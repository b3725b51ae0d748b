//! The ROS 2 face against another DDS implementation: `mammoth serve --ros2` on a domain of its
//! own, and tests/ros2/cyclone_client.py (Cyclone DDS from PyPI, no ROS installed) reading its
//! topics under their standard type names, refusing bad samples, driving it with /cmd_vel and
//! taking its hips with joint goals; and SIGTERM stopping the node cleanly.
#![cfg(feature = "ros2")]

use crate::common;

use std::io::Read;
use std::process::{Command, Stdio};

use common::repo;

/// Cyclone DDS on the loopback interface, finding the twin by unicast discovery.
const LOOPBACK: &str = "<CycloneDDS><Domain id=\"any\"><General><Interfaces>\
    <NetworkInterface name=\"lo\" multicast=\"false\"/></Interfaces>\
    <AllowMulticast>false</AllowMulticast></General><Discovery>\
    <ParticipantIndex>auto</ParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers>\
    </Discovery></Domain></CycloneDDS>";

/// The Cyclone DDS client (tests/ros2/cyclone_client.py) with `args`, on the loopback interface
/// only, by unicast discovery (no multicast needed on the machine), importing cyclonedds from
/// `python_path` where python3 lacks it.
fn cyclone_client(python_path: &Option<std::path::PathBuf>, args: &[&str]) -> Command {
    let mut client = Command::new("python3");
    client
        .arg(repo("tests/ros2/cyclone_client.py"))
        .args(args)
        .current_dir(repo("tests/ros2"))
        .env("CYCLONEDDS_URI", LOOPBACK);
    if let Some(p) = python_path {
        client.env("PYTHONPATH", p);
    }
    client
}

/// The number before `what` in `line` ("... 20 refused, ...").
fn count_before(line: &str, what: &str) -> u64 {
    let at = line
        .find(what)
        .unwrap_or_else(|| panic!("no `{what}` in {line}"));
    line[..at]
        .split_whitespace()
        .last()
        .and_then(|w| w.parse().ok())
        .unwrap_or_else(|| panic!("no count before `{what}` in {line}"))
}

#[test]
fn a_cyclone_dds_client_reads_the_twin_and_drives_it_at_the_commanded_speed() {
    let python_path = common::python_path_for("cyclonedds.domain", "cyclonedds==11.0.1");
    let domain = 100 + std::process::id() % 100;
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("ros2-{domain}"));
    std::fs::create_dir_all(&dir).unwrap();
    // The camera fitted, for /camera/depth/points; the task is left to ROS 2.
    let scenario = dir.join("ros2_camera.toml");
    std::fs::write(
        &scenario,
        "name = \"ros2_camera\"\nduration_s = 120.0\n[start]\nposition = [4.5, 4.0]\n\
         height_m = 0.7\n[camera]\nenabled = true\n[task]\nkind = \"hold\"\n",
    )
    .unwrap();
    let mut serve = Command::new(env!("CARGO_BIN_EXE_mammoth"))
        .args(["serve", "--ros2", "--domain-id", &domain.to_string()])
        .arg("--scenario")
        .arg(&scenario)
        .args(["--idle-exit", "2"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let speed = 0.1;
    let out = cyclone_client(
        &python_path,
        &[&domain.to_string(), &speed.to_string(), "8"],
    )
    .output()
    .unwrap();
    let mut log = String::new();
    let status = serve.wait().unwrap();
    serve
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut log)
        .unwrap();
    assert!(
        out.status.success(),
        "client: {}\nserve: {log}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(status.success(), "serve: {log}");
    let seen: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stdout)));

    assert_eq!(seen["clock_seen"], true, "no /clock: {seen}\nserve: {log}");
    let names: Vec<&str> = seen["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(names.len(), 20);
    assert_eq!(
        &names[..5],
        [
            "leg1_hip",
            "leg1_thigh",
            "leg1_lower_thigh",
            "leg1_steer",
            "leg1_wheel"
        ]
    );
    let frames = seen["tf_frames"].to_string();
    for frame in [
        "\"body\"",
        "ground_truth/body",
        "leg4_wheel",
        "leg2_lower_thigh",
    ] {
        assert!(frames.contains(frame), "{frame} not in /tf: {frames}");
    }
    assert_eq!(
        seen["robot_description_chars"].as_u64(),
        Some(mammoth::DEFAULT_URDF.len() as u64)
    );
    let rate = seen["clock_rate"].as_f64().unwrap();
    assert!(
        (0.7..1.3).contains(&rate),
        "sim time ran at {rate} x real time"
    );
    // Standing: the IMU's specific force is +g along the body's z.
    assert_eq!(seen["imu"][0], "body");
    let g = seen["imu"][1].as_f64().unwrap();
    assert!((g - 9.81).abs() < 0.3, "imu z {g}");
    assert_eq!(seen["odom_frames"], serde_json::json!(["odom", "body"]));
    assert_eq!(seen["power"][1], 32);
    assert_eq!(seen["battery_voltage"].as_f64(), Some(24.0));
    assert_eq!(seen["cloud"][0], "camera_depth_optical_frame");
    assert!(
        seen["cloud"][1].as_u64().unwrap() > 1000,
        "{}",
        seen["cloud"]
    );
    assert_eq!(seen["cloud"][2], 12);
    // The controller's terrain map from those clouds, in its track's frame.
    assert_eq!(seen["terrain_map"][0], "odom", "{}", seen["terrain_map"]);
    assert!(
        seen["terrain_map"][1].as_u64().unwrap() > 1000,
        "{}",
        seen["terrain_map"]
    );

    // The malformed and the non-finite twists did nothing, and were counted.
    let moved = seen["moved_after_bad_m"].as_f64().unwrap();
    assert!(moved < 0.005, "moved {moved} m on refused twists");
    let summary = log
        .lines()
        .find(|l| l.contains("samples published"))
        .unwrap_or_else(|| panic!("no summary: {log}"));
    assert!(count_before(summary, "refused") >= 20, "{summary}");
    // The commanded speed, in the twin's own truth.
    let driven = seen["driven_speed_m_s"].as_f64().unwrap();
    assert!(
        (driven - speed).abs() < 0.15 * speed,
        "drove at {driven} m/s for {speed}"
    );
    // The hips went to their goals; once the goals stopped, the managers' watchdog stopped the
    // rover.
    let hips: Vec<f64> = seen["hips_after_goals"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    for (got, want) in hips.iter().zip([0.1, -0.1, 0.1, -0.1]) {
        assert!((got - want).abs() < 0.02, "hips {hips:?}");
    }
    assert!(count_before(summary, "watchdog stops") >= 1, "{summary}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sigterm_stops_the_ros2_face_with_its_report_and_exit_0() {
    use std::io::{BufRead, BufReader};
    let domain = 200 + std::process::id() % 30;
    let mut serve = Command::new(env!("CARGO_BIN_EXE_mammoth"))
        .args(["serve", "--ros2", "--domain-id", &domain.to_string()])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(serve.stderr.take().unwrap());
    let mut first = String::new();
    stderr.read_line(&mut first).unwrap();
    assert!(first.contains("ROS 2 node /mammoth_twin"), "{first}");
    // A second of the node running, then the signal a service manager sends.
    std::thread::sleep(std::time::Duration::from_secs(1));
    common::send_signal(serve.id(), "TERM");
    let mut log = String::new();
    stderr.read_to_string(&mut log).unwrap();
    let status = serve.wait().unwrap();
    assert_eq!(status.code(), Some(0), "{status:?}: {log}");
    assert!(log.contains("stopped by a signal"), "{log}");
    assert!(log.contains("samples published"), "{log}");
    assert!(log.contains("mammoth serve: final pose x "), "{log}");
}

/// A scenario's plan is followed until ROS 2 commands, and published as the nav_msgs/Path it
/// is on `/plan` (latched): the one-step corridor's plan, read back by Cyclone DDS, from the
/// start to the goal, while the true body moves along the corridor with no command sent.
#[test]
fn the_plan_being_followed_is_on_plan_and_followed_until_a_command() {
    let domain = 150 + 2 * (std::process::id() % 25);
    let seen = watch_plan(&repo("tests/data/plan_one_step.toml"), 30.0, domain);
    let plan = &seen["plan"];
    assert_eq!(plan[0], "odom", "{seen}");
    assert!(plan[1].as_u64().unwrap() >= 3, "{plan}");
    // From the scenario's start to the world's goal (tests/data/one_step.toml).
    let xy = |v: &serde_json::Value| [v[0].as_f64().unwrap(), v[1].as_f64().unwrap()];
    let (first, last) = (xy(&plan[2]), xy(&plan[3]));
    assert!(
        (first[0] - 1.2).abs() < 0.01 && (first[1] - 1.05).abs() < 0.01,
        "{plan}"
    );
    assert!(
        (last[0] - 3.8).abs() < 0.01 && (last[1] - 1.05).abs() < 0.01,
        "{plan}"
    );
    let moved = seen["moved_x_m"].as_f64().unwrap();
    assert!(moved > 0.05, "the rover followed the plan: {moved} m");
}

/// Serve `scenario` on the ROS 2 face at 8x in DDS `domain` and watch, with the Cyclone DDS
/// client, `/plan` (waiting up to `plan_wait_s`) and the true body's travel over 6 s: the
/// client's JSON.
fn watch_plan(scenario: &std::path::Path, plan_wait_s: f64, domain: u32) -> serde_json::Value {
    let python_path = common::python_path_for("cyclonedds.domain", "cyclonedds==11.0.1");
    let mut serve = Command::new(env!("CARGO_BIN_EXE_mammoth"))
        .args(["serve", "--ros2", "--domain-id", &domain.to_string()])
        .arg("--scenario")
        .arg(scenario)
        .args(["--speed", "8", "--duration", "200"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let out = cyclone_client(
        &python_path,
        &[&domain.to_string(), "plan", "6", &plan_wait_s.to_string()],
    )
    .output()
    .unwrap();
    common::send_signal(serve.id(), "TERM");
    let mut log = String::new();
    serve
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut log)
        .unwrap();
    serve.wait().unwrap();
    assert!(
        out.status.success(),
        "client: {}\nserve: {log}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "{e}: {}\nserve: {log}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

/// The ablation of the plan following on the ROS 2 face: the same scenario holding instead of
/// following its plan publishes no `/plan`, and the rover does not move along the corridor (it
/// settles by a centimetre or two).
#[test]
fn a_scenario_that_holds_publishes_no_plan_and_does_not_move() {
    let dir = common::temp_dir("ros2", "hold");
    let data = repo("tests/data");
    let text = std::fs::read_to_string(data.join("plan_one_step.toml"))
        .unwrap()
        .replace(
            "world = \"one_step.toml\"",
            &format!("world = {:?}", data.join("one_step.toml")),
        )
        .replace(
            "kind = \"plan\"\nplanner = \"hbfmt\"\nplanner_seed = 1\nstall_s = 20.0",
            "kind = \"hold\"",
        );
    assert!(text.contains("kind = \"hold\""), "{text}");
    let scenario = dir.join("hold.toml");
    std::fs::write(&scenario, text).unwrap();
    // A domain of its own: the plan-following test may be serving beside it.
    let domain = 151 + 2 * (std::process::id() % 25);
    let seen = watch_plan(&scenario, 3.0, domain);
    assert!(seen.get("plan").is_none(), "{seen}");
    let moved = seen["moved_x_m"].as_f64().unwrap();
    // The following test's criterion (more than 5 cm along the corridor) fails.
    assert!(moved < 0.05, "the rover held: {moved} m");
    std::fs::remove_dir_all(&dir).ok();
}
