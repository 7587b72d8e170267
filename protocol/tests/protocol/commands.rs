//! Command decoding and validation: every range limit on both sides, names, and the messages.

use stoch_protocol::*;

const NUMERIC: [CommandKind; 4] = [
    CommandKind::Frequency,
    CommandKind::Amplitude,
    CommandKind::Turn,
    CommandKind::Height,
];

fn number(kind: CommandKind, v: f64) -> Command {
    match kind {
        CommandKind::Frequency => Command::Frequency(v),
        CommandKind::Amplitude => Command::Amplitude(v),
        CommandKind::Turn => Command::Turn(v),
        CommandKind::Height => Command::Height(v),
        _ => unreachable!(),
    }
}

/// Decodes a JSON text command, for short tests.
fn json(kind: CommandKind, text: &str) -> Result<Command, CommandError> {
    decode_command(kind, Some("application/json"), text.as_bytes())
}

fn postcard(cmd: &Command) -> Result<Command, CommandError> {
    let bytes = cmd.encode(Format::Postcard).unwrap();
    decode_command(cmd.kind(), Some(cmd.encoding(Format::Postcard)), &bytes)
}

#[test]
fn every_range_limit_both_sides_both_encodings() {
    for kind in NUMERIC {
        let r = range_of(kind).unwrap();
        let (lo, hi) = (*r.start(), *r.end());
        for ok in [lo, hi, (lo + hi) / 2.0] {
            let cmd = number(kind, ok);
            assert_eq!(postcard(&cmd).unwrap(), cmd, "{kind} {ok}");
            let text = serde_json::to_string(&ok).unwrap();
            assert_eq!(json(kind, &text).unwrap(), cmd, "{kind} {text}");
        }
        for bad in [
            lo.next_down(),
            hi.next_up(),
            lo - 1.0,
            hi + 1.0,
            f64::MAX,
            f64::MIN,
        ] {
            let want = CommandError::OutOfRange {
                kind,
                field: None,
                value: bad,
                min: lo,
                max: hi,
            };
            assert_eq!(postcard(&number(kind, bad)).unwrap_err(), want);
            let text = serde_json::to_string(&bad).unwrap();
            assert_eq!(json(kind, &text).unwrap_err(), want, "{kind} {text}");
            assert_eq!(number(kind, bad).validate().unwrap_err(), want);
        }
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let err = postcard(&number(kind, bad)).unwrap_err();
            assert!(
                matches!(err, CommandError::NotFinite { kind: k, .. } if k == kind),
                "{err}"
            );
        }
    }
}

#[test]
fn ranges_are_those_of_section_3() {
    assert_eq!(range::FREQUENCY_HZ, 0.0..=3.0);
    assert_eq!(range::AMPLITUDE, -1.0..=1.0);
    assert_eq!(range::TURN, -1.0..=1.0);
    assert_eq!(range::HEIGHT_M, 0.16..=0.22);
    assert_eq!(range::VELOCITY_FORWARD_M_S, -0.6..=0.6);
    assert_eq!(range::VELOCITY_YAW_RATE_RAD_S, -1.0..=1.0);
}

#[test]
fn range_error_messages() {
    let msg = |kind, text| json(kind, text).unwrap_err().to_string();
    assert_eq!(
        msg(CommandKind::Frequency, "5.0"),
        "cmd/frequency: 5.0 Hz is out of range; allowed 0.0 to 3.0 Hz"
    );
    assert_eq!(
        msg(CommandKind::Frequency, "-0.1"),
        "cmd/frequency: -0.1 Hz is out of range; allowed 0.0 to 3.0 Hz"
    );
    assert_eq!(
        msg(CommandKind::Amplitude, "1.5"),
        "cmd/amplitude: 1.5 is out of range; allowed -1.0 to 1.0"
    );
    assert_eq!(
        msg(CommandKind::Turn, "-2"),
        "cmd/turn: -2.0 is out of range; allowed -1.0 to 1.0"
    );
    assert_eq!(
        msg(CommandKind::Height, "0.3"),
        "cmd/height: 0.3 m is out of range; allowed 0.16 to 0.22 m"
    );
    assert_eq!(
        msg(CommandKind::Height, "0.15"),
        "cmd/height: 0.15 m is out of range; allowed 0.16 to 0.22 m"
    );
}

