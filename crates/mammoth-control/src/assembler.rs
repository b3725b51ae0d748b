//! Folding received packets into the latest [`SensorFrame`]: one sequence filter per kind, so a
//! duplicate or a late packet is counted and never overwrites newer data.

use std::collections::HashMap;

use crate::link_stats::LinkStats;
use crate::messages::SensorFrame;
use crate::protocol::{Body, DecodeError, Kind, Packet, decode, is_newer};

/// Drops packets whose sequence number is not newer than the last accepted one.
#[derive(Clone, Debug, Default)]
pub struct SequenceFilter {
    last: HashMap<Kind, u32>,
}

/// What a filter decided.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// New: use it; `gap` packets in between were lost.
    Accept {
        /// Sequence numbers skipped.
        gap: u64,
    },
    /// Its number was the last one accepted.
    Duplicate,
    /// A newer one was accepted already.
    OutOfOrder,
}

impl SequenceFilter {
    /// Judge a packet of `kind` numbered `sequence`, and remember it if accepted.
    pub fn judge(&mut self, kind: Kind, sequence: u32) -> Verdict {
        match self.last.get(&kind) {
            Some(&last) if last == sequence => Verdict::Duplicate,
            Some(&last) if !is_newer(sequence, last) => Verdict::OutOfOrder,
            last => {
                let gap = last.map_or(0, |l| {
                    u64::from(sequence.wrapping_sub(*l).saturating_sub(1))
                });
                self.last.insert(kind, sequence);
                Verdict::Accept { gap }
            }
        }
    }

    /// Count a verdict in `stats`; true when the packet is to be used.
    pub fn admit(&mut self, kind: Kind, sequence: u32, stats: &mut LinkStats) -> bool {
        match self.judge(kind, sequence) {
            Verdict::Accept { gap } => {
                stats.accepted += 1;
                stats.lost += gap;
                true
            }
            Verdict::Duplicate => {
                stats.duplicate += 1;
                false
            }
            Verdict::OutOfOrder => {
                stats.out_of_order += 1;
                false
            }
        }
    }
}

/// The client side of the sensor stream: decodes, filters and folds packets into a frame.
#[derive(Clone, Debug, Default)]
pub struct FrameAssembler {
    frame: SensorFrame,
    filter: SequenceFilter,
    stats: LinkStats,
}

impl FrameAssembler {
    /// Take raw bytes from the wire.
    pub fn take_bytes(&mut self, bytes: &[u8]) -> Result<(), DecodeError> {
        match decode(bytes) {
            Ok(p) => {
                self.take(&p);
                Ok(())
            }
            Err(e) => {
                self.stats.corrupt += 1;
                Err(e)
            }
        }
    }

    /// Take a decoded packet; commands and subscriptions are not sensor data and are ignored.
    pub fn take(&mut self, packet: &Packet) {
        let kind = packet.body.kind();
        if !matches!(
            kind,
            Kind::RotaryMobility
                | Kind::RotaryStatus
                | Kind::LinearState
                | Kind::Imu
                | Kind::Localisation
        ) {
            return;
        }
        if !self.filter.admit(kind, packet.sequence, &mut self.stats) {
            return;
        }
        let t = packet.stamp;
        let f = &mut self.frame;
        match packet.body {
            Body::RotaryMobility(m) => {
                for (r, m) in f.rotary.iter_mut().zip(m) {
                    r.position = m.position;
                    r.velocity = m.velocity;
                    r.mobility_stamp = t;
                }
            }
            Body::RotaryStatus(s) => {
                for (r, s) in f.rotary.iter_mut().zip(s) {
                    r.temperature = s.temperature;
                    r.current = s.current;
                    r.voltage = s.voltage;
                    r.status_stamp = t;
                }
            }
            Body::LinearState(l) => {
                for (mine, theirs) in f.linear.iter_mut().zip(l) {
                    *mine = theirs;
                    mine.stamp = t;
                }
            }
            Body::Imu(i) => {
                f.imu = i;
                f.imu.stamp = t;
            }
            Body::Localisation(p) => {
                f.localisation = p;
                f.localisation.stamp = t;
            }
            _ => {}
        }
    }

    /// The latest frame.
    pub fn frame(&self) -> &SensorFrame {
        &self.frame
    }

    /// The counters so far.
    pub fn stats(&self) -> LinkStats {
        self.stats
    }

    /// Count a packet refused before decoding (from a stranger).
    pub fn count_refused(&mut self) {
        self.stats.corrupt += 1;
    }

    /// Count packets sent on this link.
    pub fn count_sent(&mut self, n: u64) {
        self.stats.sent += n;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::{Mobility, encode};

    fn mobility(seq: u32, position: f64) -> Packet {
        Packet {
            sequence: seq,
            stamp: seq as f64 * 0.05,
            body: Body::RotaryMobility(
                [Mobility {
                    position,
                    velocity: 0.0,
                }; 12],
            ),
        }
    }

    #[test]
    fn duplicates_and_late_packets_never_overwrite_newer_data() {
        let mut a = FrameAssembler::default();
        a.take(&mobility(1, 0.1));
        a.take(&mobility(4, 0.4)); // 2 and 3 lost
        a.take(&mobility(4, 9.0)); // duplicate
        a.take(&mobility(3, 9.0)); // late
        assert_eq!(a.frame().rotary[0].position, 0.4);
        let s = a.stats();
        assert_eq!(
            (s.accepted, s.lost, s.duplicate, s.out_of_order),
            (2, 2, 1, 1)
        );
    }

    #[test]
    fn corrupt_bytes_are_counted_and_ignored() {
        let mut a = FrameAssembler::default();
        let mut bytes = encode(&mobility(1, 0.5));
        bytes[30] ^= 1;
        assert!(a.take_bytes(&bytes).is_err());
        assert!(a.take_bytes(&[1, 2, 3]).is_err());
        assert_eq!(a.stats().corrupt, 2);
        assert_eq!(a.frame().rotary[0].mobility_stamp, crate::messages::NEVER);
    }
}
