//! Hostile input at the robot at a high rate, from a session on 127.0.0.1: random bytes on
//! every `cmd/` key under random encodings, truncated postcard, oversized payloads, wrong
//! schemas, NaN and out-of-range values in JSON. The robot keeps its loop rate, counts and
//! reports every rejection (events limited to ~20 a second, plus summaries), accepts none of
//! it, keeps its setpoints, and still obeys a good command afterwards.

mod inputs;

use std::time::{Duration, Instant};

use inputs::{crafted, oversized, random, Hostile, Rng};
use stoch_protocol::{Command, EventKind, Gait, LoopHealth, Message, Mode, RobotMode, Status};
use stoch_tests::wait::{put, send, Feed};
use stoch_tests::{unique_id, RobotProc, RobotSpec, TIMEOUT};

/// The flood: at most this many puts, for at most this long, paced to this rate.
const MAX_PUTS: usize = 15_000;
const FLOOD: Duration = Duration::from_secs(3);
const RATE_PER_S: f64 = 5_000.0;

/// What the flood sent.
struct Flood {
    sent: usize,
    skipped: usize,
    ended: Instant,
}

fn flood(session: &zenoh::Session, keys: &stoch_protocol::Keys) -> Flood {
    let crafted = crafted(keys);
    for h in &crafted {
        assert!(
            h.is_rejected(),
            "{} {:?} {:?} must be rejected",
            h.key,
            h.encoding,
            h.payload
        );
    }
    let mut rng = Rng::new(0x5eed_0000 ^ u64::from(std::process::id()));
    let (start, mut sent, mut skipped) = (Instant::now(), 0, 0);
    while sent < MAX_PUTS && start.elapsed() < FLOOD {
        let n = sent + skipped;
        let sample: Hostile = match n % 100 {
            0 => oversized(keys, &mut rng, n / 100),
            k if k % 4 == 1 => random_rejected(keys, &mut rng, &mut skipped),
            _ => {
                let h = &crafted[n % crafted.len()];
                Hostile {
                    key: h.key.clone(),
                    encoding: h.encoding.clone(),
                    payload: h.payload.clone(),
                }
            }
        };
        put(
            session,
            &sample.key,
            sample.encoding.as_deref(),
            sample.payload,
        );
        sent += 1;
        let due = start + Duration::from_secs_f64(sent as f64 / RATE_PER_S);
        if let Some(wait) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
    }
    Flood {
        sent,
        skipped,
        ended: Instant::now(),
    }
}

/// A random sample that the robot must reject (random bytes are sometimes a valid command:
/// those are skipped and counted).
fn random_rejected(keys: &stoch_protocol::Keys, rng: &mut Rng, skipped: &mut usize) -> Hostile {
    loop {
        let h = random(keys, rng);
        if h.is_rejected() {
            return h;
        }
        *skipped += 1;
    }
}

fn health(feed: &Feed, after: Instant) -> LoopHealth {
    feed.until(TIMEOUT, "loop health", |r| match &r.message {
        Message::Loop(h) if r.at > after => Some(*h),
        _ => None,
    })
    .1
}

/// The setpoints the flood must not change (none is a default).
const GAIT: Gait = Gait::Bound;
const SETPOINTS: [Command; 5] = [
    Command::Gait(GAIT),
    Command::Frequency(1.75),
    Command::Amplitude(0.6),
    Command::Turn(-0.3),
    Command::Height(0.21),
];

fn in_force(s: &Status) -> bool {
    s.gait == GAIT
        && s.frequency_hz == 1.75
        && s.amplitude == 0.6
        && s.turn == -0.3
        && s.height_m == 0.21
        && s.mode == RobotMode::Stand
}

/// Rejection events: (detailed, summaries, commands the summaries count).
fn rejections(events: &Feed) -> (u64, u64, u64) {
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
                counted +=
                    n.unwrap_or_else(|| panic!("a summary starts with its count: {}", e.message));
            }
            (EventKind::Rejected, Some(key)) if key.starts_with("cmd/") => detailed += 1,
            _ => {}
        }
    }
    (detailed, summaries, counted)
}

