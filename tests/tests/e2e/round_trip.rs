//! Command round trip: every command kind, sent by `stoch-operator send` (a process of its
//! own), is in force in the robot's status as another session sees it; heartbeats come from a
//! `stoch-operator hold` process. Peer to peer, and through a router.

use std::time::Duration;

use stoch_protocol::{Gait, RobotMode, Status, Watchdog};
use stoch_tests::wait::Feed;
use stoch_tests::{unique_id, OperatorProc, RobotProc, RobotSpec, Router, TIMEOUT};

use super::common::fast_safety;

type Check = fn(&Status) -> bool;

/// `send SETTING VALUE`, and how the status shows it in force.
const STEPS: [(&str, &str, Check); 10] = [
    ("gait", "pace", |s| s.gait == Gait::Pace),
    ("frequency", "1.25", |s| s.frequency_hz == 1.25),
    ("amplitude", "-0.5", |s| s.amplitude == -0.5),
    ("turn", "0.4", |s| s.turn == 0.4),
    ("height", "0.18", |s| s.height_m == 0.18),
    ("mode", "stand", |s| s.mode == RobotMode::Stand),
    ("mode", "walk", |s| s.mode == RobotMode::Walk),
    ("mode", "sit", |s| {
        matches!(s.mode, RobotMode::Sit | RobotMode::Relax)
    }),
    ("mode", "estop", |s| {
        s.mode == RobotMode::Estop && s.estop_latched
    }),
    ("mode", "reset", |s| {
        s.mode == RobotMode::Relax && !s.estop_latched
    }),
];

fn round_trip(spec: RobotSpec) {
    let robot = RobotProc::start(spec.with_config(&fast_safety()));
    let net = robot.spec.net;
    let session = robot.observe();
    let status = Feed::status(&session, &robot.keys);
    let (_, before) = status.status_until(TIMEOUT, "first status", |_| true);
    let operator = unique_id("op");
    let _hold = OperatorProc::hold(net, robot.id(), &operator, false);
    status.status_until(TIMEOUT, "watchdog ok for the holder", |s| {
        s.watchdog == Watchdog::Ok && s.active_operator.as_deref() == Some(operator.as_str())
    });
    for (setting, value, in_force) in STEPS {
        // As the holder: while it holds control, only its commands act.
        let sent = OperatorProc::new(net, robot.id())
            .operator(&operator)
            .args(&["send", setting, value, "--timeout", "10"])
            .run(TIMEOUT);
        assert!(
            sent.status.success() && sent.stdout.contains("in force"),
            "send {setting} {value}: {sent:?}"
        );
        let what = format!("status showing {setting} {value}");
        status.status_until(TIMEOUT, &what, in_force);
    }
    let (_, last) = status.status_until(TIMEOUT, "a later status", |_| true);
    for (setting, value, in_force) in &STEPS[..5] {
        assert!(
            in_force(&last),
            "{setting} {value} is still in force: {last:?}"
        );
    }
    let sent = (last.accepted_commands - before.accepted_commands) as usize;
    assert_eq!(sent, STEPS.len(), "each send is one accepted command");
    assert_eq!(last.rejected_commands, before.rejected_commands);
}

#[test]
fn every_command_kind_is_in_force_peer_to_peer() {
    round_trip(RobotSpec::peer(&unique_id("rt-peer")));
}

#[test]
fn every_command_kind_is_in_force_through_a_router() {
    let router = Router::open();
    round_trip(RobotSpec::client(&unique_id("rt-router"), router.port()));
    drop(router);
}

#[test]
fn a_rejected_send_exits_one_with_the_robots_reason() {
    let robot = RobotProc::start(RobotSpec::peer(&unique_id("rt-reject")));
    let _session = robot.observe();
    let sent = OperatorProc::new(robot.spec.net, robot.id())
        .args(&["send", "frequency", "5", "--no-local-check"])
        .run(Duration::from_secs(20));
    assert_eq!(sent.status.code(), Some(1), "{sent:?}");
    assert!(
        sent.stderr
            .contains("cmd/frequency: 5.0 Hz is out of range; allowed 0.0 to 3.0 Hz"),
        "{sent:?}"
    );
}
