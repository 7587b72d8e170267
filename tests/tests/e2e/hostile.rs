//! Hostile input at the robot at a high rate, from a session on 127.0.0.1: random bytes on
//! every `cmd/` key under random encodings, truncated postcard, oversized payloads, wrong
//! schemas, NaN and out-of-range values in JSON. The robot keeps its loop rate, counts and
//! reports every rejection (events limited to ~20 a second, plus summaries), accepts none of
//! it, keeps its setpoints, stays alive, and still obeys a good command afterwards.

mod flood;
mod inputs;
pub(crate) mod probe;

use std::time::{Duration, Instant};

use flood::{flood, Flood};
use probe::StallProbe;
use stoch_protocol::{
    Command, CommandKind, EventKind, Gait, LoopHealth, Message, Mode, RobotMode, Status,
    TelemetryKind,
};
use stoch_tests::wait::{put, send, Feed};
use stoch_tests::{unique_id, RobotProc, RobotSpec, TIMEOUT};

/// The setpoints the flood must not change (none is a default).
const SETPOINTS: [Command; 6] = [
    Command::Gait(Gait::Bound),
    Command::Frequency(1.75),
    Command::Amplitude(0.6),
    Command::Turn(-0.3),
    Command::Height(0.21),
    Command::Mode(Mode::Stand),
];

fn in_force(s: &Status) -> bool {
    s.gait == Gait::Bound
        && s.frequency_hz == 1.75
        && s.amplitude == 0.6
        && s.turn == -0.3
        && s.height_m == 0.21
        && s.mode == RobotMode::Stand
}

/// The first loop-health report received after `after` and stamped at least `min_stamp_ns`.
fn health(feed: &Feed, after: Instant, min_stamp_ns: u64) -> LoopHealth {
    let pick = |r: &stoch_tests::wait::Received| match &r.message {
        Message::Loop(h) if r.at > after && h.stamp_ns >= min_stamp_ns => Some(*h),
        _ => None,
    };
    feed.until(TIMEOUT, "loop health", pick).1
}

/// Missed ticks stay at a few, beyond what the machine's own stalls cost (`probe_missed`,
/// measured beside it, and a margin for stalls that hit one vCPU and not the other); a loop
/// that the flood slowed down would miss far more.
fn assert_loop_rate(h0: &LoopHealth, h1: &LoopHealth, flood: &Flood, probe_missed: u64) {
    let (missed, ticks) = (h1.missed_ticks - h0.missed_ticks, h1.ticks - h0.ticks);
    eprintln!(
        "loop during the flood: {ticks} ticks, {missed} missed; the probe missed {probe_missed}"
    );
    let allowed = 3 + probe_missed + (ticks + missed) / 20;
    assert!(
        missed <= allowed,
        "{missed} ticks missed (at most {allowed}): {h0:?} → {h1:?}"
    );
    let spanned_s = (h1.stamp_ns - h0.stamp_ns) as f64 * 1e-9;
    assert!(spanned_s >= flood.seconds, "the two reports span the flood");
    let expected_ticks = (spanned_s * h1.rate_hz) as u64;
    assert!(
        ticks + missed + 2 >= expected_ticks,
        "{ticks} ticks and {missed} missed account for {spanned_s:.2} s at {} Hz",
        h1.rate_hz
    );
}

/// Every sample was rejected and counted, none accepted, and the setpoints stayed.
fn assert_all_rejected(before: &Status, after: &Status, flood: &Flood) -> u64 {
    let rejected = after.rejected_commands - before.rejected_commands;
    eprintln!(
        "{rejected} rejected of {} sent (and one more after)",
        flood.sent
    );
    assert_eq!(
        after.accepted_commands, before.accepted_commands,
        "nothing hostile accepted"
    );
    assert!(
        rejected as usize <= flood.sent + 1,
        "more rejected than sent"
    );
    assert!(
        rejected as usize >= flood.sent / 2,
        "most of what was sent arrived"
    );
    assert!(in_force(after), "the setpoints are intact: {after:?}");
    rejected
}

