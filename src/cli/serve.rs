//! `mammoth serve`: the twin as stand-in hardware answering docs/protocol.md over UDP.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result};
use clap::Args;
use mammoth::hardware::bus::HardwareBus;
use mammoth::hardware::faults::FaultSchedule;
use mammoth::hardware::server::HardwareServer;
use mammoth::scenario::Scenario;
use mammoth::twin::rover_build::RoverBuild;
use mammoth::twin::sensors::SensorNoise;
use mammoth::twin::{StartState, Twin};
use mammoth_world::World;

/// Arguments of `mammoth serve`.
#[derive(Debug, Args)]
pub struct ServeArgs {
    /// World file; without it, the scenario's world or the embedded Mars Lab.
    #[arg(long, value_name = "FILE")]
    pub world: Option<PathBuf>,
    /// Address of the rotary-actuator manager; the linear-actuator manager, the sensor stream and
    /// the depth stream listen on the next three ports. Port 0 picks four consecutive free ports.
    #[arg(long, value_name = "HOST:PORT", default_value = "127.0.0.1:7400")]
    pub bind: SocketAddr,
    /// Scenario whose world, start state, seed, duration and faults to serve.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Run at this many times real time, in (0, 100] (the twin runs as fast as it can when it
    /// cannot keep up).
    #[arg(long, value_name = "X", default_value_t = 1.0, value_parser = speed)]
    pub speed: f64,
    /// Stop after this much simulated time (s, at most 1e7); default: the scenario's duration,
    /// or never.
    #[arg(long, value_name = "S", value_parser = seconds)]
    pub duration: Option<f64>,
    /// Exit once no command has arrived for this long (s of simulated time, at most 1e7) after
    /// the first, e.g. when a test's client has finished.
    #[arg(long, value_name = "S", value_parser = seconds)]
    pub idle_exit: Option<f64>,
    /// Seed of the sensor noise (default: the scenario's, or 1).
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
    /// Serve the twin and its on-board controller as a ROS 2 node (DDS) instead of the UDP
    /// managers: docs/ros2.md.
    #[arg(long, conflicts_with = "bind")]
    pub ros2: bool,
    /// The DDS domain (ROS_DOMAIN_ID) of `--ros2`, 0-232.
    #[arg(long, value_name = "N", default_value_t = 0, value_parser = clap::value_parser!(u16).range(0..=232), requires = "ros2")]
    pub domain_id: u16,
}

/// The scenario `--ros2` serves without `--scenario`: the rover standing at Table 7.1's start.
#[cfg(feature = "ros2")]
const ROS2_DEFAULT_SCENARIO: &str = r#"
name = "ros2"
description = "The rover at the Table 7.1 start, commanded over ROS 2."
duration_s = 86400.0
[start]
position = [4.5, 4.0]
height_m = 0.7
[task]
kind = "hold"
"#;

/// A number in `(0, max]`.
fn bounded(text: &str, max: f64) -> Result<f64, String> {
    let v: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a number"))?;
    if v.is_finite() && v > 0.0 && v <= max {
        Ok(v)
    } else {
        Err(format!("{v} is not in (0, {max}]"))
    }
}

/// A speed factor: in (0, 100].
pub fn speed(text: &str) -> Result<f64, String> {
    bounded(text, mammoth::scenario::runner::MAX_SPEED)
}

/// A span of simulated time (s): in (0, 1e7].
fn seconds(text: &str) -> Result<f64, String> {
    bounded(text, 1e7)
}

/// A flag that SIGINT and SIGTERM set, so that `mammoth serve` stops at its next cycle, holds
/// the rover, prints its counters and exits 0. A second signal while it stops ends the process
/// at once with the shell's status for the signal (130 for SIGINT, 143 for SIGTERM).
fn stop_on_signals() -> Result<Arc<AtomicBool>> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let stop = Arc::new(AtomicBool::new(false));
    for signal in [SIGINT, SIGTERM] {
        // Registered first, so that it sees the flag as the previous signal left it.
        signal_hook::flag::register_conditional_shutdown(signal, 128 + signal, Arc::clone(&stop))
            .context("cannot install the signal handlers")?;
        signal_hook::flag::register(signal, Arc::clone(&stop))
            .context("cannot install the signal handlers")?;
    }
    Ok(stop)
}

/// The line that says why the server stopped, when a signal stopped it.
fn say_if_signalled(stop: &AtomicBool) {
    if stop.load(Ordering::Relaxed) {
        eprintln!("mammoth serve: stopped by a signal; the rover is held where it is");
    }
}

