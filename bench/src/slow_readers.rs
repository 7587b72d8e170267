//! `bench slow-readers`: what a reader that stops reading, or reads through a slow link, costs
//! everyone else (the quality of service of `stoch_protocol::qos`).
//!
//! One robot runs in-process (one CLOCK_MONOTONIC for everything) at 50 Hz with its TCP send
//! buffers bounded (so that a stuck reader's queue fills within seconds, as behind a real slow
//! link). A healthy peer counts `telemetry/cpg` frames by tick number and sends one
//! `cmd/frequency` every ~60 ms, each paired with a raw put of the same quality of service on
//! a scratch key, in three phases of equal length, side by side in one run:
//!
//! 1. `alone`: nobody else;
//! 2. `frozen`: a second reader process subscribed to everything the robot publishes (the JSON
//!    mirror too), frozen with SIGSTOP;
//! 3. `slow`: a reader behind a TCP proxy paced to 8 KB/s robot-to-reader, subscribed to
//!    everything; at the end it sends an e-stop over that link.

use super::latency::InProcessRobot;
use super::operator::{send, session, wait_for_robots};
use super::report::{Figure, Section};
use super::stats::Summary;
use serde_json::json;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use stoch_protocol::zenoh_qos as qos;
use stoch_protocol::{Command, CpgFrame, Keys, Mode, Qos, TelemetryKind, WireMessage};
use stoch_robot::runtime::clock::monotonic_now_ns;
use stoch_test_support::proxy::PacedProxy;
use zenoh::Wait;

#[derive(Clone, Copy, Debug)]
pub struct SlowReaderOptions {
    /// Length of each phase, s.
    pub seconds: f64,
    pub rate_hz: f64,
}

/// The slow link's robot-to-reader rate.
const SLOW_LINK_BYTES_S: f64 = 8000.0;
/// The robot's TCP send buffers (the kernel doubles it): see the e2e test `slow_readers`.
const ROBOT_SNDBUF: &str = "{ transport: { link: { tcp: { so_sndbuf: 16384 } } } }";
/// Set in the environment of the frozen reader: `<endpoint> <key expression>`.
const READER_ENV: &str = "STOCH_BENCH_READER";

/// In the frozen reader's process (started by this benchmark with `READER_ENV` set):
/// subscribes and waits to be frozen and killed. `None` in every other process.
pub fn reader_child() -> Option<i32> {
    let spec = std::env::var(READER_ENV).ok()?;
    let (endpoint, key) = spec.split_once(' ')?;
    let Ok(s) = session("peer", &[], &[endpoint.to_string()]) else {
        return Some(1);
    };
    let Ok(_sub) = s
        .declare_subscriber(key.to_string())
        .callback(|_| {})
        .wait()
    else {
        return Some(1);
    };
    println!("subscribed");
    loop {
        std::thread::sleep(Duration::from_secs(1));
    }
}

/// What the healthy reader and the robot's callbacks saw.
#[derive(Default)]
struct Seen {
    /// cpg frames: (tick, command_seq, command_received_ns, stamp-to-arrival ns).
    frames: Vec<(u64, u64, u64, u64)>,
    /// Raw puts: round → put-to-callback ns.
    raw: BTreeMap<u64, i64>,
}

/// One phase's figures.
struct Phase {
    name: &'static str,
    frames: u64,
    lost: u64,
    /// The healthy reader's largest stamp-to-arrival delay, ns.
    max_delay_ns: u64,
    /// Command put → robot callback, ns.
    arrival: Vec<i64>,
    /// The same minus the paired raw put's, per round, ns.
    added: Vec<i64>,
}

pub fn run(options: &SlowReaderOptions) -> Section {
    match measure(options) {
        Ok(s) => s,
        Err(e) => Section::failed("slow_readers", e),
    }
}

