//! `bench foxglove`: the live Foxglove bridge against a robot walking at 50 Hz.
//!
//! Two phases of the same length on one robot process: (1) one plain Zenoh subscriber to the
//! robot's telemetry, status and events (what `watch` or `record` is); (2) instead of it, the
//! `stoch-operator foxglove` process with one WebSocket client subscribed to every channel.
//! Figures: the robot's CPU in each phase (the bridge should cost the robot what one subscriber
//! costs), the bridge's own CPU, and on the client the transforms' rate, the ticks missing from
//! them, and the latency of the bridged joints frames (receive time minus the frame's
//! `stamp_ns`, both CLOCK_MONOTONIC on one machine).

use std::collections::HashMap;
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde_json::Value;
use stoch_robot::runtime::clock::monotonic_now_ns;
use tungstenite::client::IntoClientRequest;
use tungstenite::Message as WsMessage;
use zenoh::Wait;

use super::operator::{free_port, BenchOperator};
use super::procs::{cpu_seconds, scratch_dir, spawn_reachable, write_zenoh_config};
use super::report::{Figure, Section};
use super::stats::Summary;

#[derive(Clone, Debug)]
pub struct FoxgloveOptions {
    /// Length of each phase, s.
    pub seconds: f64,
    pub rate_hz: f64,
}

/// What the WebSocket client saw.
#[derive(Default)]
struct ClientTally {
    transforms: u64,
    /// Ticks missing from the bridged joints frames (their tick numbers count up by one).
    missing_ticks: u64,
    last_tick: Option<u64>,
    /// Transforms more than one tick after the previous one (a late or skipped robot tick, or
    /// a frame the bridge lost; the joints' ticks tell which).
    transform_gaps: u64,
    last_transform_ns: Option<u64>,
    latency_ns: Vec<i64>,
    first_at: Option<Instant>,
    last_at: Option<Instant>,
}

pub fn run(o: &FoxgloveOptions) -> Section {
    let title = format!(
        "foxglove: the live bridge on a robot walking at {} Hz, {:.0} s beside one plain subscriber",
        o.rate_hz, o.seconds
    );
    let mut s = Section::new("foxglove", title);
    if let Err(e) = measure(&mut s, o) {
        s.error = Some(e);
    }
    s
}

fn operator_binary() -> Result<std::path::PathBuf, String> {
    let dir = crate::profile_dir().ok_or("cannot tell where this program was built")?;
    let path = dir.join("stoch-operator");
    path.is_file().then_some(path.clone()).ok_or(format!(
        "{} is missing; build it with the same profile (cargo build --release --workspace --bins)",
        path.display()
    ))
}

