//! Encoding strings, how they are read back, and the JSON shapes of section 3.

use serde_json::{json, Value};
use stoch_protocol::*;

#[test]
fn encoding_strings_name_codec_version_and_schema() {
    assert_eq!(PROTOCOL_VERSION, 1);
    let v = format!("stoch/v{PROTOCOL_VERSION}/");
    for s in Schema::all() {
        assert_eq!(s.name(), format!("{v}{}", s.suffix()));
        assert_eq!(
            s.postcard_encoding(),
            format!("application/x-postcard;{}", s.name())
        );
        assert_eq!(s.json_encoding(), format!("application/json;{}", s.name()));
        assert_eq!(s.encoding(Format::Json), s.json_encoding());
    }
    assert_eq!(Schema::all().count(), 19);
    assert_eq!(
        JointsFrame::encoding(Format::Postcard),
        "application/x-postcard;stoch/v1/telemetry/joints"
    );
    assert_eq!(
        Status::encoding(Format::Json),
        "application/json;stoch/v1/status"
    );
    assert_eq!(
        Command::Mode(Mode::Sit).encoding(Format::Postcard),
        "application/x-postcard;stoch/v1/cmd/mode"
    );
}

#[test]
fn encodings_are_read_permissively() {
    let m = |e: Option<&str>| parse_encoding(e).marking;
    fn schema(e: &str) -> Option<&str> {
        parse_encoding(Some(e)).schema
    }
    assert_eq!(m(None), Marking::Unmarked);
    assert_eq!(m(Some("")), Marking::Unmarked);
    assert_eq!(m(Some("zenoh/bytes")), Marking::Unmarked);
    assert_eq!(m(Some("application/cbor")), Marking::Unmarked);
    assert_eq!(m(Some("application/x-postcard")), Marking::Postcard);
    assert_eq!(
        m(Some("Application/X-Postcard;stoch/v1/status")),
        Marking::Postcard
    );
    assert_eq!(
        m(Some("zenoh/bytes;application/x-postcard;stoch/v1/status")),
        Marking::Postcard
    );
    assert_eq!(
        m(Some("application/octet-stream;stoch/v1/status")),
        Marking::Postcard
    );
    assert_eq!(m(Some("zenoh/bytes;stoch/v1/status")), Marking::Postcard);
    assert_eq!(m(Some("application/json;stoch/v1/status")), Marking::Json);
    assert_eq!(m(Some("text/json")), Marking::Json);
    assert_eq!(m(Some("text/plain;charset=utf-8")), Marking::Text);
    assert_eq!(m(Some("zenoh/string")), Marking::Text);
    assert_eq!(
        schema("zenoh/bytes;application/x-postcard;stoch/v1/status"),
        Some("stoch/v1/status")
    );
    assert_eq!(schema("text/plain;charset=utf-8"), None);
    assert_eq!(
        schema("application/json; stoch/v1/info "),
        Some("stoch/v1/info")
    );
    assert_eq!(Marking::Text.format(), Format::Json);
    assert_eq!(Marking::Unmarked.format(), Format::Json);
}

#[test]
fn wrong_schema_or_version_is_rejected() {
    let bytes = Status::default().encode(Format::Postcard).unwrap();
    let err = Status::decode(Some("application/x-postcard;stoch/v2/status"), &bytes).unwrap_err();
    assert_eq!(
        err.to_string(),
        "status: the encoding names schema \"stoch/v2/status\", which is protocol v2; this build \
         speaks v1"
    );
    let err = Status::decode(Some(Info::encoding(Format::Postcard)), &bytes).unwrap_err();
    assert_eq!(
        err.to_string(),
        "status: the encoding names schema \"stoch/v1/info\"; this key takes \"stoch/v1/status\""
    );
    let err = decode_command(
        CommandKind::Turn,
        Some("application/json;stoch/vX/cmd/turn"),
        b"0",
    );
    assert!(matches!(
        err,
        Err(CommandError::Payload {
            error: PayloadError::WrongSchema { .. },
            ..
        })
    ));
    // Encoded with postcard but marked JSON: a decode error, not a panic or a wrong value.
    let err = Status::decode(Some("application/json"), &bytes).unwrap_err();
    assert!(err.to_string().starts_with("status: "), "{err}");
}

#[test]
fn the_one_decoder_refuses_liveliness_and_foreign_keys() {
    let err = decode("stoch/dog/alive", None, b"").unwrap_err();
    assert_eq!(
        err.to_string(),
        "stoch/dog/alive: liveliness tokens carry no payload"
    );
    assert!(matches!(
        decode("stoch/dog/operators/op", None, b""),
        Err(DecodeError::NoPayload { .. })
    ));
    assert!(matches!(
        decode("other/dog/status", None, b"{}"),
        Err(DecodeError::Key(_))
    ));
    let err = decode("stoch/dog/cmd/turn", None, b"3").unwrap_err();
    assert_eq!(
        err.to_string(),
        "cmd/turn: 3.0 is out of range; allowed -1.0 to 1.0"
    );
}

fn to_json<T: WireMessage>(m: &T) -> Value {
    serde_json::from_slice(&m.encode(Format::Json).unwrap()).unwrap()
}