fn measure(o: &SlowReaderOptions) -> Result<Section, String> {
    let dir = super::procs::scratch_dir()?;
    let sndbuf = dir.join("robot-sndbuf.json5");
    std::fs::write(&sndbuf, ROBOT_SNDBUF)
        .map_err(|e| format!("cannot write {}: {e}", sndbuf.display()))?;
    let InProcessRobot {
        robot,
        keys,
        robot_session,
        client,
        port,
        endpoint,
    } = InProcessRobot::start("bench-slow", o.rate_hz, Some(sndbuf))?;

    let seen = Arc::new(Mutex::new(Seen::default()));
    let scratch = format!("stoch/{}/bench/raw", keys.robot_id());
    let raw_seen = seen.clone();
    let _raw = robot_session
        .declare_subscriber(scratch.clone())
        .callback(move |sample| {
            let now = monotonic_now_ns() as i64;
            let bytes = sample.payload().to_bytes();
            let word = |at: usize| -> Option<u64> {
                Some(u64::from_le_bytes(bytes.get(at..at + 8)?.try_into().ok()?))
            };
            if let (Some(put), Some(round), Ok(mut s)) = (word(0), word(8), raw_seen.lock()) {
                s.raw.insert(round, now - put as i64);
            }
        })
        .wait()
        .map_err(|e| format!("cannot subscribe to {scratch}: {e}"))?;
    let cpg_seen = seen.clone();
    let _cpg = client
        .declare_subscriber(keys.telemetry(TelemetryKind::Cpg))
        .callback(move |sample| {
            let encoding = sample.encoding().to_string();
            let Ok(f) = CpgFrame::decode(Some(&encoding), &sample.payload().to_bytes()) else {
                return;
            };
            if let Ok(mut s) = cpg_seen.lock() {
                let delay_ns = monotonic_now_ns().saturating_sub(f.stamp_ns);
                s.frames
                    .push((f.tick, f.command_seq, f.command_received_ns, delay_ns));
            }
        })
        .wait()
        .map_err(|e| format!("cannot subscribe to cpg telemetry: {e}"))?;
    std::thread::sleep(Duration::from_millis(300));

    let mut rounds = Rounds::new(&client, &keys, &scratch, seen.clone());
    let alone = rounds.phase("alone", o.seconds)?;
    let everything = format!("stoch/{}/**", keys.robot_id());
    let frozen_reader = spawn_reader(&endpoint, &everything)?;
    frozen_reader.freeze();
    let frozen = rounds.phase("frozen", o.seconds)?;
    drop(frozen_reader);
    let proxy = PacedProxy::start(port, SLOW_LINK_BYTES_S)?;
    let slow_session = session("peer", &[], &[proxy.endpoint()])?;
    wait_for_robots(
        &slow_session,
        std::slice::from_ref(&keys),
        Duration::from_secs(20),
    )?;
    let slow_count = Arc::new(AtomicU64::new(0));
    let count = slow_count.clone();
    let _slow_sub = slow_session
        .declare_subscriber(everything)
        .callback(move |_| {
            count.fetch_add(1, Ordering::Relaxed);
        })
        .wait()
        .map_err(|e| format!("cannot subscribe behind the slow link: {e}"))?;
    let slow = rounds.phase("slow", o.seconds)?;
    let estop = rounds.estop(&slow_session)?;
    let forwarded = proxy.forwarded.load(Ordering::Relaxed);
    drop(_slow_sub);
    let _ = slow_session.close().wait();
    drop(proxy);
    let _ = client.close().wait();
    let _ = robot.stop();
    Ok(report(
        o,
        &[alone, frozen, slow],
        estop,
        slow_count.load(Ordering::Relaxed),
        forwarded,
    ))
}

/// The frozen reader: this program again, as a reader only.
struct ReaderProcess(std::process::Child);

