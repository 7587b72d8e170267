//! The robot's Zenoh node in one process: a real robot on the simulated bus and a client
//! session over TCP loopback.

use crate::zenoh_support::*;
use serde_json::Value;
use std::time::{Duration, Instant};
use stoch_protocol::status::{Event, EventKind, Status};
use stoch_protocol::telemetry::{CpgFrame, ImuFrame, JointsFrame};
use stoch_protocol::{Command, Keys, TelemetryKind, WireMessage};
use stoch_robot::runtime::clock::monotonic_now_ns;
use zenoh::Wait;

type Sub = zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>;

struct Fixture {
    robot: Option<stoch_robot::launch::RunningRobot>,
    session: zenoh::Session,
    keys: Keys,
}

impl Fixture {
    fn new(prefix: &str) -> Self {
        let port = free_port();
        let id = unique_id(prefix);
        let robot = start_robot(&robot_config(&id, port));
        let session = client(port);
        let keys = Keys::new(&id).expect("valid id");
        wait_for_robot(&session, &keys);
        Fixture {
            robot: Some(robot),
            session,
            keys,
        }
    }

    fn subscribe(&self, key: String) -> Sub {
        self.session
            .declare_subscriber(key)
            .wait()
            .expect("subscribe")
    }

    fn next<T: WireMessage>(&self, sub: &Sub) -> T {
        let sample = sub
            .recv_timeout(TIMEOUT)
            .expect("subscriber open")
            .expect("a sample before the timeout");
        let encoding = sample.encoding().to_string();
        T::decode(Some(&encoding), &sample.payload().to_bytes()).expect("decodes")
    }

    fn next_json(&self, sub: &Sub) -> Value {
        let sample = sub
            .recv_timeout(TIMEOUT)
            .expect("subscriber open")
            .expect("a sample before the timeout");
        serde_json::from_slice(&sample.payload().to_bytes()).expect("JSON")
    }
}

impl Drop for Fixture {
    fn drop(&mut self) {
        if let Some(robot) = self.robot.take() {
            let _ = robot.stop();
        }
    }
}

#[test]
fn a_setpoint_takes_effect_at_the_first_tick_after_it_arrives() {
    let f = Fixture::new("first-tick");
    let cpg = f.subscribe(f.keys.telemetry(TelemetryKind::Cpg));
    let before: CpgFrame = f.next(&cpg);
    let sent_ns = monotonic_now_ns();
    send(&f.session, &f.keys, &Command::Frequency(1.25));
    let mut previous = before;
    let deadline = Instant::now() + TIMEOUT;
    loop {
        assert!(Instant::now() < deadline, "the command was never applied");
        let frame: CpgFrame = f.next(&cpg);
        if frame.command_seq > before.command_seq {
            let received = frame.command_received_ns;
            assert!(received >= sent_ns, "arrival after the send");
            assert_eq!(frame.tick, previous.tick + 1, "no frame skipped");
            assert!(
                previous.stamp_ns < received,
                "the tick before had woken before the command arrived"
            );
            // Wall-clock bounds on the applying tick's wake-up are left to `bench latency`:
            // this VM stalls threads for tens of milliseconds, which a test must not mistake
            // for a late command. The order of ticks and arrival above is exact.
            break;
        }
        previous = frame;
    }
    let status_sub = f.subscribe(f.keys.status());
    let status: Status = f.next(&status_sub);
    assert_eq!(status.frequency_hz, 1.25);
}

#[test]
fn a_rejected_command_is_an_event_and_the_setpoint_stays() {
    let f = Fixture::new("reject");
    let events = f.subscribe(f.keys.events());
    let status_sub = f.subscribe(f.keys.status());
    send(&f.session, &f.keys, &Command::Frequency(1.5));
    let deadline = Instant::now() + TIMEOUT;
    while f.next::<Status>(&status_sub).frequency_hz != 1.5 {
        assert!(Instant::now() < deadline);
    }
    send(&f.session, &f.keys, &Command::Frequency(5.0));
    send_raw(
        &f.session,
        &f.keys.cmd(stoch_protocol::CommandKind::Amplitude),
        Some("application/json"),
        b"NaN".to_vec(),
    );
    send_raw(
        &f.session,
        &f.keys.cmd(stoch_protocol::CommandKind::Gait),
        None,
        b"\"canter\"".to_vec(),
    );
    let mut rejected: Vec<Event> = Vec::new();
    while rejected.len() < 3 {
        let event: Event = f.next(&events);
        if event.kind == EventKind::Rejected {
            rejected.push(event);
        }
    }
    assert_eq!(rejected[0].key.as_deref(), Some("cmd/frequency"));
    assert!(
        rejected[0].message.contains("5") && rejected[0].message.contains("3.0"),
        "{}",
        rejected[0].message
    );
    assert_eq!(rejected[1].key.as_deref(), Some("cmd/amplitude"));
    assert!(
        rejected[2].message.contains("canter"),
        "{}",
        rejected[2].message
    );
    let status: Status = f.next(&status_sub);
    assert_eq!(
        status.frequency_hz, 1.5,
        "the setpoint in force is unchanged"
    );
    assert!(status.rejected_commands >= 3);
}