fn measure(s: &mut Section, o: &FoxgloveOptions) -> Result<(), String> {
    let dir = scratch_dir()?;
    let port = free_port()?;
    let zenoh = format!(
        "listen = [\"tcp/127.0.0.1:{port}\"]\nmulticast_scouting = false\ngossip_scouting = false"
    );
    let config = write_zenoh_config(&dir, "foxglove", &zenoh)?;
    let id = "bench-foxglove";
    let (mut robot, client, keys) = spawn_reachable(&config, id, o.rate_hz, &[], port)?;
    let _operator = BenchOperator::start(client.clone(), vec![keys.clone()])?;
    let pid = robot.pid().to_string();
    let phase = Duration::from_secs_f64(o.seconds);
    // Let the robot stand up and start walking before measuring.
    std::thread::sleep(Duration::from_secs(2));

    // Phase 1: one plain subscriber, decoding nothing (the robot's side is what is measured).
    let received = Arc::new(std::sync::atomic::AtomicU64::new(0));
    let counter = received.clone();
    let subs: Vec<_> = [keys.telemetry_all(), keys.status(), keys.events()]
        .into_iter()
        .map(|k| {
            let c = counter.clone();
            client
                .declare_subscriber(k)
                .callback(move |_| {
                    c.fetch_add(1, Ordering::Relaxed);
                })
                .wait()
                .map_err(|e| format!("cannot subscribe: {e}"))
        })
        .collect::<Result<_, _>>()?;
    let (cpu_sub, _) = cpu_over(&pid, phase, &mut robot)?;
    drop(subs);

    // Phase 2: the bridge process and one WebSocket client.
    let ws_port = free_port()?;
    let mut bridge = spawn_bridge(port, id, ws_port, &dir)?;
    let tally = Arc::new(Mutex::new(ClientTally::default()));
    let stop = Arc::new(AtomicBool::new(false));
    let reader = {
        let (tally, stop) = (tally.clone(), stop.clone());
        let tick_ns = 1e9 / o.rate_hz;
        std::thread::spawn(move || client_loop(ws_port, id, tick_ns, &tally, &stop))
    };
    // Measure only once the client receives transforms.
    let deadline = Instant::now() + Duration::from_secs(30);
    while tally.lock().map(|t| t.transforms).unwrap_or(0) == 0 {
        if Instant::now() > deadline || reader.is_finished() {
            stop.store(true, Ordering::Relaxed);
            let err = reader.join().ok().and_then(Result::err);
            let _ = bridge.kill();
            return Err(err.unwrap_or("the Foxglove client received no transforms in 30 s".into()));
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    if let Ok(mut t) = tally.lock() {
        *t = ClientTally::default();
    }
    let bridge_pid = bridge.id().to_string();
    let bridge_cpu0 = cpu_seconds(&bridge_pid);
    let (cpu_bridge, window_s) = cpu_over(&pid, phase, &mut robot)?;
    let bridge_cpu = bridge_cpu0
        .zip(cpu_seconds(&bridge_pid))
        .map(|(a, b)| 100.0 * (b - a) / window_s);
    stop.store(true, Ordering::Relaxed);
    let client_result = reader
        .join()
        .map_err(|_| "the Foxglove client thread panicked".to_string())?;
    // SAFETY: kill on the pid of a child we started and have not reaped yet.
    unsafe { libc::kill(bridge.id() as i32, libc::SIGTERM) };
    let _ = bridge.wait();
    robot.stop();
    client_result?;

    let t = tally.lock().map_err(|_| "tally poisoned".to_string())?;
    let span_s = t
        .first_at
        .zip(t.last_at)
        .map(|(a, b)| (b - a).as_secs_f64())
        .filter(|s| *s > 0.0);
    let rate = span_s.map(|span| (t.transforms.saturating_sub(1)) as f64 / span);
    let latency = Summary::of_ns(&t.latency_ns);
    s.figure(Figure::new(
        "robot_cpu_one_subscriber_pct",
        "robot CPU, one plain subscriber (% of one core)",
        cpu_sub,
        "%",
    ));
    s.figure(Figure::new(
        "robot_cpu_bridge_pct",
        "robot CPU, the bridge instead (% of one core)",
        cpu_bridge,
        "%",
    ));
    let extra = cpu_sub.zip(cpu_bridge).map(|(a, b)| b - a);
    s.figure(
        Figure::new(
            "robot_cpu_bridge_extra_pct",
            "robot CPU, bridge minus one subscriber",
            extra,
            "%",
        )
        .at_most(1.0),
    );
    s.figure(Figure::new(
        "bridge_cpu_pct",
        "bridge process CPU (% of one core)",
        bridge_cpu,
        "%",
    ));
    s.figure(
        Figure::new(
            "transforms_hz",
            "transforms at the Foxglove client",
            rate,
            "Hz",
        )
        .at_least(0.99 * o.rate_hz),
    );
    s.figure(
        Figure::new(
            "joints_lost",
            "joints frames lost by the bridge (tick gaps)",
            Some(t.missing_ticks as f64),
            "",
        )
        .at_most(0.0),
    );
    s.figure(Figure::new(
        "transform_gaps",
        "transforms more than one tick apart (robot clock)",
        Some(t.transform_gaps as f64),
        "",
    ));
    s.figure(Figure::new(
        "joints_latency_p50_ms",
        "joints frame, robot to Foxglove client, p50",
        latency.as_ref().map(|l| l.p50_us / 1e3),
        "ms",
    ));
    s.figure(
        Figure::new(
            "joints_latency_p99_ms",
            "joints frame, robot to Foxglove client, p99",
            latency.as_ref().map(|l| l.p99_us / 1e3),
            "ms",
        )
        .at_most(20.0),
    );
    s.note(format!(
        "{} transforms in {:.1} s; phase 1's subscriber took {} samples",
        t.transforms,
        span_s.unwrap_or(0.0),
        received.load(Ordering::Relaxed)
    ));
    Ok(())
}

/// The robot's CPU over `window` (% of one core) and the window's real length.
fn cpu_over(
    pid: &str,
    window: Duration,
    robot: &mut super::procs::RobotProcess,
) -> Result<(Option<f64>, f64), String> {
    let (cpu0, t0) = (cpu_seconds(pid), Instant::now());
    let mut alive = Ok(());
    super::wait_with_progress("foxglove", window, || {
        alive = robot.check_alive();
        alive.is_ok()
    });
    alive?;
    let window_s = t0.elapsed().as_secs_f64();
    Ok((
        cpu0.zip(cpu_seconds(pid))
            .map(|(a, b)| 100.0 * (b - a) / window_s),
        window_s,
    ))
}

fn spawn_bridge(
    zenoh_port: u16,
    robot: &str,
    ws_port: u16,
    dir: &std::path::Path,
) -> Result<Child, String> {
    let exe = operator_binary()?;
    let log = std::fs::File::create(dir.join("foxglove-bridge.log")).map_err(|e| e.to_string())?;
    Command::new(&exe)
        .args([
            "--connect",
            &format!("tcp/127.0.0.1:{zenoh_port}"),
            "--robot",
            robot,
        ])
        .args([
            "foxglove",
            "--port",
            &ws_port.to_string(),
            "--timeout",
            "20",
        ])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(log)
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", exe.display()))
}

/// A Foxglove WebSocket client: waits for the bridge, subscribes to every advertised channel,
/// and tallies the transforms and the joints frames until `stop`.
fn client_loop(
    port: u16,
    robot: &str,
    tick_ns: f64,
    tally: &Mutex<ClientTally>,
    stop: &AtomicBool,
) -> Result<(), String> {
    let deadline = Instant::now() + Duration::from_secs(30);
    let stream = loop {
        match TcpStream::connect(("127.0.0.1", port)) {
            Ok(s) => break s,
            Err(_) if Instant::now() < deadline => std::thread::sleep(Duration::from_millis(100)),
            Err(e) => return Err(format!("cannot reach the bridge on port {port}: {e}")),
        }
    };
    stream
        .set_read_timeout(Some(Duration::from_millis(200)))
        .map_err(|e| e.to_string())?;
    let mut request = format!("ws://127.0.0.1:{port}/")
        .into_client_request()
        .map_err(|e| e.to_string())?;
    request.headers_mut().insert(
        "Sec-WebSocket-Protocol",
        "foxglove.sdk.v1".parse().map_err(|_| "header")?,
    );
    let (mut ws, _) =
        tungstenite::client(request, stream).map_err(|e| format!("WebSocket handshake: {e}"))?;
    let joints_topic = format!("stoch/{robot}/telemetry/joints");
    // subscription id -> topic
    let mut subscribed: HashMap<u32, String> = HashMap::new();
    while !stop.load(Ordering::Relaxed) {
        let message = match ws.read() {
            Ok(m) => m,
            Err(tungstenite::Error::Io(e))
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                continue
            }
            Err(e) => return Err(format!("the bridge's WebSocket: {e}")),
        };
        match message {
            WsMessage::Text(text) => {
                let v: Value = serde_json::from_str(text.as_str()).unwrap_or(Value::Null);
                if v["op"] != "advertise" {
                    continue;
                }
                let mut subs = Vec::new();
                for ch in v["channels"].as_array().into_iter().flatten() {
                    let (Some(id), Some(topic)) = (ch["id"].as_u64(), ch["topic"].as_str()) else {
                        continue;
                    };
                    let sub = subscribed.len() as u32 + 1;
                    subscribed.insert(sub, topic.to_string());
                    subs.push(serde_json::json!({"id": sub, "channelId": id}));
                }
                let msg = serde_json::json!({"op": "subscribe", "subscriptions": subs});
                ws.send(WsMessage::text(msg.to_string()))
                    .map_err(|e| e.to_string())?;
            }
            WsMessage::Binary(data) if data.len() >= 13 && data[0] == 1 => {
                let now = monotonic_now_ns();
                let sub = u32::from_le_bytes([data[1], data[2], data[3], data[4]]);
                let mut stamp = [0u8; 8];
                stamp.copy_from_slice(&data[5..13]);
                let stamp = u64::from_le_bytes(stamp);
                let Some(topic) = subscribed.get(&sub) else {
                    continue;
                };
                let mut t = tally.lock().map_err(|_| "tally poisoned")?;
                if topic == "viz/transforms" {
                    t.transforms += 1;
                    let at = Instant::now();
                    t.first_at.get_or_insert(at);
                    t.last_at = Some(at);
                    if let Some(last) = t.last_transform_ns {
                        let ticks = (stamp.saturating_sub(last) as f64 / tick_ns).round() as u64;
                        t.transform_gaps += u64::from(ticks > 1);
                    }
                    t.last_transform_ns = Some(stamp);
                } else if *topic == joints_topic {
                    if let Ok(v) = serde_json::from_slice::<Value>(&data[13..]) {
                        if let Some(s) = v["stamp_ns"].as_u64() {
                            t.latency_ns.push(now as i64 - s as i64);
                        }
                        if let Some(tick) = v["tick"].as_u64() {
                            if let Some(last) = t.last_tick {
                                t.missing_ticks += tick.saturating_sub(last + 1);
                            }
                            t.last_tick = Some(tick);
                        }
                    }
                }
            }
            _ => {}
        }
    }
    let _ = ws.close(None);
    Ok(())
}
