//! The HIL link behaves like the real bus: bad packets are counted by kind and never acted on,
//! one client is in control at a time, each manager takes only its own commands, a restarted
//! client or server is served at its next packet (epochs), every datagram lands in one counter and
//! nothing is counted lost on a loss-free link, a signal stops `mammoth serve` cleanly, and a
//! run with no server fails fast.

use crate::common;

use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use common::{Server, repo};
use mammoth_control::actuators::{ActuatorRole, rotary_index};
use mammoth_control::messages::{ActuatorCommands, ImuSample, RotaryCommand};
use mammoth_control::protocol::{Body, Endpoint, Packet, decode, encode};
use mammoth_control::udp_link::endpoints;
use mammoth_control::{Transport, UdpLink};
use mammoth_kinematics::RoverGeometry;

fn packet(epoch: u32, sequence: u32, body: Body) -> Vec<u8> {
    encode(&Packet {
        epoch,
        sequence,
        stamp: 0.0,
        body,
    })
}

fn hold(position: f64) -> Body {
    Body::RotaryWrite(
        [RotaryCommand {
            position,
            velocity: 0.0,
        }; 12],
    )
}

fn port(base: SocketAddr, e: Endpoint) -> SocketAddr {
    endpoints(base)[e as usize]
}

/// Commands that drive leg 1's wheel at `rate` (rad/s) and hold everything else where the rover
/// stands at Table 7.1's start (hips and ankles at 0, thighs at their 0.7 m stroke).
fn wheel_1_at(rate: f64) -> ActuatorCommands {
    let g = RoverGeometry::mammoth();
    let thigh = g.thigh_for_standing_height(0.7).unwrap();
    let mut c = ActuatorCommands::default();
    for l in &mut c.linear {
        l.stroke = g.thigh_triangle.stroke_from_angle(thigh);
        l.speed = 0.003;
    }
    c.rotary[rotary_index(0, ActuatorRole::Wheel)].velocity = rate;
    c
}

/// Cycle `link` every 50 ms of wall time for at most `seconds`, driving leg 1's wheel at `rate`,
/// and return the time (s from the start) at which it was first seen turning at over half that.
fn first_turning(link: &mut UdpLink, seconds: f64, rate: f64) -> Option<f64> {
    let start = Instant::now();
    let slot = rotary_index(0, ActuatorRole::Wheel);
    while start.elapsed().as_secs_f64() < seconds {
        let now = start.elapsed().as_secs_f64();
        let frame = link.receive(now).unwrap();
        if frame.rotary[slot].velocity > 0.5 * rate {
            return Some(now);
        }
        link.send(now, &wheel_1_at(rate)).unwrap();
        std::thread::sleep(Duration::from_millis(50));
    }
    None
}