#[test]
fn nan_and_infinity_are_rejected() {
    let err = postcard(&Command::Turn(f64::NAN)).unwrap_err();
    assert_eq!(
        err.to_string(),
        "cmd/turn: NaN is not a finite number; allowed -1.0 to 1.0"
    );
    // JSON has no NaN; text/plain and unmarked bare words do.
    let err = decode_command(CommandKind::Frequency, Some("text/plain"), b"inf").unwrap_err();
    assert_eq!(
        err.to_string(),
        "cmd/frequency: inf is not a finite number; allowed 0.0 to 3.0 Hz"
    );
    let err = decode_command(CommandKind::Height, None, b"NaN\n").unwrap_err();
    assert!(matches!(err, CommandError::NotFinite { .. }), "{err}");
    let err = json(CommandKind::Frequency, "NaN").unwrap_err();
    assert!(matches!(err, CommandError::Payload { .. }), "{err}");
}

#[test]
fn integers_are_numbers() {
    assert_eq!(
        json(CommandKind::Frequency, "2").unwrap(),
        Command::Frequency(2.0)
    );
    assert_eq!(json(CommandKind::Turn, "-1").unwrap(), Command::Turn(-1.0));
    assert_eq!(
        json(CommandKind::Amplitude, " 0 \n").unwrap(),
        Command::Amplitude(0.0)
    );
}

