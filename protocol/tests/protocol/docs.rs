//! The JSON examples of PROTOCOL.md decode, and every published schema has one.

use stoch_protocol::*;

const REFERENCE: &str = include_str!("../../PROTOCOL.md");

/// `(key, json)` for each `<!-- example: KEY -->` followed by a json code block.
fn examples() -> Vec<(&'static str, &'static str)> {
    REFERENCE
        .split("<!-- example: ")
        .skip(1)
        .map(|chunk| {
            let (key, rest) = chunk.split_once(" -->").unwrap();
            let body = rest.split_once("```json\n").unwrap().1;
            (key, body.split_once("```").unwrap().0)
        })
        .collect()
}

#[test]
fn every_json_example_decodes() {
    let found = examples();
    assert_eq!(found.len(), 12);
    for (key, json) in &found {
        let m = decode(key, Some("application/json"), json.as_bytes())
            .unwrap_or_else(|e| panic!("{key}: {e}"));
        assert!(parse_key(key).unwrap().json, "{key}");
        // And it survives the postcard round trip too.
        let again = m.encode(Format::Postcard).unwrap();
        let schema = m.schema();
        assert_eq!(
            decode_schema(schema, Some(schema.postcard_encoding()), &again).unwrap(),
            m
        );
    }
    for schema in Schema::all().filter(|s| !matches!(s, Schema::Command(_))) {
        let key = Keys::new("stoch").unwrap().mirror(schema).unwrap();
        assert!(found.iter().any(|(k, _)| *k == key), "no example for {key}");
    }
}

#[test]
fn the_error_sentences_quoted_in_the_reference_are_current() {
    let cases: [(CommandKind, &[u8]); 7] = [
        (CommandKind::Frequency, b"5.0"),
        (CommandKind::Height, b"0.3"),
        (CommandKind::Gait, b"\"jog\""),
        (CommandKind::Heartbeat, br#"{"operator":"Laptop","seq":1}"#),
        (CommandKind::Frequency, b"abc"),
        (
            CommandKind::Velocity,
            br#"{"forward_m_s": 0.9, "yaw_rate_rad_s": 0.0}"#,
        ),
        (
            CommandKind::Velocity,
            br#"{"forward_m_s": 0.0, "yaw_rate_rad_s": -1.5}"#,
        ),
    ];
    for (kind, payload) in cases {
        let err = decode_command(kind, Some("application/json"), payload).unwrap_err();
        assert!(REFERENCE.contains(&err.to_string()), "{err}");
    }
    let nan = Command::Turn(f64::NAN).encode(Format::Postcard).unwrap();
    let err = decode_command(CommandKind::Turn, Some("application/x-postcard"), &nan).unwrap_err();
    assert!(REFERENCE.contains(&err.to_string()), "{err}");
}
