//! `watch` against the wire-level fake robot.

use std::time::Duration;

use stoch_operator::watch::{resolve_topics, watch, WatchOptions};

use super::common::{operator_session, unique_robot};
use super::fake_robot::FakeRobot;

fn options(endpoint: &str, json: bool, topics: &[&str], count: u64) -> WatchOptions {
    WatchOptions {
        session: operator_session(&[endpoint]),
        robot: None,
        json,
        topics: topics.iter().map(|t| t.to_string()).collect(),
        timeout: Duration::from_secs(3),
        count: Some(count),
        duration: Some(Duration::from_secs(10)),
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn json_lines_with_key_topic_and_message() {
    let robot = FakeRobot::start(&unique_robot("watch-json")).await;
    let mut out = Vec::new();
    let n = watch(&options(&robot.endpoint, true, &[], 12), &mut out)
        .await
        .expect("watch");
    assert_eq!(n, 12);
    let text = String::from_utf8(out).expect("utf-8");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 12);
    for line in lines {
        let v: serde_json::Value = serde_json::from_str(line).expect("one JSON object a line");
        let key = v["key"].as_str().expect("key");
        let topic = v["topic"].as_str().expect("topic");
        assert_eq!(key, format!("stoch/{}/{topic}", robot.id));
        assert!(v["message"]["tick"].is_u64(), "{line}");
        // The message is the protocol's JSON shape: it decodes as such.
        let json = serde_json::to_vec(&v["message"]).expect("json");
        stoch_protocol::decode(key, Some("application/json"), &json).expect("protocol JSON");
    }
    robot.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn topic_filter_and_human_lines() {
    let robot = FakeRobot::start(&unique_robot("watch-imu")).await;
    let mut out = Vec::new();
    watch(&options(&robot.endpoint, false, &["imu"], 3), &mut out)
        .await
        .expect("watch");
    let text = String::from_utf8(out).expect("utf-8");
    assert_eq!(text.lines().count(), 3, "{text}");
    for line in text.lines() {
        assert!(
            line.starts_with(&format!("{} telemetry/imu", robot.id)),
            "{line}"
        );
        assert!(line.contains(" roll ") && line.contains(" yaw "), "{line}");
    }
    let mut out = Vec::new();
    watch(&options(&robot.endpoint, false, &["status"], 1), &mut out)
        .await
        .expect("watch");
    let text = String::from_utf8(out).expect("utf-8");
    assert!(
        text.contains("status") && text.contains("mode stand, gait trot, 2.00 Hz"),
        "{text}"
    );
    robot.stop().await;
}

#[test]
fn topic_names() {
    assert_eq!(resolve_topics(&[]).expect("all").len(), 9);
    let t =
        |names: &[&str]| resolve_topics(&names.iter().map(|s| s.to_string()).collect::<Vec<_>>());
    assert_eq!(
        t(&["joints", "telemetry/imu", "events"]).expect("ok"),
        ["telemetry/joints", "telemetry/imu", "events"]
    );
    assert_eq!(t(&["telemetry"]).expect("ok").len(), 7);
    assert_eq!(t(&["odometry"]).expect("ok"), ["telemetry/odometry"]);
    let err = t(&["jionts"]).expect_err("typo");
    assert!(
        err.to_string().contains("unknown topic \"jionts\""),
        "{err}"
    );
}
