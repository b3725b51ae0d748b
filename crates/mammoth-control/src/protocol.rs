//! The UDP wire protocol of docs/protocol.md: a fixed header, a payload of little-endian f64s and
//! a CRC-32. Decoding refuses anything malformed, with the reason, and never panics.
//!
//! Every packet carries its sender's **epoch**, a nonzero number the sender draws when it starts
//! (and a server draws again for each new client session), and a **sequence number** per kind
//! and port that starts at 1 in each epoch ([`Outbox`]). A receiver that sees a new epoch starts
//! over; packets of an epoch it has left are stale ([`crate::assembler::Inbox`]).

use thiserror::Error;

use crate::messages::{
    ImuSample, LINEAR_COUNT, LinearActuatorCommand, LinearSensor, PoseSample, ROTARY_COUNT,
    RotaryCommand,
};
pub use mammoth_perception::DepthCloud;

/// First two bytes of every packet: "MT".
pub const MAGIC: [u8; 2] = *b"MT";
/// Protocol version.
pub const VERSION: u8 = 4;
/// Bytes before the payload: magic (2), version (1), kind (1), epoch (4), sequence (4), stamp (8),
/// length (2).
pub const HEADER_LEN: usize = 22;
/// Bytes after the payload: CRC-32.
pub const TRAILER_LEN: usize = 4;
/// Points in a full depth fragment: the most that keep a datagram below 1,400 bytes.
pub const FRAGMENT_POINTS: usize = 112;
/// Bytes of a depth fragment's payload before its points: frame id (4), fragment index (2),
/// fragment count (2), points in this fragment (2), reserved (2).
pub const FRAGMENT_HEADER: usize = 12;
/// The largest packet (a full depth fragment, 1,382 bytes).
pub const MAX_PACKET: usize = HEADER_LEN + FRAGMENT_HEADER + FRAGMENT_POINTS * 12 + TRAILER_LEN;

/// Message kinds and their codes on the wire.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    /// Client to rotary manager: goal position and velocity of the 12 DXL-Pro units.
    RotaryWrite = 0x01,
    /// Rotary manager to client: position and velocity of the 12 units.
    RotaryMobility = 0x02,
    /// Rotary manager to client: temperature, current, voltage of the 12 units.
    RotaryStatus = 0x03,
    /// Client to linear manager: goal stroke and speed of the 4 thighs.
    LinearCommand = 0x11,
    /// Linear manager to client: current, voltage, stroke, force of the 4 thighs.
    LinearState = 0x12,
    /// Sensor stream to client: the IMU.
    Imu = 0x21,
    /// Sensor stream to client: the localisation pose.
    Localisation = 0x22,
    /// Depth stream to client: one fragment of an RGB-D frame.
    DepthFragment = 0x23,
    /// Client to any endpoint: send me your stream (no payload).
    Subscribe = 0x30,
}

/// One transaction of the DXL-Pro manager's RS-485 bus (s): 20 a second, in a 250 ms cycle of
/// write, mobility read, write, mobility read, status read (sec. 3.3.1). Goals are applied and
/// positions read at 8 Hz, status read at 4 Hz.
pub const ROTARY_TRANSACTION: f64 = 0.05;
/// The linear-actuator manager's period (s): commands applied and state sent at 10 Hz.
pub const LINEAR_PERIOD: f64 = 0.1;
/// The IMU's period (s): 50 Hz (not in the thesis; chosen).
pub const IMU_PERIOD: f64 = 0.02;
/// The localisation's period (s): 10 Hz (not in the thesis; chosen).
pub const LOCALISATION_PERIOD: f64 = 0.1;
/// The RGB-D camera's frame period (s): 30 Hz, the Xtion's depth rate at 640 x 480.
pub const DEPTH_PERIOD: f64 = 1.0 / 30.0;
/// The managers' watchdog (s): with no command for this long after the first, they stop the
/// rover (wheels to zero, every joint held where it is) until the next command.
pub const WATCHDOG: f64 = 0.5;

/// The four endpoints of the hardware, on consecutive ports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Endpoint {
    /// The rotary-actuator manager, port P.
    Rotary = 0,
    /// The linear-actuator manager, port P + 1.
    Linear = 1,
    /// The sensor stream, port P + 2.
    Sensors = 2,
    /// The RGB-D camera's depth stream, port P + 3.
    Depth = 3,
}

