//! The operator-loss watchdog, with a real operator process: killed (`kill -9`: its TCP
//! connection closes, so its token vanishes at once) or frozen (`SIGSTOP`: the heartbeats stop,
//! the token stays until the zenoh lease expires). The robot stops stepping and stands within
//! the watchdog time, sits after `sit_after_s`, relaxes, and then accepts a new operator.

use std::time::Instant;

use stoch_protocol::{Message, RobotMode, TelemetryKind, Watchdog};
use stoch_tests::net::{endpoint, listening_session};
use stoch_tests::wait::{Feed, TokenWatch};
use stoch_tests::{free_port, unique_id, OperatorProc, Proc, RobotProc, RobotSpec, TIMEOUT};

use super::common::{fast_safety, secs, walking_for, SIT_AFTER_S, STAND_AFTER_S, STOP_TIMEOUT_S};

/// Slack on every bound: these are correctness tests, not benchmarks.
const SLACK_S: f64 = 1.0;

struct Scene {
    robot: RobotProc,
    _session: zenoh::Session,
    status: Feed,
    cpg: Feed,
    holder: Proc,
    /// The holder's token, as a session it connects to directly sees it.
    token: TokenWatch,
    _listener: zenoh::Session,
}

/// A robot walking for a `hold --walk` process, which also connects to a session of the test.
fn walking_robot(prefix: &str) -> Scene {
    let spec = RobotSpec::peer(&unique_id(prefix)).with_config(&fast_safety());
    let robot = RobotProc::start(spec);
    let session = robot.observe();
    let status = Feed::status(&session, &robot.keys);
    let cpg = Feed::new(&session, &robot.keys.telemetry(TelemetryKind::Cpg));
    let operator = unique_id("op");
    let port = free_port();
    let listener = listening_session(port);
    let token = TokenWatch::new(&listener, &robot.keys.operator(&operator).expect("id"));
    let holder = OperatorProc::new(robot.spec.net, robot.id())
        .operator(&operator)
        .connect_also(&endpoint(port))
        .spawn_hold(true);
    token.until(TIMEOUT, true);
    status.status_until(TIMEOUT, "walking for the holder", walking_for(&operator));
    Scene {
        robot,
        _session: session,
        status,
        cpg,
        holder,
        token,
        _listener: listener,
    }
}

/// When each stage of the staged stop was seen.
struct Stages {
    stand_s: f64,
    sit_s: f64,
}

/// From the loss at `lost_at`: the stand stage (no more stepping, then standing), the sit
/// stage after `sit_after_s`, then relax; asserts the generous bounds of each.
fn staged_stop(scene: &Scene, lost_at: Instant) -> Stages {
    let (stand_at, _) = scene.status.status_until(TIMEOUT, "the stand stage", |s| {
        s.watchdog == Watchdog::OperatorLostStand
    });
    let stand_s = secs(lost_at, stand_at);
    assert!(
        stand_s <= STAND_AFTER_S + SLACK_S,
        "stand stage {stand_s:.2} s after the loss"
    );
    let _ = scene.cpg.drain();
    let (_, omega_d) = scene
        .cpg
        .until(TIMEOUT, "a cpg frame", |r| match &r.message {
            Message::Cpg(c) => Some(c.omega_desired_rad_s),
            _ => None,
        });
    assert_eq!(
        omega_d, 0.0,
        "it stops stepping: the desired frequency is zero"
    );
    let (stood_at, _) = scene
        .status
        .status_until(TIMEOUT, "mode stand", |s| s.mode == RobotMode::Stand);
    let stood_s = secs(lost_at, stood_at);
    let most = STAND_AFTER_S + STOP_TIMEOUT_S + SLACK_S;
    assert!(
        stood_s <= most,
        "stood {stood_s:.2} s after the loss; at most {most} s"
    );
    let (sit_at, sitting) = scene.status.status_until(TIMEOUT, "the sit stage", |s| {
        s.watchdog == Watchdog::OperatorLostSit
    });
    let sit_s = secs(lost_at, sit_at);
    assert!(
        (SIT_AFTER_S - 0.3..=SIT_AFTER_S + SLACK_S).contains(&sit_s),
        "sit stage {sit_s:.2} s after the loss; expected about {SIT_AFTER_S} s"
    );
    // It sits (often in the same tick as the stage changes), then relaxes.
    let mut modes = vec![sitting.mode];
    scene.status.status_until(TIMEOUT, "sit, then relax", |s| {
        modes.push(s.mode);
        s.mode == RobotMode::Relax
    });
    modes.dedup();
    assert!(
        modes.ends_with(&[RobotMode::Sit, RobotMode::Relax]),
        "{modes:?}"
    );
    Stages { stand_s, sit_s }
}

/// A new `hold --walk` process is accepted: watchdog ok, walking, for the new operator.
fn new_operator_accepted(scene: &Scene) -> Proc {
    let operator = unique_id("op-new");
    let holder = OperatorProc::hold(scene.robot.spec.net, scene.robot.id(), &operator, true);
    scene.status.status_until(
        TIMEOUT,
        "walking for the new operator",
        walking_for(&operator),
    );
    holder
}

#[test]
fn operator_killed_robot_stands_then_sits_then_takes_a_new_operator() {
    let mut scene = walking_robot("loss-kill");
    let lost_at = Instant::now();
    scene.holder.kill9();
    let gone_s = secs(lost_at, scene.token.until(TIMEOUT, false));
    let stages = staged_stop(&scene, lost_at);
    eprintln!(
        "kill -9: token gone {gone_s:.2} s, stand stage {:.2} s, sit stage {:.2} s",
        stages.stand_s, stages.sit_s
    );
    // Its TCP connection closed: the token went at once, well before a heartbeat timeout.
    assert!(
        gone_s < STAND_AFTER_S,
        "the token went {gone_s:.2} s after the kill"
    );
    let _new = new_operator_accepted(&scene);
    assert!(scene.robot.proc.running());
}

#[test]
fn operator_frozen_robot_stands_on_missing_heartbeats_then_sits() {
    let scene = walking_robot("loss-stop");
    let lost_at = Instant::now();
    scene.holder.freeze();
    let stages = staged_stop(&scene, lost_at);
    eprintln!(
        "SIGSTOP: stand stage {:.2} s, sit stage {:.2} s",
        stages.stand_s, stages.sit_s
    );
    // Heartbeats came at 10 Hz: the loss shows 0.5 s after the last one, not at once; and the
    // frozen process's token stayed all along (its zenoh lease is 10 s).
    assert!(
        stages.stand_s >= STAND_AFTER_S - 0.15,
        "{:.2} s",
        stages.stand_s
    );
    let change = scene.token.next(std::time::Instant::now());
    assert!(
        change.is_none(),
        "the frozen operator's token changed: {change:?}"
    );
    let _new = new_operator_accepted(&scene);
}