#[test]
fn telemetry_ticks_arrive_consecutive_and_complete() {
    let f = Fixture::new("ticks");
    let joints = f.subscribe(f.keys.telemetry(TelemetryKind::Joints));
    let cpg = f.subscribe(f.keys.telemetry(TelemetryKind::Cpg));
    let imu = f.subscribe(f.keys.telemetry(TelemetryKind::Imu));
    let ticks = |sub: &Sub, f: &Fixture, kind: TelemetryKind| -> Vec<u64> {
        (0..60)
            .map(|_| match kind {
                TelemetryKind::Joints => f.next::<JointsFrame>(sub).tick,
                TelemetryKind::Cpg => f.next::<CpgFrame>(sub).tick,
                _ => f.next::<ImuFrame>(sub).tick,
            })
            .collect()
    };
    let (j, c, i) = (
        ticks(&joints, &f, TelemetryKind::Joints),
        ticks(&cpg, &f, TelemetryKind::Cpg),
        ticks(&imu, &f, TelemetryKind::Imu),
    );
    for series in [&j, &c, &i] {
        for pair in series.windows(2) {
            assert_eq!(
                pair[1],
                pair[0] + 1,
                "a telemetry frame was lost: {series:?}"
            );
        }
    }
    let common = j.iter().filter(|t| c.contains(t) && i.contains(t)).count();
    assert!(common >= 50, "every tick carries joints, cpg and imu");
}

fn array_of(value: &Value, key: &str, len: usize) -> Vec<Value> {
    let array = value[key]
        .as_array()
        .unwrap_or_else(|| panic!("`{key}` is an array in {value}"));
    assert_eq!(array.len(), len, "`{key}` has {len} entries");
    array.clone()
}

#[test]
fn the_json_mirror_carries_the_documented_shapes() {
    let f = Fixture::new("json");
    let joints = f.next_json(&f.subscribe(f.keys.json_telemetry(TelemetryKind::Joints)));
    assert!(joints["tick"].is_u64() && joints["stamp_ns"].is_u64());
    for joint in array_of(&joints, "joints", 8) {
        for field in ["target_rad", "commanded_rad", "measured_rad", "pulse_us"] {
            assert!(joint[field].is_f64(), "joints[].{field} in {joint}");
        }
    }
    let cpg = f.next_json(&f.subscribe(f.keys.json_telemetry(TelemetryKind::Cpg)));
    assert!(cpg["omega_rad_s"].is_f64() && cpg["tick"].is_u64());
    for field in [
        "phase_rad",
        "offset_rad",
        "turn_alpha",
        "foot_x_m",
        "foot_y_m",
    ] {
        assert!(array_of(&cpg, field, 4).iter().all(Value::is_f64));
    }
    let imu = f.next_json(&f.subscribe(f.keys.json_telemetry(TelemetryKind::Imu)));
    assert!(imu["roll_rad"].is_f64() && imu["stamp_ns"].is_u64());
    let status = f.next_json(&f.subscribe(f.keys.json("status")));
    assert_eq!(status["mode"], "relax");
    assert_eq!(status["gait"], "trot");
    for field in ["frequency_hz", "amplitude", "turn", "height_m"] {
        assert!(status[field].is_number(), "status.{field}");
    }
    assert!(
        status["faults"].is_array() && status["watchdog"].is_string() && status["tick"].is_u64()
    );
    let events_sub = f.subscribe(f.keys.json("events"));
    send_raw(
        &f.session,
        &f.keys.cmd(stoch_protocol::CommandKind::Height),
        Some("text/plain"),
        b"0.5".to_vec(),
    );
    let event = f.next_json(&events_sub);
    assert_eq!(event["kind"], "rejected");
    assert_eq!(event["key"], "cmd/height");
    assert!(
        event["message"].as_str().is_some_and(|m| m.contains("0.5")),
        "{event}"
    );
    // The info queryable answers in JSON under json/.
    let replies = f
        .session
        .get(f.keys.json("info"))
        .timeout(Duration::from_secs(5))
        .wait()
        .expect("get");
    let reply = replies
        .recv_timeout(TIMEOUT)
        .expect("open")
        .expect("a reply");
    let info: Value =
        serde_json::from_slice(&reply.result().expect("ok reply").payload().to_bytes())
            .expect("JSON");
    assert_eq!(info["robot_id"], f.keys.robot_id());
    assert_eq!(info["protocol_version"], 1);
    assert!(info["config_toml"]
        .as_str()
        .is_some_and(|t| t.contains("[control.gains]")));
}