/// Run `mammoth serve`.
pub fn run(args: &ServeArgs) -> Result<ExitCode> {
    let stop = stop_on_signals()?;
    if args.ros2 {
        return run_ros2(args, &stop);
    }
    let scenario = args.scenario.as_ref().map(Scenario::load).transpose()?;
    let world = match (&args.world, &scenario) {
        (Some(path), _) => World::load(path)?,
        (None, Some(s)) => s.world.clone(),
        (None, None) => mammoth::default_world(),
    };
    let seed = args.seed.or(scenario.as_ref().map(|s| s.seed)).unwrap_or(1);
    let start = scenario
        .as_ref()
        .map_or_else(StartState::table_7_1, |s| s.start);
    let rover = scenario
        .as_ref()
        .map_or_else(RoverBuild::default, |s| s.rover.clone());
    let twin = Twin::new(world, &mammoth::default_robot(), rover, &start, seed)
        .context("cannot place the rover")?;
    let noise = scenario
        .as_ref()
        .map_or_else(SensorNoise::default, |s| s.sensor_noise);
    let mut bus = HardwareBus::new(twin, noise, seed);
    // A scenario that fits the RGB-D camera (a `[camera]` section or a suspension task) has the
    // server send its depth frames too.
    if let Some(s) = &scenario
        && let Some(camera) = s.camera
    {
        bus.fit_camera(mammoth::twin::depth_camera::TwinCamera::new(
            camera,
            s.controller.mapping.mount,
        ));
    }
    let faults = FaultSchedule::new(
        scenario
            .as_ref()
            .map(|s| s.faults.clone())
            .unwrap_or_default(),
    );
    let mut server = HardwareServer::bind(bus, args.bind, faults, seed)
        .with_context(|| format!("cannot bind {}", args.bind))?
        .with_log(true);
    let at = server.local_addr()?;
    eprintln!(
        "mammoth serve: rotary manager on {at}, linear manager on port {}, sensor stream on port {}, depth stream on port {} ({}x real time)",
        at.port() + 1,
        at.port() + 2,
        at.port() + 3,
        args.speed
    );
    let duration = args.duration.or(scenario.as_ref().map(|s| s.duration));
    let report = server.run(args.speed, duration, args.idle_exit, &stop)?;
    say_if_signalled(&stop);
    let s = report.stats;
    let counts: Vec<String> = s
        .named()
        .iter()
        .skip(1)
        .map(|(name, v)| format!("{v} {}", name.replace('_', " ")))
        .collect();
    eprintln!(
        "mammoth serve: {:.1} s simulated in {:.1} s; packets sent {}; received: {}; {} sessions, {} watchdog stops",
        report.sim_time,
        report.wall_time,
        s.sent,
        counts.join(", "),
        report.sessions,
        report.watchdog_trips
    );
    print_final_pose(&report.final_pose);
    Ok(ExitCode::SUCCESS)
}

/// The closing line of both faces: the twin's true body pose.
fn print_final_pose(p: &mammoth_kinematics::BodyPose) {
    eprintln!(
        "mammoth serve: final pose x {:.4} y {:.4} z {:.4} m, roll {:.3} pitch {:.3} yaw {:.3} deg",
        p.position.x,
        p.position.y,
        p.position.z,
        p.roll.to_degrees(),
        p.pitch.to_degrees(),
        p.yaw.to_degrees()
    );
}

/// `mammoth serve --ros2`.
#[cfg(feature = "ros2")]
fn run_ros2(args: &ServeArgs, stop: &AtomicBool) -> Result<ExitCode> {
    use mammoth::ros2::{Ros2Options, serve};
    let mut scenario = match &args.scenario {
        Some(path) => Scenario::load(path)?,
        None => Scenario::from_toml(ROS2_DEFAULT_SCENARIO, "ros2 default scenario")?,
    };
    if let Some(path) = &args.world {
        scenario.world = World::load(path)?;
    }
    if let Some(seed) = args.seed {
        scenario.seed = seed;
    }
    let until = args
        .duration
        .or(args.scenario.as_ref().map(|_| scenario.duration));
    let options = Ros2Options {
        domain_id: args.domain_id,
        speed: args.speed,
        until,
        idle_exit: args.idle_exit,
    };
    eprintln!(
        "mammoth serve: ROS 2 node /mammoth_twin on DDS domain {} ({}x real time)",
        args.domain_id, args.speed
    );
    let r = serve(&scenario, &options, stop)?;
    say_if_signalled(stop);
    eprintln!(
        "mammoth serve: {:.1} s simulated in {:.1} s; {} samples published ({} dropped), {} commands taken, {} refused, {} watchdog stops",
        r.sim_time, r.wall_time, r.published, r.dropped, r.received, r.refused, r.watchdog_trips
    );
    print_final_pose(&r.final_pose);
    Ok(ExitCode::SUCCESS)
}

/// `mammoth serve --ros2` in a build without the face.
#[cfg(not(feature = "ros2"))]
fn run_ros2(_args: &ServeArgs, _stop: &AtomicBool) -> Result<ExitCode> {
    anyhow::bail!("--ros2: built without the ros2 feature: rebuild with --features ros2")
}