#[test]
fn json_shapes_of_section_3() {
    let mut joints = JointsFrame {
        tick: 12,
        stamp_ns: 34,
        ..JointsFrame::default()
    };
    joints.joints[Joint::HrKnee.index()].pulse_us = 1500.0;
    let v = to_json(&joints);
    assert_eq!(
        (v["tick"].clone(), v["stamp_ns"].clone()),
        (json!(12), json!(34))
    );
    let arr = v["joints"].as_array().unwrap();
    assert_eq!(arr.len(), 8);
    for j in arr {
        for field in ["target_rad", "commanded_rad", "measured_rad", "pulse_us"] {
            assert!(j[field].is_number(), "{field}");
        }
    }
    assert_eq!(arr[7]["pulse_us"], json!(1500.0));

    let v = to_json(&CpgFrame::default());
    assert_eq!(v["gait"], json!("trot"));
    assert!(v["omega_rad_s"].is_number());
    for field in [
        "phase_rad",
        "offset_rad",
        "turn_alpha",
        "foot_x_m",
        "foot_y_m",
    ] {
        assert_eq!(v[field].as_array().unwrap().len(), 4, "{field}");
    }

    let status = Status {
        faults: vec![
            Fault::ServoBoard,
            Fault::StuckJoint(Joint::FlKnee),
            Fault::Other("x".into()),
        ],
        active_operator: Some("laptop".into()),
        ..Status::default()
    };
    let v = to_json(&status);
    assert_eq!(v["mode"], json!("relax"));
    assert_eq!(v["gait"], json!("trot"));
    for field in [
        "frequency_hz",
        "amplitude",
        "turn",
        "height_m",
        "tick",
        "stamp_ns",
    ] {
        assert!(v[field].is_number(), "{field}");
    }
    assert_eq!(
        v["faults"],
        json!(["servo-board", "stuck-joint:fl-knee", "x"])
    );
    assert_eq!(v["watchdog"], json!("no-operator"));
    assert_eq!(v["active_operator"], json!("laptop"));
    assert_eq!(v["controlled_by"], json!(null));
    assert_eq!(v["applied"]["frequency_hz"], json!(2.0));
    assert_eq!(v["operators"], json!([]));
    assert_eq!(v["dropped_events"], json!(0));

    let err = decode_command(CommandKind::Gait, None, b"\"jog\"").unwrap_err();
    let v = to_json(&Event::rejected(1, 2, &err));
    assert_eq!(v["kind"], json!("rejected"));
    assert_eq!(v["key"], json!("cmd/gait"));
    assert_eq!(
        v["detail"],
        json!({"rejected": {"key": "cmd/gait", "reason": "unknown-name", "operator": null,
                            "holder": null, "count": 1}})
    );
    assert!(v["message"]
        .as_str()
        .unwrap()
        .starts_with("cmd/gait: unknown gait"));
    let v = to_json(&Event::new(1, 2, EventKind::FaultCleared, "IMU is back."));
    assert_eq!(
        (v["kind"].clone(), v["key"].clone()),
        (json!("fault-cleared"), Value::Null)
    );

    for (m, name) in RobotMode::ALL
        .iter()
        .zip(["relax", "stand", "walk", "sit", "estop"])
    {
        assert_eq!(serde_json::to_value(m).unwrap(), json!(name));
        assert_eq!(Mode::from(*m).name(), name);
        assert_eq!(RobotMode::from_mode(Mode::from(*m)), Some(*m));
    }
    assert_eq!(RobotMode::from_mode(Mode::Reset), None);
    for (w, name) in [
        (Watchdog::Ok, "ok"),
        (Watchdog::OperatorLostStand, "operator-lost-stand"),
        (Watchdog::OperatorLostSit, "operator-lost-sit"),
    ] {
        assert_eq!(serde_json::to_value(w).unwrap(), json!(name));
    }
}

#[test]
fn json_accepts_more_fields_and_integers() {
    let text =
        br#"{"tick": 5, "stamp_ns": 6, "pressed": [true,false,false,false,false,false,false,false],
        "voltage_v": [3,0,0,0,0,0,0,1.5], "future_field": {"a": 1}}"#;
    let m = LimitsFrame::decode(Some("application/json"), text).unwrap();
    assert_eq!(
        (m.tick, m.pressed[0], m.voltage_v[0], m.voltage_v[7]),
        (5, true, 3.0, 1.5)
    );
}

#[test]
fn faults_parse_from_their_names() {
    for f in [
        Fault::ServoBoard,
        Fault::Encoder(Joint::HlHip),
        Fault::StuckJoint(Joint::FrKnee),
        Fault::ImuLost,
        Fault::LoopOverrun,
    ] {
        assert_eq!(Fault::from_name(&f.to_string()), f);
    }
    assert_eq!(
        Fault::from_name("encoder:elbow"),
        Fault::Other("encoder:elbow".into())
    );
    assert_eq!(Joint::HrKnee.leg(), Leg::Hr);
    assert!(Joint::FlKnee.is_knee() && !Joint::FlHip.is_knee());
}

#[test]
fn serde_names_are_the_wire_names() {
    for g in Gait::ALL {
        assert_eq!(serde_json::to_value(g).unwrap(), json!(g.name()));
        assert_eq!(g.name().parse::<Gait>().unwrap(), g);
    }
    for m in Mode::ALL {
        assert_eq!(serde_json::to_value(m).unwrap(), json!(m.name()));
    }
    // The old serde spelling is still read.
    let g: Gait = serde_json::from_str("\"modified-trot1\"").unwrap();
    assert_eq!(g, Gait::ModifiedTrot1);
}
