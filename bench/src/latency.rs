//! `bench latency`: from a put on the operator side to the tick that applies it, beside raw
//! Zenoh put → callback latency over the same sessions in the same run.
//!
//! One robot runs in-process (so one CLOCK_MONOTONIC for everything); a peer session plays
//! the operator. Each round puts a timestamp on a scratch key (a plain subscriber on the
//! robot's own session answers it: raw Zenoh), then a postcard `cmd/frequency`, both with the
//! command's quality of service (`stoch_protocol::qos`). The robot's
//! `telemetry/cpg` says when each command arrived at its callback and which tick applied it.

use super::operator::{free_port, send, session, wait_for_robots};
use super::report::{Figure, Section};
use super::stats::Summary;
use serde_json::json;
use std::sync::{Arc, Mutex};
use std::time::Duration;
use stoch_hardware::HardwareKind;
use stoch_protocol::{Command, CpgFrame, Format, Keys, TelemetryKind, WireMessage};
use stoch_robot::config::RobotConfig;
use stoch_robot::launch;
use stoch_robot::node::commands::NodeShared;
use stoch_robot::runtime::clock::monotonic_now_ns;
use stoch_robot::runtime::mailbox::{mailbox, DesiredState};
use zenoh::Wait;

#[derive(Clone, Copy, Debug)]
pub struct LatencyOptions {
    pub seconds: f64,
    pub rate_hz: f64,
}

const WARM_UP_ROUNDS: usize = 10;

/// A cpg frame whose command count differs from the previous frame's.
#[derive(Clone, Copy, Debug)]
struct Applied {
    seq: u64,
    received_ns: u64,
    stamp_ns: u64,
    previous_stamp_ns: u64,
}

#[derive(Default)]
struct Frames {
    last_seq: u64,
    last_stamp_ns: u64,
    applied: Vec<Applied>,
}

/// Callback entry → mailbox written: the robot's decode, validation and merge, timed
/// in-process on the same payloads.
fn processing_ns(rounds: usize) -> Vec<i64> {
    let (writer, _reader) = mailbox(DesiredState::default());
    let shared = NodeShared::new(writer);
    let keys = Keys::new("bench").expect("a valid constant id");
    let commands = [Command::Frequency(1.0), Command::Frequency(1.1)];
    let encoded: Vec<(String, &str, Vec<u8>)> = commands
        .iter()
        .map(|c| {
            let bytes = c.encode(Format::Postcard).unwrap_or_default();
            (keys.cmd(c.kind()), c.encoding(Format::Postcard), bytes)
        })
        .collect();
    (0..rounds)
        .map(|i| {
            let (key, encoding, bytes) = &encoded[i % 2];
            let start = monotonic_now_ns();
            shared.on_command(key, Some(encoding), std::hint::black_box(bytes));
            (monotonic_now_ns() - start) as i64
        })
        .collect()
}

pub fn run(options: &LatencyOptions) -> Section {
    match measure(options) {
        Ok(s) => s,
        Err(e) => Section::failed("latency", e),
    }
}

