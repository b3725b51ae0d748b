//! The controller against hardware it reaches only through the transport: trial 1 over UDP
//! against `mammoth serve` in a separate process ends where the in-process run ends; trial 1
//! survives 20 % packet loss with 50 ms of jitter; a silent link stops the rover; a
//! teleoperation timeline drives over UDP as it does in-process.

use std::path::{Path, PathBuf};

use crate::common;

use common::Server;
use mammoth::scenario::{CycleView, Observer, RunOptions, run};
use mammoth::scenario::{Fault, FaultKind, Scenario};
use mammoth_control::StopReason;
use mammoth_control::actuators::{ActuatorRole, rotary_index};

fn scenario(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name);
    Scenario::load(path).unwrap()
}

#[test]
fn trial_1_over_udp_against_mammoth_serve_ends_within_2_cm_of_the_in_process_run() {
    let s = scenario("kinematic_validation_trial1.toml");
    let local = run(&s, &RunOptions::default(), &mut []).unwrap();
    assert!(local.pass, "{:?}", local.criteria);

    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios/kinematic_validation_trial1.toml");
    // Twice real time, not four times: the link's wall-clock latency counts that many times over
    // in simulated time, and at 4x a loaded 2-core VM ended 2.1-2.4 cm from the in-process run
    // (1.2 cm when this test was written).
    let speed = 2.0;
    let server = Server::for_scenario(&path, speed);
    let options = server.run_options(speed);
    let remote = run(&s, &options, &mut []).unwrap();
    // The client has stopped commanding: the server exits a second later and prints the truth.
    let (_, (x, y)) = server.finish();
    let a = &local.metrics.final_pose;
    let gap = (a.x - x).hypot(a.y - y);
    let e = &remote.metrics.final_pose;
    println!(
        "in-process ends at ({:.4}, {:.4}); over UDP at ({x:.4}, {y:.4}) (its estimate ({:.4}, {:.4})): {:.4} m apart; UDP link {:?}",
        a.x, a.y, e.x, e.y, gap, remote.metrics.link
    );
    assert!(remote.metrics.task_done, "the trial finished over UDP");
    assert!(gap < 0.02, "{gap} m apart");
    assert!(remote.metrics.link.accepted > 1000);
    assert_eq!(remote.metrics.link.corrupt, 0);
}

#[test]
fn trial_1_completes_with_20_percent_packet_loss_and_50_ms_jitter() {
    let mut s = scenario("kinematic_validation_trial1.toml");
    s.faults.push(Fault {
        at: 0.0,
        kind: FaultKind::PacketLoss {
            probability: 0.2,
            jitter: 0.05,
            duration: None,
        },
    });
    let r = run(&s, &RunOptions::default(), &mut []).unwrap();
    let m = &r.metrics;
    println!(
        "lossy trial 1: done {} in {:.1} s, goal error {:?} m, link {:?}",
        m.task_done, r.sim_time_s, m.final_position_error_m, m.link
    );
    assert!(m.task_done);
    assert!(m.final_position_error_m.unwrap() < 0.1);
    assert!(m.beta_min_deg > 0.0);
    assert!(m.link.lost > 100, "loss was injected");
    assert!(m.link.out_of_order > 10, "jitter reordered packets");
}

/// Records what the controller did around a silence.
#[derive(Default)]
struct Watch {
    cycles: Vec<(f64, bool, f64, f64)>,
}

impl Observer for Watch {
    fn cycle(&mut self, view: &CycleView) {
        let stopped = matches!(
            view.controller.status().stop,
            Some(StopReason::LinkTimeout { .. })
        );
        let wheels = view.commands.map_or(f64::NAN, |c| {
            (0..4)
                .map(|leg| {
                    c.rotary[rotary_index(leg, ActuatorRole::Wheel)]
                        .velocity
                        .abs()
                })
                .fold(0.0, f64::max)
        });
        let speed = view.twin.map_or(f64::NAN, |t| t.body_velocity().0.norm());
        self.cycles.push((view.time, stopped, wheels, speed));
    }
}

#[test]
fn a_link_silent_past_its_timeout_stops_the_rover_within_one_cycle() {
    let mut s = scenario("link_loss.toml");
    s.faults = vec![Fault {
        at: 10.0,
        kind: FaultKind::LinkSilence(6.0),
    }];
    s.duration = 16.0;
    let mut watch = Watch::default();
    let r = run(&s, &RunOptions::default(), &mut [&mut watch]).unwrap();
    let cycle = 0.05;
    let timeout = s.controller.timeouts.rotary;
    let before: Vec<_> = watch.cycles.iter().filter(|c| c.0 < 10.0).collect();
    assert!(before.iter().all(|c| !c.1), "no timeout before the silence");
    assert!(before.last().unwrap().3 > 0.2, "driving before the silence");
    let first_stop = watch
        .cycles
        .iter()
        .find(|c| c.1)
        .expect("the controller stops");
    // Each stream times out on its own: the oldest stream before the silence is the rotary
    // mobility read (8 Hz, so at most 125 ms old); the timeout fires on the first cycle after
    // it expires, and that cycle already commands the stop.
    assert!(
        first_stop.0 > 10.0 + timeout - 0.125 - 1e-9
            && first_stop.0 <= 10.0 + timeout + cycle + 1e-9,
        "first stop at {} s",
        first_stop.0
    );
    assert_eq!(
        first_stop.2, 0.0,
        "the stop cycle commands the wheels to zero"
    );
    let late = watch.cycles.iter().filter(|c| c.0 > 14.0 && c.0 < 16.0);
    for c in late {
        assert!(c.1, "still stopped at {}", c.0);
        assert!(
            c.3 < 0.005,
            "the twin shows the rover stopped at {} s: {} m/s",
            c.0,
            c.3
        );
    }
    assert!(r.metrics.link_timeouts >= 100);
}

#[test]
fn a_teleoperation_timeline_drives_the_rover_over_udp_too() {
    // drive_highway cut to 15 s: the timeline's request must reach the controller before it
    // decides, over UDP as in-process (it once did only in-process, and the rover stood still).
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/drive_highway.toml"),
    )
    .unwrap()
    .replace("duration_s = 45.0", "duration_s = 15.0");
    let dir = std::env::temp_dir().join(format!("mammoth-hil-teleop-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("drive_15s.toml");
    std::fs::write(&path, &text).unwrap();
    let s = Scenario::load(&path).unwrap();
    assert_eq!(s.duration, 15.0);
    let speed = 2.0;
    let server = Server::for_scenario(&path, speed);
    let options = server.run_options(speed);
    let remote = run(&s, &options, &mut []).unwrap();
    let (_, (x, y)) = server.finish();
    println!(
        "teleop over UDP: true end ({x:.3}, {y:.3}), estimated speed {:.4} m/s",
        remote.metrics.speed_final_mps
    );
    // From x = 1.5 at 0.23 m/s once the ankles have turned: about 3 m in 15 s.
    assert!(x - 1.5 > 2.5, "the rover drove only to x = {x}");
    assert!((remote.metrics.speed_final_mps - 0.23).abs() < 0.02);
}
