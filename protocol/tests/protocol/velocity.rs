//! `cmd/velocity` and the drive mode in `status`: shapes, ranges, messages, old payloads.

use serde_json::json;
use stoch_protocol::*;

fn vel(forward_m_s: f64, yaw_rate_rad_s: f64) -> Command {
    Command::Velocity(VelocityCommand {
        forward_m_s,
        yaw_rate_rad_s,
    })
}

fn json_cmd(text: &str) -> Result<Command, CommandError> {
    decode_command(
        CommandKind::Velocity,
        Some("application/json"),
        text.as_bytes(),
    )
}

fn postcard(cmd: &Command) -> Result<Command, CommandError> {
    let bytes = cmd.encode(Format::Postcard).unwrap();
    decode_command(cmd.kind(), Some(cmd.encoding(Format::Postcard)), &bytes)
}

fn json_roundtrip(cmd: &Command) -> Result<Command, CommandError> {
    let bytes = cmd.encode(Format::Json).unwrap();
    decode_command(cmd.kind(), Some(cmd.encoding(Format::Json)), &bytes)
}

/// `(field, command with that field set to v and the other at 0)`.
fn with(field: VelocityField, v: f64) -> Command {
    match field {
        VelocityField::Forward => vel(v, 0.0),
        VelocityField::YawRate => vel(0.0, v),
    }
}

#[test]
fn the_key_and_encodings() {
    let keys = Keys::new("dog1").unwrap();
    assert_eq!(keys.cmd(CommandKind::Velocity), "stoch/dog1/cmd/velocity");
    assert_eq!(
        vel(0.1, 0.2).encoding(Format::Postcard),
        "application/x-postcard;stoch/v1/cmd/velocity"
    );
    let parsed = parse_key("stoch/dog1/cmd/velocity").unwrap();
    assert_eq!(parsed.kind, KeyKind::Command(CommandKind::Velocity));
    assert_eq!(
        Qos::of_command(CommandKind::Velocity),
        Qos::of_command(CommandKind::Frequency)
    );
}

#[test]
fn every_range_limit_of_both_fields_both_encodings() {
    for field in VelocityField::ALL {
        let r = field.range();
        let (lo, hi) = (*r.start(), *r.end());
        for ok in [lo, hi, (lo + hi) / 2.0, 0.1] {
            let cmd = with(field, ok);
            assert_eq!(postcard(&cmd).unwrap(), cmd, "{field} {ok}");
            assert_eq!(json_roundtrip(&cmd).unwrap(), cmd, "{field} {ok}");
        }
        for bad in [lo.next_down(), hi.next_up(), lo - 1.0, hi + 1.0, f64::MAX] {
            let want = CommandError::OutOfRange {
                kind: CommandKind::Velocity,
                field: Some(field),
                value: bad,
                min: lo,
                max: hi,
            };
            let cmd = with(field, bad);
            assert_eq!(cmd.validate().unwrap_err(), want);
            assert_eq!(postcard(&cmd).unwrap_err(), want);
            assert_eq!(json_roundtrip(&cmd).unwrap_err(), want);
            assert_eq!(RejectReason::of(&want), RejectReason::OutOfRange);
        }
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let err = postcard(&with(field, bad)).unwrap_err();
            assert!(
                matches!(err, CommandError::NotFinite { field: Some(f), .. } if f == field),
                "{err}"
            );
            assert_eq!(RejectReason::of(&err), RejectReason::NotFinite);
        }
    }
}

