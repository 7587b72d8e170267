//! What each role can do, checked the same way for both robot configurations.

use std::time::Duration;

use stoch_operator::send::{send, SendError, SendOptions, Setting};
use stoch_operator::SessionOptions;
use stoch_protocol::{Command, CommandKind, Format, Gait, Heartbeat, Keys, Mode};
use tokio::time::Instant;

use crate::support::{
    answers_info, open, receives_telemetry, sees_robot, status, status_after, NO_EFFECT_WAIT,
    TIMEOUT,
};

/// The operator role: `stoch-operator send` with these options gets the setpoint confirmed in
/// the robot's status, its presence token and heartbeat make it the robot's active operator,
/// and the robot counts the accepted command.
pub async fn assert_operator_commands(options: &SessionOptions, keys: &Keys, frequency: &str) {
    // The operator id both `send` and the heartbeats below use: once this operator holds
    // control (an earlier call on the same robot), the robot obeys only commands naming it.
    let id = format!("op-{}", std::process::id());
    let line = send(&SendOptions {
        session: options.clone(),
        robot: Some(keys.robot_id().to_string()),
        setting: Setting::Frequency,
        value: frequency.to_string(),
        timeout: TIMEOUT,
        local_check: true,
        operator: Some(id.clone()),
    })
    .await
    .unwrap_or_else(|e| panic!("the operator's command should be in force: {e}"));
    assert!(line.contains("Hz"), "{line}");

    let session = open(options).await.expect("the operator's session opens");
    let _token = session
        .liveliness()
        .declare_token(keys.operator(&id).expect("operator key"))
        .await
        .expect("operator token");
    // Heartbeats keep coming, as from a real operator: one put may be lost on a loaded machine.
    let deadline = Instant::now() + TIMEOUT;
    let mut seq = 0;
    let shown = loop {
        seq += 1;
        let heartbeat = Heartbeat {
            operator: id.clone(),
            seq,
        };
        put(&session, keys, &Command::Heartbeat(heartbeat)).await;
        let s = status(&session, keys).await;
        if s.active_operator.as_deref() == Some(id.as_str()) || Instant::now() > deadline {
            break s;
        }
    };
    let wanted: f64 = frequency.parse().expect("a number");
    assert_eq!(shown.frequency_hz, wanted, "{shown:?}");
    assert_eq!(
        shown.active_operator.as_deref(),
        Some(id.as_str()),
        "{shown:?}"
    );
    assert!(shown.accepted_commands >= 1, "{shown:?}");
    session.close().await.expect("close");
}

async fn put(session: &zenoh::Session, keys: &Keys, command: &Command) {
    session
        .put(
            keys.cmd(command.kind()),
            command.encode(Format::Postcard).expect("encodes"),
        )
        .encoding(command.encoding(Format::Postcard))
        .congestion_control(zenoh::qos::CongestionControl::Block)
        .await
        .expect("put");
}

/// A read-only client: it sees the robot, receives telemetry (postcard and JSON), status and
/// `info` replies, but nothing it publishes under `cmd/` takes effect. The robot's command
/// subscribers are visible to it (its publisher has a match), so its commands do leave for the
/// robot: it is the robot's access control that drops them, before they are decoded (they
/// count neither as accepted nor as rejected). Its presence token and heartbeat do not make it
/// the robot's operator, and `stoch-operator send` with its options is not confirmed.
pub async fn assert_reads_but_cannot_command(what: &str, options: &SessionOptions, keys: &Keys) {
    let session = open(options)
        .await
        .unwrap_or_else(|| panic!("{what}: the session opens"));
    assert!(
        sees_robot(&session, keys, TIMEOUT).await,
        "{what}: sees the robot's liveliness"
    );
    assert!(
        receives_telemetry(&session, keys).await,
        "{what}: receives telemetry"
    );
    assert!(
        answers_info(&session, keys).await,
        "{what}: info is answered"
    );
    let before = status(&session, keys).await;
    assert_eq!(before.accepted_commands, 0, "{what}: {before:?}");

    let publisher = session
        .declare_publisher(keys.cmd(CommandKind::Frequency))
        .await
        .expect("publisher");
    let deadline = Instant::now() + TIMEOUT;
    while !publisher
        .matching_status()
        .await
        .expect("matching")
        .matching()
    {
        assert!(
            Instant::now() < deadline,
            "{what}: the robot's command subscribers never reached the client"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let frequency = Command::Frequency(0.75);
    publisher
        .put(frequency.encode(Format::Postcard).expect("encodes"))
        .encoding(frequency.encoding(Format::Postcard))
        .await
        .expect("put");
    // The JSON form the zenoh tools would send, a mode change and a heartbeat.
    session
        .put(keys.cmd(CommandKind::Gait), "\"pace\"")
        .await
        .expect("put");
    put(&session, keys, &Command::Mode(Mode::Walk)).await;
    let _token = session
        .liveliness()
        .declare_token(keys.operator("viewer").expect("operator key"))
        .await
        .expect("token");
    put(
        &session,
        keys,
        &Command::Heartbeat(Heartbeat {
            operator: "viewer".into(),
            seq: 1,
        }),
    )
    .await;

    let after = status_after(&session, keys, NO_EFFECT_WAIT).await;
    assert_eq!(after.frequency_hz, before.frequency_hz, "{what}: {after:?}");
    assert_eq!(after.gait, before.gait, "{what}: {after:?}");
    assert_ne!(after.gait, Gait::Pace, "{what}: {after:?}");
    assert_eq!(after.mode, before.mode, "{what}: {after:?}");
    assert_eq!(after.accepted_commands, 0, "{what}: {after:?}");
    assert_eq!(after.rejected_commands, 0, "{what}: {after:?}");
    assert_eq!(after.active_operator, None, "{what}: {after:?}");
    assert_eq!(after.watchdog, before.watchdog, "{what}: {after:?}");
    drop(publisher);
    session.close().await.expect("close");

    let err = send(&SendOptions {
        session: options.clone(),
        robot: Some(keys.robot_id().to_string()),
        setting: Setting::Amplitude,
        value: "0.5".into(),
        timeout: NO_EFFECT_WAIT,
        local_check: true,
        operator: None,
    })
    .await
    .expect_err("a read-only client's send is never confirmed");
    // Sent and dropped by the robot's access control (not in force), or, on a loaded machine,
    // not sent because the robot's subscriber took longer than the wait to reach the new
    // session; the puts above already showed the access control dropping what arrives.
    assert!(
        matches!(
            err,
            SendError::NotInForce { .. } | SendError::NotListening { .. }
        ),
        "{what}: {err}"
    );
}
