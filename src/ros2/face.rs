//! The twin and its on-board controller as one ROS 2 node (`mammoth serve --ros2`).
//!
//! The twin runs behind its managers on the in-process link, as in `mammoth run`, with the
//! controller in closed loop; time runs at real time times a speed factor and is published on
//! `/clock`. Every [`CLOCK_PERIOD`] of simulated time the node reads what has come on its
//! subscriptions and publishes the clock (and a new IMU sample or depth frame when there is one);
//! every control cycle it runs the controller on the commands in force
//! ([`super::commands::CommandArbiter`]) and publishes the joint states, the transforms and the
//! odometry; every [`POWER_PERIOD`] the actuators' power and the bus. docs/ros2.md lists it all.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result, anyhow};
use mammoth_control::{Controller, Task, Transport};
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{
    Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, Publisher,
    QosProfile, Subscription,
};
use serde::Serialize;
use serde::de::DeserializeOwned;

use super::commands::{CommandArbiter, Decision, JointGroup};
use super::messages::{
    BatteryState, Bool, Clock, Float64MultiArray, Header, Imu, JointState, Odometry, Path, Point,
    PointCloud2, Pose, PoseStamped, StringMessage, TfMessage, Time, Twist,
};
use super::robot_messages as rm;
use crate::hardware::{FaultSchedule, InProcessLink};
use crate::scenario::Scenario;
use crate::scenario::setup;
use crate::twin::RobotDescription;

/// Simulated time between looks at the subscriptions and `/clock` samples (s): 100 Hz.
pub const CLOCK_PERIOD: f64 = 0.01;
/// Simulated time between samples of `/actuator_power` and `/battery_state` (s): the DXL-Pro
/// manager's status period.
pub const POWER_PERIOD: f64 = 0.25;
/// Period of the controller's terrain map on `/terrain_map` (s): 2 Hz.
pub const MAP_PERIOD: f64 = 0.5;

/// How the face runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ros2Options {
    /// The DDS domain id (ROS_DOMAIN_ID), 0-232.
    pub domain_id: u16,
    /// Times real time.
    pub speed: f64,
    /// Stop at this simulated time (s).
    pub until: Option<f64>,
    /// Stop once no command has come for this long (s of simulated time) after the first.
    pub idle_exit: Option<f64>,
}

/// What a run of the face did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ros2Report {
    /// The twin's true body pose at the end.
    pub final_pose: mammoth_kinematics::BodyPose,
    /// Simulated time reached (s).
    pub sim_time: f64,
    /// Wall time taken (s).
    pub wall_time: f64,
    /// Samples published.
    pub published: u64,
    /// Samples a full reliable send window dropped.
    pub dropped: u64,
    /// Commands taken.
    pub received: u64,
    /// Samples refused: undecodable, or with values out of their domain.
    pub refused: u64,
    /// Times the managers' watchdog stopped the rover.
    pub watchdog_trips: u64,
}

/// A ROS 2 type name, `package/msg/Type`.
type TypeName = (&'static str, &'static str);

/// Counters of the node's traffic.
#[derive(Default)]
struct Counts {
    published: u64,
    dropped: u64,
    received: u64,
    refused: u64,
}

/// The node with its topics.
struct FaceNode {
    node: Node,
    counts: Counts,
}

/// Reliable, as ROS 2's default profile, keeping the last `depth`; a full send window drops the
/// sample rather than stall the simulation.
fn reliable(depth: usize) -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Fail)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

/// Best effort: a subscription that matches reliable and best-effort publishers alike.
fn best_effort(depth: usize) -> QosProfile {
    QosProfile::subscription_default()
        .reliability_best_effort()
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

/// `/a/b/c` as a ROS name.
fn name(path: &str) -> Result<Name> {
    let (ns, base) = path.rsplit_once('/').unwrap_or(("", path));
    let ns = if ns.is_empty() { "/" } else { ns };
    Name::new(ns, base).map_err(|e| anyhow!("bad topic name {path}: {e:?}"))
}

impl FaceNode {
    fn publisher<M: Serialize>(
        &mut self,
        path: &str,
        (package, kind): TypeName,
        qos: QosProfile,
    ) -> Result<Publisher<M>> {
        let topic = self
            .node
            .create_topic(&name(path)?, MessageTypeName::new(package, kind), &qos)
            .map_err(|e| anyhow!("cannot create topic {path}: {e}"))?;
        self.node
            .create_publisher(&topic, Some(qos))
            .map_err(|e| anyhow!("cannot publish {path}: {e}"))
    }

    fn subscription<M: DeserializeOwned + 'static>(
        &mut self,
        path: &str,
        (package, kind): TypeName,
    ) -> Result<Subscription<M>> {
        let qos = best_effort(10);
        let topic = self
            .node
            .create_topic(&name(path)?, MessageTypeName::new(package, kind), &qos)
            .map_err(|e| anyhow!("cannot create topic {path}: {e}"))?;
        self.node
            .create_subscription(&topic, Some(qos))
            .map_err(|e| anyhow!("cannot subscribe to {path}: {e}"))
    }

    fn publish<M: Serialize>(&mut self, publisher: &Publisher<M>, message: M) {
        match publisher.publish(message) {
            Ok(()) => self.counts.published += 1,
            Err(_) => self.counts.dropped += 1,
        }
    }

    /// Everything waiting on `subscription`: the decoded samples (undecodable ones counted as
    /// refused and skipped).
    fn take_all<M: DeserializeOwned + 'static>(
        &mut self,
        subscription: &Subscription<M>,
    ) -> Vec<M> {
        let mut taken = Vec::new();
        for _ in 0..1000 {
            match subscription.take() {
                Ok(Some((m, _))) => taken.push(m),
                Ok(None) => break,
                Err(_) => self.counts.refused += 1,
            }
        }
        taken
    }
}