/// Rejection events: at most ~20 a second each with its own event, the rest counted in
/// summaries; together they account for every rejection.
fn assert_events(events: &Feed, rejected: u64, flood: &Flood) {
    let (mut detailed, mut summaries, mut counted) = (0, 0, 0);
    for r in events.drain() {
        let Message::Event(e) = r.message else {
            continue;
        };
        match (e.kind, e.key.as_deref()) {
            (EventKind::Rejected, Some("cmd")) => {
                summaries += 1;
                let n = e
                    .message
                    .split(' ')
                    .next()
                    .and_then(|n| n.parse::<u64>().ok());
                counted += n.unwrap_or_else(|| panic!("a summary starts with a count: {e:?}"));
            }
            (EventKind::Rejected, Some(key)) if key.starts_with("cmd/") => detailed += 1,
            _ => {}
        }
    }
    eprintln!("{detailed} rejection events and {summaries} summaries counting {counted}");
    let windows = (flood.seconds + 3.0).ceil() as u64;
    assert!(
        (1..=20 * windows).contains(&detailed),
        "{detailed} rejection events"
    );
    assert!(
        summaries >= 1,
        "a summary of the rejections without an event"
    );
    assert_eq!(
        detailed + counted,
        rejected,
        "events account for every rejection"
    );
}

#[test]
fn hostile_flood_keeps_the_loop_rate_and_the_setpoints() {
    // As deployed: real-time priority where permitted (CI runs as root).
    let mut robot = RobotProc::start(RobotSpec::peer(&unique_id("hostile")).realtime());
    let (session, keys) = (robot.observe(), robot.keys.clone());
    let status = Feed::status(&session, &keys);
    let events = Feed::new(&session, &keys.events());
    let loop_health = Feed::new(&session, &keys.telemetry(TelemetryKind::Loop));
    for command in &SETPOINTS {
        send(&session, &keys, command);
    }
    let (_, before) = status.status_until(TIMEOUT, "the setpoints in force", in_force);
    let h0 = health(&loop_health, Instant::now(), 0);
    let probe = StallProbe::start(h0.rate_hz);
    let _ = events.drain();
    let flood = flood(&session, &keys);
    eprintln!(
        "sent {} hostile samples in {:.1} s ({} valid random ones skipped)",
        flood.sent, flood.seconds, flood.skipped
    );
    // One more bad command once the last rate window is over flushes the last summary.
    std::thread::sleep(Duration::from_millis(1100));
    let gait = keys.cmd(CommandKind::Gait);
    put(
        &session,
        &gait,
        Some("application/json"),
        b"\"jog\"".to_vec(),
    );
    let settled = Instant::now() + Duration::from_millis(1100);
    let (_, after) = status.status_until(TIMEOUT, "a status after the flood", |s| {
        Instant::now() > settled && s.rejected_commands > before.rejected_commands
    });
    // Received after the flood is not enough: under load a report stamped before the flood's
    // end can arrive after it. Its stamp (the robot's clock) must span the flood too.
    let flood_ns = (flood.seconds * 1e9).ceil() as u64;
    let h1 = health(&loop_health, flood.ended, h0.stamp_ns + flood_ns);
    let probe_missed = probe.missed();
    assert!(robot.proc.running(), "the robot is alive");
    eprintln!("real-time priority: {}", robot.realtime_granted());
    assert_loop_rate(&h0, &h1, &flood, probe_missed);
    let rejected = assert_all_rejected(&before, &after, &flood);
    assert_events(&events, rejected, &flood);
    send(&session, &keys, &Command::Frequency(1.5));
    status.status_until(TIMEOUT, "a good command in force after the flood", |s| {
        s.frequency_hz == 1.5
    });
    assert!(
        robot.stop().success(),
        "SIGTERM: it sits, relaxes and exits 0"
    );
}
