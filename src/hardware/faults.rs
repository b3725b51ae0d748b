//! A scenario's timed faults (what strikes, and when), applied to the hardware side (the twin
//! behind its managers) and to the link as their times come.

use mammoth_control::protocol::Kind;

use crate::hardware::bus::HardwareBus;
use crate::hardware::lossy_channel::LinkFaults;
use crate::twin::ActuatorId;

/// A body sensor stream that can drop out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorStream {
    /// The IMU.
    Imu,
    /// The localisation.
    Localisation,
    /// The DXL-Pro mobility and status reads.
    Rotary,
    /// The linear manager's broadcast.
    Linear,
    /// The RGB-D camera's depth frames.
    Rgbd,
}

/// One timed fault.
#[derive(Clone, Debug, PartialEq)]
pub enum FaultKind {
    /// Press the E-STOP.
    Estop,
    /// Release it.
    EstopRelease,
    /// An actuator seizes where it is.
    ActuatorStuck(ActuatorId),
    /// An actuator loses power.
    ActuatorLimp(ActuatorId),
    /// Scale the body sensors' noise.
    SensorNoise(f64),
    /// Shift every localisation fix by (x, y) m from now on: a fiducial map surveyed wrong, or a
    /// marker moved since the survey.
    LocalisationBias([f64; 2]),
    /// A stream goes silent for a while (s).
    SensorDropout(SensorStream, f64),
    /// The link loses packets with this probability and delays them up to `jitter` (s), for a
    /// while (s) or to the end.
    PacketLoss {
        /// Loss probability.
        probability: f64,
        /// Largest delay (s).
        jitter: f64,
        /// How long (s); `None` to the end.
        duration: Option<f64>,
    },
    /// The link carries nothing for a while (s).
    LinkSilence(f64),
}

/// A fault and when it strikes.
#[derive(Clone, Debug, PartialEq)]
pub struct Fault {
    /// Time (s).
    pub at: f64,
    /// What.
    pub kind: FaultKind,
}

/// The faults still to come.
#[derive(Clone, Debug, Default)]
pub struct FaultSchedule {
    pending: Vec<Fault>,
}

impl FaultSchedule {
    /// The faults of a scenario, in time order.
    pub fn new(mut faults: Vec<Fault>) -> Self {
        faults.sort_by(|a, b| b.at.total_cmp(&a.at));
        Self { pending: faults }
    }

    /// Apply every fault due by `t`.
    pub fn apply_due(&mut self, t: f64, bus: &mut HardwareBus, link: &mut LinkFaults) {
        while self.pending.last().is_some_and(|f| f.at <= t) {
            let fault = self.pending.pop().expect("checked above");
            apply(&fault, bus, link);
        }
    }
}

/// Apply one fault.
pub fn apply(fault: &Fault, bus: &mut HardwareBus, link: &mut LinkFaults) {
    let t = fault.at;
    match &fault.kind {
        FaultKind::Estop => bus.twin_mut().set_estop(true),
        FaultKind::EstopRelease => bus.twin_mut().set_estop(false),
        FaultKind::ActuatorStuck(id) => bus.twin_mut().seize(*id),
        FaultKind::ActuatorLimp(id) => bus.twin_mut().set_powered(*id, false),
        FaultKind::SensorNoise(factor) => bus.sensors_mut().scale_noise(*factor),
        FaultKind::LocalisationBias(offset) => bus.sensors_mut().localisation_bias = *offset,
        FaultKind::SensorDropout(stream, duration) => {
            let kinds: &[Kind] = match stream {
                SensorStream::Imu => &[Kind::Imu],
                SensorStream::Localisation => &[Kind::Localisation],
                SensorStream::Rotary => &[Kind::RotaryMobility, Kind::RotaryStatus],
                SensorStream::Linear => &[Kind::LinearState],
                SensorStream::Rgbd => &[Kind::DepthFragment],
            };
            for k in kinds {
                bus.drop_out(*k, t + duration);
            }
        }
        FaultKind::PacketLoss {
            probability,
            jitter,
            duration,
        } => {
            link.loss = *probability;
            link.jitter = *jitter;
            link.loss_until = duration.map(|d| t + d);
        }
        FaultKind::LinkSilence(duration) => link.silences.push((t, t + duration)),
    }
}
