//! Random, truncated and hostile bytes: never a panic, never an unbounded allocation.

use proptest::prelude::*;
use stoch_protocol::*;

use crate::alloc_meter::largest_allocation;
use crate::strategies as s;

fn encodings(schema: Schema) -> [Option<&'static str>; 6] {
    [
        None,
        Some(schema.postcard_encoding()),
        Some(schema.json_encoding()),
        Some("text/plain"),
        Some("zenoh/bytes"),
        Some("application/cbor"),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..600)) {
        for schema in Schema::all() {
            for enc in encodings(schema) {
                let _ = decode_schema(schema, enc, &bytes);
            }
        }
        stoch_protocol::codec::fuzz_decode(&bytes);
    }

    #[test]
    fn random_text_never_panics(text in "\\PC{0,200}") {
        for schema in Schema::all() {
            let _ = decode_schema(schema, Some("text/plain"), text.as_bytes());
            let _ = decode_schema(schema, None, text.as_bytes());
        }
    }

    #[test]
    fn truncated_messages_fail_cleanly(m in s::message(), cut in any::<prop::sample::Index>()) {
        let schema = m.schema();
        for format in [Format::Postcard, Format::Json] {
            let bytes = m.encode(format).unwrap();
            let n = cut.index(bytes.len());
            let r = decode_schema(schema, Some(schema.encoding(format)), &bytes[..n]);
            // A postcard prefix is always incomplete (a JSON number prefix may still be a number).
            if format == Format::Postcard && !matches!(m, Message::Command(_)) {
                prop_assert!(r.is_err(), "prefix {n} of {} decoded", bytes.len());
            }
        }
    }

    #[test]
    fn flipped_bytes_never_panic(m in s::message(), at in any::<prop::sample::Index>(), b in any::<u8>()) {
        let schema = m.schema();
        for format in [Format::Postcard, Format::Json] {
            let mut bytes = m.encode(format).unwrap();
            let i = at.index(bytes.len());
            bytes[i] = b;
            let _ = decode_schema(schema, Some(schema.encoding(format)), &bytes);
        }
    }
}

#[test]
fn payloads_over_the_cap_are_refused_before_decoding() {
    let big = vec![0u8; MAX_PAYLOAD_BYTES + 1];
    for schema in Schema::all() {
        for enc in encodings(schema) {
            let err = decode_schema(schema, enc, &big).unwrap_err();
            assert!(
                err.to_string().contains("over the 65536-byte limit"),
                "{err}"
            );
        }
    }
    // At the cap it is decoded (and fails for other reasons).
    let at_cap = vec![b' '; MAX_PAYLOAD_BYTES];
    let err = Status::decode(None, &at_cap).unwrap_err();
    assert!(!err.to_string().contains("limit"), "{err}");
}

#[test]
fn encoders_refuse_what_decoders_would_refuse() {
    let info = Info::new("dog", "0.1.0", true, 50.0, "x".repeat(MAX_PAYLOAD_BYTES));
    assert!(matches!(
        info.encode(Format::Json),
        Err(EncodeError::TooLarge { .. })
    ));
}

/// A varint claiming `u32::MAX` elements or bytes.
const HUGE: [u8; 5] = [0xff, 0xff, 0xff, 0xff, 0x0f];

#[test]
fn hostile_length_prefixes_do_not_allocate() {
    // Status up to `faults`: tick, stamp, mode, estop, gait, 4 × f64, then the faults length.
    let mut status = vec![0, 0, 0, 0, 0];
    status.extend([0u8; 32]);
    status.extend(HUGE);
    // Info: the robot_id string length.
    let info = HUGE.to_vec();
    // Heartbeat: the operator string length.
    let hb = HUGE.to_vec();
    let pc = Some("application/x-postcard");
    let (r, largest) = largest_allocation(|| {
        (
            decode_schema(Schema::Status, pc, &status),
            decode_schema(Schema::Info, pc, &info),
            decode_command(CommandKind::Heartbeat, pc, &hb),
        )
    });
    assert!(r.0.is_err() && r.1.is_err() && r.2.is_err());
    assert!(largest < 4096, "largest allocation {largest} bytes");
}

#[test]
fn allocation_is_bounded_by_the_payload_even_when_lengths_are_honest() {
    // The worst case: a status whose 64 KiB are all one-byte faults (empty names).
    let mut status = vec![0, 0, 0, 0, 0];
    status.extend([0u8; 32]);
    let count = MAX_PAYLOAD_BYTES - 100;
    let mut varint = Vec::new();
    let mut n = count;
    while n >= 0x80 {
        varint.push((n as u8) | 0x80);
        n >>= 7;
    }
    varint.push(n as u8);
    status.extend(varint);
    status.resize(status.len() + count, 0);
    status.extend([0, 0, 0, 0]); // watchdog, no operator, two counters
    status.extend([0, 0]); // no holder, applied gait
    status.extend([0u8; 32]); // applied frequency, amplitude, turn, height
    status.extend([0, 0]); // no operators, no dropped events
    status.extend([0, 0]); // setpoints drive mode, no velocity
    assert!(status.len() <= MAX_PAYLOAD_BYTES);
    let (r, largest) =
        largest_allocation(|| Status::decode(Some("application/x-postcard"), &status));
    assert_eq!(r.unwrap().faults.len(), count);
    let per_fault = std::mem::size_of::<Fault>();
    assert!(
        largest <= 2 * count * per_fault,
        "largest allocation {largest} bytes"
    );
}

#[test]
fn deeply_nested_json_is_refused_without_overflowing_the_stack() {
    let deep = "[".repeat(MAX_PAYLOAD_BYTES);
    for schema in Schema::all() {
        assert!(decode_schema(schema, Some("application/json"), deep.as_bytes()).is_err());
    }
    let deep_obj = format!("{}{}", r#"{"a":"#.repeat(10_000), "1");
    assert!(Status::decode(None, deep_obj.as_bytes()).is_err());
}

#[test]
fn error_messages_stay_short_on_hostile_input() {
    let junk = vec![b'x'; MAX_PAYLOAD_BYTES];
    let err = decode_command(CommandKind::Gait, Some("application/json"), &junk).unwrap_err();
    assert!(err.to_string().len() < 400, "{}", err.to_string().len());
    let name = format!("\"{}\"", "q".repeat(MAX_PAYLOAD_BYTES - 2));
    let err = decode_command(CommandKind::Gait, None, name.as_bytes()).unwrap_err();
    assert!(err.to_string().len() < 400, "{}", err.to_string().len());
    let pc = vec![0xffu8; 1000];
    let err = decode_schema(Schema::Info, Some("application/x-postcard"), &pc).unwrap_err();
    assert!(err.to_string().len() < 200, "{err}");
}
