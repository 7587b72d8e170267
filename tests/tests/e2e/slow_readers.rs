//! Slow readers cannot slow anyone else, and commands go first (`stoch_protocol::qos`).
//!
//! A robot process at 50 Hz with a healthy reader that counts `telemetry/joints` by tick
//! number, beside a reader that stops reading (a `watch` process frozen with SIGSTOP,
//! [`frozen`]) or that reads through a link paced to 8 KB/s ([`slow_link`]). The healthy reader
//! loses no frame, its frames keep arriving, the loop misses no more ticks than the machine's
//! own stalls cost a thread beside it, and a command (an e-stop over the slow link itself) is
//! applied.

mod frozen;
mod slow_link;
mod ticks;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use stoch_protocol::zenoh_qos as qos;
use stoch_protocol::{Command, Format, Heartbeat, Keys, LoopHealth, Message, Qos, TelemetryKind};
use stoch_tests::procs::temp_file;
use stoch_tests::{unique_id, Feed, RobotProc, RobotSpec, TIMEOUT};
use tempfile::NamedTempFile;
use zenoh::{Session, Wait};

use super::hostile::probe::StallProbe;
use ticks::TickCounter;

/// How long the healthy reader's frames may take from their tick to its callback while the
/// other reader is stuck. Zenoh's blocking back-pressure held every reader for its 5 s
/// `wait_before_close`; this machine's own stalls are a few hundred ms.
const MAX_DELAY_S: f64 = 2.5;

/// The robot's TCP send buffers (the kernel doubles it). Left to itself Linux grows a loopback
/// socket's buffer up to 4 MiB, which a stuck reader would take minutes to fill before zenoh's
/// own queue for it did (and zenoh's 10 s lease closes a frozen reader's link first); bounded,
/// the queue fills within seconds, as behind a real slow link whose buffers are small.
const ROBOT_SNDBUF: &str = "{ transport: { link: { tcp: { so_sndbuf: 16384 } } } }";

/// Publishes `command` in postcard with its key's quality of service, as the operator does,
/// naming `sender` in the attachment (as an operator holding control must).
pub fn send(session: &Session, keys: &Keys, command: &Command, sender: Option<&str>) {
    let bytes = command
        .encode(Format::Postcard)
        .unwrap_or_else(|e| panic!("{command:?} encodes: {e}"));
    let qos = Qos::of_command(command.kind());
    session
        .put(keys.cmd(command.kind()), bytes)
        .encoding(command.encoding(Format::Postcard))
        .priority(qos::priority(qos))
        .congestion_control(qos::congestion(qos))
        .express(qos.express)
        .attachment(sender.map(stoch_protocol::sender_attachment))
        .wait()
        .unwrap_or_else(|e| panic!("put {command:?}: {e}"));
}

/// The healthy side: an operator (token and heartbeats at 10 Hz, so it may command the robot)
/// and a reader counting frames, on one session connected straight to the robot.
pub struct Scene {
    pub robot: RobotProc,
    pub session: Session,
    pub ticks: TickCounter,
    pub status: Feed,
    pub health: Feed,
    /// The healthy side's operator id.
    pub operator: String,
    stop: Arc<AtomicBool>,
    _zenoh_config: NamedTempFile,
    heartbeats: Option<std::thread::JoinHandle<()>>,
    _token: zenoh::liveliness::LivelinessToken,
}

