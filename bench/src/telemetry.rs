//! `bench telemetry`: loss and latency of one robot process at 50 Hz on loopback; and
//! `bench scale`: N robot processes through one in-process router, one subscriber for all.
//!
//! Loss is counted from tick gaps (every frame carries its tick); latency is receive time
//! minus the frame's `stamp_ns` (CLOCK_MONOTONIC, shared by processes on one machine).

use super::operator::{free_port, session, wait_for_robots, BenchOperator};
use super::procs::{
    cpu_seconds, scratch_dir, spawn_reachable, status_kib, write_zenoh_config, RobotProcess,
};
use super::report::{Figure, Section};
use super::stats::Summary;
use serde_json::json;
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use stoch_protocol::{CpgFrame, ImuFrame, JointsFrame, Keys, LoopHealth, WireMessage};
use stoch_robot::runtime::clock::monotonic_now_ns;
use zenoh::Wait;

#[derive(Clone, Debug)]
pub struct TelemetryOptions {
    pub seconds: f64,
    pub rate_hz: f64,
    pub robots: usize,
    /// Extra flags for every robot process (e.g. `--zenoh-config FILE`).
    pub robot_args: Vec<String>,
}

/// Tick bookkeeping of one stream.
#[derive(Clone, Debug, Default)]
pub struct Stream {
    pub first_tick: Option<u64>,
    pub next_tick: u64,
    pub received: u64,
    pub lost: u64,
    pub out_of_order: u64,
    pub latency_ns: Vec<i64>,
}

impl Stream {
    pub fn on_frame(&mut self, tick: u64, stamp_ns: u64, now_ns: u64) {
        self.received += 1;
        self.latency_ns.push(now_ns as i64 - stamp_ns as i64);
        if self.first_tick.is_none() {
            self.first_tick = Some(tick);
        } else if tick > self.next_tick {
            self.lost += tick - self.next_tick;
        } else if tick < self.next_tick {
            self.out_of_order += 1;
            return;
        }
        self.next_tick = tick + 1;
    }

    pub fn expected(&self) -> u64 {
        self.first_tick.map_or(0, |f| self.next_tick - f)
    }
}

