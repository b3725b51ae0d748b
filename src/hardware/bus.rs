//! The rover's embedded managers around the twin, on the real bus schedule (sec. 3.3.1):
//!
//! - the DXL-Pro manager runs the RS-485 bus at 20 transactions a second in a 250 ms cycle of
//!   write, mobility read, write, mobility read, status read: goals reach the 12 servos every
//!   125 ms, positions and velocities come back every 125 ms, temperature, current and voltage
//!   every 250 ms;
//! - the linear actuator manager takes the thighs' goals and broadcasts their state at 10 Hz;
//! - the IMU streams at 50 Hz; the localisation solves a fix from an image at 10 Hz and sends it
//!   [`LATENCY`] later, stamped with the image's time, unless too few markers were seen;
//! - the RGB-D camera, when fitted, sends a depth frame at 30 Hz, in fragments.
//!
//! A watchdog in the managers stops the rover (wheels to zero, every joint held where it is)
//! when no command has arrived for [`WATCHDOG`]. The same bus serves the in-process link
//! and `mammoth serve`.

use mammoth_control::messages::{
    LINEAR_COUNT, LinearActuatorCommand, LinearSensor, PoseSample, ROTARY_COUNT, RotaryCommand,
};
use mammoth_control::protocol::{Body, DEPTH_PERIOD, Kind, Mobility, Status, fragments};
use mammoth_kinematics::LEG_COUNT;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::twin::actuators::dxl_pro::DxlCommand;
use crate::twin::actuators::linear_actuator::LinearCommand;
use crate::twin::depth_camera::TwinCamera;
use crate::twin::physics_world::PHYSICS_DT;
use crate::twin::sensors::{BodySensors, LATENCY, SensorNoise};
use crate::twin::{ActuatorId, Twin};

pub use mammoth_control::protocol::{
    IMU_PERIOD, LINEAR_PERIOD, LOCALISATION_PERIOD, ROTARY_TRANSACTION, WATCHDOG,
};

/// One transaction of the 250 ms DXL-Pro cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Slot {
    Write,
    Mobility,
    Status,
}

const CYCLE: [Slot; 5] = [
    Slot::Write,
    Slot::Mobility,
    Slot::Write,
    Slot::Mobility,
    Slot::Status,
];

/// The twin's actuator behind slot `i` of the rotary messages.
fn rotary_actuator(i: usize) -> ActuatorId {
    ActuatorId::from_rotary_slot(i).expect("a rotary slot")
}

/// A message the managers send out: a sample and when it was taken (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading {
    /// The time it was sampled (s).
    pub stamp: f64,
    /// The message.
    pub body: Body,
}

/// The twin behind its embedded managers.
pub struct HardwareBus {
    twin: Twin,
    sensors: BodySensors,
    rng: ChaCha8Rng,
    rotary_goal: Option<[RotaryCommand; ROTARY_COUNT]>,
    linear_goal: Option<[LinearActuatorCommand; LINEAR_COUNT]>,
    last_command: Option<f64>,
    watchdog_tripped: bool,
    step: u64,
    dropouts: Vec<(Kind, f64)>,
    /// Localisation fixes solved and not yet delivered, oldest first, with their due time (s).
    fixes_in_flight: std::collections::VecDeque<(f64, PoseSample)>,
    camera: Option<TwinCamera>,
    depth_frames: u64,
}

/// Steps of the physics per period.
fn steps(period: f64) -> u64 {
    (period / PHYSICS_DT).round() as u64
}

impl HardwareBus {
    /// The managers around `twin`; `seed` drives the body sensors' noise.
    pub fn new(twin: Twin, noise: SensorNoise, seed: u64) -> Self {
        let step = twin.steps();
        Self {
            twin,
            sensors: BodySensors::new(noise),
            rng: ChaCha8Rng::seed_from_u64(seed ^ 0x05EE_DB05),
            rotary_goal: None,
            linear_goal: None,
            last_command: None,
            watchdog_tripped: false,
            step,
            dropouts: Vec::new(),
            fixes_in_flight: std::collections::VecDeque::new(),
            camera: None,
            depth_frames: 0,
        }
    }