/// The publishers.
struct Outputs {
    clock: Publisher<Clock>,
    joint_states: Publisher<JointState>,
    tf: Publisher<TfMessage>,
    tf_static: Publisher<TfMessage>,
    odom: Publisher<Odometry>,
    ground_truth: Publisher<Odometry>,
    imu: Publisher<Imu>,
    description: Publisher<StringMessage>,
    power: Publisher<Float64MultiArray>,
    battery: Publisher<BatteryState>,
    cloud: Publisher<PointCloud2>,
    terrain_map: Publisher<PointCloud2>,
    plan: Publisher<Path>,
}

/// The subscriptions.
struct Inputs {
    cmd_vel: Subscription<Twist>,
    goals: Vec<(JointGroup, Subscription<Float64MultiArray>)>,
    estop: Subscription<Bool>,
}

/// Serve `scenario`'s twin (its world, start, seed, faults and camera; its task is left to the
/// ROS 2 commands) as a ROS 2 node until `options.until`, the idle limit or `stop`.
pub fn serve(scenario: &Scenario, options: &Ros2Options, stop: &AtomicBool) -> Result<Ros2Report> {
    let scenario = setup::prepare(scenario)?;
    let description: RobotDescription = crate::default_robot();
    let bus = setup::hardware(&scenario).context("cannot place the rover")?;
    let mut link = InProcessLink::new(bus, Default::default(), scenario.seed);
    let mut controller = Controller::new(scenario.rover.geometry.clone(), scenario.controller);
    // A scenario's path to follow (a plan task, planned above, or waypoints) is followed until
    // the first ROS 2 command; every other task is left to ROS 2.
    let follow = setup::task_at(&scenario, 0.0).filter(|t| matches!(t, Task::Follow(..)));
    let following = follow.is_some();
    controller.set_task(follow.unwrap_or(Task::Hold), 0.0);
    let mut schedule = FaultSchedule::new(scenario.faults.clone());
    let noise = scenario.sensor_noise;

    let context = Context::with_options(ContextOptions::new().domain_id(options.domain_id))
        .map_err(|e| anyhow!("cannot join DDS domain {}: {e}", options.domain_id))?;
    let node = context
        .new_node(
            NodeName::new("/", "mammoth_twin").map_err(|e| anyhow!("{e:?}"))?,
            NodeOptions::new().enable_rosout(false),
        )
        .map_err(|e| anyhow!("cannot create the node: {e}"))?;
    let mut n = FaceNode {
        node,
        counts: Counts::default(),
    };
    let latched = reliable(1).durability(Durability::TransientLocal);
    let out = Outputs {
        clock: n.publisher("/clock", ("rosgraph_msgs", "Clock"), reliable(1))?,
        joint_states: n.publisher("/joint_states", ("sensor_msgs", "JointState"), reliable(10))?,
        tf: n.publisher("/tf", ("tf2_msgs", "TFMessage"), reliable(100))?,
        tf_static: n.publisher("/tf_static", ("tf2_msgs", "TFMessage"), latched.clone())?,
        odom: n.publisher("/odom", ("nav_msgs", "Odometry"), reliable(10))?,
        ground_truth: n.publisher("/ground_truth/odom", ("nav_msgs", "Odometry"), reliable(10))?,
        imu: n.publisher("/imu", ("sensor_msgs", "Imu"), reliable(10))?,
        description: n.publisher("/robot_description", ("std_msgs", "String"), latched)?,
        power: n.publisher(
            "/actuator_power",
            ("std_msgs", "Float64MultiArray"),
            reliable(10),
        )?,
        battery: n.publisher(
            "/battery_state",
            ("sensor_msgs", "BatteryState"),
            reliable(10),
        )?,
        cloud: n.publisher(
            "/camera/depth/points",
            ("sensor_msgs", "PointCloud2"),
            reliable(2),
        )?,
        terrain_map: n.publisher("/terrain_map", ("sensor_msgs", "PointCloud2"), reliable(1))?,
        plan: n.publisher(
            "/plan",
            ("nav_msgs", "Path"),
            reliable(1).durability(Durability::TransientLocal),
        )?,
    };
    let mut goals = Vec::new();
    for group in JointGroup::ALL {
        let path = format!("/{}/commands", group.controller_name());
        goals.push((
            group,
            n.subscription(&path, ("std_msgs", "Float64MultiArray"))?,
        ));
    }
    let inputs = Inputs {
        cmd_vel: n.subscription("/cmd_vel", ("geometry_msgs", "Twist"))?,
        goals,
        estop: n.subscription("/estop", ("std_msgs", "Bool"))?,
    };

    n.publish(
        &out.description,
        StringMessage {
            data: crate::DEFAULT_URDF.to_owned(),
        },
    );
    if let Some(camera) = link.bus().camera() {
        let iso = camera.mount().body_from_sensor();
        let t = rm::transform(0.0, rm::BASE_FRAME, rm::CAMERA_FRAME, &iso);
        n.publish(
            &out.tf_static,
            TfMessage {
                transforms: vec![t],
            },
        );
    }

    if let Task::Follow(follower, _) = controller.task() {
        n.publish(&out.plan, plan_path(&follower.waypoints));
    }

    let cycle_ticks = (controller.config().cycle / CLOCK_PERIOD).round().max(1.0) as u64;
    let power_ticks = (POWER_PERIOD / CLOCK_PERIOD).round() as u64;
    let map_ticks = (MAP_PERIOD / CLOCK_PERIOD).round() as u64;
    let mut bus_energy_before = link.bus().twin().total_bus_energy();
    let mut arbiter = CommandArbiter::default();
    let mut energy_before: Vec<f64> = link
        .bus()
        .twin()
        .energy_by_actuator()
        .iter()
        .map(|(_, e)| *e)
        .collect();
    let mut last_imu = f64::NEG_INFINITY;
    let mut last_cloud = None;
    let mut watchdog_trips = 0;
    let mut tripped = false;
    let wall = Instant::now();
    let mut k: u64 = 0;
    loop {
        let now = k as f64 * CLOCK_PERIOD;
        let idle = match (options.idle_exit, arbiter.last_command()) {
            (Some(limit), Some(last)) => now - last > limit,
            _ => false,
        };
        if stop.load(Ordering::Relaxed) {
            // Told to stop: the managers hold the rover, as their watchdog does.
            link.bus_mut().hold();
            break;
        }
        if idle || options.until.is_some_and(|u| now + 0.5 * CLOCK_PERIOD >= u) {
            break;
        }
        let t = (k + 1) as f64 * CLOCK_PERIOD;
        let due = wall.elapsed().as_secs_f64() * options.speed;
        if t > due {
            let wait = ((t - due) / options.speed).min(0.002);
            std::thread::sleep(Duration::from_secs_f64(wait));
            continue;
        }
        k += 1;

        let estimate = controller.status().estimate;
        for twist in n.take_all(&inputs.cmd_vel) {
            match arbiter.take_twist(twist, now) {
                Ok(()) => n.counts.received += 1,
                Err(_) => n.counts.refused += 1,
            }
        }
        for (group, subscription) in &inputs.goals {
            for goal in n.take_all(subscription) {
                match arbiter.take_goals(*group, &goal.data, &controller, estimate.as_ref(), now) {
                    Ok(()) => n.counts.received += 1,
                    Err(_) => n.counts.refused += 1,
                }
            }
        }
        for pressed in n.take_all(&inputs.estop) {
            link.bus_mut().twin_mut().set_estop(pressed.data);
            n.counts.received += 1;
        }

        link.apply_faults(&mut schedule, t);
        let frame = link.receive(t)?;
        n.publish(
            &out.clock,
            Clock {
                clock: Time::from_seconds(t),
            },
        );
        if frame.imu.stamp > last_imu {
            last_imu = frame.imu.stamp;
            n.publish(&out.imu, rm::imu(&frame.imu, &noise));
        }
        if let Some(cloud) = &frame.depth
            && last_cloud != Some(cloud.frame_id)
        {
            last_cloud = Some(cloud.frame_id);
            n.publish(
                &out.cloud,
                PointCloud2::xyz(cloud.stamp, rm::CAMERA_FRAME, &cloud.points),
            );
        }

        if k.is_multiple_of(cycle_ticks) {
            // The path is followed until ROS 2 sends its first command.
            let decision = if following && arbiter.last_command().is_none() {
                None
            } else {
                arbiter.decide(t, controller.status().estimate.as_ref())
            };
            match &decision {
                Some(Decision::Teleop(input)) => controller.set_task(Task::Teleop(*input), t),
                Some(Decision::Hold) if *controller.task() != Task::Hold => {
                    controller.set_task(Task::Hold, t)
                }
                _ => {}
            }
            let commands = controller.step(t, &frame);
            let send = match decision {
                Some(Decision::Direct(c)) => Some(c),
                Some(Decision::Silent) => None,
                Some(Decision::Teleop(_) | Decision::Hold) | None => commands,
            };
            if let Some(c) = send {
                link.send(t, &c)?;
            }
            let twin = link.bus().twin();
            n.publish(&out.joint_states, rm::joint_state(twin, t));
            let mut transforms = rm::link_transforms(&description, twin, t);
            let truth = rm::true_odometry(twin, t);
            transforms.push(rm::odometry_transform(&truth));
            if let Some(e) = &controller.status().estimate {
                let odom = rm::estimated_odometry(e, &noise, t);
                transforms.push(rm::odometry_transform(&odom));
                n.publish(&out.odom, odom);
            }
            n.publish(&out.tf, TfMessage { transforms });
            n.publish(&out.ground_truth, truth);
            let now_tripped = link.bus().watchdog_tripped();
            if now_tripped && !tripped {
                watchdog_trips += 1;
            }
            tripped = now_tripped;
        }

        if k.is_multiple_of(power_ticks) {
            let twin = link.bus().twin();
            let energy = twin.energy_by_actuator();
            let power = rm::actuator_power(&energy, &energy_before, POWER_PERIOD);
            energy_before = energy.iter().map(|(_, e)| *e).collect();
            // The battery gives what the drives draw from the bus, not what they report.
            let bus_energy = twin.total_bus_energy();
            let watts = (bus_energy - bus_energy_before) / POWER_PERIOD;
            bus_energy_before = bus_energy;
            let voltage = twin.bus_voltage();
            n.publish(&out.power, power);
            n.publish(&out.battery, battery(t, voltage, watts));
        }
        if k.is_multiple_of(map_ticks)
            && let Some(mapper) = controller.mapper()
        {
            // The map's frame is the controller's track: the estimate's odom.
            let points: Vec<[f32; 3]> =
                mapper.map().points().map(|p| p.map(|v| v as f32)).collect();
            n.publish(
                &out.terrain_map,
                PointCloud2::xyz(t, rm::ODOM_FRAME, &points),
            );
        }
    }
    let twin = link.bus().twin();
    Ok(Ros2Report {
        final_pose: twin.body_pose(),
        sim_time: twin.time(),
        wall_time: wall.elapsed().as_secs_f64(),
        published: n.counts.published,
        dropped: n.counts.dropped,
        received: n.counts.received,
        refused: n.counts.refused,
        watchdog_trips,
    })
}