fn measure(o: &LatencyOptions) -> Result<Section, String> {
    let InProcessRobot {
        robot,
        keys,
        robot_session,
        client,
        ..
    } = InProcessRobot::start("bench-latency", o.rate_hz, None)?;

    // Raw samples: (round, slot, ns). Slot 0 pairs with the command; slots 1 and 2 are an
    // A/A control on two scratch keys, to show what the pairing method reads for no difference.
    let raw = Arc::new(Mutex::new(Vec::<(u64, u64, i64)>::new()));
    let scratch = format!("stoch/{}/bench/raw", keys.robot_id());
    let scratch2 = format!("stoch/{}/bench/raw2", keys.robot_id());
    let declare_raw = |key: &str| {
        let raw_cb = raw.clone();
        robot_session
            .declare_subscriber(key.to_string())
            .callback(move |sample| {
                let now = monotonic_now_ns();
                let bytes = sample.payload().to_bytes();
                let word = |at: usize| {
                    let b = bytes.get(at..at + 8)?;
                    Some(u64::from_le_bytes(<[u8; 8]>::try_from(b).ok()?))
                };
                if let (Some(put_ns), Some(round), Some(slot)) = (word(0), word(8), word(16)) {
                    if let Ok(mut v) = raw_cb.lock() {
                        v.push((round, slot, now as i64 - put_ns as i64));
                    }
                }
            })
            .wait()
            .map_err(|e| format!("cannot subscribe to {key}: {e}"))
    };
    let _raw_sub = declare_raw(&scratch)?;
    let _raw2_sub = declare_raw(&scratch2)?;
    let frames = Arc::new(Mutex::new(Frames::default()));
    let frames_cb = frames.clone();
    let _cpg_sub = client
        .declare_subscriber(keys.telemetry(TelemetryKind::Cpg))
        .callback(move |sample| {
            let encoding = sample.encoding().to_string();
            let Ok(frame) = CpgFrame::decode(Some(&encoding), &sample.payload().to_bytes()) else {
                return;
            };
            if let Ok(mut f) = frames_cb.lock() {
                if frame.command_seq != f.last_seq {
                    let previous_stamp_ns = f.last_stamp_ns;
                    f.applied.push(Applied {
                        seq: frame.command_seq,
                        received_ns: frame.command_received_ns,
                        stamp_ns: frame.stamp_ns,
                        previous_stamp_ns,
                    });
                    f.last_seq = frame.command_seq;
                }
                f.last_stamp_ns = frame.stamp_ns;
            }
        })
        .wait()
        .map_err(|e| format!("cannot subscribe to cpg telemetry: {e}"))?;
    std::thread::sleep(Duration::from_millis(300));

    // One command per round, spaced beyond a period so each has its own applying tick; the
    // spacing varies so arrivals fall at every phase of the tick.
    let period_ms = 1000.0 / o.rate_hz;
    let spacing_ms = (2.5 * period_ms).max(50.0);
    let rounds = WARM_UP_ROUNDS + (o.seconds * 1000.0 / (spacing_ms + 6.0)).ceil() as usize;
    let mut put_ns = Vec::with_capacity(rounds);
    let start = std::time::Instant::now();
    let mut next_line = 1.0;
    for i in 0..rounds {
        // The raw put and the command go back to back, in alternating order, so both meet
        // the same conditions on a shared machine.
        let raw_put = |key: &str, slot: u64| -> Result<(), String> {
            let mut payload = monotonic_now_ns().to_le_bytes().to_vec();
            payload.extend_from_slice(&(i as u64).to_le_bytes());
            payload.extend_from_slice(&slot.to_le_bytes());
            // The command's own quality of service, so that the pair differs only in the
            // robot's handling (a default put is batched, at a lower priority).
            let q = stoch_protocol::Qos::of_command(stoch_protocol::CommandKind::Frequency);
            client
                .put(key, payload)
                .priority(stoch_protocol::zenoh_qos::priority(q))
                .congestion_control(stoch_protocol::zenoh_qos::congestion(q))
                .express(q.express)
                .wait()
                .map_err(|e| format!("put failed: {e}"))
        };
        let command = Command::Frequency(if i % 2 == 0 { 1.0 } else { 1.1 });
        if i % 2 == 0 {
            raw_put(&scratch, 0)?;
        }
        put_ns.push(monotonic_now_ns());
        send(&client, &keys, &command)?;
        if i % 2 == 1 {
            raw_put(&scratch, 0)?;
        }
        std::thread::sleep(Duration::from_millis(3));
        let a_a = [(&scratch, 1), (&scratch2, 2)];
        for (key, slot) in if i % 2 == 0 { a_a } else { [a_a[1], a_a[0]] } {
            raw_put(key, slot)?;
        }
        let jitter_ms = (i * 7 % 13) as f64;
        std::thread::sleep(Duration::from_secs_f64((spacing_ms + jitter_ms) / 1000.0));
        if start.elapsed().as_secs_f64() >= next_line {
            eprintln!(
                "bench latency: {:.0}/{:.0} s, {i} commands",
                next_line, o.seconds
            );
            next_line += 1.0;
        }
    }
    std::thread::sleep(Duration::from_secs_f64(3.0 * period_ms / 1000.0 + 0.1));
    drop(_cpg_sub);
    drop(_raw_sub);
    drop(_raw2_sub);
    let _ = client.close().wait();
    let _ = robot.stop();

    let raw = raw.lock().map(|v| v.clone()).unwrap_or_default();
    let applied = frames.lock().map(|f| f.applied.clone()).unwrap_or_default();
    let processing = processing_ns(20_000);
    Ok(report(o, &put_ns, &raw, &applied, &processing))
}

