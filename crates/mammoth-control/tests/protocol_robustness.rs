//! No input makes a decoder panic, and no damaged packet is accepted or acted on: the packet
//! decoder, and the client's frame assembler fed from any endpoint.

use mammoth_control::assembler::FrameAssembler;
use mammoth_control::messages::{RotaryCommand, SensorFrame};
use mammoth_control::protocol::{Body, Endpoint, Mobility, Packet, decode, encode};
use proptest::prelude::*;

/// A valid mobility reading, as the rotary manager sends it.
fn reading(seq: u32, values: &[f64]) -> Packet {
    Packet {
        epoch: 0x5EED,
        sequence: seq,
        stamp: 1.0,
        body: Body::RotaryMobility(std::array::from_fn(|i| Mobility {
            position: values[2 * i],
            velocity: values[2 * i + 1],
        })),
    }
}

/// A damage done to a datagram.
#[derive(Clone, Debug)]
enum Damage {
    Flip(usize, u8),
    Cut(usize),
    Insert(usize, u8),
    Append(Vec<u8>),
}

fn damage() -> impl Strategy<Value = Damage> {
    prop_oneof![
        (any::<usize>(), 1u8..=255).prop_map(|(i, f)| Damage::Flip(i, f)),
        any::<usize>().prop_map(Damage::Cut),
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Damage::Insert(i, b)),
        prop::collection::vec(any::<u8>(), 1..8).prop_map(Damage::Append),
    ]
}

fn apply(bytes: &[u8], d: &Damage) -> Vec<u8> {
    let mut v = bytes.to_vec();
    match d {
        Damage::Flip(i, f) => {
            let i = i % v.len();
            v[i] ^= f;
        }
        Damage::Cut(n) => v.truncate(n % v.len()),
        Damage::Insert(i, b) => v.insert(i % (v.len() + 1), *b),
        Damage::Append(tail) => v.extend_from_slice(tail),
    }
    v
}

fn packet(seq: u32, stamp: f64, values: &[f64]) -> Packet {
    Packet {
        epoch: 0x5EED,
        sequence: seq,
        stamp,
        body: Body::RotaryWrite(std::array::from_fn(|i| RotaryCommand {
            position: values[2 * i],
            velocity: values[2 * i + 1],
        })),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn arbitrary_datagrams_into_the_assembler_never_panic_and_change_nothing(
        datagrams in prop::collection::vec(prop::collection::vec(any::<u8>(), 0..400), 1..20),
        endpoint in prop::sample::select(Endpoint::ALL.to_vec()),
    ) {
        let mut a = FrameAssembler::default();
        for d in &datagrams {
            let _ = a.take_bytes(d, endpoint);
        }
        prop_assert_eq!(a.frame(), &SensorFrame::default());
        prop_assert_eq!(a.stats().received(), datagrams.len() as u64);
        prop_assert_eq!(a.stats().accepted, 0);
    }

    #[test]
    fn a_damaged_reading_is_never_acted_on(
        values in prop::collection::vec(-100.0f64..100.0, 24),
        how in damage(),
    ) {
        let good = encode(&reading(1, &values));
        let bad = apply(&good, &how);
        prop_assume!(bad != good);
        let mut a = FrameAssembler::default();
        prop_assert!(a.take_bytes(&bad, Endpoint::Rotary).is_err(), "{:?} accepted", how);
        prop_assert_eq!(a.frame(), &SensorFrame::default());
        // The undamaged packet still goes in afterwards.
        prop_assert!(a.take_bytes(&good, Endpoint::Rotary).is_ok());
        prop_assert_eq!(a.frame().rotary[0].position, values[0]);
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let _ = decode(&bytes);
    }

    #[test]
    fn valid_packets_round_trip(
        seq in any::<u32>(),
        stamp in -1e6f64..1e6,
        values in prop::collection::vec(-100.0f64..100.0, 24),
    ) {
        let p = packet(seq, stamp, &values);
        prop_assert_eq!(decode(&encode(&p)), Ok(p));
    }

    #[test]
    fn any_damaged_byte_or_truncation_is_refused(
        values in prop::collection::vec(-100.0f64..100.0, 24),
        at in 0usize..1000,
        flip in 1u8..=255,
        cut in 0usize..1000,
    ) {
        let good = encode(&packet(3, 1.0, &values));
        let mut damaged = good.clone();
        let i = at % damaged.len();
        damaged[i] ^= flip;
        prop_assert!(decode(&damaged).is_err(), "byte {} ^ {:#x} accepted", i, flip);
        let n = cut % good.len();
        prop_assert!(decode(&good[..n]).is_err());
        let mut longer = good.clone();
        longer.push(0);
        prop_assert!(decode(&longer).is_err());
    }
}

/// The example of docs/protocol.md, byte for byte.
#[test]
fn the_documented_example_is_what_is_sent() {
    let p = Packet {
        epoch: 1,
        sequence: 1,
        stamp: 0.0,
        body: Body::RotaryWrite([RotaryCommand::default(); 12]),
    };
    let bytes = encode(&p);
    assert_eq!(bytes.len(), 218);
    assert_eq!(
        bytes[..22],
        [
            0x4D, 0x54, 0x04, 0x01, 0x01, 0, 0, 0, 0x01, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xC0,
            0x00
        ]
    );
    assert!(bytes[22..214].iter().all(|b| *b == 0));
    let crc = u32::from_le_bytes(bytes[214..].try_into().unwrap());
    assert_eq!(
        crc, 0x331E_F992,
        "the CRC printed in docs/protocol.md (zlib.crc32)"
    );
}