impl Endpoint {
    /// All four, in port order.
    pub const ALL: [Endpoint; 4] = [Self::Rotary, Self::Linear, Self::Sensors, Self::Depth];
}

impl Kind {
    /// The endpoint that takes (commands) or sends (readings) this kind; `None` for
    /// `SUBSCRIBE`, which every endpoint takes.
    pub fn endpoint(self) -> Option<Endpoint> {
        match self {
            Self::RotaryWrite | Self::RotaryMobility | Self::RotaryStatus => Some(Endpoint::Rotary),
            Self::LinearCommand | Self::LinearState => Some(Endpoint::Linear),
            Self::Imu | Self::Localisation => Some(Endpoint::Sensors),
            Self::DepthFragment => Some(Endpoint::Depth),
            Self::Subscribe => None,
        }
    }

    /// Whether a client sends it (a command or a subscription).
    pub fn from_client(self) -> bool {
        matches!(
            self,
            Self::RotaryWrite | Self::LinearCommand | Self::Subscribe
        )
    }

    /// Every kind.
    pub const ALL: [Kind; 9] = [
        Self::RotaryWrite,
        Self::RotaryMobility,
        Self::RotaryStatus,
        Self::LinearCommand,
        Self::LinearState,
        Self::Imu,
        Self::Localisation,
        Self::DepthFragment,
        Self::Subscribe,
    ];

    /// The kind with wire code `code`.
    pub fn from_code(code: u8) -> Option<Self> {
        Self::ALL.into_iter().find(|k| *k as u8 == code)
    }

    /// The number of f64 values its payload holds (a depth fragment's payload is not f64s:
    /// see [`DepthFragment`]; 0 here).
    pub fn values(self) -> usize {
        match self {
            Self::DepthFragment => 0,
            Self::RotaryWrite | Self::RotaryMobility => 2 * ROTARY_COUNT,
            Self::RotaryStatus => 3 * ROTARY_COUNT,
            Self::LinearCommand => 2 * LINEAR_COUNT,
            Self::LinearState => 4 * LINEAR_COUNT,
            Self::Imu => 9,
            Self::Localisation => 8,
            Self::Subscribe => 0,
        }
    }
}

/// Position and velocity of one rotary unit, as the mobility read returns it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Mobility {
    /// Position (rad).
    pub position: f64,
    /// Velocity (rad/s).
    pub velocity: f64,
}

/// Temperature, current and voltage of one rotary unit, as the status read returns it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Status {
    /// Temperature (degC).
    pub temperature: f64,
    /// Current (A).
    pub current: f64,
    /// Voltage (V).
    pub voltage: f64,
}

/// One datagram's share of a depth frame: a frame of n points travels as ceil(n / 112)
/// fragments (one, empty, when nothing returned), each with the frame's number, its index and
/// the count, so a receiver rebuilds the frame only when every fragment has come.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthFragment {
    /// The sensor's frame counter.
    pub frame_id: u32,
    /// This fragment's place, from 0.
    pub index: u16,
    /// Fragments in the frame.
    pub count: u16,
    /// Points used in `points`.
    pub len: u16,
    /// The points (optical frame, m), the first `len` used.
    pub points: [[f32; 3]; FRAGMENT_POINTS],
}

impl DepthFragment {
    /// The points it carries.
    pub fn used(&self) -> &[[f32; 3]] {
        &self.points[..usize::from(self.len).min(FRAGMENT_POINTS)]
    }
}

/// Split a cloud into the fragments that carry it.
pub fn fragments(cloud: &DepthCloud) -> Vec<DepthFragment> {
    let chunks: Vec<&[[f32; 3]]> = if cloud.points.is_empty() {
        vec![&[]]
    } else {
        cloud.points.chunks(FRAGMENT_POINTS).collect()
    };
    let count = chunks.len().min(usize::from(u16::MAX)) as u16;
    chunks
        .into_iter()
        .take(usize::from(count))
        .enumerate()
        .map(|(i, chunk)| {
            let mut points = [[0.0f32; 3]; FRAGMENT_POINTS];
            points[..chunk.len()].copy_from_slice(chunk);
            DepthFragment {
                frame_id: cloud.frame_id,
                index: i as u16,
                count,
                len: chunk.len() as u16,
                points,
            }
        })
        .collect()
}