#[test]
fn a_json_command_from_any_client_is_applied() {
    let f = Fixture::new("json-cmd");
    let status_sub = f.subscribe(f.keys.json("status"));
    send_raw(
        &f.session,
        &f.keys.cmd(stoch_protocol::CommandKind::Gait),
        Some("application/json"),
        b"\"walk\"".to_vec(),
    );
    send_raw(
        &f.session,
        &f.keys.cmd(stoch_protocol::CommandKind::Frequency),
        None,
        b"1".to_vec(),
    );
    let deadline = Instant::now() + TIMEOUT;
    loop {
        assert!(
            Instant::now() < deadline,
            "the JSON commands were not applied"
        );
        let status = f.next_json(&status_sub);
        if status["gait"] == "walk" && status["frequency_hz"] == 1.0 {
            break;
        }
    }
}

#[test]
fn a_flood_of_bad_commands_is_summarised_not_echoed() {
    let f = Fixture::new("flood");
    let events = f.subscribe(f.keys.events());
    let status_sub = f.subscribe(f.keys.status());
    let key = f.keys.cmd(stoch_protocol::CommandKind::Turn);
    for _ in 0..300 {
        send_raw(&f.session, &key, Some("application/json"), b"7".to_vec());
    }
    let deadline = Instant::now() + TIMEOUT;
    loop {
        assert!(
            Instant::now() < deadline,
            "the rejections were not all counted"
        );
        if f.next::<Status>(&status_sub).rejected_commands >= 300 {
            break;
        }
    }
    std::thread::sleep(Duration::from_millis(1100));
    send_raw(&f.session, &key, Some("application/json"), b"8".to_vec());
    // Each rejection has its own event or is counted in a summary; on a slow machine the
    // flood may span more than one one-second window, so only the totals are exact.
    let (mut individual, mut summarised, mut summaries) = (0u64, 0u64, 0);
    while let Ok(Some(sample)) = events.recv_timeout(Duration::from_millis(500)) {
        let event = Event::decode(
            Some(&sample.encoding().to_string()),
            &sample.payload().to_bytes(),
        )
        .expect("event");
        if event.kind != EventKind::Rejected {
            continue;
        }
        match event.message.split_once(" more commands were rejected") {
            Some((count, _)) => {
                summarised += count.parse::<u64>().expect("a count");
                summaries += 1;
            }
            None => individual += 1,
        }
    }
    assert!(summaries >= 1, "a summary of the suppressed rejections");
    assert_eq!(
        individual + summarised,
        301,
        "every rejection accounted for"
    );
    assert!(
        individual <= 100,
        "{individual} rejection events for 301 bad commands"
    );
}

/// The robot subscribes to each command key and to `cmd/**` for the rest: every sample must be
/// handled exactly once, whichever subscriptions it matches.
#[test]
fn each_command_is_handled_once_and_other_cmd_keys_are_rejected_once() {
    let f = Fixture::new("once");
    let status_sub = f.subscribe(f.keys.status());
    let before: Status = f.next(&status_sub);
    let frequency_key = f.keys.cmd(stoch_protocol::CommandKind::Frequency);
    send(&f.session, &f.keys, &Command::Frequency(1.5));
    for key in [
        format!("stoch/{}/cmd/bogus", f.keys.robot_id()),
        format!("{frequency_key}/extra"),
        format!("stoch/{}/cmd/*", f.keys.robot_id()),
    ] {
        send_raw(&f.session, &key, Some("application/json"), b"1.2".to_vec());
    }
    // Samples from one session are handled in order, so once the last command is counted
    // every sample before it has been handled.
    send(&f.session, &f.keys, &Command::Frequency(1.25));
    let deadline = Instant::now() + TIMEOUT;
    let status = loop {
        assert!(
            Instant::now() < deadline,
            "the last command was never counted"
        );
        let status: Status = f.next(&status_sub);
        if status.accepted_commands >= before.accepted_commands + 2 {
            break status;
        }
    };
    assert_eq!(status.accepted_commands, before.accepted_commands + 2);
    assert_eq!(status.rejected_commands, before.rejected_commands + 3);
    assert_eq!(status.frequency_hz, 1.25);
}