#[test]
fn the_server_counts_bad_packets_by_kind_and_acts_on_none() {
    let stand = repo("scenarios/stand.toml");
    let server = Server::for_scenario(&stand, 4.0);
    let addr = server.addr;
    let client = UdpSocket::bind("127.0.0.1:0").unwrap();
    let stranger = UdpSocket::bind("127.0.0.1:0").unwrap();
    let rotary = port(addr, Endpoint::Rotary);
    let epoch = 77;
    client
        .send_to(&packet(epoch, 1, Body::Subscribe), rotary)
        .unwrap();
    let good = packet(epoch, 1, hold(0.0));
    client.send_to(&good, rotary).unwrap();
    client.send_to(&good, rotary).unwrap(); // a duplicate
    // Garbage of every kind: empty, short, truncated, flipped, wrong magic, a NaN goal.
    let mut flipped = packet(epoch, 2, hold(0.0));
    flipped[40] ^= 0x55;
    let mut nan = Packet {
        epoch,
        sequence: 3,
        stamp: 0.0,
        body: hold(0.0),
    };
    if let Body::RotaryWrite(c) = &mut nan.body {
        c[0].position = f64::NAN;
    }
    for bad in [
        vec![],
        vec![0x4D],
        good[..100].to_vec(),
        flipped,
        b"XXXXXXXXXXXXXXXXXXXXXXXXXXX".to_vec(),
        encode(&nan),
    ] {
        client.send_to(&bad, rotary).unwrap();
    }
    // A rotary write at the linear manager's port, and a reading sent to the hardware.
    client
        .send_to(&packet(epoch, 4, hold(1.0)), port(addr, Endpoint::Linear))
        .unwrap();
    client
        .send_to(
            &packet(epoch, 1, Body::Imu(ImuSample::default())),
            port(addr, Endpoint::Sensors),
        )
        .unwrap();
    // A command from someone else while the client is in control.
    stranger.send_to(&packet(5, 1, hold(2.0)), rotary).unwrap();
    // The stream still flows to the client, numbered from 1 in the server's new epoch.
    client
        .set_read_timeout(Some(Duration::from_secs(5)))
        .unwrap();
    let mut buffer = [0u8; 512];
    let (n, _) = client.recv_from(&mut buffer).unwrap();
    let first = decode(&buffer[..n]).unwrap();
    assert_eq!(first.sequence, 1, "{first:?}");
    // Go quiet: the server exits a second later and reports its counts.
    let (counts, _) = server.finish();
    println!("{counts:?}");
    assert_eq!(counts["accepted"], 2, "the subscription and one write");
    assert_eq!(counts["duplicate"], 1);
    assert_eq!(counts["corrupt"], 6);
    assert_eq!(counts["misrouted"], 2);
    assert_eq!(counts["foreign"], 1);
    assert_eq!(counts["sessions"], 1);
}

#[test]
fn a_second_client_is_refused_while_the_first_is_in_control() {
    let server = Server::start("127.0.0.1:0", &["--speed", "2", "--duration", "6"]);
    let addr = server.addr;
    let mut first = UdpLink::connect(addr).unwrap();
    let mut second = UdpLink::connect(addr).unwrap();
    assert!(first_turning(&mut first, 1.0, 1.0).is_some());
    // The second subscribes and commands the wheel the other way: refused, counted, and the
    // streams stay with the first.
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(1) {
        let now = start.elapsed().as_secs_f64();
        second.receive(now).unwrap();
        second.send(now, &wheel_1_at(-1.0)).unwrap();
        first.receive(now).unwrap();
        first.send(now, &wheel_1_at(1.0)).unwrap();
        std::thread::sleep(Duration::from_millis(50));
    }
    let slot = rotary_index(0, ActuatorRole::Wheel);
    let frame = first.receive(10.0).unwrap();
    assert!(frame.rotary[slot].velocity > 0.5, "the first still drives");
    assert_eq!(second.stats().accepted, 0, "the second hears nothing");
    let (counts, _) = server.finish();
    assert!(counts["foreign"] >= 30, "{counts:?}");
    assert_eq!(counts["sessions"], 1);
}