#[test]
fn range_errors_name_the_field_and_its_unit() {
    let msg = |text: &str| json_cmd(text).unwrap_err().to_string();
    assert_eq!(
        msg(r#"{"forward_m_s": 0.9, "yaw_rate_rad_s": 0.0}"#),
        "cmd/velocity: forward_m_s 0.9 m/s is out of range; allowed -0.6 to 0.6 m/s"
    );
    assert_eq!(
        msg(r#"{"forward_m_s": 0.2, "yaw_rate_rad_s": -1.5}"#),
        "cmd/velocity: yaw_rate_rad_s -1.5 rad/s is out of range; allowed -1.0 to 1.0 rad/s"
    );
    let nan = postcard(&vel(0.0, f64::NAN)).unwrap_err();
    assert_eq!(
        nan.to_string(),
        "cmd/velocity: yaw_rate_rad_s NaN is not a finite number; allowed -1.0 to 1.0 rad/s"
    );
    // Both wrong: the forward speed is reported, as it comes first.
    assert!(msg(r#"{"forward_m_s": -2, "yaw_rate_rad_s": 3}"#).contains("forward_m_s -2.0 m/s"));
}

#[test]
fn only_the_object_with_both_keys_is_accepted() {
    for bad in [
        r#"{"forward_m_s": 0.3}"#,
        r#"{"yaw_rate_rad_s": 0.1}"#,
        r#"{"forward_m_s": 0.3, "yaw_rate_rad_s": 0.0, "lateral_m_s": 0.1}"#,
        r#"[0.3, 0.0]"#,
        "0.3",
        r#""fast""#,
        r#"{"forward_m_s": "0.3", "yaw_rate_rad_s": 0.0}"#,
    ] {
        let err = json_cmd(bad).unwrap_err();
        assert!(matches!(err, CommandError::Payload { .. }), "{bad}: {err}");
        let text = err.to_string();
        assert!(text.starts_with("cmd/velocity: "), "{text}");
        assert!(
            text.ends_with(
                r#"expected {"forward_m_s": <-0.6 to 0.6 m/s>, "yaw_rate_rad_s": <-1.0 to 1.0 rad/s>}"#
            ),
            "{text}"
        );
        assert_eq!(RejectReason::of(&err), RejectReason::Undecodable);
    }
    // Integers are numbers, and text/plain or unmarked payloads are JSON too.
    for enc in [Some("text/plain"), None] {
        let cmd = decode_command(
            CommandKind::Velocity,
            enc,
            br#"{"forward_m_s": 0, "yaw_rate_rad_s": 1}"#,
        );
        assert_eq!(cmd.unwrap(), vel(0.0, 1.0), "{enc:?}");
    }
}

#[test]
fn postcard_is_two_little_endian_f64_forward_first() {
    let bytes = vel(0.25, -0.5).encode(Format::Postcard).unwrap();
    let mut want = 0.25f64.to_le_bytes().to_vec();
    want.extend((-0.5f64).to_le_bytes());
    assert_eq!(bytes, want);
    // One f64 is not enough.
    let short = decode_command(
        CommandKind::Velocity,
        Some("application/x-postcard"),
        &want[..8],
    );
    assert!(matches!(short, Err(CommandError::Payload { .. })));
}

#[test]
fn negative_zero_becomes_zero_in_both_encodings() {
    let positive = |c: Command| match c {
        Command::Velocity(v) => {
            v.forward_m_s.is_sign_positive() && v.yaw_rate_rad_s.is_sign_positive()
        }
        _ => false,
    };
    assert!(positive(postcard(&vel(-0.0, -0.0)).unwrap()));
    assert!(positive(
        json_cmd(r#"{"forward_m_s": -0.0, "yaw_rate_rad_s": -0}"#).unwrap()
    ));
}

#[test]
fn velocity_sets_no_field_of_the_setpoints() {
    let mut sp = Setpoints::default();
    assert!(!sp.apply(&vel(0.3, 0.2)));
    assert_eq!(sp, Setpoints::default());
    assert_eq!(Setpoints::field_name(CommandKind::Velocity), "velocity");
}

#[test]
fn status_carries_drive_mode_and_velocity() {
    let status = Status {
        drive_mode: DriveMode::Velocity,
        velocity: Some(VelocityCommand {
            forward_m_s: 0.3,
            yaw_rate_rad_s: -0.2,
        }),
        ..Status::default()
    };
    let v: serde_json::Value =
        serde_json::from_slice(&status.encode(Format::Json).unwrap()).unwrap();
    assert_eq!(v["drive_mode"], json!("velocity"));
    assert_eq!(
        v["velocity"],
        json!({"forward_m_s": 0.3, "yaw_rate_rad_s": -0.2})
    );
    for format in [Format::Postcard, Format::Json] {
        let bytes = status.encode(format).unwrap();
        let back = Status::decode(Some(Status::encoding(format)), &bytes).unwrap();
        assert_eq!(back, status, "{format:?}");
    }
    let v: serde_json::Value =
        serde_json::from_slice(&Status::default().encode(Format::Json).unwrap()).unwrap();
    assert_eq!(v["drive_mode"], json!("setpoints"));
    assert_eq!(v["velocity"], json!(null));
    assert_eq!(
        DriveMode::ALL.map(DriveMode::name),
        ["setpoints", "velocity"]
    );
}

#[test]
fn status_json_without_the_new_fields_reads_as_setpoints_mode() {
    let mut v: serde_json::Value =
        serde_json::from_slice(&Status::default().encode(Format::Json).unwrap()).unwrap();
    let map = v.as_object_mut().unwrap();
    map.remove("drive_mode");
    map.remove("velocity");
    let bytes = serde_json::to_vec(&v).unwrap();
    let back = Status::decode(Some("application/json"), &bytes).unwrap();
    assert_eq!(back.drive_mode, DriveMode::Setpoints);
    assert_eq!(back.velocity, None);
}