/// A decoded message body.
// A depth fragment (1.4 kB) is five times the next body; it stays inline so that bodies stay
// `Copy` through the links' queues, where only tens of them wait at a time.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Body {
    /// See [`Kind::RotaryWrite`].
    RotaryWrite([RotaryCommand; ROTARY_COUNT]),
    /// See [`Kind::RotaryMobility`].
    RotaryMobility([Mobility; ROTARY_COUNT]),
    /// See [`Kind::RotaryStatus`].
    RotaryStatus([Status; ROTARY_COUNT]),
    /// See [`Kind::LinearCommand`].
    LinearCommand([LinearActuatorCommand; LINEAR_COUNT]),
    /// See [`Kind::LinearState`] (the stamp field of each entry is unused on the wire).
    LinearState([LinearSensor; LINEAR_COUNT]),
    /// See [`Kind::Imu`] (the stamp is the header's).
    Imu(ImuSample),
    /// See [`Kind::Localisation`] (the stamp is the header's).
    Localisation(PoseSample),
    /// See [`Kind::DepthFragment`] (the stamp, the frame's sample time, is the header's).
    DepthFragment(DepthFragment),
    /// See [`Kind::Subscribe`].
    Subscribe,
}

impl Body {
    /// Its kind.
    pub fn kind(&self) -> Kind {
        match self {
            Self::RotaryWrite(_) => Kind::RotaryWrite,
            Self::RotaryMobility(_) => Kind::RotaryMobility,
            Self::RotaryStatus(_) => Kind::RotaryStatus,
            Self::LinearCommand(_) => Kind::LinearCommand,
            Self::LinearState(_) => Kind::LinearState,
            Self::Imu(_) => Kind::Imu,
            Self::Localisation(_) => Kind::Localisation,
            Self::DepthFragment(_) => Kind::DepthFragment,
            Self::Subscribe => Kind::Subscribe,
        }
    }

    fn values(&self) -> Vec<f64> {
        match self {
            Self::RotaryWrite(c) => c.iter().flat_map(|c| [c.position, c.velocity]).collect(),
            Self::RotaryMobility(m) => m.iter().flat_map(|m| [m.position, m.velocity]).collect(),
            Self::RotaryStatus(s) => s
                .iter()
                .flat_map(|s| [s.temperature, s.current, s.voltage])
                .collect(),
            Self::LinearCommand(c) => c.iter().flat_map(|c| [c.stroke, c.speed]).collect(),
            Self::LinearState(l) => l
                .iter()
                .flat_map(|l| [l.current, l.voltage, l.stroke, l.force])
                .collect(),
            Self::Imu(i) => i
                .attitude
                .iter()
                .chain(&i.angular_rate)
                .chain(&i.acceleration)
                .copied()
                .collect(),
            Self::Localisation(p) => p
                .position
                .iter()
                .chain(&p.attitude)
                .chain(&[p.position_sigma, p.yaw_sigma])
                .copied()
                .collect(),
            Self::DepthFragment(_) | Self::Subscribe => Vec::new(),
        }
    }