impl Scene {
    /// A robot whose TCP send buffers are bounded ([`ROBOT_SNDBUF`]), and the healthy side.
    pub fn start(prefix: &str) -> Scene {
        let zenoh_config = temp_file("json5", ROBOT_SNDBUF);
        let path = zenoh_config.path().to_string_lossy().into_owned();
        let spec = RobotSpec::peer(&unique_id(prefix)).with_args(&["--zenoh-config", &path]);
        let robot = RobotProc::start(spec);
        let (session, keys) = (robot.observe(), robot.keys.clone());
        let ticks = TickCounter::new(&session, &keys);
        let status = Feed::status(&session, &keys);
        let health = Feed::new(&session, &keys.telemetry(TelemetryKind::Loop));
        let operator = unique_id("op");
        let token = session
            .liveliness()
            .declare_token(keys.operator(&operator).expect("a valid operator id"))
            .wait()
            .unwrap_or_else(|e| panic!("the operator token: {e}"));
        let stop = Arc::new(AtomicBool::new(false));
        let (flag, beat_session, beat_keys) = (stop.clone(), session.clone(), keys.clone());
        let beat_operator = operator.clone();
        let heartbeats = std::thread::spawn(move || {
            let mut seq = 0;
            while !flag.load(Ordering::Relaxed) {
                seq += 1;
                let beat = Heartbeat {
                    operator: beat_operator.clone(),
                    seq,
                };
                let sender = Some(beat_operator.as_str());
                send(&beat_session, &beat_keys, &Command::Heartbeat(beat), sender);
                std::thread::sleep(Duration::from_millis(100));
            }
        });
        let first = ticks.past(0, TIMEOUT, "the healthy reader's first frame");
        eprintln!("healthy reader receiving from tick {}", first.last_tick);
        Scene {
            robot,
            session,
            ticks,
            status,
            health,
            operator,
            stop,
            _zenoh_config: zenoh_config,
            heartbeats: Some(heartbeats),
            _token: token,
        }
    }

    pub fn keys(&self) -> &Keys {
        &self.robot.keys
    }

    /// The first loop report received after `after` and stamped at least `min_stamp_ns`.
    pub fn loop_health(&self, after: Instant, min_stamp_ns: u64) -> LoopHealth {
        let pick = |r: &stoch_tests::wait::Received| match &r.message {
            Message::Loop(h) if r.at > after && h.stamp_ns >= min_stamp_ns => Some(*h),
            _ => None,
        };
        self.health.until(TIMEOUT, "a loop report", pick).1
    }
}

impl Drop for Scene {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(h) = self.heartbeats.take() {
            let _ = h.join();
        }
    }
}

/// A stretch of the test: loop reports at both ends, and the stall probe beside it.
pub struct Window {
    h0: LoopHealth,
    probe: StallProbe,
}

impl Window {
    pub fn open(scene: &Scene) -> Window {
        let h0 = scene.loop_health(Instant::now(), 0);
        Window {
            h0,
            probe: StallProbe::start(h0.rate_hz),
        }
    }

    /// Closes it: the loop neither dropped telemetry nor missed more ticks than the machine's
    /// own stalls cost the probe (plus a margin for stalls that hit one vCPU and not the
    /// other); returns the loop report at the end.
    pub fn close(self, scene: &Scene, spanned_s: f64) -> LoopHealth {
        let min_stamp_ns = self.h0.stamp_ns + (spanned_s * 1e9) as u64;
        let h1 = scene.loop_health(Instant::now(), min_stamp_ns);
        let probe_missed = self.probe.missed();
        let (h0, ticks) = (self.h0, h1.ticks - self.h0.ticks);
        let missed = h1.missed_ticks - h0.missed_ticks;
        eprintln!(
            "loop: {ticks} ticks, {missed} missed; the probe beside it missed {probe_missed}"
        );
        let allowed = 3 + probe_missed + (ticks + missed) / 20;
        assert!(
            missed <= allowed,
            "{missed} ticks missed (at most {allowed}): {h0:?} → {h1:?}"
        );
        assert_eq!(
            h1.telemetry_drops, h0.telemetry_drops,
            "the robot's telemetry ring overflowed: its publisher was held up"
        );
        h1
    }
}

/// Seconds from `from` to `to`.
pub fn secs(from: Instant, to: Instant) -> f64 {
    to.saturating_duration_since(from).as_secs_f64()
}