#[test]
fn subscriptions_sent_to_the_four_ports_in_any_order_are_all_accepted() {
    // Each port keeps its own sequence: ten bursts to P+3, P+2, P+1 and P, each port's numbers
    // rising from 1, all from one socket. A receiver that drains its sockets one after another
    // sees P's burst before P+3's, whatever order they were sent in.
    let server = Server::start("127.0.0.1:0", &["--speed", "4", "--duration", "4"]);
    let client = UdpSocket::bind("127.0.0.1:0").unwrap();
    for burst in 1..=10 {
        for e in Endpoint::ALL.into_iter().rev() {
            client
                .send_to(&packet(41, burst, Body::Subscribe), port(server.addr, e))
                .unwrap();
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let (counts, _) = server.finish();
    println!("{counts:?}");
    assert_eq!(counts["accepted"], 40, "{counts:?}");
    assert_eq!(counts["out of order"], 0, "{counts:?}");
    assert_eq!(counts["duplicate"], 0, "{counts:?}");
    assert_eq!(counts["lost"], 0, "{counts:?}");
}

#[test]
fn a_client_that_takes_over_has_lost_nothing_it_sent_while_refused() {
    // The session lapses after 2.5 s of simulated time: 1.25 s of wall at 2x.
    let server = Server::start("127.0.0.1:0", &["--speed", "2", "--duration", "12"]);
    let addr = server.addr;
    let mut first = UdpLink::connect(addr).unwrap();
    assert!(first_turning(&mut first, 1.0, 1.0).is_some());
    let second = UdpSocket::bind("127.0.0.1:0").unwrap();
    let rotary = port(addr, Endpoint::Rotary);
    for sequence in 1..=10 {
        second
            .send_to(&packet(42, sequence, Body::Subscribe), rotary)
            .unwrap();
    }
    // The first goes quiet; once its session has lapsed the second's next subscription takes
    // over: the ten it sent before were received (as foreign), not lost.
    drop(first);
    std::thread::sleep(Duration::from_millis(2500));
    second
        .send_to(&packet(42, 11, Body::Subscribe), rotary)
        .unwrap();
    second
        .set_read_timeout(Some(Duration::from_secs(5)))
        .unwrap();
    let mut buffer = [0u8; 2048];
    let (n, _) = second.recv_from(&mut buffer).unwrap();
    assert_eq!(decode(&buffer[..n]).unwrap().sequence, 1, "served");
    let (counts, _) = server.finish();
    println!("{counts:?}");
    assert_eq!(counts["foreign"], 10, "{counts:?}");
    assert_eq!(counts["sessions"], 2, "{counts:?}");
    assert_eq!(counts["lost"], 0, "{counts:?}");
}

/// A free local address below Linux's ephemeral ports (32768-60999): no other test's `bind` to
/// port 0 (nor the four consecutive ports a server takes from one) can take it in the moment
/// between a client's close and its restart on the same address.
fn free_port_outside_the_ephemeral_range() -> SocketAddr {
    (30_000..32_000)
        .step_by(7)
        .find_map(|port| UdpSocket::bind(("127.0.0.1", port)).ok())
        .and_then(|s| s.local_addr().ok())
        .expect("a free port in 30000-32000")
}

#[test]
fn a_client_restarted_on_the_same_address_is_served_within_one_cycle() {
    let server = Server::start("127.0.0.1:0", &["--duration", "20"]);
    let local = free_port_outside_the_ephemeral_range();
    let mut before = UdpLink::connect_from(server.addr, local).unwrap();
    // Long enough that the old numbers are far ahead of a fresh start's.
    assert!(first_turning(&mut before, 3.0, 1.0).is_some());
    for k in 0..40 {
        before
            .send(3.0 + k as f64 * 0.05, &wheel_1_at(1.0))
            .unwrap();
    }
    let old_epoch = before.epoch();
    drop(before);
    // The same address, a new epoch: its first commands are obeyed, the wheel turns the other
    // way at once (the 125 ms write slot and a mobility read later, well within a second).
    let mut after = UdpLink::connect_from(server.addr, local).unwrap();
    assert_ne!(after.epoch(), old_epoch);
    let reversed = {
        let start = Instant::now();
        let slot = rotary_index(0, ActuatorRole::Wheel);
        let mut at = None;
        while start.elapsed() < Duration::from_secs(3) && at.is_none() {
            let now = start.elapsed().as_secs_f64();
            let frame = after.receive(now).unwrap();
            if frame.rotary[slot].velocity < -0.5 {
                at = Some(now);
            }
            after.send(now, &wheel_1_at(-1.0)).unwrap();
            std::thread::sleep(Duration::from_millis(50));
        }
        at
    };
    let at = reversed.expect("the restarted client's commands were never obeyed");
    println!("reversed {at:.3} s after the restart");
    assert!(at < 1.0, "{at} s");
    let (counts, _) = server.finish();
    assert_eq!(counts["sessions"], 2, "{counts:?}");
}

#[test]
fn a_restarted_server_is_heard_within_one_cycle() {
    let first = Server::start("127.0.0.1:0", &[]);
    let addr = first.addr;
    let mut link = UdpLink::connect(addr).unwrap();
    assert!(first_turning(&mut link, 3.0, 1.0).is_some());
    let old = link.hardware_epoch().expect("heard");
    drop(first);
    let second = Server::start(&addr.to_string(), &["--duration", "4"]);
    // The next command opens a session with the new server, which numbers its streams from 1
    // in its own epoch: its readings are taken at once.
    let start = Instant::now();
    let mut heard = None;
    while start.elapsed() < Duration::from_secs(3) && heard.is_none() {
        let now = start.elapsed().as_secs_f64();
        link.receive(now).unwrap();
        if link.hardware_epoch() != Some(old) {
            heard = Some(now);
        }
        link.send(now, &wheel_1_at(1.0)).unwrap();
        std::thread::sleep(Duration::from_millis(50));
    }
    let at = heard.expect("the restarted server was never heard");
    println!("heard the new server {at:.3} s after it started");
    assert!(at < 0.5, "{at} s");
    // Nothing of the new server's was taken for a late packet of the old one, and on loopback
    // neither side lost anything: the new server takes the client's numbers up where it first
    // hears them (the client's epoch goes on across the server's restart).
    assert_eq!(link.stats().out_of_order, 0, "{:?}", link.stats());
    assert_eq!(link.stats().lost, 0, "{:?}", link.stats());
    let (counts, _) = second.finish();
    assert_eq!(counts["sessions"], 1, "{counts:?}");
    assert_eq!(counts["lost"], 0, "{counts:?}");
}

#[test]
fn a_udp_run_with_no_server_fails_fast_with_exit_2() {
    // A port nobody serves.
    let nobody = UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap();
    let start = Instant::now();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mammoth"))
        .arg("run")
        .arg(repo("scenarios/stand.toml"))
        .args(["--quiet", "--link", &format!("udp://{nobody}")])
        .output()
        .unwrap();
    let took = start.elapsed().as_secs_f64();
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!("{took:.1} s: {stderr}");
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(&format!("no answer from udp://{nobody} in 5 s")),
        "{stderr}"
    );
    assert!(took < 8.0, "{took} s");
}

/// The hardware server in this process (the rover standing at Table 7.1's start) on four free
/// ports, to be run on a thread of the test's.
fn in_process_server() -> mammoth::hardware::HardwareServer {
    use mammoth::hardware::{FaultSchedule, HardwareBus, HardwareServer};
    use mammoth::twin::sensors::SensorNoise;
    use mammoth::twin::{RoverBuild, StartState, Twin};
    let twin = Twin::new(
        mammoth::default_world(),
        &mammoth::default_robot(),
        RoverBuild::default(),
        &StartState::table_7_1(),
        1,
    )
    .unwrap();
    let bus = HardwareBus::new(twin, SensorNoise::default(), 1);
    HardwareServer::bind(
        bus,
        "127.0.0.1:0".parse().unwrap(),
        FaultSchedule::default(),
        1,
    )
    .unwrap()
}

#[test]
fn random_and_damaged_datagrams_at_every_port_are_counted_and_never_acted_on() {
    use rand::{RngExt, SeedableRng};
    use std::sync::atomic::{AtomicBool, Ordering};
    let mut server = in_process_server();
    let addr = server.local_addr().unwrap();
    let stop = AtomicBool::new(false);
    let sent = 600;
    let report = std::thread::scope(|scope| {
        let running = scope.spawn(|| server.run(4.0, None, None, &stop).unwrap());
        let client = UdpSocket::bind("127.0.0.1:0").unwrap();
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(99);
        let good = packet(7, 1, hold(0.3));
        for k in 0..sent {
            let bytes: Vec<u8> = if k % 2 == 0 {
                let n = r.random_range(0..300);
                (0..n).map(|_| r.random::<u8>()).collect()
            } else {
                let mut b = good.clone();
                let i = r.random_range(0..b.len());
                b[i] ^= r.random_range(1..=255u8);
                b
            };
            client
                .send_to(&bytes, port(addr, Endpoint::ALL[k % 3]))
                .unwrap();
            // Paced at one datagram per port per millisecond: a burst of 600 overflows the
            // kernel's receive buffers when CI's two cores are busy with other tests, and a
            // datagram the kernel drops never reaches the server to be counted.
            if k % 3 == 2 {
                std::thread::sleep(Duration::from_millis(1));
            }
        }
        std::thread::sleep(Duration::from_millis(300));
        stop.store(true, Ordering::Relaxed);
        running.join().unwrap()
    });
    assert_eq!(
        server.bus().last_command(),
        None,
        "a damaged command was obeyed"
    );
    assert_eq!(server.client(), None, "a damaged packet opened a session");
    assert_eq!(report.stats.corrupt, sent as u64, "{:?}", report.stats);
    assert_eq!(report.stats.received(), sent as u64);
}

#[test]
fn a_short_soak_of_mammoth_serve_keeps_memory_flat_and_the_watchdog_quiet() {
    // The CI cut of `mammoth bench soak` (the full one is two hours of simulated time; see
    // BENCHMARKS.md): 40 s of it at 4x (CI's two cores are shared with other tests), 20 % loss
    // and 50 ms of jitter each way.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mammoth"))
        .args(["bench", "soak", "--sim-s", "40", "--speed", "4"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    println!("{text}{}", String::from_utf8_lossy(&out.stderr));
    // Exit 1 when a check fails. Whether the server kept the speed asked is a matter of the
    // machine's load (2.8x of 4x once, with this binary's other tests on CI's two cores): speed
    // is the benchmark's to judge (BENCHMARKS.md), so this test holds only memory and watchdog.
    assert!(matches!(out.status.code(), Some(0 | 1)), "{text}");
    assert!(
        text.contains("[ok] memory flat") && text.contains("[ok] no missed watchdog"),
        "{text}"
    );
}

/// `mammoth serve` with no duration, driven for a second, then sent `signal`: it stops at its
/// next cycle, prints its counters and final pose, and exits 0.
fn serve_stops_cleanly_on(signal: &str) {
    let server = Server::start("127.0.0.1:0", &["--speed", "2"]);
    let mut link = UdpLink::connect(server.addr).unwrap();
    assert!(first_turning(&mut link, 3.0, 1.0).is_some());
    server.signal(signal);
    let (counts, status, text) = server.finish_and_exit(Duration::from_secs(10));
    println!("{text}");
    assert_eq!(status.code(), Some(0), "SIG{signal}: {status:?}\n{text}");
    assert!(text.contains("stopped by a signal"), "{text}");
    assert!(text.contains("mammoth serve: final pose x "), "{text}");
    assert!(
        counts["accepted"] > 0 && counts["sessions"] == 1,
        "{counts:?}"
    );
}

#[test]
fn sigint_stops_mammoth_serve_with_its_counters_and_exit_0() {
    serve_stops_cleanly_on("INT");
}

#[test]
fn sigterm_stops_mammoth_serve_with_its_counters_and_exit_0() {
    serve_stops_cleanly_on("TERM");
}

#[test]
fn a_server_told_to_stop_holds_the_rover_as_its_watchdog_does() {
    use mammoth::twin::ActuatorId;
    use std::sync::atomic::{AtomicBool, Ordering};
    let mut server = in_process_server();
    let addr = server.local_addr().unwrap();
    let stop = AtomicBool::new(false);
    let wheel = ActuatorId {
        leg: 0,
        role: ActuatorRole::Wheel,
    };
    std::thread::scope(|scope| {
        let running = scope.spawn(|| server.run(2.0, None, None, &stop).unwrap());
        let mut link = UdpLink::connect(addr).unwrap();
        assert!(first_turning(&mut link, 3.0, 1.0).is_some());
        // Still commanding the wheel when the stop comes.
        link.send(10.0, &wheel_1_at(1.0)).unwrap();
        std::thread::sleep(Duration::from_millis(100));
        stop.store(true, Ordering::Relaxed);
        running.join().unwrap()
    });
    let twin = server.bus().twin();
    assert_eq!(
        twin.servo(wheel).unwrap().goal().velocity,
        0.0,
        "wheel stopped"
    );
    let thigh = twin.thigh_actuator(0);
    assert_eq!(thigh.goal().speed, 0.0, "thigh held");
    assert_eq!(
        thigh.goal().stroke,
        thigh.stroke(),
        "thigh held where it is"
    );
}

#[test]
fn serve_help_names_the_four_ports() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mammoth"))
        .args(["serve", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&out.stdout).replace('\n', " ");
    let help = help.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        help.contains("the depth stream listen on the next three ports")
            && help.contains("Port 0 picks four consecutive free ports"),
        "{help}"
    );
}