fn report(
    o: &LatencyOptions,
    put_ns: &[u64],
    raw: &[(u64, u64, i64)],
    applied: &[Applied],
    processing: &[i64],
) -> Section {
    let (mut arrival, mut to_tick, mut wait, mut missed, mut unmatched) =
        (vec![], vec![], vec![], 0, 0);
    let of_slot = |want: u64| -> std::collections::BTreeMap<u64, i64> {
        raw.iter()
            .filter(|(_, slot, _)| *slot == want)
            .map(|(round, _, ns)| (*round, *ns))
            .collect()
    };
    let (raw_of, first_key, second_key) = (of_slot(0), of_slot(1), of_slot(2));
    let mut control: [Vec<i64>; 2] = [vec![], vec![]];
    for (round, a) in first_key.range(WARM_UP_ROUNDS as u64..) {
        if let Some(b) = second_key.get(round) {
            control[(round % 2) as usize].push(b - a);
        }
    }
    // Differences per round, by order: [raw put first, command first].
    let mut paired: [Vec<i64>; 2] = [vec![], vec![]];
    for a in applied {
        let Some(&put) = usize::try_from(a.seq)
            .ok()
            .and_then(|k| put_ns.get(k.wrapping_sub(1)))
        else {
            unmatched += 1;
            continue;
        };
        if (a.seq as usize) <= WARM_UP_ROUNDS || a.received_ns < put {
            unmatched += usize::from(a.received_ns < put);
            continue;
        }
        arrival.push(a.received_ns as i64 - put as i64);
        if let Some(r) = raw_of.get(&(a.seq - 1)) {
            paired[((a.seq - 1) % 2) as usize].push(a.received_ns as i64 - put as i64 - r);
        }
        to_tick.push(a.stamp_ns as i64 - put as i64);
        wait.push(a.stamp_ns as i64 - a.received_ns as i64);
        if a.previous_stamp_ns >= a.received_ns {
            missed += 1;
        }
    }
    let raw: Vec<i64> = raw_of
        .range(WARM_UP_ROUNDS as u64..)
        .map(|(_, ns)| *ns)
        .collect();
    let (d_raw_first, d_cmd_first) = (Summary::of_ns(&paired[0]), Summary::of_ns(&paired[1]));
    let (r, ar, p, t, w) = (
        Summary::of_ns(&raw),
        Summary::of_ns(&arrival),
        Summary::of_ns(processing),
        Summary::of_ns(&to_tick),
        Summary::of_ns(&wait),
    );
    let mut s = Section::new(
        "latency",
        format!(
            "command latency: {} commands over {:.0} s, robot at {} Hz in-process, operator a peer on loopback",
            arrival.len(),
            o.seconds,
            o.rate_hz
        ),
    );
    let f = |x: Option<Summary>, pick: fn(&Summary) -> f64| x.as_ref().map(pick);
    s.figure(Figure::new(
        "raw_p50_us",
        "raw zenoh put -> callback p50",
        f(r, |x| x.p50_us),
        "us",
    ));
    s.figure(Figure::new(
        "raw_p99_us",
        "raw zenoh put -> callback p99",
        f(r, |x| x.p99_us),
        "us",
    ));
    s.figure(Figure::new(
        "arrival_p50_us",
        "put -> robot command callback p50",
        f(ar, |x| x.p50_us),
        "us",
    ));
    s.figure(Figure::new(
        "arrival_p99_us",
        "put -> robot command callback p99",
        f(ar, |x| x.p99_us),
        "us",
    ));
    s.figure(Figure::new(
        "processing_p50_us",
        "decode+validate+mailbox p50",
        f(p, |x| x.p50_us),
        "us",
    ));
    s.figure(Figure::new(
        "processing_p99_us",
        "decode+validate+mailbox p99",
        f(p, |x| x.p99_us),
        "us",
    ));
    // Per round, the command and the raw put went back to back: their difference cancels
    // what the shared machine did to both. The second of the two waits a little behind the
    // first, so the order alternates and the two orders are averaged (an ABBA design). The
    // robot's own processing comes on top.
    let added = |pick: fn(&Summary) -> f64| match (d_raw_first, d_cmd_first, p) {
        (Some(a), Some(b), Some(p)) => Some(0.5 * (pick(&a) + pick(&b)) + pick(&p)),
        _ => None,
    };
    let (c0, c1) = (Summary::of_ns(&control[0]), Summary::of_ns(&control[1]));
    let floor = |pick: fn(&Summary) -> f64| c0.zip(c1).map(|(a, b)| 0.5 * (pick(&a) + pick(&b)));
    let by_order =
        |d: Option<Summary>| d.map(|d| json!({"p50": d.p50_us, "p99": d.p99_us, "n": d.count}));
    s.detail(
        "paired_difference_us",
        json!({"raw_first": by_order(d_raw_first), "command_first": by_order(d_cmd_first),
               "control_first_key_first": by_order(c0), "control_second_key_first": by_order(c1)}),
    );
    let unpaired = |pick: fn(&Summary) -> f64| match (r, ar, p) {
        (Some(r), Some(a), Some(p)) => Some(pick(&a) - pick(&r) + pick(&p)),
        _ => None,
    };
    s.detail(
        "added_from_distributions_us",
        json!({"p50": unpaired(|x| x.p50_us), "p99": unpaired(|x| x.p99_us)}),
    );
    s.figure(
        Figure::new(
            "added_p50_us",
            "added to zenoh p50",
            added(|x| x.p50_us),
            "us",
        )
        .at_most(50.0),
    );
    s.figure(
        Figure::new(
            "added_p99_us",
            "added to zenoh p99",
            added(|x| x.p99_us),
            "us",
        )
        .at_most(50.0),
    );
    let label = "A/A control: raw vs raw, same pairing";
    s.figure(Figure::new(
        "control_p50_us",
        &format!("{label} p50"),
        floor(|x| x.p50_us),
        "us",
    ));
    s.figure(Figure::new(
        "control_p99_us",
        &format!("{label} p99"),
        floor(|x| x.p99_us),
        "us",
    ));
    s.figure(Figure::new(
        "to_tick_p50_us",
        "put -> applying tick p50",
        f(t, |x| x.p50_us),
        "us",
    ));
    s.figure(Figure::new(
        "to_tick_p99_us",
        "put -> applying tick p99",
        f(t, |x| x.p99_us),
        "us",
    ));
    s.figure(Figure::new(
        "to_tick_max_us",
        "put -> applying tick max",
        f(t, |x| x.max_us),
        "us",
    ));
    s.figure(Figure::new(
        "wait_p50_us",
        "arrival -> applying tick p50",
        f(w, |x| x.p50_us),
        "us",
    ));
    s.figure(Figure::new(
        "wait_max_us",
        "arrival -> applying tick max",
        f(w, |x| x.max_us),
        "us",
    ));
    s.figure(
        Figure::new(
            "missed_first_tick",
            "commands not applied by the first tick after arrival",
            Some(missed as f64),
            "",
        )
        .at_most(0.0),
    );
    s.note(
        "added = percentile of (put->arrival - raw put->callback) paired per round, mean of both orders, + decode/validate/mailbox time",
    );
    s.note(format!(
        "put -> applying tick includes waiting for the next tick (up to one period, {:.0} us); the target is on the added part",
        1e6 / o.rate_hz
    ));
    s.note("arrival -> tick can be slightly negative: a tick stamps its wake-up and reads the mailbox a few us later");
    if unmatched > 0 {
        s.note(format!(
            "{unmatched} cpg frames could not be matched to a put"
        ));
    }
    s.detail(
        "settings",
        json!({"rate_hz": o.rate_hz, "seconds": o.seconds, "warm_up_rounds": WARM_UP_ROUNDS,
        "raw_samples": raw.len(), "processing_samples": processing.len()}),
    );
    s
}

