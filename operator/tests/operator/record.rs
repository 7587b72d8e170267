//! `record` from the wire-level fake robot, read back with the `mcap` crate.

use std::collections::BTreeMap;
use std::time::Duration;

use stoch_operator::record::{record, RecordOptions};
use stoch_operator::schemas::json_schema;
use stoch_operator::watch::{message_json, topic_schema, TOPICS};
use stoch_protocol::{
    CpgFrame, Event, EventKind, ImuFrame, JointsFrame, LimitsFrame, LoopHealth, Message,
    OdometryFrame, Status,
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
    let mut ticks: BTreeMap<String, Vec<u64>> = BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes).expect("stream") {
        let message = message.expect("message");
        let topic = message.channel.topic.clone();
        let json: serde_json::Value = serde_json::from_slice(&message.data).expect("JSON message");
        let tick = json["tick"].as_u64().expect("every message has a tick");
        stoch_protocol::decode(&topic, Some("application/json"), &message.data).expect("decodes");
        assert!(
            message.log_time > 1_600_000_000_000_000_000,
            "wall-clock log time"
        );
        *counts.entry(topic.clone()).or_default() += 1;
        ticks.entry(topic).or_default().push(tick);
    }
    let stats = file.stats.expect("statistics");
    assert_eq!(stats.message_count, summary.total());
    for (suffix, n) in &summary.counts {
        let key = format!("stoch/{id}/{suffix}");
        assert_eq!(counts.get(&key).copied().unwrap_or(0), *n, "{key}");
    }
    // No rate window on the wall clock: what was recorded is checked against the fake's own
    // tick numbering. Each tick it publishes joints, cpg, imu and odometry in that order, loop health on
    // every 10th tick and limits on every 20th; the recording starts and stops between two
    // puts, so the four per-tick topics differ by at most one frame at each end.
    let of = |topic: &str| {
        ticks
            .get(&format!("stoch/{id}/{topic}"))
            .cloned()
            .unwrap_or_default()
    };
    let joints = of("telemetry/joints");
    assert!(!joints.is_empty(), "{:?}", summary.counts);
    assert!(
        joints.windows(2).all(|w| w[1] > w[0]),
        "in tick order: {joints:?}"
    );
    for topic in ["telemetry/cpg", "telemetry/imu", "telemetry/odometry"] {
        let other = of(topic);
        let missing = joints.iter().filter(|t| !other.contains(t)).count();
        let extra = other.iter().filter(|t| !joints.contains(t)).count();
        assert!(
            missing <= 2 && extra <= 2,
            "{topic}: {other:?} vs joints {joints:?}"
        );
    }
    assert!(of("telemetry/loop").iter().all(|t| t % 10 == 0));
    assert!(of("telemetry/limits").iter().all(|t| t % 20 == 0));
    let inner = |t: &&u64| joints.first() < Some(*t) && Some(*t) < joints.last();
    let tenths = joints.iter().filter(|t| inner(t) && *t % 10 == 0).count();
    let loops = of("telemetry/loop").iter().filter(|t| inner(t)).count();
    assert_eq!(loops, tenths, "a loop frame for every 10th tick recorded");
    assert_eq!(summary.counts.get("events").copied().unwrap_or(0), 0);
}

#[test]
fn schemas_name_exactly_the_protocols_json_fields() {
    let samples = [
        Message::Joints(JointsFrame::default()),
        Message::Cpg(CpgFrame::default()),
        Message::Imu(ImuFrame::default()),
        Message::Limits(LimitsFrame::default()),
        Message::Loop(LoopHealth::default()),
        Message::Odometry(OdometryFrame::default()),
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
