//! `stoch-operator watch`: decoded telemetry, status and events, one line per message.

use std::io::Write;
use std::time::Duration;

use anyhow::{anyhow, Result};
use serde_json::{json, Value};
use stoch_protocol::{Format, Joint, Keys, Message, Schema, TelemetryKind};
use tokio::sync::mpsc;
use tokio::time::Instant;

use crate::link::{find_robot, subscribe_keys, Incoming};
use crate::send::describe_status;
use crate::session::SessionOptions;

/// Every topic `watch` and `record` know, as key suffixes: the telemetry first
/// ([`TELEMETRY_TOPICS`] of them), then status and events.
pub const TOPICS: [&str; 9] = [
    "telemetry/joints",
    "telemetry/cpg",
    "telemetry/imu",
    "telemetry/limits",
    "telemetry/loop",
    // Simulation only (the physics plant's ground truth); absent from a real robot.
    "telemetry/body",
    // The robot's own estimate of its motion (leg kinematics and IMU).
    "telemetry/odometry",
    "status",
    "events",
];

/// How many of [`TOPICS`] are telemetry.
pub const TELEMETRY_TOPICS: usize = 7;

/// The schema behind a topic suffix.
pub fn topic_schema(suffix: &str) -> Option<Schema> {
    TelemetryKind::ALL
        .into_iter()
        .map(Schema::Telemetry)
        .chain([Schema::Status, Schema::Events])
        .find(|s| s.suffix() == suffix)
}

/// Resolves TOPIC arguments (`joints`, `telemetry/imu`, `telemetry`, `status`, `events`) to
/// suffixes; none means all of them.
pub fn resolve_topics(names: &[String]) -> Result<Vec<&'static str>> {
    if names.is_empty() {
        return Ok(TOPICS.to_vec());
    }
    let mut out = Vec::new();
    for name in names {
        let name = name.trim().trim_matches('/');
        let found: Vec<&'static str> = if name == "telemetry" {
            TOPICS[..TELEMETRY_TOPICS].to_vec()
        } else {
            TOPICS
                .iter()
                .copied()
                .filter(|t| *t == name || t.strip_prefix("telemetry/") == Some(name))
                .collect()
        };
        if found.is_empty() {
            return Err(anyhow!(
                "unknown topic {name:?}; topics are joints, cpg, imu, limits, loop, body, \
                 odometry (or telemetry/<name>, or telemetry for all seven), status and events"
            ));
        }
        for t in found {
            if !out.contains(&t) {
                out.push(t);
            }
        }
    }
    Ok(out)
}

/// The protocol's JSON shape of a message.
pub fn message_json(message: &Message) -> Value {
    message
        .encode(Format::Json)
        .ok()
        .and_then(|bytes| serde_json::from_slice(&bytes).ok())
        .unwrap_or(Value::Null)
}

/// `{"key": ..., "topic": ..., "message": {...}}`.
pub fn json_line(incoming: &Incoming) -> String {
    json!({
        "key": incoming.key,
        "topic": incoming.suffix,
        "message": message_json(&incoming.message),
    })
    .to_string()
}

fn deg(rad: f64) -> f64 {
    rad.to_degrees()
}

