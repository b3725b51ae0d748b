//! The controller's link to the twin in the same process: the twin steps in lockstep with the
//! controller's clock, behind the real bus schedule of [`HardwareBus`], and packets cross as
//! values through a channel that can lose, delay, reorder, duplicate or silence them. Both sides
//! number their packets as on the wire (each in a fixed epoch, so runs repeat bit for bit).

use mammoth_control::assembler::{FrameAssembler, Inbox};
use mammoth_control::link_stats::LinkStats;
use mammoth_control::messages::{ActuatorCommands, SensorFrame};
use mammoth_control::protocol::{Body, Endpoint, Outbox, Packet};
use mammoth_control::transport::{Transport, TransportError};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::hardware::bus::{HardwareBus, Reading};
use crate::hardware::lossy_channel::{Channel, LinkFaults};
use crate::twin::physics_world::PHYSICS_DT;

/// The epochs of the two sides of an in-process link (fixed: nothing restarts in a run).
const EPOCH: u32 = 1;

/// A [`Transport`] to the twin in this process.
pub struct InProcessLink {
    bus: HardwareBus,
    faults: LinkFaults,
    rng: ChaCha8Rng,
    uplink: Channel<Packet>,
    downlink: Channel<Packet>,
    assembler: FrameAssembler,
    bus_inbox: Inbox,
    bus_outbox: Outbox,
    bus_stats: LinkStats,
    outbox: Outbox,
    outgoing: Vec<Reading>,
}

impl InProcessLink {
    /// A link to `bus`; `seed` drives the faults.
    pub fn new(bus: HardwareBus, faults: LinkFaults, seed: u64) -> Self {
        Self {
            bus,
            faults,
            rng: ChaCha8Rng::seed_from_u64(seed ^ 0x114C),
            uplink: Channel::default(),
            downlink: Channel::default(),
            assembler: FrameAssembler::default(),
            bus_inbox: Inbox::default(),
            bus_outbox: Outbox::new(EPOCH),
            bus_stats: LinkStats::default(),
            outbox: Outbox::new(EPOCH),
            outgoing: Vec::new(),
        }
    }

    /// The managers and the twin behind them.
    pub fn bus(&self) -> &HardwareBus {
        &self.bus
    }

    /// The managers and the twin, to press the E-STOP.
    pub fn bus_mut(&mut self) -> &mut HardwareBus {
        &mut self.bus
    }

    /// Apply the scheduled faults due by `t`, to the hardware and to this link.
    pub fn apply_faults(&mut self, schedule: &mut crate::hardware::faults::FaultSchedule, t: f64) {
        schedule.apply_due(t, &mut self.bus, &mut self.faults);
    }

    /// What the hardware side saw of the controller's packets.
    pub fn hardware_stats(&self) -> LinkStats {
        self.bus_stats
    }

    /// Run the hardware to `t`, delivering the controller's packets when they arrive (to the
    /// nearest physics step).
    fn run_hardware_to(&mut self, t: f64) {
        let half_step = 0.5 * PHYSICS_DT;
        loop {
            let now = self.bus.time();
            while let Some(p) = self.uplink.receive(now + half_step) {
                let port = p.body.kind().endpoint().unwrap_or(Endpoint::Rotary);
                if self.bus_inbox.admit(&p, port, &mut self.bus_stats) {
                    self.bus.deliver(&p.body);
                }
            }
            if now + half_step >= t {
                break;
            }
            let next = self
                .uplink
                .next_arrival()
                .map_or(t, |a| a.min(t))
                .max(now + PHYSICS_DT);
            self.outgoing.clear();
            self.bus.advance_to(next, &mut self.outgoing);
            for r in self.outgoing.drain(..) {
                let port = r.body.kind().endpoint().unwrap_or(Endpoint::Sensors);
                let p = self.bus_outbox.packet(port, r.stamp, r.body);
                self.bus_stats.sent += 1;
                self.downlink.send(&self.faults, &mut self.rng, p.stamp, p);
            }
        }
    }
}

impl Transport for InProcessLink {
    fn receive(&mut self, now: f64) -> Result<SensorFrame, TransportError> {
        self.run_hardware_to(now);
        while let Some(p) = self.downlink.receive(now) {
            let from = p.body.kind().endpoint().unwrap_or(Endpoint::Sensors);
            self.assembler.take(&p, from);
        }
        Ok(self.assembler.frame().clone())
    }

    fn send(&mut self, now: f64, commands: &ActuatorCommands) -> Result<(), TransportError> {
        if !commands.is_finite() {
            return Err(TransportError::Closed(
                "refusing to send a command that is not finite".into(),
            ));
        }
        for body in [
            Body::RotaryWrite(commands.rotary),
            Body::LinearCommand(commands.linear),
        ] {
            let port = body.kind().endpoint().unwrap_or(Endpoint::Rotary);
            let packet = self.outbox.packet(port, now, body);
            self.assembler.count_sent(1);
            self.uplink.send(&self.faults, &mut self.rng, now, packet);
        }
        Ok(())
    }

    fn stats(&self) -> LinkStats {
        self.assembler.stats()
    }
}

impl crate::scenario::run_loop::Link for InProcessLink {
    fn twin(&self) -> Option<&crate::twin::Twin> {
        Some(self.bus.twin())
    }

    fn apply_faults(&mut self, schedule: &mut crate::hardware::FaultSchedule, t: f64) {
        InProcessLink::apply_faults(self, schedule, t);
    }
}
