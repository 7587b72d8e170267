//! The dashboard's heartbeat loop against the wire-level fake robot.

use std::time::Duration;

use stoch_operator::tui::shell::heartbeat_loop;
use stoch_protocol::Command;
use tokio::sync::watch;

use super::common::{operator_session, unique_robot};
use super::fake_robot::FakeRobot;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn heartbeats_at_the_configured_rate_with_increasing_seq() {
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
    let (tx, rx) = watch::channel(None);
    let task = tokio::spawn(heartbeat_loop(
        session.clone(),
        "hb-test".into(),
        20.0,
        rx,
        |e| panic!("{e}"),
    ));
    tokio::time::sleep(Duration::from_millis(300)).await;
    assert!(robot.commands().is_empty() && robot.seen.lock().expect("seen").commands.is_empty());
    tx.send_replace(Some(found));
    tokio::time::sleep(Duration::from_millis(1000)).await;
    task.abort();
    tokio::time::sleep(Duration::from_millis(100)).await;
    let beats: Vec<(String, u64)> = robot
        .seen
        .lock()
        .expect("seen")
        .commands
        .iter()
        .filter_map(|c| match c {
            Command::Heartbeat(h) => Some((h.operator.clone(), h.seq)),
            _ => None,
        })
        .collect();
    assert!(
        (15..=25).contains(&beats.len()),
        "{} heartbeats in 1 s at 20 Hz",
        beats.len()
    );
    assert!(beats.iter().all(|(op, _)| op == "hb-test"));
    let seqs: Vec<u64> = beats.iter().map(|(_, s)| *s).collect();
    assert_eq!(seqs, (0..seqs.len() as u64).collect::<Vec<_>>());
    let _ = session.close().await;
    robot.stop().await;
}