#[test]
fn the_json_shapes_of_section_3() {
    let cases: [(CommandKind, &str, Command); 9] = [
        (CommandKind::Gait, r#""trot""#, Command::Gait(Gait::Trot)),
        (CommandKind::Frequency, "2.0", Command::Frequency(2.0)),
        (CommandKind::Amplitude, "0.8", Command::Amplitude(0.8)),
        (CommandKind::Turn, "-0.5", Command::Turn(-0.5)),
        (CommandKind::Height, "0.2", Command::Height(0.2)),
        (CommandKind::Mode, r#""walk""#, Command::Mode(Mode::Walk)),
        (
            CommandKind::Heartbeat,
            r#"{"operator": "laptop", "seq": 17}"#,
            Command::Heartbeat(Heartbeat {
                operator: "laptop".into(),
                seq: 17,
            }),
        ),
        (
            CommandKind::TakeControl,
            r#""laptop""#,
            Command::TakeControl("laptop".into()),
        ),
        (
            CommandKind::Velocity,
            r#"{"forward_m_s": 0.3, "yaw_rate_rad_s": 0.0}"#,
            Command::Velocity(VelocityCommand {
                forward_m_s: 0.3,
                yaw_rate_rad_s: 0.0,
            }),
        ),
    ];
    for (kind, text, want) in cases {
        for enc in [
            Some("application/json"),
            Some("text/plain"),
            None,
            Some("zenoh/bytes"),
        ] {
            assert_eq!(
                decode_command(kind, enc, text.as_bytes()).unwrap(),
                want,
                "{enc:?}"
            );
        }
        // And what we send is exactly that shape (modulo spaces).
        let sent = String::from_utf8(want.encode(Format::Json).unwrap()).unwrap();
        assert_eq!(sent, text.replace(' ', ""));
    }
}

#[test]
fn bare_words_in_text_plain_and_unmarked() {
    let gait = |enc, text: &str| decode_command(CommandKind::Gait, enc, text.as_bytes());
    assert_eq!(
        gait(Some("text/plain"), "pace\n").unwrap(),
        Command::Gait(Gait::Pace)
    );
    assert_eq!(
        gait(None, "modified-trot-2").unwrap(),
        Command::Gait(Gait::ModifiedTrot2)
    );
    let mode = decode_command(
        CommandKind::Mode,
        Some("text/plain;charset=utf-8"),
        b"estop",
    );
    assert_eq!(mode.unwrap(), Command::Mode(Mode::Estop));
    // application/json means JSON.
    assert!(gait(Some("application/json"), "trot").is_err());
}

#[test]
fn unknown_names_are_rejected() {
    let err = json(CommandKind::Gait, r#""jog""#).unwrap_err();
    assert_eq!(
        err.to_string(),
        "cmd/gait: unknown gait \"jog\"; allowed: trot, bound, walk, gallop, modified-trot-1, \
         modified-trot-2, pace, pronk"
    );
    let err = json(CommandKind::Mode, r#""run""#).unwrap_err();
    assert_eq!(
        err.to_string(),
        "cmd/mode: unknown mode \"run\"; allowed: relax, stand, walk, sit, estop, reset"
    );
    // Postcard names are indexes; one past the end is unknown.
    let err = decode_command(CommandKind::Gait, Some("application/x-postcard"), &[8]).unwrap_err();
    assert_eq!(err.key(), "cmd/gait");
    assert!(
        err.to_string().starts_with("cmd/gait: unknown gait \"#8\""),
        "{err}"
    );
    let err = decode_command(CommandKind::Mode, Some("application/x-postcard"), &[6]).unwrap_err();
    assert!(matches!(err, CommandError::UnknownName { .. }), "{err}");
    // Wrong type.
    let err = json(CommandKind::Gait, "3").unwrap_err();
    assert!(
        err.to_string()
            .starts_with("cmd/gait: \"3\" is not valid JSON here"),
        "{err}"
    );
}

#[test]
fn heartbeat_operator_ids_are_validated() {
    let hb = |text: &str| json(CommandKind::Heartbeat, text);
    assert!(hb(r#"{"operator":"op_2-b","seq":0,"extra":true}"#).is_ok());
    let err = hb(r#"{"operator":"Laptop","seq":1}"#).unwrap_err();
    assert_eq!(
        err.to_string(),
        "cmd/heartbeat: operator id \"Laptop\" is invalid: it starts with 'L'; ids match \
         [a-z0-9][a-z0-9_-]{0,31}"
    );
    assert_eq!(err.key(), "cmd/heartbeat");
    let err = hb(r#"{"operator":"","seq":1}"#).unwrap_err();
    assert!(err.to_string().contains("it is empty"), "{err}");
    let long = format!(r#"{{"operator":"{}","seq":1}}"#, "a".repeat(33));
    assert!(hb(&long).unwrap_err().to_string().contains("33 bytes long"));
    let err = hb(r#"{"operator":"lap top","seq":1}"#).unwrap_err();
    assert!(err.to_string().contains("' ' at position 3"), "{err}");
    let err = hb(r#"{"operator":"laptop"}"#).unwrap_err();
    assert!(err.to_string().contains("missing field `seq`"), "{err}");
    assert!(err
        .to_string()
        .ends_with(r#"expected {"operator": "<id>", "seq": <integer>}"#));
}

#[test]
fn decode_error_messages_name_key_value_and_what_is_allowed() {
    let err = json(CommandKind::Frequency, "abc").unwrap_err();
    assert_eq!(
        err.to_string(),
        "cmd/frequency: \"abc\" is not valid JSON here (expected value at line 1 column 1); \
         expected a number from 0.0 to 3.0 Hz"
    );
    let err =
        decode_command(CommandKind::Turn, Some("application/x-postcard"), &[1, 2]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "cmd/turn: 2 bytes [01 02] are not valid postcard (Hit the end of buffer, expected more \
         data); expected a number from -1.0 to 1.0"
    );
    let big = vec![b' '; MAX_PAYLOAD_BYTES + 1];
    let err = decode_command(CommandKind::Mode, None, &big).unwrap_err();
    assert_eq!(
        err.to_string(),
        "cmd/mode: a payload of 65537 bytes is over the 65536-byte limit; expected a mode name, \
         one of relax, stand, walk, sit, estop, reset"
    );
}

#[test]
fn decode_command_at_full_keys() {
    let key = "stoch/dog1/cmd/height";
    assert_eq!(
        decode_command_at(key, None, b"0.2").unwrap(),
        Command::Height(0.2)
    );
    let err = decode_command_at("stoch/dog1/status", None, b"0.2").unwrap_err();
    assert_eq!(
        err.to_string(),
        "key \"stoch/dog1/status\" is not a command key; commands go to stoch/<id>/cmd/<name>"
    );
    let err = decode_command_at("stoch/Dog/cmd/height", None, b"0.2").unwrap_err();
    assert!(err.to_string().contains("robot id \"Dog\""), "{err}");
}

#[test]
fn rejection_events_carry_the_sentence_and_key() {
    let err = json(CommandKind::Frequency, "5.0").unwrap_err();
    let ev = Event::rejected(7, 8, &err);
    assert_eq!(ev.kind, EventKind::Rejected);
    assert_eq!(ev.key.as_deref(), Some("cmd/frequency"));
    assert_eq!(ev.message, err.to_string());
}

#[test]
fn setpoints_validate_like_commands() {
    assert!(Setpoints::default().validate().is_ok());
    let bad = Setpoints {
        height_m: 0.5,
        ..Setpoints::default()
    };
    assert_eq!(
        bad.validate().unwrap_err().to_string(),
        "cmd/height: 0.5 m is out of range; allowed 0.16 to 0.22 m"
    );
}

/// `-0` is zero: accepted, and never echoed back as `-0.0`.
#[test]
fn negative_zero_becomes_zero_in_both_encodings() {
    for kind in [
        CommandKind::Turn,
        CommandKind::Amplitude,
        CommandKind::Frequency,
    ] {
        for decoded in [
            json(kind, "-0").unwrap(),
            json(kind, "-0.0").unwrap(),
            postcard(&number(kind, -0.0)).unwrap(),
        ] {
            let value = match decoded {
                Command::Frequency(v) | Command::Amplitude(v) | Command::Turn(v) => v,
                other => panic!("{other:?}"),
            };
            assert!(
                value == 0.0 && value.is_sign_positive(),
                "{kind}: {value:?}"
            );
            let echoed = String::from_utf8(decoded.encode(Format::Json).unwrap()).unwrap();
            assert_eq!(echoed, "0.0", "{kind}");
        }
    }
}

/// Only the documented object form of a heartbeat is accepted; serde's array form is not.
#[test]
fn a_heartbeat_in_array_form_is_rejected() {
    let object = json(
        CommandKind::Heartbeat,
        r#"{"operator": "laptop", "seq": 17}"#,
    );
    assert!(object.is_ok(), "{object:?}");
    let error = json(CommandKind::Heartbeat, r#"["laptop", 17]"#).unwrap_err();
    let text = error.to_string();
    assert!(text.contains("a heartbeat is a JSON object"), "{text}");
    assert_eq!(error.key(), "cmd/heartbeat");
}

#[test]
fn take_control_names_a_valid_operator() {
    let take = |text: &str| json(CommandKind::TakeControl, text);
    assert_eq!(
        take(r#""laptop-a""#),
        Ok(Command::TakeControl("laptop-a".into()))
    );
    let bare = decode_command(CommandKind::TakeControl, Some("text/plain"), b"laptop-a");
    assert_eq!(bare, Ok(Command::TakeControl("laptop-a".into())));
    let err = take(r#""Laptop""#).unwrap_err();
    assert_eq!(
        err.to_string(),
        "cmd/take-control: operator id \"Laptop\" is invalid: it starts with 'L'; ids match \
         [a-z0-9][a-z0-9_-]{0,31}"
    );
    assert_eq!(err.key(), "cmd/take-control");
    let err = take("17").unwrap_err();
    assert!(
        err.to_string()
            .ends_with("expected an operator id as a string"),
        "{err}"
    );
    let cmd = Command::TakeControl("tablet".into());
    assert_eq!(postcard(&cmd), Ok(cmd));
}

#[test]
fn the_sender_is_the_attachment_as_an_operator_id() {
    let kind = CommandKind::Frequency;
    assert_eq!(decode_sender(kind, None), Ok(None));
    assert_eq!(
        decode_sender(kind, Some(&sender_attachment("laptop-a"))),
        Ok(Some("laptop-a".into()))
    );
    assert_eq!(
        decode_sender(kind, Some(b" laptop-a\n")),
        Ok(Some("laptop-a".into()))
    );
    let err = decode_sender(kind, Some(b"Laptop")).unwrap_err();
    assert_eq!(
        err.to_string(),
        "cmd/frequency: the attachment names the sender, and operator id \"Laptop\" is invalid: \
         it starts with 'L'; ids match [a-z0-9][a-z0-9_-]{0,31}"
    );
    let err = decode_sender(kind, Some(&[0xff, 0xfe])).unwrap_err();
    assert_eq!(
        err.to_string(),
        "cmd/frequency: the attachment (2 bytes) is not an operator id; it must be the sender's \
         operator id as UTF-8 text"
    );
    assert!(decode_sender(kind, Some(&[b'a'; 5000])).is_err());
    assert_eq!(
        RejectReason::of(&err),
        RejectReason::BadSender,
        "the event names the reason"
    );
}