/// A robot launched in this process (one CLOCK_MONOTONIC for the robot and the bench), on the
/// simulated bus, listening on a free loopback port, with a client session that has seen it.
pub(crate) struct InProcessRobot {
    pub robot: launch::RunningRobot,
    pub keys: Keys,
    /// The robot's own session: subscribers on it see what the robot's callbacks see.
    pub robot_session: zenoh::Session,
    pub client: zenoh::Session,
    pub port: u16,
    pub endpoint: String,
}

impl InProcessRobot {
    /// `zenoh_file`, when given, is applied under the robot's `[zenoh]` keys.
    pub fn start(
        id: &str,
        rate_hz: f64,
        zenoh_file: Option<std::path::PathBuf>,
    ) -> Result<InProcessRobot, String> {
        let port = free_port()?;
        let endpoint = format!("tcp/127.0.0.1:{port}");
        let mut config = RobotConfig {
            robot_id: id.into(),
            rate_hz,
            ..RobotConfig::default()
        };
        config.zenoh.listen_only(vec![endpoint.clone()]);
        config.zenoh.config_file = zenoh_file;
        let hardware = launch::open_configured_hardware(&config, HardwareKind::Sim)
            .map_err(|e| format!("{e:#}"))?;
        let robot =
            launch::launch(&config, HardwareKind::Sim, hardware).map_err(|e| format!("{e:#}"))?;
        let keys = robot.keys().clone();
        let robot_session = robot
            .node()
            .ok_or("the robot has no zenoh node")?
            .session()
            .clone();
        let client = session("peer", &[], std::slice::from_ref(&endpoint))?;
        wait_for_robots(
            &client,
            std::slice::from_ref(&keys),
            Duration::from_secs(10),
        )?;
        Ok(InProcessRobot {
            robot,
            keys,
            robot_session,
            client,
            port,
            endpoint,
        })
    }
}
