//! Heartbeats: when they are due (the clock, on simulated time), and what reaches the wire-level
//! fake robot through a publisher lane (counted, not timed).

use std::time::Duration;

use stoch_operator::tui::outbox::{HeartbeatClock, Lane, Outbox};
use stoch_protocol::{Command, Heartbeat};

use super::common::{operator_session, spawn_lanes, unique_robot};
use super::fake_robot::FakeRobot;

/// Polls the clock every `poll` for `span` of simulated time, handing a heartbeat over when
/// due and `idle(now)`; returns the times they were handed over.
fn run_clock(
    hz: f64,
    poll: Duration,
    span: Duration,
    idle: impl Fn(Duration) -> bool,
) -> Vec<Duration> {
    let mut clock = HeartbeatClock::new(hz);
    let mut sent = Vec::new();
    let mut now = Duration::ZERO;
    while now < span {
        if clock.due(now) && idle(now) {
            assert_eq!(clock.sent(now), sent.len() as u64, "seq counts up from 0");
            sent.push(now);
        }
        now += poll;
    }
    sent
}

#[test]
fn the_clock_beats_at_the_configured_rate_however_often_the_loop_turns() {
    let second = Duration::from_secs(1);
    for poll_ms in [1, 7, 40, 50] {
        let poll = Duration::from_millis(poll_ms);
        let at_20 = run_clock(20.0, poll, second, |_| true);
        let at_10 = run_clock(10.0, poll, second, |_| true);
        // A loop turning slower than the heartbeat period sends one per turn, never two.
        let turns = second.as_millis().div_ceil(u128::from(poll_ms)) as usize;
        assert_eq!(
            at_20.len(),
            20.min(turns),
            "20 Hz polled every {poll_ms} ms"
        );
        assert_eq!(
            at_10.len(),
            10.min(turns),
            "10 Hz polled every {poll_ms} ms"
        );
    }
}

#[test]
fn after_a_stall_the_clock_resumes_without_a_burst() {
    let stalled =
        |now: Duration| !(Duration::from_millis(200)..Duration::from_millis(700)).contains(&now);
    let sent = run_clock(
        20.0,
        Duration::from_millis(1),
        Duration::from_secs(1),
        stalled,
    );
    // 0..200 ms: 4 beats; none while stalled; at 700 ms one at once, then every 50 ms.
    let ms: Vec<u128> = sent.iter().map(Duration::as_millis).collect();
    assert_eq!(ms, vec![0, 50, 100, 150, 700, 750, 800, 850, 900, 950]);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn heartbeats_through_the_lane_reach_the_robot_in_order() {
    let robot = FakeRobot::start(&unique_robot("hb")).await;
    let session = operator_session(&[&robot.endpoint])
        .open()
        .await
        .expect("session");
    let found = stoch_operator::link::find_robot(
        &session,
        Some(&robot.id),
        Duration::from_secs(5),
        Duration::ZERO,
    )
    .await
    .expect("robot present");
    let (lanes, mut reports) = spawn_lanes(&session, "hb-test");
    let mut outbox = Outbox::default();
    let mut clock = HeartbeatClock::new(20.0);
    let (count, far) = (20u64, Duration::from_secs(3600));
    for _ in 0..count {
        // Each is offered once the previous one is out, as the event loop does.
        assert!(outbox.heartbeat_idle());
        let heartbeat = Heartbeat {
            operator: "hb-test".into(),
            seq: clock.seq,
        };
        assert!(outbox.offer_heartbeat(&found, heartbeat, far));
        assert!(!outbox.heartbeat_idle(), "one at a time");
        clock.sent(Duration::ZERO);
        lanes.pump(&mut outbox, Duration::ZERO);
        let done = tokio::time::timeout(Duration::from_secs(10), reports.recv())
            .await
            .expect("the lane reports within 10 s")
            .expect("lane open");
        assert_eq!((done.lane, done.error.as_deref()), (Lane::Commands, None));
        outbox.done(done.lane, done.id, done.error, Duration::ZERO);
    }
    let beats = |robot: &FakeRobot| -> Vec<(String, u64)> {
        let seen = robot.seen.lock().expect("seen");
        seen.commands
            .iter()
            .filter_map(|c| match c {
                Command::Heartbeat(h) => Some((h.operator.clone(), h.seq)),
                _ => None,
            })
            .collect()
    };
    let deadline = tokio::time::Instant::now() + Duration::from_secs(10);
    while (beats(&robot).len() as u64) < count && tokio::time::Instant::now() < deadline {
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let beats = beats(&robot);
    assert!(beats.iter().all(|(op, _)| op == "hb-test"));
    let seqs: Vec<u64> = beats.iter().map(|(_, s)| *s).collect();
    assert_eq!(seqs, (0..count).collect::<Vec<_>>());
    drop(lanes);
    let _ = session.close().await;
    robot.stop().await;
}