type Streams = Arc<Mutex<BTreeMap<(String, &'static str), Stream>>>;
/// The last `telemetry/loop` frame of each robot.
type Healths = Arc<Mutex<BTreeMap<String, LoopHealth>>>;

/// Decodes the tick and stamp of a telemetry sample; `None` for keys it does not count.
fn tick_of(key: &str, encoding: &str, payload: &[u8]) -> Option<(String, &'static str, u64, u64)> {
    let mut parts = key.split('/');
    let (_, robot, what, kind) = (parts.next()?, parts.next()?, parts.next()?, parts.next()?);
    if what != "telemetry" || parts.next().is_some() {
        return None;
    }
    let enc = Some(encoding);
    let (name, tick, stamp) = match kind {
        "joints" => JointsFrame::decode(enc, payload)
            .ok()
            .map(|f| ("joints", f.tick, f.stamp_ns))?,
        "cpg" => CpgFrame::decode(enc, payload)
            .ok()
            .map(|f| ("cpg", f.tick, f.stamp_ns))?,
        "imu" => ImuFrame::decode(enc, payload)
            .ok()
            .map(|f| ("imu", f.tick, f.stamp_ns))?,
        _ => return None,
    };
    Some((robot.to_string(), name, tick, stamp))
}

fn subscribe(
    s: &zenoh::Session,
    key: String,
    streams: Streams,
    health: Healths,
) -> Result<zenoh::pubsub::Subscriber<()>, String> {
    s.declare_subscriber(key.clone())
        .callback(move |sample| {
            let now = monotonic_now_ns();
            let key = sample.key_expr().as_str();
            let encoding = sample.encoding().to_string();
            let payload = sample.payload().to_bytes();
            if key.ends_with("/telemetry/loop") {
                if let (Ok(h), Some(robot)) = (
                    LoopHealth::decode(Some(&encoding), &payload),
                    key.split('/').nth(1),
                ) {
                    if let Ok(mut d) = health.lock() {
                        d.insert(robot.to_string(), h);
                    }
                }
                return;
            }
            if let Some((robot, kind, tick, stamp)) = tick_of(key, &encoding, &payload) {
                if let Ok(mut map) = streams.lock() {
                    map.entry((robot, kind))
                        .or_default()
                        .on_frame(tick, stamp, now);
                }
            }
        })
        .wait()
        .map_err(|e| format!("cannot subscribe to {key}: {e}"))
}

fn loss_figures(s: &mut Section, streams: &[&Stream], prefix: &str) {
    let expected: u64 = streams.iter().map(|x| x.expected()).sum();
    let lost: u64 = streams.iter().map(|x| x.lost).sum();
    let received: u64 = streams.iter().map(|x| x.received).sum();
    let latency: Vec<i64> = streams
        .iter()
        .flat_map(|x| x.latency_ns.iter().copied())
        .collect();
    let lat = Summary::of_ns(&latency);
    s.figure(Figure::new(
        &format!("{prefix}frames"),
        "frames received",
        Some(received as f64),
        "",
    ));
    s.figure(
        Figure::new(
            &format!("{prefix}lost"),
            "frames lost (tick gaps)",
            Some(lost as f64),
            "",
        )
        .at_most(0.0),
    );
    let pct = (expected > 0).then(|| 100.0 * lost as f64 / expected as f64);
    s.figure(Figure::new(&format!("{prefix}loss_pct"), "loss", pct, "%"));
    s.figure(Figure::new(
        &format!("{prefix}latency_p50_us"),
        "latency (stamp -> receive) p50",
        lat.map(|l| l.p50_us),
        "us",
    ));
    s.figure(Figure::new(
        &format!("{prefix}latency_p99_us"),
        "latency (stamp -> receive) p99",
        lat.map(|l| l.p99_us),
        "us",
    ));
    s.figure(Figure::new(
        &format!("{prefix}latency_max_us"),
        "latency (stamp -> receive) max",
        lat.map(|l| l.max_us),
        "us",
    ));
    let ooo: u64 = streams.iter().map(|x| x.out_of_order).sum();
    if ooo > 0 {
        s.note(format!("{ooo} frames arrived out of order or twice"));
    }
}

/// One robot process (peer, listening on loopback), one subscriber on all its telemetry.
pub fn run_single(o: &TelemetryOptions) -> Section {
    single(o).unwrap_or_else(|e| Section::failed("telemetry", e))
}

fn single(o: &TelemetryOptions) -> Result<Section, String> {
    let dir = scratch_dir()?;
    let port = free_port()?;
    let config = write_zenoh_config(
        &dir,
        "telemetry",
        &format!(
        "listen = [\"tcp/127.0.0.1:{port}\"]\nmulticast_scouting = false\ngossip_scouting = false"),
    )?;
    let id = "bench-telemetry";
    let (mut robot, client, keys) = spawn_reachable(&config, id, o.rate_hz, &o.robot_args, port)?;
    let streams: Streams = Arc::default();
    let health: Healths = Arc::default();
    let _operator = BenchOperator::start(client.clone(), vec![keys.clone()])?;
    std::thread::sleep(Duration::from_secs(2)); // stand up and start walking
    let sub = subscribe(
        &client,
        keys.telemetry_all(),
        streams.clone(),
        Arc::clone(&health),
    )?;
    let pid = robot.pid().to_string();
    let (cpu0, t0) = (cpu_seconds(&pid), Instant::now());
    let mut alive = Ok(());
    super::wait_with_progress("telemetry", Duration::from_secs_f64(o.seconds), || {
        alive = robot.check_alive();
        alive.is_ok()
    });
    alive?;
    let (cpu1, window) = (cpu_seconds(&pid), t0.elapsed().as_secs_f64());
    let rss = status_kib(&pid, "VmRSS");
    drop(sub);
    robot.stop();
    let map = streams.lock().map(|m| m.clone()).unwrap_or_default();
    let mut s = Section::new("telemetry", format!(
        "telemetry: one robot process walking at {} Hz for {:.0} s, subscriber a peer on loopback, joints+cpg+imu",
        o.rate_hz, window));
    let all: Vec<&Stream> = map.values().collect();
    loss_figures(&mut s, &all, "");
    let cpu = cpu0.zip(cpu1).map(|(a, b)| 100.0 * (b - a) / window);
    s.figure(Figure::new(
        "robot_cpu_pct",
        "robot CPU (% of one core)",
        cpu,
        "%",
    ));
    s.figure(Figure::new(
        "robot_rss_mib",
        "robot resident memory",
        rss.map(|k| k as f64 / 1024.0),
        "MiB",
    ));
    let last = health.lock().ok().and_then(|d| d.get(id).copied());
    let counter = |pick: fn(&LoopHealth) -> u64| last.as_ref().map(|h| pick(h) as f64);
    s.figure(
        Figure::new(
            "robot_ring_drops",
            "robot telemetry ring drops",
            counter(|h| h.telemetry_drops),
            "",
        )
        .at_most(0.0),
    );
    s.figure(Figure::new(
        "robot_missed_ticks",
        "robot missed ticks (since start)",
        counter(|h| h.missed_ticks),
        "",
    ));
    s.figure(Figure::new(
        "robot_overruns",
        "robot overruns (since start)",
        counter(|h| h.overruns),
        "",
    ));
    let per: serde_json::Map<String, serde_json::Value> = map
        .iter()
        .map(|((_, k), x)| {
            (
                k.to_string(),
                json!({"received": x.received, "lost": x.lost, "expected": x.expected()}),
            )
        })
        .collect();
    s.detail("streams", json!(per));
    s.note("the robot runs with its defaults (JSON mirror on); frames are counted on the postcard keys");
    Ok(s)
}

/// N robot processes in client mode through one router; one subscriber on `stoch/*/telemetry/joints`.
pub fn run_scale(o: &TelemetryOptions) -> Section {
    scale(o).unwrap_or_else(|e| Section::failed("scale", e))
}

fn scale(o: &TelemetryOptions) -> Result<Section, String> {
    let dir = scratch_dir()?;
    let port = free_port()?;
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let router = session("router", std::slice::from_ref(&endpoint), &[])?;
    let config = write_zenoh_config(&dir, "scale", &format!(
        "mode = \"client\"\nlisten = []\nconnect = [\"{endpoint}\"]\nmulticast_scouting = false\ngossip_scouting = false"))?;
    let ids: Vec<String> = (0..o.robots).map(|i| format!("bench-r{i:02}")).collect();
    let mut robots = Vec::new();
    for id in &ids {
        robots.push(RobotProcess::spawn(&config, id, o.rate_hz, &o.robot_args)?);
    }
    let client = session("client", &[], std::slice::from_ref(&endpoint))?;
    let keys: Vec<Keys> = ids
        .iter()
        .map(|id| Keys::new(id).map_err(|e| e.to_string()))
        .collect::<Result<_, _>>()?;
    if let Err(e) = wait_for_robots(&client, &keys, Duration::from_secs(60)) {
        let dead = robots.iter_mut().find_map(|r| r.check_alive().err());
        return Err(dead.unwrap_or(e));
    }
    let _operator = BenchOperator::start(client.clone(), keys.clone())?;
    std::thread::sleep(Duration::from_secs(2));
    let streams: Streams = Arc::default();
    let health: Healths = Arc::default();
    let sub = subscribe(
        &client,
        "stoch/*/telemetry/joints".into(),
        streams.clone(),
        Arc::default(),
    )?;
    let health_sub = subscribe(
        &client,
        "stoch/*/telemetry/loop".into(),
        Arc::default(),
        health.clone(),
    )?;
    let pids: Vec<String> = robots.iter().map(|r| r.pid().to_string()).collect();
    let cpu0: Vec<Option<f64>> = pids.iter().map(|p| cpu_seconds(p)).collect();
    let (self0, t0) = (cpu_seconds("self"), Instant::now());
    let mut alive = Ok(());
    super::wait_with_progress("scale", Duration::from_secs_f64(o.seconds), || {
        alive = robots.iter_mut().try_for_each(|r| r.check_alive());
        alive.is_ok()
    });
    alive?;
    let window = t0.elapsed().as_secs_f64();
    let cpu: Vec<Option<f64>> = pids
        .iter()
        .zip(&cpu0)
        .map(|(p, c0)| {
            c0.zip(cpu_seconds(p))
                .map(|(a, b)| 100.0 * (b - a) / window)
        })
        .collect();
    let self_cpu = self0
        .zip(cpu_seconds("self"))
        .map(|(a, b)| 100.0 * (b - a) / window);
    let rss: Vec<Option<u64>> = pids.iter().map(|p| status_kib(p, "VmRSS")).collect();
    drop(sub);
    drop(health_sub);
    robots.iter_mut().for_each(RobotProcess::terminate);
    robots.iter_mut().for_each(RobotProcess::stop);
    let _ = router.close().wait();
    let map = streams.lock().map(|m| m.clone()).unwrap_or_default();
    let mut s = Section::new("scale", format!(
        "scale: {} robot processes walking at {} Hz through one router for {:.0} s, one subscriber on stoch/*/telemetry/joints",
        o.robots, o.rate_hz, window));
    let all: Vec<&Stream> = map.values().collect();
    let silent = ids
        .iter()
        .filter(|id| !map.contains_key(&((*id).clone(), "joints")))
        .count();
    loss_figures(&mut s, &all, "");
    s.figure(
        Figure::new(
            "silent_robots",
            "robots never heard from",
            Some(silent as f64),
            "",
        )
        .at_most(0.0),
    );
    let known: Vec<f64> = cpu.iter().flatten().copied().collect();
    let mean = |v: &[f64]| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
    s.figure(Figure::new(
        "cpu_per_robot_pct",
        "CPU per robot, mean (% of one core)",
        mean(&known),
        "%",
    ));
    s.figure(Figure::new(
        "cpu_per_robot_max_pct",
        "CPU per robot, max",
        known.iter().copied().reduce(f64::max),
        "%",
    ));
    let rss_mib: Vec<f64> = rss.iter().flatten().map(|k| *k as f64 / 1024.0).collect();
    s.figure(Figure::new(
        "rss_per_robot_mib",
        "resident memory per robot, mean",
        mean(&rss_mib),
        "MiB",
    ));
    let missed: u64 = health
        .lock()
        .map(|h| h.values().map(|x| x.missed_ticks).sum())
        .unwrap_or(0);
    s.figure(Figure::new(
        "missed_ticks",
        "robots' missed ticks, all robots",
        Some(missed as f64),
        "",
    ));
    s.figure(Figure::new(
        "router_cpu_pct",
        "router + subscriber process CPU",
        self_cpu,
        "%",
    ));
    let per: serde_json::Map<String, serde_json::Value> = ids.iter().zip(&cpu).zip(&rss).map(|((id, c), r)| {
        let st = map.get(&(id.clone(), "joints"));
        (id.clone(), json!({"cpu_pct": c, "rss_kib": r, "received": st.map(|x| x.received), "lost": st.map(|x| x.lost)}))
    }).collect();
    s.detail("robots", json!(per));
    s.note("each robot is its own process (stoch-robot --sim, zenoh client mode); the router and the subscriber run in the bench process");
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_count_as_loss_and_repeats_do_not() {
        let mut s = Stream::default();
        for tick in [5, 6, 7, 9, 10, 10, 13] {
            s.on_frame(tick, 0, 1000);
        }
        assert_eq!(
            (s.lost, s.out_of_order, s.expected(), s.received),
            (3, 1, 9, 7)
        );
    }
}