/// A compact human line.
pub fn human_line(incoming: &Incoming) -> String {
    let head = format!("{} {:<16}", incoming.robot, incoming.suffix);
    let body = match &incoming.message {
        Message::Joints(j) => {
            let joints: Vec<String> = Joint::ALL
                .iter()
                .zip(&j.joints)
                .map(|(name, s)| {
                    format!(
                        "{name} {:+.1}/{:+.1}{}",
                        deg(s.target_rad),
                        deg(s.measured_rad),
                        if s.limited { "!" } else { "" }
                    )
                })
                .collect();
            format!("tick {} target/measured deg: {}", j.tick, joints.join(" "))
        }
        Message::Cpg(c) => format!(
            "tick {} {} omega {:.2}/{:.2} rad/s amplitude {:.2} phase deg [{}]",
            c.tick,
            c.gait,
            c.omega_rad_s,
            c.omega_desired_rad_s,
            c.amplitude,
            c.phase_rad.map(|p| format!("{:.0}", deg(p))).join(" ")
        ),
        Message::Imu(i) => format!(
            "tick {} roll {:+.1} pitch {:+.1} yaw {:+.1} deg{}",
            i.tick,
            deg(i.roll_rad),
            deg(i.pitch_rad),
            deg(i.yaw_rad),
            if i.valid { "" } else { " (invalid)" }
        ),
        Message::Body(b) => format!(
            "tick {} at x {:+.3} y {:+.3} z {:.3} m, {:.3} m/s, yaw {:+.1} deg, {:+.1} deg/s",
            b.tick,
            b.position_m[0],
            b.position_m[1],
            b.position_m[2],
            b.velocity_m_s[0].hypot(b.velocity_m_s[1]),
            deg(b.yaw_rad),
            deg(b.yaw_rate_rad_s),
        ),
        Message::Odometry(o) => format!(
            "tick {} odometry x {:+.3} y {:+.3} m, yaw {:+.1} deg, {:+.3} m/s forward, {:+.1} deg/s",
            o.tick,
            o.position_m[0],
            o.position_m[1],
            deg(o.yaw_rad),
            o.velocity_m_s[0],
            deg(o.yaw_rate_rad_s),
        ),
        Message::Limits(l) => {
            let pressed: Vec<&str> = Joint::ALL
                .iter()
                .zip(l.pressed)
                .filter(|(_, p)| *p)
                .map(|(j, _)| j.name())
                .collect();
            let shown = if pressed.is_empty() {
                "none".to_string()
            } else {
                pressed.join(" ")
            };
            format!("tick {} pressed: {shown}", l.tick)
        }
        Message::Loop(h) => format!(
            "tick {} {:.0} Hz lateness p50/p99/max {:.0}/{:.0}/{:.0} us compute p99 {:.1} us \
             overruns {} missed {} i2c/spi errors {}/{} drops {}",
            h.tick,
            h.rate_hz,
            h.lateness_p50_us,
            h.lateness_p99_us,
            h.lateness_max_us,
            h.compute_p99_us,
            h.overruns,
            h.missed_ticks,
            h.i2c_errors,
            h.spi_errors,
            h.telemetry_drops
        ),
        Message::Status(s) => {
            let faults: Vec<String> = s.faults.iter().map(ToString::to_string).collect();
            format!(
                "{} watchdog {} operator {} faults [{}]",
                describe_status(s),
                crate::watchdog_name(s.watchdog),
                s.active_operator.as_deref().unwrap_or("-"),
                faults.join(" ")
            )
        }
        Message::Event(e) => format!("[{}] {}", crate::event_kind_name(e.kind), e.message),
        Message::Info(i) => format!("robot {} v{}", i.robot_id, i.robot_version),
        Message::Command(c) => format!("{c:?}"),
    };
    format!("{head} {body}")
}

/// Options of `watch`.
#[derive(Clone, Debug)]
pub struct WatchOptions {
    pub session: SessionOptions,
    pub robot: Option<String>,
    pub json: bool,
    pub topics: Vec<String>,
    /// Discovery timeout, when no `--robot` is given.
    pub timeout: Duration,
    /// Stop after this many messages.
    pub count: Option<u64>,
    /// Stop after this long.
    pub duration: Option<Duration>,
}

/// Runs `watch`, writing lines to `out`; returns how many it wrote.
pub async fn watch(options: &WatchOptions, out: &mut (dyn Write + Send)) -> Result<u64> {
    // First, so that a signal at any later point ends us with exit 0 instead of killing us.
    let stop = crate::signals::stop_requested();
    let topics = resolve_topics(&options.topics)?;
    let session = options.session.open().await?;
    let robot = match &options.robot {
        Some(r) => r.clone(),
        None => find_robot(&session, None, options.timeout, Duration::from_millis(300)).await?,
    };
    let keys = Keys::new(&robot)?;
    let key_exprs = topics
        .iter()
        .map(|t| format!("stoch/{robot}/{t}"))
        .collect();
    let (tx, mut rx) = mpsc::channel(4096);
    let _subs = subscribe_keys(
        &session,
        key_exprs,
        move |m| {
            let _ = tx.try_send(m);
        },
        |e| tracing::warn!("undecodable sample: {e}"),
    )
    .await?;
    tracing::info!("watching {} on {}", topics.join(", "), keys.robot_id());
    let deadline = options.duration.map(|d| Instant::now() + d);
    let far = Instant::now() + Duration::from_secs(100 * 365 * 24 * 3600);
    tokio::pin!(stop);
    let mut written = 0;
    while options.count.is_none_or(|n| written < n) {
        let next = tokio::select! {
            next = rx.recv() => next,
            _ = tokio::time::sleep_until(deadline.unwrap_or(far)) => break,
            // SIGINT, SIGTERM or SIGHUP: stop and exit 0 like the end of --count.
            _ = &mut stop => break,
        };
        let Some(incoming) = next else { break };
        let line = if options.json {
            json_line(&incoming)
        } else {
            human_line(&incoming)
        };
        writeln!(out, "{line}")?;
        out.flush()?;
        written += 1;
    }
    drop(_subs);
    let _ = session.close().await;
    Ok(written)
}
