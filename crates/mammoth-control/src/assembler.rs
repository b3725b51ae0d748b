//! Receiving packets: an [`Inbox`] per peer follows the peer's epochs and drops duplicates,
//! late and stale packets; the [`FrameAssembler`] folds a client's accepted readings into the
//! latest [`SensorFrame`], so a duplicate, a late packet or one from before the hardware
//! restarted never overwrites newer data.

use std::collections::HashMap;
use std::sync::Arc;

use crate::link_stats::LinkStats;
use crate::messages::{DepthCloud, SensorFrame};
use crate::protocol::{Body, DecodeError, DepthFragment, Endpoint, Kind, Packet, decode, is_newer};

/// How many epochs a receiver remembers having left.
const RETIRED_EPOCHS: usize = 8;

/// Drops packets whose sequence number is not newer than the last accepted one of their kind on
/// their port (docs/protocol.md: each kind is numbered per port).
#[derive(Clone, Debug, Default)]
pub struct SequenceFilter {
    last: HashMap<(Kind, Endpoint), u32>,
}

/// What a receiver decided about a packet.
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
    /// Its epoch is one the receiver has left: sent before its sender restarted.
    Stale,
}

impl SequenceFilter {
    /// Judge a packet of `kind` on `port` numbered `sequence`, and remember it if accepted.
    ///
    /// Only gaps between accepted numbers are lost packets. The numbers before the first packet
    /// accepted of a kind and port in an epoch are not counted: the receiver cannot tell them
    /// from packets sent before it was listening, or refused (foreign) before the sender's
    /// session opened.
    pub fn judge(&mut self, kind: Kind, port: Endpoint, sequence: u32) -> Verdict {
        match self.last.get(&(kind, port)) {
            Some(&last) if last == sequence => Verdict::Duplicate,
            Some(&last) if !is_newer(sequence, last) => Verdict::OutOfOrder,
            last => {
                let gap = last.map_or(0, |l| {
                    u64::from(sequence.wrapping_sub(*l).saturating_sub(1))
                });
                self.last.insert((kind, port), sequence);
                Verdict::Accept { gap }
            }
        }
    }
}

/// One peer's packets as a receiver sees them: the peer's current epoch, the epochs it has left,
/// and a sequence filter for the current one.
#[derive(Clone, Debug, Default)]
pub struct Inbox {
    epoch: Option<u32>,
    retired: Vec<u32>,
    filter: SequenceFilter,
}

impl Inbox {
    /// The peer's current epoch, once a packet has arrived.
    pub fn epoch(&self) -> Option<u32> {
        self.epoch
    }

    /// Judge `packet`, which reached (or came from) `port`: a new epoch is taken up at once (the
    /// peer restarted: its numbers start over), one left before is stale, the current one goes
    /// through the sequence filter.
    pub fn judge(&mut self, packet: &Packet, port: Endpoint) -> Verdict {
        if self.retired.contains(&packet.epoch) {
            return Verdict::Stale;
        }
        if self.epoch != Some(packet.epoch) {
            if let Some(old) = self.epoch.replace(packet.epoch) {
                self.retired.push(old);
                if self.retired.len() > RETIRED_EPOCHS {
                    self.retired.remove(0);
                }
            }
            self.filter = SequenceFilter::default();
        }
        self.filter.judge(packet.body.kind(), port, packet.sequence)
    }

    /// Judge `packet` on `port` and count the verdict in `stats`; true when it is to be used.
    pub fn admit(&mut self, packet: &Packet, port: Endpoint, stats: &mut LinkStats) -> bool {
        match self.judge(packet, port) {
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
            Verdict::Stale => {
                stats.stale += 1;
                false
            }
        }
    }
}

/// Rebuilds depth frames from their fragments: a frame is handed on when all its fragments
/// have come; one left incomplete when a newer frame's fragment arrives is dropped whole.
#[derive(Clone, Debug, Default)]
pub struct DepthReassembly {
    frame_id: Option<u32>,
    stamp: f64,
    parts: Vec<Option<Vec<[f32; 3]>>>,
    missing: usize,
}

impl DepthReassembly {
    /// Take one fragment sampled at `stamp`; the frame it completes, if it does. `dropped` counts
    /// the frames abandoned incomplete.
    pub fn take(&mut self, f: &DepthFragment, stamp: f64, dropped: &mut u64) -> Option<DepthCloud> {
        if self.frame_id != Some(f.frame_id) || self.parts.len() != usize::from(f.count) {
            if self.missing > 0 {
                *dropped += 1;
            }
            self.frame_id = Some(f.frame_id);
            self.stamp = stamp;
            self.parts = vec![None; usize::from(f.count)];
            self.missing = usize::from(f.count);
        }
        let slot = self.parts.get_mut(usize::from(f.index))?;
        if slot.is_some() {
            return None;
        }
        *slot = Some(f.used().to_vec());
        self.missing -= 1;
        if self.missing > 0 {
            return None;
        }
        let points = self.parts.drain(..).flatten().flatten().collect();
        Some(DepthCloud {
            frame_id: f.frame_id,
            stamp: self.stamp,
            points,
        })
    }
}