    /// Fit the RGB-D camera: from now on it sends a frame every [`DEPTH_PERIOD`].
    pub fn fit_camera(&mut self, camera: TwinCamera) {
        self.camera = Some(camera);
    }

    /// The RGB-D camera, if fitted.
    pub fn camera(&self) -> Option<&TwinCamera> {
        self.camera.as_ref()
    }

    /// The twin.
    pub fn twin(&self) -> &Twin {
        &self.twin
    }

    /// The twin, to inject faults.
    pub fn twin_mut(&mut self) -> &mut Twin {
        &mut self.twin
    }

    /// The body sensors, to inject faults.
    pub fn sensors_mut(&mut self) -> &mut BodySensors {
        &mut self.sensors
    }

    /// The current time (s).
    pub fn time(&self) -> f64 {
        self.twin.time()
    }

    /// When the last command arrived (s), if one has.
    pub fn last_command(&self) -> Option<f64> {
        self.last_command
    }

    /// Whether the watchdog has stopped the rover (until the next command).
    pub fn watchdog_tripped(&self) -> bool {
        self.watchdog_tripped
    }

    /// Stop sending messages of `kind` until `until` (s): a sensor dropout.
    pub fn drop_out(&mut self, kind: Kind, until: f64) {
        self.dropouts.push((kind, until));
    }

    /// A command arriving now from the controller: applied at the next write slot (rotary) or
    /// manager period (linear). Sensor messages are not commands and are ignored.
    pub fn deliver(&mut self, body: &Body) {
        match *body {
            Body::RotaryWrite(goal) => self.rotary_goal = Some(goal),
            Body::LinearCommand(goal) => self.linear_goal = Some(goal),
            _ => return,
        }
        self.last_command = Some(self.twin.time());
        self.watchdog_tripped = false;
    }

    /// Run until `t` (s), appending what the managers send out (to be numbered by the link
    /// that carries it).
    pub fn advance_to(&mut self, t: f64, out: &mut Vec<Reading>) {
        let rotary = steps(ROTARY_TRANSACTION);
        let linear = steps(LINEAR_PERIOD);
        let imu = steps(IMU_PERIOD);
        let localisation = steps(LOCALISATION_PERIOD);
        while self.twin.time() + 0.5 * PHYSICS_DT < t {
            let k = self.step;
            self.watchdog();
            if k.is_multiple_of(rotary) {
                match CYCLE[((k / rotary) % CYCLE.len() as u64) as usize] {
                    Slot::Write => self.write_rotary(),
                    Slot::Mobility => {
                        let p = self.mobility();
                        self.emit(out, p);
                    }
                    Slot::Status => {
                        let p = self.status();
                        self.emit(out, p);
                    }
                }
            }
            if k.is_multiple_of(linear) {
                self.write_linear();
                let p = self.linear_state();
                self.emit(out, p);
            }
            if k.is_multiple_of(imu) {
                let s = self.sensors.imu(&self.twin, &mut self.rng);
                let p = self.reading(Body::Imu(s));
                self.emit(out, p);
            }
            // An image taken in a dropout gives no fix, even one that would arrive after it.
            if k.is_multiple_of(localisation)
                && !self.dropping(Kind::Localisation)
                && let Some(s) = self.sensors.localisation(&self.twin, &mut self.rng)
            {
                self.fixes_in_flight.push_back((s.stamp + LATENCY, s));
            }
            self.deliver_fixes(out);
            self.depth_frame(out);
            self.twin.step();
            self.step += 1;
        }
    }

    /// A depth frame when one is due: at the first step at or after each multiple of the 30 Hz
    /// period (the period is not a whole number of physics steps).
    fn depth_frame(&mut self, out: &mut Vec<Reading>) {
        let Some(camera) = &mut self.camera else {
            return;
        };
        let t = self.twin.time();
        if t + 0.5 * PHYSICS_DT < self.depth_frames as f64 * DEPTH_PERIOD {
            return;
        }
        self.depth_frames += 1;
        let cloud = camera.capture(&self.twin, &mut self.rng);
        for f in fragments(&cloud) {
            let p = self.reading(Body::DepthFragment(f));
            self.emit(out, p);
        }
    }

