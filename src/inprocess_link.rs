//! The controller's link to the twin in the same process: the twin steps in lockstep with the
//! controller's clock, behind the real bus schedule of [`HardwareBus`], and packets cross as
//! values through a channel that can lose, delay, reorder, duplicate or silence them.

use std::collections::VecDeque;

use mammoth_control::assembler::{FrameAssembler, SequenceFilter};
use mammoth_control::link_stats::LinkStats;
use mammoth_control::messages::{ActuatorCommands, SensorFrame};
use mammoth_control::protocol::{Body, Packet};
use mammoth_control::transport::{Transport, TransportError};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::hardware_bus::HardwareBus;
use crate::physics_world::PHYSICS_DT;

/// What the channel does to packets, both ways.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LinkFaults {
    /// Probability that a packet is lost.
    pub loss: f64,
    /// Each packet is delayed uniformly in [0, jitter] (s), so packets can arrive out of order.
    pub jitter: f64,
    /// Probability that a packet arrives twice.
    pub duplicate: f64,
    /// Windows [start, end) (s) in which the link carries nothing.
    pub silences: Vec<(f64, f64)>,
}

impl LinkFaults {
    fn silent(&self, t: f64) -> bool {
        self.silences.iter().any(|&(a, b)| (a..b).contains(&t))
    }
}

/// Packets on their way, ordered by arrival.
#[derive(Clone, Debug, Default)]
struct Channel {
    in_flight: VecDeque<(f64, Packet)>,
}

impl Channel {
    fn push(&mut self, arrival: f64, packet: Packet) {
        let at = self.in_flight.partition_point(|(t, _)| *t <= arrival);
        self.in_flight.insert(at, (arrival, packet));
    }

    fn pop_until(&mut self, t: f64) -> Option<(f64, Packet)> {
        match self.in_flight.front() {
            Some((arrival, _)) if *arrival <= t => self.in_flight.pop_front(),
            _ => None,
        }
    }

    fn next_arrival(&self) -> Option<f64> {
        self.in_flight.front().map(|(t, _)| *t)
    }
}

/// A [`Transport`] to the twin in this process.
pub struct InProcessLink {
    bus: HardwareBus,
    faults: LinkFaults,
    rng: ChaCha8Rng,
    uplink: Channel,
    downlink: Channel,
    assembler: FrameAssembler,
    bus_filter: SequenceFilter,
    bus_stats: LinkStats,
    sequence: [u32; 2],
    outgoing: Vec<Packet>,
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
            bus_filter: SequenceFilter::default(),
            bus_stats: LinkStats::default(),
            sequence: [0; 2],
            outgoing: Vec::new(),
        }
    }

    /// The managers and the twin behind them.
    pub fn bus(&self) -> &HardwareBus {
        &self.bus
    }

    /// The managers and the twin, to inject faults.
    pub fn bus_mut(&mut self) -> &mut HardwareBus {
        &mut self.bus
    }

    /// Change the channel's faults from now on.
    pub fn set_faults(&mut self, faults: LinkFaults) {
        self.faults = faults;
    }

    /// What the hardware side saw of the controller's packets.
    pub fn hardware_stats(&self) -> LinkStats {
        self.bus_stats
    }

    /// Send `packet` at `now` on `channel`, through the faults.
    fn transmit(
        faults: &LinkFaults,
        rng: &mut ChaCha8Rng,
        channel: &mut Channel,
        now: f64,
        packet: Packet,
    ) {
        if faults.silent(now) || (faults.loss > 0.0 && rng.random::<f64>() < faults.loss) {
            return;
        }
        let copies = if faults.duplicate > 0.0 && rng.random::<f64>() < faults.duplicate {
            2
        } else {
            1
        };
        for _ in 0..copies {
            let delay = if faults.jitter > 0.0 {
                rng.random::<f64>() * faults.jitter
            } else {
                0.0
            };
            channel.push(now + delay, packet);
        }
    }

    /// Run the hardware to `t`, delivering the controller's packets when they arrive (to the
    /// nearest physics step).
    fn run_hardware_to(&mut self, t: f64) {
        let half_step = 0.5 * PHYSICS_DT;
        loop {
            let now = self.bus.time();
            while let Some((_, p)) = self.uplink.pop_until(now + half_step) {
                if self
                    .bus_filter
                    .admit(p.body.kind(), p.sequence, &mut self.bus_stats)
                {
                    self.bus.deliver(&p);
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
            for p in self.outgoing.drain(..) {
                let at = p.stamp;
                Self::transmit(&self.faults, &mut self.rng, &mut self.downlink, at, p);
            }
        }
    }
}

impl Transport for InProcessLink {
    fn receive(&mut self, now: f64) -> Result<SensorFrame, TransportError> {
        self.run_hardware_to(now);
        while let Some((_, p)) = self.downlink.pop_until(now) {
            self.assembler.take(&p);
        }
        Ok(*self.assembler.frame())
    }

    fn send(&mut self, now: f64, commands: &ActuatorCommands) -> Result<(), TransportError> {
        if !commands.is_finite() {
            return Err(TransportError::Closed(
                "refusing to send a command that is not finite".into(),
            ));
        }
        for (k, body) in [
            Body::RotaryWrite(commands.rotary),
            Body::LinearCommand(commands.linear),
        ]
        .into_iter()
        .enumerate()
        {
            self.sequence[k] = self.sequence[k].wrapping_add(1);
            let packet = Packet {
                sequence: self.sequence[k],
                stamp: now,
                body,
            };
            self.assembler.count_sent(1);
            Self::transmit(&self.faults, &mut self.rng, &mut self.uplink, now, packet);
        }
        Ok(())
    }

    fn stats(&self) -> LinkStats {
        self.assembler.stats()
    }
}
