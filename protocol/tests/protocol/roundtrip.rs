//! encode → decode is the identity, for every type, in both encodings.

use proptest::prelude::*;
use stoch_protocol::*;

use crate::strategies as s;

/// Typed round trip in one format, with the encoding string as published and as zenoh renders it.
fn typed<T: WireMessage + PartialEq + std::fmt::Debug>(m: &T, format: Format) {
    let bytes = m.encode(format).unwrap();
    let enc = T::encoding(format);
    assert_eq!(&T::decode(Some(enc), &bytes).unwrap(), m);
    if format == Format::Postcard {
        let zenoh = format!("zenoh/bytes;{enc}");
        assert_eq!(&T::decode(Some(&zenoh), &bytes).unwrap(), m);
        let mut buf = [0u8; 4096];
        let n = m.encode_postcard_into(&mut buf).unwrap();
        assert_eq!(&buf[..n], &bytes[..]);
    } else {
        // Unmarked payloads are JSON.
        assert_eq!(&T::decode(None, &bytes).unwrap(), m);
    }
}

/// Generic round trip through `decode(key, ...)`, on the primary key and on the JSON mirror.
fn generic(m: &Message) {
    let keys = Keys::new("dog-1").unwrap();
    let schema = m.schema();
    for format in [Format::Postcard, Format::Json] {
        let bytes = m.encode(format).unwrap();
        let enc = Some(schema.encoding(format));
        assert_eq!(&decode(&keys.key(schema), enc, &bytes).unwrap(), m);
        if let Some(mirror) = keys.mirror(schema) {
            assert_eq!(&decode(&mirror, enc, &bytes).unwrap(), m);
        }
    }
}

macro_rules! roundtrips {
    ($($name:ident: $strategy:expr),* $(,)?) => {
        proptest! {
            $(
                #[test]
                fn $name(m in $strategy) {
                    typed(&m, Format::Postcard);
                    typed(&m, Format::Json);
                }
            )*
        }
    };
}

roundtrips! {
    joints: s::joints(),
    cpg: s::cpg(),
    imu: s::imu(),
    limits: s::limits(),
    loop_health: s::loop_health(),
    body: s::body(),
    odometry: s::odometry(),
    status: s::status(),
    event: s::event(),
    info: s::info(),
}

proptest! {
    #[test]
    fn commands(cmd in s::valid_command()) {
        for format in [Format::Postcard, Format::Json] {
            let bytes = cmd.encode(format).unwrap();
            let decoded = decode_command(cmd.kind(), Some(cmd.encoding(format)), &bytes).unwrap();
            prop_assert_eq!(&decoded, &cmd);
        }
        // JSON also as text/plain and unmarked, which is what the zenoh tools send.
        let json = cmd.encode(Format::Json).unwrap();
        prop_assert_eq!(&decode_command(cmd.kind(), Some("text/plain"), &json).unwrap(), &cmd);
        prop_assert_eq!(&decode_command(cmd.kind(), None, &json).unwrap(), &cmd);
    }

    #[test]
    fn any_message_through_the_one_decoder(m in s::message()) {
        generic(&m);
    }

    #[test]
    fn setpoints_apply_what_commands_set(cmd in s::valid_command()) {
        let mut sp = Setpoints::default();
        let changed = sp.apply(&cmd);
        prop_assert_eq!(
            changed,
            !matches!(
                cmd,
                Command::Mode(_)
                    | Command::Heartbeat(_)
                    | Command::TakeControl(_)
                    | Command::Velocity(_)
            )
        );
        prop_assert!(sp.validate().is_ok());
    }
}

#[test]
fn default_frames_round_trip() {
    typed(&JointsFrame::default(), Format::Postcard);
    typed(&CpgFrame::default(), Format::Json);
    typed(&Status::default(), Format::Json);
}

#[test]
fn status_setpoints_are_flattened() {
    let mut st = Status::default();
    let sp = Setpoints {
        gait: Gait::Pronk,
        frequency_hz: 1.5,
        amplitude: -0.5,
        turn: 0.25,
        height_m: 0.18,
    };
    st.set_setpoints(sp);
    assert_eq!(st.setpoints(), sp);
}