/// The client side of the hardware's streams: decodes, filters and folds readings into a frame.
#[derive(Clone, Debug, Default)]
pub struct FrameAssembler {
    frame: SensorFrame,
    inbox: Inbox,
    stats: LinkStats,
    depth: DepthReassembly,
}

impl FrameAssembler {
    /// Take raw bytes that arrived from endpoint `from`.
    pub fn take_bytes(&mut self, bytes: &[u8], from: Endpoint) -> Result<(), DecodeError> {
        match decode(bytes) {
            Ok(p) => {
                self.take(&p, from);
                Ok(())
            }
            Err(e) => {
                self.stats.corrupt += 1;
                Err(e)
            }
        }
    }

    /// Take a decoded packet that arrived from endpoint `from`. Only readings, each from the
    /// endpoint that sends its kind, are used; anything else is counted as misrouted.
    pub fn take(&mut self, packet: &Packet, from: Endpoint) {
        let kind = packet.body.kind();
        if kind.from_client() || kind.endpoint() != Some(from) {
            self.stats.misrouted += 1;
            return;
        }
        if !self.inbox.admit(packet, from, &mut self.stats) {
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
            Body::DepthFragment(d) => {
                if let Some(cloud) = self.depth.take(&d, t, &mut self.stats.depth_frames_dropped) {
                    f.depth = Some(Arc::new(cloud));
                }
            }
            Body::RotaryWrite(_) | Body::LinearCommand(_) | Body::Subscribe => {}
        }
    }

    /// The latest frame.
    pub fn frame(&self) -> &SensorFrame {
        &self.frame
    }

    /// The hardware's current epoch, once it has been heard.
    pub fn epoch(&self) -> Option<u32> {
        self.inbox.epoch()
    }

    /// The counters so far.
    pub fn stats(&self) -> LinkStats {
        self.stats
    }

