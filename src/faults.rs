//! A scenario's timed faults, applied to the hardware side (the twin behind its managers) and to
//! the link as their times come.

use mammoth_control::protocol::Kind;

use crate::hardware_bus::HardwareBus;
use crate::lossy_channel::LinkFaults;
use crate::scenario::{Fault, FaultKind, SensorStream};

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
        FaultKind::SensorDropout(stream, duration) => {
            let kinds: &[Kind] = match stream {
                SensorStream::Imu => &[Kind::Imu],
                SensorStream::Localisation => &[Kind::Localisation],
                SensorStream::Rotary => &[Kind::RotaryMobility, Kind::RotaryStatus],
                SensorStream::Linear => &[Kind::LinearState],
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