    /// The payload's bytes.
    fn payload(&self) -> Vec<u8> {
        let Self::DepthFragment(f) = self else {
            return self.values().iter().flat_map(|v| v.to_le_bytes()).collect();
        };
        let mut out = Vec::with_capacity(FRAGMENT_HEADER + 12 * usize::from(f.len));
        out.extend_from_slice(&f.frame_id.to_le_bytes());
        out.extend_from_slice(&f.index.to_le_bytes());
        out.extend_from_slice(&f.count.to_le_bytes());
        out.extend_from_slice(&f.len.to_le_bytes());
        out.extend_from_slice(&[0, 0]);
        for p in f.used() {
            for v in p {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        out
    }

    fn from_values(kind: Kind, v: &[f64]) -> Self {
        let three = |o: usize| [v[o], v[o + 1], v[o + 2]];
        match kind {
            Kind::RotaryWrite => Self::RotaryWrite(std::array::from_fn(|i| RotaryCommand {
                position: v[2 * i],
                velocity: v[2 * i + 1],
            })),
            Kind::RotaryMobility => Self::RotaryMobility(std::array::from_fn(|i| Mobility {
                position: v[2 * i],
                velocity: v[2 * i + 1],
            })),
            Kind::RotaryStatus => Self::RotaryStatus(std::array::from_fn(|i| Status {
                temperature: v[3 * i],
                current: v[3 * i + 1],
                voltage: v[3 * i + 2],
            })),
            Kind::LinearCommand => {
                Self::LinearCommand(std::array::from_fn(|i| LinearActuatorCommand {
                    stroke: v[2 * i],
                    speed: v[2 * i + 1],
                }))
            }
            Kind::LinearState => Self::LinearState(std::array::from_fn(|i| LinearSensor {
                current: v[4 * i],
                voltage: v[4 * i + 1],
                stroke: v[4 * i + 2],
                force: v[4 * i + 3],
                stamp: crate::messages::NEVER,
            })),
            Kind::Imu => Self::Imu(ImuSample {
                attitude: three(0),
                angular_rate: three(3),
                acceleration: three(6),
                stamp: crate::messages::NEVER,
            }),
            Kind::Localisation => Self::Localisation(PoseSample {
                position: three(0),
                attitude: three(3),
                position_sigma: v[6],
                yaw_sigma: v[7],
                stamp: crate::messages::NEVER,
            }),
            // A depth fragment is not f64s: `decode_fragment` reads it.
            Kind::DepthFragment | Kind::Subscribe => Self::Subscribe,
        }
    }
}

/// A depth fragment's payload, checked: its point count at most [`FRAGMENT_POINTS`] and its
/// length against it, the reserved field 0, the index against the count, every coordinate finite.
fn decode_fragment(payload: &[u8]) -> Result<DepthFragment, DecodeError> {
    let bad = |want: usize| DecodeError::BadLength {
        kind: Kind::DepthFragment as u8,
        got: payload.len(),
        want,
    };
    if payload.len() < FRAGMENT_HEADER {
        return Err(bad(FRAGMENT_HEADER));
    }
    let u16_at = |at: usize| u16::from_le_bytes([payload[at], payload[at + 1]]);
    let frame_id = u32::from_le_bytes(payload[0..4].try_into().expect("4 bytes"));
    let (index, count, len) = (u16_at(4), u16_at(6), u16_at(8));
    let want = FRAGMENT_HEADER + 12 * usize::from(len);
    if usize::from(len) > FRAGMENT_POINTS || payload.len() != want {
        return Err(bad(want.min(FRAGMENT_HEADER + 12 * FRAGMENT_POINTS)));
    }
    if u16_at(10) != 0 {
        return Err(DecodeError::ReservedNotZero(u16_at(10)));
    }
    if count == 0 || index >= count {
        return Err(DecodeError::BadFragment { index, count });
    }
    let mut points = [[0.0f32; 3]; FRAGMENT_POINTS];
    for (k, c) in payload[FRAGMENT_HEADER..].chunks_exact(4).enumerate() {
        let v = f32::from_le_bytes(c.try_into().expect("4 bytes"));
        if !v.is_finite() {
            return Err(DecodeError::NotFinite);
        }
        points[k / 3][k % 3] = v;
    }
    Ok(DepthFragment {
        frame_id,
        index,
        count,
        len,
        points,
    })
}

/// A packet: its sender's epoch and sequence number, the sender's time, and the body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Packet {
    /// The sender's session, nonzero: drawn when the sender starts (see [`new_epoch`]).
    pub epoch: u32,
    /// Per-sender counter of the packet's kind and port, from 1 in each epoch; receivers drop
    /// packets not newer than the last accepted.
    pub sequence: u32,
    /// The sender's clock when sent or sampled (s).
    pub stamp: f64,
    /// The message.
    pub body: Body,
}

/// Why bytes are not a packet.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Error)]
pub enum DecodeError {
    /// Shorter than a header and a checksum.
    #[error("{0} bytes is shorter than any packet")]
    TooShort(usize),
    /// Does not start with "MT".
    #[error("bad magic")]
    BadMagic,
    /// Another protocol version.
    #[error("protocol version {0}, expected {VERSION}")]
    BadVersion(u8),
    /// An unknown kind code.
    #[error("unknown message kind 0x{0:02x}")]
    UnknownKind(u8),
    /// The length field, the kind's payload size and the bytes received disagree.
    #[error("payload of {got} bytes where kind 0x{kind:02x} has {want}")]
    BadLength {
        /// Kind code.
        kind: u8,
        /// Bytes there.
        got: usize,
        /// Bytes the kind needs.
        want: usize,
    },
    /// The CRC-32 does not match.
    #[error("checksum mismatch")]
    BadChecksum,
    /// A value is NaN or infinite.
    #[error("a value is not finite")]
    NotFinite,
    /// The epoch is 0, which no sender uses.
    #[error("epoch 0")]
    ZeroEpoch,
    /// A depth fragment's reserved field (bytes 10-11 of its payload) is not 0.
    #[error("depth fragment with reserved field {0}, not 0")]
    ReservedNotZero(u16),
    /// A depth fragment's index is not below its frame's fragment count.
    #[error("depth fragment {index} of {count}")]
    BadFragment {
        /// Its index.
        index: u16,
        /// The frame's count.
        count: u16,
    },
}

/// Encode a packet.
pub fn encode(packet: &Packet) -> Vec<u8> {
    let payload = packet.body.payload();
    let payload_len = payload.len();
    let mut out = Vec::with_capacity(HEADER_LEN + payload_len + TRAILER_LEN);
    out.extend_from_slice(&MAGIC);
    out.push(VERSION);
    out.push(packet.body.kind() as u8);
    out.extend_from_slice(&packet.epoch.to_le_bytes());
    out.extend_from_slice(&packet.sequence.to_le_bytes());
    out.extend_from_slice(&packet.stamp.to_le_bytes());
    out.extend_from_slice(&(payload_len as u16).to_le_bytes());
    out.extend_from_slice(&payload);
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// Decode a packet, refusing anything malformed.
pub fn decode(bytes: &[u8]) -> Result<Packet, DecodeError> {
    if bytes.len() < HEADER_LEN + TRAILER_LEN {
        return Err(DecodeError::TooShort(bytes.len()));
    }
    if bytes[0..2] != MAGIC {
        return Err(DecodeError::BadMagic);
    }
    if bytes[2] != VERSION {
        return Err(DecodeError::BadVersion(bytes[2]));
    }
    let code = bytes[3];
    let kind = Kind::from_code(code).ok_or(DecodeError::UnknownKind(code))?;
    let word = |at: usize, n: usize| &bytes[at..at + n];
    let epoch = u32::from_le_bytes(word(4, 4).try_into().expect("4 bytes"));
    let sequence = u32::from_le_bytes(word(8, 4).try_into().expect("4 bytes"));
    let stamp = f64::from_le_bytes(word(12, 8).try_into().expect("8 bytes"));
    let declared = u16::from_le_bytes(word(20, 2).try_into().expect("2 bytes")) as usize;
    let got = bytes.len() - HEADER_LEN - TRAILER_LEN;
    // A depth fragment's length depends on its points; its payload is checked when decoded.
    let want = match kind {
        Kind::DepthFragment => got,
        _ => kind.values() * 8,
    };
    if declared != want || got != want {
        return Err(DecodeError::BadLength {
            kind: code,
            got: got.min(declared),
            want,
        });
    }
    let body_end = HEADER_LEN + want;
    let crc = u32::from_le_bytes(word(body_end, 4).try_into().expect("4 bytes"));
    if crc32fast::hash(&bytes[..body_end]) != crc {
        return Err(DecodeError::BadChecksum);
    }
    if epoch == 0 {
        return Err(DecodeError::ZeroEpoch);
    }
    if !stamp.is_finite() {
        return Err(DecodeError::NotFinite);
    }
    let payload = &bytes[HEADER_LEN..body_end];
    let body = if kind == Kind::DepthFragment {
        Body::DepthFragment(decode_fragment(payload)?)
    } else {
        let values: Vec<f64> = payload
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect();
        if values.iter().any(|v| !v.is_finite()) {
            return Err(DecodeError::NotFinite);
        }
        Body::from_values(kind, &values)
    };
    Ok(Packet {
        epoch,
        sequence,
        stamp,
        body,
    })
}

/// A fresh epoch: nonzero, and different from run to run (drawn from the standard library's
/// per-process random hash keys and the clock; not for cryptography).
pub fn new_epoch() -> u32 {
    use std::hash::{BuildHasher, Hasher};
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    h.write_u128(
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos()),
    );
    let x = h.finish();
    ((x ^ (x >> 32)) as u32).max(1)
}

/// Numbers a sender's packets: its epoch, and per kind a sequence from 1.
#[derive(Clone, Debug)]
pub struct Outbox {
    epoch: u32,
    sent: [[u32; Endpoint::ALL.len()]; Kind::ALL.len()],
}

impl Outbox {
    /// An outbox in `epoch` (nonzero; see [`new_epoch`]).
    pub fn new(epoch: u32) -> Self {
        Self {
            epoch: epoch.max(1),
            sent: [[0; Endpoint::ALL.len()]; Kind::ALL.len()],
        }
    }