    /// Count a datagram from a stranger (not one of the hardware's endpoints): corrupt if it is
    /// malformed, else foreign; nothing in it is used.
    pub fn count_stranger(&mut self, bytes: &[u8]) {
        match decode(bytes) {
            Ok(_) => self.stats.foreign += 1,
            Err(_) => self.stats.corrupt += 1,
        }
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

    fn mobility(epoch: u32, seq: u32, position: f64) -> Packet {
        Packet {
            epoch,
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
    fn a_depth_frame_missing_a_fragment_is_dropped_whole_and_counted() {
        let cloud = |id: u32| DepthCloud {
            frame_id: id,
            stamp: f64::from(id) / 30.0,
            points: (0..250).map(|i| [i as f32, 0.0, 1.0]).collect(),
        };
        let mut a = FrameAssembler::default();
        let mut seq = 0;
        let mut send = |a: &mut FrameAssembler, c: &DepthCloud, skip: Option<usize>| {
            for (i, f) in crate::protocol::fragments(c).into_iter().enumerate() {
                seq += 1;
                if Some(i) == skip {
                    continue;
                }
                let p = Packet {
                    epoch: 2,
                    sequence: seq,
                    stamp: c.stamp,
                    body: Body::DepthFragment(f),
                };
                a.take(&p, Endpoint::Depth);
            }
        };
        send(&mut a, &cloud(1), None);
        assert_eq!(a.frame().depth.as_deref(), Some(&cloud(1)));
        send(&mut a, &cloud(2), Some(1));
        // Frame 2 never completes: frame 1 stays the latest until frame 3 replaces it.
        assert_eq!(a.frame().depth.as_ref().map(|d| d.frame_id), Some(1));
        send(&mut a, &cloud(3), None);
        assert_eq!(a.frame().depth.as_deref(), Some(&cloud(3)));
        assert_eq!((a.stats().depth_frames_dropped, a.stats().lost), (1, 1));
        // A fragment on the wrong port is misrouted.
        let f = crate::protocol::fragments(&cloud(4))[0];
        a.take(
            &Packet {
                epoch: 2,
                sequence: 99,
                stamp: 0.2,
                body: Body::DepthFragment(f),
            },
            Endpoint::Sensors,
        );
        assert_eq!(a.stats().misrouted, 1);
    }

    #[test]
    fn duplicates_and_late_packets_never_overwrite_newer_data() {
        let mut a = FrameAssembler::default();
        a.take(&mobility(7, 1, 0.1), Endpoint::Rotary);
        a.take(&mobility(7, 4, 0.4), Endpoint::Rotary); // 2 and 3 lost
        a.take(&mobility(7, 4, 9.0), Endpoint::Rotary); // duplicate
        a.take(&mobility(7, 3, 9.0), Endpoint::Rotary); // late
        assert_eq!(a.frame().rotary[0].position, 0.4);
        let s = a.stats();
        assert_eq!(
            (s.accepted, s.lost, s.duplicate, s.out_of_order),
            (2, 2, 1, 1)
        );
    }

    #[test]
    fn each_port_keeps_its_own_sequence_and_nothing_before_the_first_packet_is_lost() {
        let subscribe = |sequence| Packet {
            epoch: 3,
            sequence,
            stamp: 0.0,
            body: Body::Subscribe,
        };
        let mut inbox = Inbox::default();
        let mut stats = LinkStats::default();
        // A client's bursts to the four ports, in reverse port order and arriving port by port
        // (a receiver that drains one socket, then the next): each port numbers from 1.
        for port in Endpoint::ALL.into_iter().rev() {
            for sequence in 1..=10 {
                assert!(inbox.admit(&subscribe(sequence), port, &mut stats));
            }
        }
        assert_eq!((stats.accepted, stats.out_of_order, stats.lost), (40, 0, 0));
        // A sender heard first at number 11 (its first ten refused, or sent before this
        // receiver listened) has lost nothing; a gap after that is lost.
        let mut late = Inbox::default();
        let mut stats = LinkStats::default();
        late.admit(&subscribe(11), Endpoint::Rotary, &mut stats);
        late.admit(&subscribe(14), Endpoint::Rotary, &mut stats);
        assert_eq!((stats.accepted, stats.lost), (2, 2));
    }

    #[test]
    fn a_strangers_datagram_is_corrupt_if_malformed_else_foreign() {
        let mut a = FrameAssembler::default();
        let good = encode(&mobility(7, 1, 0.1));
        a.count_stranger(&good);
        a.count_stranger(&good[..good.len() - 1]);
        a.count_stranger(b"not a packet");
        let s = a.stats();
        assert_eq!((s.foreign, s.corrupt, s.accepted), (1, 2, 0));
        assert_eq!(s.received(), 3);
        assert_eq!(a.frame().rotary[0].position, 0.0, "nothing used");
    }

    #[test]
    fn a_restarted_sender_is_heard_at_once_and_its_old_packets_are_stale() {
        let mut a = FrameAssembler::default();
        for seq in 1..=500 {
            a.take(&mobility(7, seq, 0.1), Endpoint::Rotary);
        }
        // The hardware restarts: a new epoch, numbered from 1 again, is used at once.
        a.take(&mobility(8, 1, 0.8), Endpoint::Rotary);
        assert_eq!(a.frame().rotary[0].position, 0.8);
        assert_eq!(a.epoch(), Some(8));
        // A packet of the old epoch still in flight is dropped.
        a.take(&mobility(7, 501, 9.0), Endpoint::Rotary);
        assert_eq!(a.frame().rotary[0].position, 0.8);
        let s = a.stats();
        assert_eq!(
            (s.accepted, s.stale, s.out_of_order, s.lost),
            (501, 1, 0, 0)
        );
    }

    #[test]
    fn readings_from_the_wrong_endpoint_and_commands_are_misrouted() {
        let mut a = FrameAssembler::default();
        a.take(&mobility(7, 1, 0.5), Endpoint::Sensors);
        let write = Packet {
            epoch: 7,
            sequence: 1,
            stamp: 0.0,
            body: Body::RotaryWrite(Default::default()),
        };
        a.take(&write, Endpoint::Rotary);
        assert_eq!(a.stats().misrouted, 2);
        assert_eq!(a.stats().accepted, 0);
        assert_eq!(a.frame().rotary[0].mobility_stamp, crate::messages::NEVER);
    }

    #[test]
    fn corrupt_bytes_are_counted_and_ignored() {
        let mut a = FrameAssembler::default();
        let mut bytes = encode(&mobility(7, 1, 0.5));
        bytes[30] ^= 1;
        assert!(a.take_bytes(&bytes, Endpoint::Rotary).is_err());
        assert!(a.take_bytes(&[1, 2, 3], Endpoint::Rotary).is_err());
        assert_eq!(a.stats().corrupt, 2);
        assert_eq!(a.frame().rotary[0].mobility_stamp, crate::messages::NEVER);
    }
}