fn spawn_reader(endpoint: &str, key: &str) -> Result<ReaderProcess, String> {
    use std::io::BufRead;
    let exe = std::env::current_exe().map_err(|e| format!("cannot find this program: {e}"))?;
    let mut child = std::process::Command::new(exe)
        .env(READER_ENV, format!("{endpoint} {key}"))
        .stdout(std::process::Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start the frozen reader: {e}"))?;
    let stdout = child.stdout.take().ok_or("the reader has no stdout")?;
    let mut line = String::new();
    let _ = std::io::BufReader::new(stdout).read_line(&mut line);
    if line.trim() != "subscribed" {
        let _ = child.kill();
        return Err("the frozen reader did not subscribe".into());
    }
    // Let its subscription reach the robot before it stops reading.
    std::thread::sleep(Duration::from_millis(500));
    Ok(ReaderProcess(child))
}

impl ReaderProcess {
    fn freeze(&self) {
        // SAFETY: kill(2) on our own child's pid.
        unsafe { libc::kill(self.0.id() as libc::pid_t, libc::SIGSTOP) };
    }
}

impl Drop for ReaderProcess {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Command rounds: each a raw put and a `cmd/frequency` back to back (alternating order), both
/// with the command's quality of service, 53 to 65 ms apart.
struct Rounds<'a> {
    client: &'a zenoh::Session,
    keys: &'a Keys,
    scratch: &'a str,
    seen: Arc<Mutex<Seen>>,
    /// Put time of every accepted command so far, by its sequence number − 1.
    puts: Vec<u64>,
    /// Round number of each command (the raw put it pairs with).
    round_of: Vec<u64>,
    next_round: u64,
}

impl<'a> Rounds<'a> {
    fn new(
        client: &'a zenoh::Session,
        keys: &'a Keys,
        scratch: &'a str,
        seen: Arc<Mutex<Seen>>,
    ) -> Self {
        Rounds {
            client,
            keys,
            scratch,
            seen,
            puts: vec![],
            round_of: vec![],
            next_round: 0,
        }
    }

    fn raw_put(&self, round: u64) -> Result<(), String> {
        let q = Qos::of_command(stoch_protocol::CommandKind::Frequency);
        let mut payload = monotonic_now_ns().to_le_bytes().to_vec();
        payload.extend_from_slice(&round.to_le_bytes());
        self.client
            .put(self.scratch, payload)
            .priority(qos::priority(q))
            .congestion_control(qos::congestion(q))
            .express(q.express)
            .wait()
            .map_err(|e| format!("put failed: {e}"))
    }

    fn phase(&mut self, name: &'static str, seconds: f64) -> Result<Phase, String> {
        let first_command = self.puts.len();
        let start_frame = self.seen.lock().map(|s| s.frames.len()).unwrap_or(0);
        let start = Instant::now();
        while start.elapsed().as_secs_f64() < seconds {
            let round = self.next_round;
            self.next_round += 1;
            let command = Command::Frequency(if round.is_multiple_of(2) { 1.0 } else { 1.1 });
            if round.is_multiple_of(2) {
                self.raw_put(round)?;
            }
            self.puts.push(monotonic_now_ns());
            self.round_of.push(round);
            send(self.client, self.keys, &command)?;
            if round % 2 == 1 {
                self.raw_put(round)?;
            }
            std::thread::sleep(Duration::from_millis(53 + round * 7 % 13));
        }
        std::thread::sleep(Duration::from_millis(200));
        let s = self.seen.lock().map_err(|_| "a callback panicked")?;
        let frames = &s.frames[start_frame..];
        // Gaps inside the phase and the one from the previous phase's last frame.
        let from = start_frame.saturating_sub(1);
        let lost = s.frames[from..]
            .windows(2)
            .map(|w| w[1].0.saturating_sub(w[0].0 + 1))
            .sum();
        let max_delay_ns = frames.iter().map(|f| f.3).max().unwrap_or(0);
        let (mut arrival, mut added) = (vec![], vec![]);
        let mut last_seq = frames.first().map_or(0, |f| f.1);
        for &(_, seq, received_ns, _) in frames {
            if seq == last_seq {
                continue;
            }
            last_seq = seq;
            let index = seq as usize - 1;
            let (Some(&put), Some(&round)) = (self.puts.get(index), self.round_of.get(index))
            else {
                continue;
            };
            if index < first_command || received_ns < put {
                continue;
            }
            let a = received_ns as i64 - put as i64;
            arrival.push(a);
            if let Some(raw) = s.raw.get(&round) {
                added.push(a - raw);
            }
        }
        eprintln!(
            "bench slow-readers: phase {name} done, {} frames, {lost} lost",
            frames.len()
        );
        Ok(Phase {
            name,
            frames: frames.len() as u64,
            max_delay_ns,
            lost,
            arrival,
            added,
        })
    }

    /// An e-stop sent from behind the slow link: put → the robot's callback, ns.
    fn estop(&mut self, slow: &zenoh::Session) -> Result<Option<i64>, String> {
        let put = monotonic_now_ns();
        self.puts.push(put);
        self.round_of.push(u64::MAX);
        send(slow, self.keys, &Command::Mode(Mode::Estop))?;
        let want = self.puts.len() as u64;
        let deadline = Instant::now() + Duration::from_secs(10);
        while Instant::now() < deadline {
            let found = self.seen.lock().ok().and_then(|s| {
                s.frames
                    .iter()
                    .rev()
                    .find(|f| f.1 >= want)
                    .map(|f| f.2 as i64 - put as i64)
            });
            if found.is_some() {
                return Ok(found);
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        Ok(None)
    }
}

fn report(
    o: &SlowReaderOptions,
    phases: &[Phase],
    estop_ns: Option<i64>,
    slow_samples: u64,
    forwarded: u64,
) -> Section {
    let mut s = Section::new(
        "slow_readers",
        format!(
            "slow readers: 3 phases of {:.0} s, robot at {} Hz in-process, healthy peer and commands on loopback",
            o.seconds, o.rate_hz
        ),
    );
    let mut details = serde_json::Map::new();
    for p in phases {
        let (a, d) = (Summary::of_ns(&p.arrival), Summary::of_ns(&p.added));
        let pick = |x: Option<Summary>, f: fn(&Summary) -> f64| x.as_ref().map(f);
        let key = |k: &str| format!("{}_{k}", p.name);
        s.figure(
            Figure::new(
                &key("lost"),
                &format!("{}: healthy reader frames lost", p.name),
                Some(p.lost as f64),
                "",
            )
            .at_most(0.0),
        );
        s.figure(Figure::new(
            &key("arrival_p50_us"),
            &format!("{}: command put -> robot callback p50", p.name),
            pick(a, |x| x.p50_us),
            "us",
        ));
        s.figure(Figure::new(
            &key("arrival_p99_us"),
            &format!("{}: command put -> robot callback p99", p.name),
            pick(a, |x| x.p99_us),
            "us",
        ));
        s.figure(Figure::new(
            &key("added_p50_us"),
            &format!("{}: command minus paired raw put p50", p.name),
            pick(d, |x| x.p50_us),
            "us",
        ));
        s.figure(Figure::new(
            &key("added_p99_us"),
            &format!("{}: command minus paired raw put p99", p.name),
            pick(d, |x| x.p99_us),
            "us",
        ));
        details.insert(p.name.into(), json!({"frames": p.frames, "lost": p.lost, "max_delay_ms": p.max_delay_ns as f64 * 1e-6, "commands": p.arrival.len(), "paired": p.added.len()}));
    }
    let p99 = |p: &Phase| Summary::of_ns(&p.arrival).map(|x| x.p99_us);
    if let (Some(alone), Some(slow), Some(frozen)) =
        (p99(&phases[0]), p99(&phases[2]), p99(&phases[1]))
    {
        s.figure(Figure::new(
            "frozen_over_alone_p99",
            "command p99, frozen reader / alone",
            Some(frozen / alone),
            "",
        ));
        s.figure(Figure::new(
            "slow_over_alone_p99",
            "command p99, slow reader / alone",
            Some(slow / alone),
            "",
        ));
    }
    s.figure(Figure::new(
        "estop_over_slow_link_us",
        "e-stop from behind the slow link: put -> robot callback",
        estop_ns.map(|ns| ns as f64 / 1000.0),
        "us",
    ));
    s.detail("phases", serde_json::Value::Object(details));
    s.detail("slow_reader", json!({"samples": slow_samples, "bytes_through_link": forwarded, "link_bytes_s": SLOW_LINK_BYTES_S}));
    s.note("loss is counted by tick numbers of telemetry/cpg; raw and command puts share the command's quality of service");
    s
}