/// The path being followed as a nav_msgs/Path in [`rm::ODOM_FRAME`] (the controller's frame):
/// each waypoint's x, y, its clearance above the wheels as z, and its yaw.
fn plan_path(waypoints: &[mammoth_control::path_follower::Waypoint]) -> Path {
    let header = Header::new(0.0, rm::ODOM_FRAME);
    let poses = waypoints
        .iter()
        .map(|w| PoseStamped {
            header: header.clone(),
            pose: Pose {
                position: Point {
                    x: w.position[0],
                    y: w.position[1],
                    z: w.height,
                },
                orientation: nalgebra::UnitQuaternion::from_euler_angles(0.0, 0.0, w.yaw).into(),
            },
        })
        .collect();
    Path { header, poses }
}

/// The 24 V actuator bus as a sensor_msgs/BatteryState: its voltage and the current all 16
/// actuators draw (negative: discharging); what the twin does not model is NaN or unknown.
fn battery(t: f64, voltage: f64, watts: f64) -> BatteryState {
    BatteryState {
        header: Header::new(t, rm::BASE_FRAME),
        voltage: voltage as f32,
        temperature: f32::NAN,
        current: if voltage > 0.0 {
            -(watts / voltage) as f32
        } else {
            0.0
        },
        charge: f32::NAN,
        capacity: f32::NAN,
        design_capacity: f32::NAN,
        percentage: f32::NAN,
        power_supply_status: 2, // DISCHARGING
        power_supply_health: 0, // UNKNOWN
        power_supply_technology: 0,
        present: true,
        location: "actuator bus (24 V)".into(),
        ..BatteryState::default()
    }
}