#[test]
fn hostile_flood_keeps_the_loop_rate_and_the_setpoints() {
    // As deployed: real-time priority where permitted (CI runs as root), so that the loop's
    // timing is the robot's and not the machine's load.
    let mut robot = RobotProc::start(RobotSpec::peer(&unique_id("hostile")).realtime());
    let session = robot.observe();
    let keys = robot.keys.clone();
    let (status, events) = (
        Feed::status(&session, &keys),
        Feed::new(&session, &keys.events()),
    );
    let health_feed = Feed::new(
        &session,
        &keys.telemetry(stoch_protocol::TelemetryKind::Loop),
    );
    for command in SETPOINTS.iter().chain([&Command::Mode(Mode::Stand)]) {
        send(&session, &keys, command);
    }
    let (_, before) = status.status_until(TIMEOUT, "the setpoints in force", in_force);
    let h0 = health(&health_feed, Instant::now());
    let _ = events.drain();
    let flood = flood(&session, &keys);
    let secs = flood.sent as f64 / RATE_PER_S;
    eprintln!(
        "sent {} hostile samples in {secs:.1} s ({} valid random ones skipped)",
        flood.sent, flood.skipped
    );
    // A last bad command after the flood's last window, to flush the robot's summary event.
    std::thread::sleep(Duration::from_millis(1100));
    put(
        &session,
        &keys.cmd(stoch_protocol::CommandKind::Gait),
        Some("application/json"),
        b"\"jog\"".to_vec(),
    );
    let settled = Instant::now() + Duration::from_millis(1100);
    let (_, after) = status.status_until(TIMEOUT, "a status after the flood", |s| {
        Instant::now() > settled && s.rejected_commands > before.rejected_commands
    });
    let h1 = health(&health_feed, flood.ended);
    assert!(robot.proc.running(), "the robot is alive");

    // Its loop kept its rate.
    let missed = h1.missed_ticks - h0.missed_ticks;
    let ticks = h1.ticks - h0.ticks;
    // A few, plus what this machine's own stalls cost: on a shared 2-vCPU VM the loop misses
    // ticks in bursts even at SCHED_FIFO with no flood at all. A loop that the flood slowed
    // down would miss far more.
    let allowed = 3 + (ticks + missed) / 10;
    eprintln!(
        "loop during the flood: {ticks} ticks, {missed} missed (real-time: {})",
        robot.realtime_granted()
    );
    assert!(
        missed <= allowed,
        "{missed} ticks missed during the flood: {h0:?} → {h1:?}"
    );
    let elapsed_s = (h1.stamp_ns - h0.stamp_ns) as f64 * 1e-9;
    assert!(
        elapsed_s >= FLOOD.as_secs_f64(),
        "the two reports span the flood"
    );

    // Every sample was rejected and counted; none was accepted.
    let rejected = after.rejected_commands - before.rejected_commands;
    assert_eq!(
        after.accepted_commands, before.accepted_commands,
        "nothing hostile accepted"
    );
    assert!(
        rejected as usize <= flood.sent + 1,
        "{rejected} rejected of {} sent",
        flood.sent
    );
    assert!(
        rejected as usize >= flood.sent / 2,
        "only {rejected} of {} sent arrived",
        flood.sent
    );
    assert!(in_force(&after), "the setpoints are intact: {after:?}");

    // Events: limited to 20 a second, the rest summarised; together they count every one.
    let (detailed, summaries, counted) = rejections(&events);
    let windows = (secs + 3.0).ceil() as u64;
    assert!(
        (1..=20 * windows).contains(&detailed),
        "{detailed} rejection events"
    );
    assert!(
        summaries >= 1,
        "a summary event of the suppressed rejections"
    );
    assert_eq!(
        detailed + counted,
        rejected,
        "events account for every rejection"
    );

    // And it still obeys.
    send(&session, &keys, &Command::Frequency(1.5));
    status.status_until(TIMEOUT, "the good command in force", |s| {
        s.frequency_hz == 1.5
    });
    assert!(robot.stop().success());
}
