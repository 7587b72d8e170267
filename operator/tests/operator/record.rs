//! `record` from the wire-level fake robot, read back with the `mcap` crate.

use std::collections::BTreeMap;
use std::time::Duration;

use stoch_operator::record::{record, RecordOptions};
use stoch_operator::schemas::json_schema;
use stoch_operator::watch::{message_json, topic_schema, TOPICS};
use stoch_protocol::{
    CpgFrame, Event, EventKind, ImuFrame, JointsFrame, LimitsFrame, LoopHealth, Message, Status,
};

use super::common::{operator_session, unique_robot};
use super::fake_robot::FakeRobot;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn records_an_mcap_with_one_json_channel_per_topic() {
    let robot = FakeRobot::start(&unique_robot("rec")).await;
    let out = std::env::temp_dir().join(format!("{}.mcap", robot.id));
    let options = RecordOptions {
        session: operator_session(&[&robot.endpoint]),
        robot: None,
        out: out.clone(),
        duration: Some(Duration::from_secs(2)),
        timeout: Duration::from_secs(3),
        progress: false,
    };
    let summary = record(&options).await.expect("record");
    let id = robot.id.clone();
    robot.stop().await;
    let bytes = std::fs::read(&out).expect("read mcap");
    std::fs::remove_file(&out).ok();

    // Channels: one per topic, JSON with a jsonschema schema.
    let file = mcap::Summary::read(&bytes)
        .expect("summary")
        .expect("has a summary");
    let mut topics: Vec<String> = file.channels.values().map(|c| c.topic.clone()).collect();
    topics.sort();
    let mut expected: Vec<String> = TOPICS.iter().map(|t| format!("stoch/{id}/{t}")).collect();
    expected.sort();
    assert_eq!(topics, expected);
    for channel in file.channels.values() {
        assert_eq!(channel.message_encoding, "json");
        let schema = channel.schema.as_ref().expect("schema");
        assert_eq!(schema.encoding, "jsonschema");
        let parsed: serde_json::Value = serde_json::from_slice(&schema.data).expect("schema JSON");
        assert_eq!(parsed["type"], "object");
    }

    // Messages: counts per channel match what the recorder says it wrote.
    let mut counts: BTreeMap<String, u64> = BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes).expect("stream") {
        let message = message.expect("message");
        let topic = message.channel.topic.clone();
        let json: serde_json::Value = serde_json::from_slice(&message.data).expect("JSON message");
        assert!(json["tick"].is_u64());
        stoch_protocol::decode(&topic, Some("application/json"), &message.data).expect("decodes");
        assert!(
            message.log_time > 1_600_000_000_000_000_000,
            "wall-clock log time"
        );
        *counts.entry(topic).or_default() += 1;
    }
    let stats = file.stats.expect("statistics");
    assert_eq!(stats.message_count, summary.total());
    for (suffix, n) in &summary.counts {
        let key = format!("stoch/{id}/{suffix}");
        assert_eq!(counts.get(&key).copied().unwrap_or(0), *n, "{key}");
    }
    // About 2 s of 20 Hz telemetry, 2 Hz loop health, 1 Hz limits and status.
    let c = |s: &str| summary.counts.get(s).copied().unwrap_or(0);
    assert!(
        (20..=50).contains(&c("telemetry/joints")),
        "{:?}",
        summary.counts
    );
    assert_eq!(c("telemetry/joints"), c("telemetry/cpg"));
    assert!(
        c("telemetry/loop") >= 2 && c("telemetry/limits") >= 1 && c("status") >= 1,
        "{:?}",
        summary.counts
    );
    assert_eq!(c("events"), 0);
}

#[test]
fn schemas_name_exactly_the_protocols_json_fields() {
    let samples = [
        Message::Joints(JointsFrame::default()),
        Message::Cpg(CpgFrame::default()),
        Message::Imu(ImuFrame::default()),
        Message::Limits(LimitsFrame::default()),
        Message::Loop(LoopHealth::default()),
        Message::Status(Status::default()),
        Message::Event(Event::new(0, 0, EventKind::Notice, "hi")),
    ];
    for sample in samples {
        let schema = sample.schema();
        assert!(topic_schema(schema.suffix()).is_some());
        let body = json_schema(schema).expect("schema");
        let mut declared: Vec<&String> = body["properties"]
            .as_object()
            .expect("properties")
            .keys()
            .collect();
        declared.sort();
        let json = message_json(&sample);
        let mut actual: Vec<&String> = json.as_object().expect("object").keys().collect();
        actual.sort();
        assert_eq!(declared, actual, "{schema}");
    }
}