    /// Its epoch.
    pub fn epoch(&self) -> u32 {
        self.epoch
    }

    /// Start `epoch` over: every kind numbers from 1 again.
    pub fn restart(&mut self, epoch: u32) {
        *self = Self::new(epoch);
    }

    /// The next packet of `body`'s kind on `port` (the endpoint a client sends it to, or the one
    /// the hardware sends it from), stamped `stamp`. Each kind is numbered per port: the four
    /// endpoints are four receivers, so a `SUBSCRIBE` to each has its own sequence.
    pub fn packet(&mut self, port: Endpoint, stamp: f64, body: Body) -> Packet {
        let kind = body.kind();
        let i = Kind::ALL
            .iter()
            .position(|k| *k == kind)
            .expect("every kind is listed");
        let n = &mut self.sent[i][port as usize];
        *n = n.wrapping_add(1).max(1);
        Packet {
            epoch: self.epoch,
            sequence: *n,
            stamp,
            body,
        }
    }
}

/// Whether sequence `a` comes after `b`, with wrap-around (serial number arithmetic).
pub fn is_newer(a: u32, b: u32) -> bool {
    a != b && a.wrapping_sub(b) < 0x8000_0000
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Packet {
        Packet {
            epoch: 9,
            sequence: 7,
            stamp: 12.5,
            body: Body::RotaryWrite(std::array::from_fn(|i| RotaryCommand {
                position: i as f64 * 0.1,
                velocity: -(i as f64),
            })),
        }
    }

    #[test]
    fn packets_round_trip() {
        let p = sample();
        let bytes = encode(&p);
        assert_eq!(bytes.len(), HEADER_LEN + 24 * 8 + TRAILER_LEN);
        assert_eq!(decode(&bytes), Ok(p));
        let sub = Packet {
            epoch: 9,
            sequence: 1,
            stamp: 0.0,
            body: Body::Subscribe,
        };
        assert_eq!(decode(&encode(&sub)), Ok(sub));
    }

    #[test]
    fn every_kind_of_damage_is_refused() {
        let good = encode(&sample());
        assert!(matches!(
            decode(&good[..10]),
            Err(DecodeError::TooShort(10))
        ));
        assert!(matches!(
            decode(&good[..good.len() - 1]),
            Err(DecodeError::BadLength { .. })
        ));
        let mut flipped = good.clone();
        flipped[40] ^= 0x10;
        assert_eq!(decode(&flipped), Err(DecodeError::BadChecksum));
        let mut magic = good.clone();
        magic[0] = b'X';
        assert_eq!(decode(&magic), Err(DecodeError::BadMagic));
        let mut zero = sample();
        zero.epoch = 0;
        assert_eq!(decode(&encode(&zero)), Err(DecodeError::ZeroEpoch));
        let mut kind = good.clone();
        kind[3] = 0x7f;
        assert_eq!(decode(&kind), Err(DecodeError::UnknownKind(0x7f)));
        let mut nan = sample();
        if let Body::RotaryWrite(c) = &mut nan.body {
            c[3].position = f64::NAN;
        }
        assert_eq!(decode(&encode(&nan)), Err(DecodeError::NotFinite));
    }

    #[test]
    fn an_outbox_numbers_each_kind_and_port_from_1_in_its_epoch() {
        let mut o = Outbox::new(5);
        let a = o.packet(Endpoint::Rotary, 0.0, Body::Subscribe);
        let b = o.packet(Endpoint::Rotary, 0.1, Body::Subscribe);
        let c = o.packet(
            Endpoint::Sensors,
            0.1,
            Body::Imu(crate::messages::ImuSample::default()),
        );
        let e = o.packet(Endpoint::Linear, 0.1, Body::Subscribe);
        assert_eq!(
            (a.epoch, a.sequence, b.sequence, c.sequence, e.sequence),
            (5, 1, 2, 1, 1)
        );
        o.restart(6);
        let d = o.packet(Endpoint::Rotary, 0.2, Body::Subscribe);
        assert_eq!((d.epoch, d.sequence), (6, 1));
        assert_ne!(new_epoch(), 0);
        for k in Kind::ALL {
            assert_eq!(
                k.from_client(),
                k.endpoint().is_none() || matches!(k, Kind::RotaryWrite | Kind::LinearCommand)
            );
        }
    }

    #[test]
    fn a_fragment_over_112_points_or_with_its_reserved_field_set_is_corrupt() {
        let cloud = DepthCloud {
            frame_id: 1,
            stamp: 0.0,
            points: vec![[0.0, 0.0, 1.0]; 10],
        };
        let packet = |f| Packet {
            epoch: 1,
            sequence: 1,
            stamp: 0.0,
            body: Body::DepthFragment(f),
        };
        let good = encode(&packet(fragments(&cloud)[0]));
        assert!(decode(&good).is_ok());
        // The bytes with a correct length field and CRC, so that only the fragment is wrong.
        let seal = |mut bytes: Vec<u8>| {
            let payload = (bytes.len() - HEADER_LEN) as u16;
            bytes[20..22].copy_from_slice(&payload.to_le_bytes());
            let crc = crc32fast::hash(&bytes);
            bytes.extend_from_slice(&crc.to_le_bytes());
            bytes
        };
        let unsealed = &good[..good.len() - TRAILER_LEN];
        let mut reserved = unsealed.to_vec();
        reserved[HEADER_LEN + 10] = 1;
        assert_eq!(
            decode(&seal(reserved)),
            Err(DecodeError::ReservedNotZero(1))
        );
        let mut big = unsealed[..HEADER_LEN + FRAGMENT_HEADER].to_vec();
        big[HEADER_LEN + 8..HEADER_LEN + 10].copy_from_slice(&113u16.to_le_bytes());
        big.extend(std::iter::repeat_n(0u8, 12 * 113));
        assert!(matches!(
            decode(&seal(big)),
            Err(DecodeError::BadLength { .. })
        ));
    }

    #[test]
    fn a_cloud_travels_in_fragments_below_1400_bytes() {
        let cloud = DepthCloud {
            frame_id: 42,
            stamp: 1.5,
            points: (0..300)
                .map(|i| [i as f32 * 0.01, -0.5, 1.0 + i as f32 * 1e-3])
                .collect(),
        };
        let parts = fragments(&cloud);
        assert_eq!(parts.len(), 3);
        let mut back = Vec::new();
        for (i, f) in parts.iter().enumerate() {
            let p = Packet {
                epoch: 3,
                sequence: i as u32 + 1,
                stamp: cloud.stamp,
                body: Body::DepthFragment(*f),
            };
            let bytes = encode(&p);
            assert!(bytes.len() < 1400 && bytes.len() <= MAX_PACKET);
            assert_eq!(decode(&bytes), Ok(p));
            back.extend_from_slice(f.used());
        }
        assert_eq!(back, cloud.points);
        assert_eq!(
            encode(&Packet {
                epoch: 3,
                sequence: 1,
                stamp: 0.0,
                body: Body::DepthFragment(parts[0])
            })
            .len(),
            MAX_PACKET
        );
        let empty = fragments(&DepthCloud::default());
        assert_eq!((empty.len(), empty[0].count, empty[0].len), (1, 1, 0));
    }

    #[test]
    fn a_damaged_fragment_is_refused() {
        let cloud = DepthCloud {
            frame_id: 1,
            stamp: 0.0,
            points: vec![[0.0, 0.0, 1.0]; 5],
        };
        let mut f = fragments(&cloud)[0];
        let packet = |f: DepthFragment| Packet {
            epoch: 3,
            sequence: 1,
            stamp: 0.0,
            body: Body::DepthFragment(f),
        };
        f.index = 1;
        assert_eq!(
            decode(&encode(&packet(f))),
            Err(DecodeError::BadFragment { index: 1, count: 1 })
        );
        f.index = 0;
        f.points[2][1] = f32::NAN;
        assert_eq!(decode(&encode(&packet(f))), Err(DecodeError::NotFinite));
        // A point count that disagrees with the bytes.
        f.points[2][1] = 0.0;
        let mut bytes = encode(&packet(f));
        bytes[HEADER_LEN + 8] = 6;
        let n = bytes.len();
        let crc = crc32fast::hash(&bytes[..n - 4]);
        bytes[n - 4..].copy_from_slice(&crc.to_le_bytes());
        assert!(matches!(decode(&bytes), Err(DecodeError::BadLength { .. })));
    }

    #[test]
    fn sequence_numbers_wrap() {
        assert!(is_newer(1, 0));
        assert!(!is_newer(0, 0));
        assert!(!is_newer(0, 1));
        assert!(is_newer(2, u32::MAX));
    }
}
