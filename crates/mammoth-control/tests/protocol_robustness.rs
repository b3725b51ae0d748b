//! No input makes the decoder panic, and no damaged packet is accepted.

use mammoth_control::messages::RotaryCommand;
use mammoth_control::protocol::{Body, Packet, decode, encode};
use proptest::prelude::*;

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
            0x4D, 0x54, 0x02, 0x01, 0x01, 0, 0, 0, 0x01, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xC0,
            0x00
        ]
    );
    assert!(bytes[22..214].iter().all(|b| *b == 0));
    let crc = u32::from_le_bytes(bytes[214..].try_into().unwrap());
    assert_eq!(crc, 0xC2EF_E3E9, "the CRC printed in docs/protocol.md");
}