    /// Send `reading` unless its stream is dropped out.
    /// Whether messages of `kind` are in a dropout now.
    fn dropping(&self, kind: Kind) -> bool {
        let t = self.twin.time();
        self.dropouts
            .iter()
            .any(|(k, until)| *k == kind && t < *until)
    }

    fn emit(&self, out: &mut Vec<Reading>, reading: Reading) {
        if !self.dropping(reading.body.kind()) {
            out.push(reading);
        }
    }

    /// Send the fixes due by now, each stamped with its image's time.
    fn deliver_fixes(&mut self, out: &mut Vec<Reading>) {
        let now = self.twin.time();
        while let Some(&(due, fix)) = self.fixes_in_flight.front() {
            if due > now + 0.5 * PHYSICS_DT {
                break;
            }
            self.fixes_in_flight.pop_front();
            self.emit(
                out,
                Reading {
                    stamp: fix.stamp,
                    body: Body::Localisation(fix),
                },
            );
        }
    }

    fn reading(&self, body: Body) -> Reading {
        Reading {
            stamp: self.twin.time(),
            body,
        }
    }

    /// Stop the rover when the controller has gone quiet.
    fn watchdog(&mut self) {
        let Some(last) = self.last_command else {
            return;
        };
        if self.watchdog_tripped || self.twin.time() - last <= WATCHDOG {
            return;
        }
        self.watchdog_tripped = true;
        self.hold();
    }

    /// Stop the rover safely, as the watchdog does: wheels to zero, the hips, ankles and thighs
    /// held where they are, until the next command (`mammoth serve` does this when it is told to
    /// stop).
    pub fn hold(&mut self) {
        let mut hold = [RotaryCommand::default(); ROTARY_COUNT];
        for (i, h) in hold.iter_mut().enumerate() {
            h.position = self.twin.joint_position(rotary_actuator(i));
        }
        self.rotary_goal = Some(hold);
        self.linear_goal = Some(std::array::from_fn(|leg| LinearActuatorCommand {
            stroke: self.twin.thigh_actuator(leg).stroke(),
            speed: 0.0,
        }));
        self.write_rotary();
        self.write_linear();
    }

    fn write_rotary(&mut self) {
        let Some(goal) = self.rotary_goal else {
            return;
        };
        for (i, g) in goal.iter().enumerate() {
            let command = DxlCommand {
                position: g.position,
                velocity: g.velocity,
            };
            self.twin.command_rotary(rotary_actuator(i), command);
        }
    }

    fn write_linear(&mut self) {
        let Some(goal) = self.linear_goal else {
            return;
        };
        for (leg, g) in goal.iter().enumerate() {
            self.twin.command_thigh(
                leg,
                LinearCommand {
                    stroke: g.stroke,
                    speed: g.speed,
                },
            );
        }
    }

    fn mobility(&mut self) -> Reading {
        let m = std::array::from_fn(|i| {
            let reading = self
                .twin
                .rotary_reading(rotary_actuator(i))
                .expect("a rotary slot");
            Mobility {
                position: reading.position,
                velocity: reading.velocity,
            }
        });
        self.reading(Body::RotaryMobility(m))
    }

    fn status(&mut self) -> Reading {
        let s = std::array::from_fn(|i| {
            let reading = self
                .twin
                .rotary_reading(rotary_actuator(i))
                .expect("a rotary slot");
            Status {
                temperature: reading.temperature,
                current: reading.current,
                voltage: reading.voltage,
            }
        });
        self.reading(Body::RotaryStatus(s))
    }

    fn linear_state(&mut self) -> Reading {
        let l: [LinearSensor; LEG_COUNT] = std::array::from_fn(|leg| {
            let r = self.twin.thigh_reading(leg);
            LinearSensor {
                stroke: r.stroke,
                current: r.current,
                voltage: r.voltage,
                force: r.force,
                stamp: self.twin.time(),
            }
        });
        self.reading(Body::LinearState(l))
    }
}
