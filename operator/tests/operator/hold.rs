//! `hold` against the real robot (loop, drivers on the simulated bus, Zenoh node) started
//! in-process: while `hold --walk` runs the robot walks with its watchdog ok; when it stops, the
//! token goes and the robot stands.

use std::time::Duration;

use stoch_hardware::HardwareKind;
use stoch_operator::demo::DemoOptions;
use stoch_operator::hold::{hold, HoldOptions};
use stoch_operator::link::{subscribe_keys, FindError, RobotSubscriptions};
use stoch_protocol::{Keys, Message, RobotMode, Status, Watchdog};
use stoch_robot::launch::{self, RunningRobot};
use tokio::sync::{mpsc, oneshot};
use tokio::time::Instant;

use super::common::{free_endpoint, operator_session, unique_robot};

fn start(prefix: &str) -> (RunningRobot, String, String) {
    let id = unique_robot(prefix);
    let demo = DemoOptions::new(super::common::free_port(), id.clone());
    let config = demo.robot_config().expect("config");
    let hardware = launch::open_configured_hardware(&config, HardwareKind::Sim).expect("sim");
    let robot = launch::launch(&config, HardwareKind::Sim, hardware).expect("robot");
    (robot, id, demo.endpoint())
}

fn options(endpoint: &str, robot: &str, walk: bool) -> HoldOptions {
    HoldOptions {
        session: operator_session(&[endpoint]),
        robot: Some(robot.to_string()),
        operator: "hold-test".into(),
        heartbeat_hz: 10.0,
        walk,
        timeout: Duration::from_secs(5),
        duration: None,
    }
}

type Statuses = (
    zenoh::Session,
    RobotSubscriptions,
    mpsc::UnboundedReceiver<Status>,
);

/// Statuses of `robot`, seen from a session of their own.
async fn statuses(endpoint: &str, robot: &str) -> Statuses {
    let session = operator_session(&[endpoint]).open().await.expect("session");
    let keys = Keys::new(robot).expect("id");
    let (tx, rx) = mpsc::unbounded_channel();
    let subs = subscribe_keys(
        &session,
        vec![keys.status()],
        move |m| {
            if let Message::Status(s) = m.message {
                let _ = tx.send(s);
            }
        },
        |e| panic!("{e}"),
    )
    .await
    .expect("subscribe");
    (session, subs, rx)
}

/// The first status that satisfies `done` within `secs`.
async fn until(
    rx: &mut mpsc::UnboundedReceiver<Status>,
    secs: f64,
    done: impl Fn(&Status) -> bool,
) -> Status {
    let deadline = Instant::now() + Duration::from_secs_f64(secs);
    let mut last = None;
    while let Ok(Some(s)) = tokio::time::timeout_at(deadline, rx.recv()).await {
        if done(&s) {
            return s;
        }
        last = Some(s);
    }
    panic!("no such status within {secs} s; last {last:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn while_hold_walk_runs_the_robot_walks_with_watchdog_ok() {
    let (robot, id, ep) = start("hold-walk");
    let (session, _subs, mut rx) = statuses(&ep, &id).await;
    let (stop_tx, stop_rx) = oneshot::channel::<()>();
    let opts = options(&ep, &id, true);
    let task = tokio::spawn(async move {
        let mut out = Vec::new();
        let result = hold(&opts, &mut out, async {
            let _ = stop_rx.await;
        })
        .await;
        (result, String::from_utf8_lossy(&out).into_owned())
    });
    let walking = |s: &Status| {
        s.mode == RobotMode::Walk
            && s.watchdog == Watchdog::Ok
            && s.active_operator.as_deref() == Some("hold-test")
    };
    until(&mut rx, 10.0, walking).await;
    // Well past the 0.5 s watchdog: every status still shows it walking for this operator.
    let held_until = Instant::now() + Duration::from_millis(2500);
    while let Ok(Some(s)) = tokio::time::timeout_at(held_until, rx.recv()).await {
        assert!(walking(&s), "while hold runs: {s:?}");
    }
    stop_tx.send(()).expect("hold still running");
    let (result, out) = task.await.expect("join");
    result.expect("hold ends cleanly");
    assert!(
        out.starts_with(&format!(
            "holding robot {id} as operator hold-test (10 Hz heartbeat, walking)"
        )),
        "{out}"
    );
    assert_eq!(out.lines().count(), 1, "one line: {out}");
    // Its token is gone: the robot stops stepping and stands.
    until(&mut rx, 2.0, |s| s.watchdog == Watchdog::OperatorLostStand).await;
    until(&mut rx, 5.0, |s| s.mode == RobotMode::Stand).await;
    let _ = session.close().await;
    tokio::task::spawn_blocking(move || robot.stop())
        .await
        .expect("join")
        .expect("stops");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn hold_without_walk_keeps_the_mode_and_ends_after_its_seconds() {
    let (robot, id, ep) = start("hold-still");
    let (session, _subs, mut rx) = statuses(&ep, &id).await;
    let mut opts = options(&ep, &id, false);
    opts.duration = Some(Duration::from_millis(1500));
    let mut out = Vec::new();
    let started = Instant::now();
    hold(&opts, &mut out, std::future::pending())
        .await
        .expect("holds");
    assert!(started.elapsed() >= Duration::from_millis(1500));
    let s = until(&mut rx, 2.0, |s| s.watchdog == Watchdog::Ok).await;
    assert_eq!(s.active_operator.as_deref(), Some("hold-test"));
    assert_eq!(
        s.mode,
        RobotMode::Relax,
        "hold alone does not move the robot"
    );
    assert!(String::from_utf8_lossy(&out).contains("(10 Hz heartbeat)"));
    let _ = session.close().await;
    tokio::task::spawn_blocking(move || robot.stop())
        .await
        .expect("join")
        .expect("stops");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn hold_without_a_robot_fails_as_not_found_and_checks_its_rate() {
    let mut opts = options(&free_endpoint(), "nobody", false);
    opts.timeout = Duration::from_millis(500);
    let err = hold(&opts, &mut Vec::new(), std::future::pending())
        .await
        .expect_err("no robot");
    assert!(
        matches!(
            err.downcast_ref::<FindError>(),
            Some(FindError::NotFound { .. })
        ),
        "{err:#}"
    );
    opts.heartbeat_hz = 50.0;
    let err = hold(&opts, &mut Vec::new(), std::future::pending())
        .await
        .expect_err("bad rate");
    assert_eq!(
        err.to_string(),
        "--heartbeat-hz: 50 is out of range; allowed 10 to 20 Hz"
    );
}
