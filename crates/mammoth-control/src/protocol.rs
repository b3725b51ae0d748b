//! The UDP wire protocol of docs/protocol.md: a fixed header, a payload of little-endian f64s and
//! a CRC-32. Decoding refuses anything malformed, with the reason, and never panics.

use thiserror::Error;

use crate::messages::{
    ImuSample, LINEAR_COUNT, LinearActuatorCommand, LinearSensor, PoseSample, ROTARY_COUNT,
    RotaryCommand,
};

/// First two bytes of every packet: "MT".
pub const MAGIC: [u8; 2] = *b"MT";
/// Protocol version.
pub const VERSION: u8 = 1;
/// Bytes before the payload: magic (2), version (1), kind (1), sequence (4), stamp (8), length (2).
pub const HEADER_LEN: usize = 18;
/// Bytes after the payload: CRC-32.
pub const TRAILER_LEN: usize = 4;
/// The largest packet (the status read).
pub const MAX_PACKET: usize = HEADER_LEN + ROTARY_COUNT * 3 * 8 + TRAILER_LEN;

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
    /// Client to any endpoint: send me your stream (no payload).
    Subscribe = 0x30,
}

impl Kind {
    /// Every kind.
    pub const ALL: [Kind; 8] = [
        Self::RotaryWrite,
        Self::RotaryMobility,
        Self::RotaryStatus,
        Self::LinearCommand,
        Self::LinearState,
        Self::Imu,
        Self::Localisation,
        Self::Subscribe,
    ];

    /// The kind with wire code `code`.
    pub fn from_code(code: u8) -> Option<Self> {
        Self::ALL.into_iter().find(|k| *k as u8 == code)
    }

    /// The number of f64 values its payload holds.
    pub fn values(self) -> usize {
        match self {
            Self::RotaryWrite | Self::RotaryMobility => 2 * ROTARY_COUNT,
            Self::RotaryStatus => 3 * ROTARY_COUNT,
            Self::LinearCommand => 2 * LINEAR_COUNT,
            Self::LinearState => 4 * LINEAR_COUNT,
            Self::Imu => 9,
            Self::Localisation => 6,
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

/// A decoded message body.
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
            Self::Localisation(p) => p.position.iter().chain(&p.attitude).copied().collect(),
            Self::Subscribe => Vec::new(),
        }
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
                stamp: crate::messages::NEVER,
            }),
            Kind::Subscribe => Self::Subscribe,
        }
    }
}

/// A packet: its sequence number, the sender's time, and the body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Packet {
    /// Per-sender, per-kind counter; receivers drop packets not newer than the last accepted.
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
    #[error("protocol version {0}, expected 1")]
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
}

/// Encode a packet.
pub fn encode(packet: &Packet) -> Vec<u8> {
    let values = packet.body.values();
    let payload_len = values.len() * 8;
    let mut out = Vec::with_capacity(HEADER_LEN + payload_len + TRAILER_LEN);
    out.extend_from_slice(&MAGIC);
    out.push(VERSION);
    out.push(packet.body.kind() as u8);
    out.extend_from_slice(&packet.sequence.to_le_bytes());
    out.extend_from_slice(&packet.stamp.to_le_bytes());
    out.extend_from_slice(&(payload_len as u16).to_le_bytes());
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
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
    let sequence = u32::from_le_bytes(word(4, 4).try_into().expect("4 bytes"));
    let stamp = f64::from_le_bytes(word(8, 8).try_into().expect("8 bytes"));
    let declared = u16::from_le_bytes(word(16, 2).try_into().expect("2 bytes")) as usize;
    let want = kind.values() * 8;
    let got = bytes.len() - HEADER_LEN - TRAILER_LEN;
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
    let values: Vec<f64> = bytes[HEADER_LEN..body_end]
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect();
    if !stamp.is_finite() || values.iter().any(|v| !v.is_finite()) {
        return Err(DecodeError::NotFinite);
    }
    Ok(Packet {
        sequence,
        stamp,
        body: Body::from_values(kind, &values),
    })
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
    fn sequence_numbers_wrap() {
        assert!(is_newer(1, 0));
        assert!(!is_newer(0, 0));
        assert!(!is_newer(0, 1));
        assert!(is_newer(2, u32::MAX));
    }
}
