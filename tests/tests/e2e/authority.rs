//! Control authority across processes: a `stoch-robot` process and two operators in raw zenoh
//! sessions of this test (tokens, heartbeats and commands named by their attachment). The
//! second operator's setpoints are rejected naming the holder and change nothing, its e-stop
//! works, its explicit take-over is reported in events and status; tokenless and replayed
//! heartbeats renew nothing.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use stoch_protocol::status::{ControlCause, EventDetail, RejectReason};
use stoch_protocol::{
    sender_attachment, Command, Format, Heartbeat, Keys, Message, Mode, RobotMode, Watchdog,
};
use stoch_tests::wait::Feed;
use stoch_tests::{unique_id, RobotProc, RobotSpec, TIMEOUT};
use zenoh::Wait;

use super::common::fast_safety;

/// Publishes `command` as `sender` (its attachment), postcard, blocking rather than dropping.
fn send_as(session: &zenoh::Session, keys: &Keys, sender: &str, command: &Command) {
    let bytes = command.encode(Format::Postcard).expect("encodes");
    session
        .put(keys.cmd(command.kind()), bytes)
        .encoding(command.encoding(Format::Postcard))
        .attachment(sender_attachment(sender))
        .congestion_control(zenoh::qos::CongestionControl::Block)
        .wait()
        .expect("put");
}

/// Heartbeats from `operator` at 10 Hz on a thread until dropped; `seq` advances unless
/// `replay` (then the same heartbeat is sent over and over).
struct Heartbeats {
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Heartbeats {
    fn start(session: &zenoh::Session, keys: &Keys, operator: &str, replay: bool) -> Heartbeats {
        let (session, keys, operator) = (session.clone(), keys.clone(), operator.to_string());
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let thread = std::thread::spawn(move || {
            let mut seq = 1;
            while !flag.load(Ordering::Relaxed) {
                let hb = Command::Heartbeat(Heartbeat {
                    operator: operator.clone(),
                    seq,
                });
                send_as(&session, &keys, &operator, &hb);
                if !replay {
                    seq += 1;
                }
                std::thread::sleep(Duration::from_millis(100));
            }
        });
        Heartbeats {
            stop,
            thread: Some(thread),
        }
    }
}

impl Drop for Heartbeats {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn event_where(events: &Feed, what: &str, want: impl Fn(&EventDetail) -> bool) -> String {
    events
        .until(TIMEOUT, what, |r| match &r.message {
            Message::Event(e) if e.detail.as_ref().is_some_and(&want) => Some(e.message.clone()),
            _ => None,
        })
        .1
}

#[test]
fn a_second_operator_is_refused_can_estop_and_can_take_control() {
    let robot = RobotProc::start(RobotSpec::peer(&unique_id("auth")).with_config(&fast_safety()));
    let keys = robot.keys.clone();
    let observer = robot.observe();
    let status = Feed::status(&observer, &keys);
    let events = Feed::new(&observer, &keys.events());
    let (a, b) = (unique_id("laptop"), unique_id("tablet"));
    let op_a = robot.observe();
    let op_b = robot.observe();
    let _token_a = op_a
        .liveliness()
        .declare_token(keys.operator(&a).expect("id"))
        .wait()
        .expect("token");
    let _token_b = op_b
        .liveliness()
        .declare_token(keys.operator(&b).expect("id"))
        .wait()
        .expect("token");
    let _beats_a = Heartbeats::start(&op_a, &keys, &a, false);
    status.status_until(TIMEOUT, "control for a", |s| {
        s.controlled_by.as_deref() == Some(a.as_str()) && s.watchdog == Watchdog::Ok
    });
    send_as(&op_a, &keys, &a, &Command::Mode(Mode::Walk));
    status.status_until(TIMEOUT, "walking for a", |s| s.mode == RobotMode::Walk);
    let beats_b = Heartbeats::start(&op_b, &keys, &b, false);
    status.status_until(TIMEOUT, "b listed with a token", |s| {
        s.operators
            .iter()
            .any(|o| o.id == b && o.token_present && o.heartbeats > 0)
    });

    // b's setpoint: rejected, naming a; nothing changes.
    send_as(&op_b, &keys, &b, &Command::Frequency(0.5));
    let sentence = event_where(&events, "b's rejection", |d| {
        matches!(
            d,
            EventDetail::Rejected {
                reason: RejectReason::NotInControl,
                ..
            }
        )
    });
    let robot_id = robot.id();
    assert_eq!(
        sentence,
        format!("cmd/frequency: {robot_id} is controlled by {a}; take control to drive it")
    );
    let (_, s) = status.status_until(TIMEOUT, "a status after the rejection", |s| {
        s.rejected_commands > 0
    });
    assert_eq!((s.frequency_hz, s.mode), (2.0, RobotMode::Walk), "{s:?}");

    // b takes control explicitly: reported in events and status; the walk goes on.
    send_as(&op_b, &keys, &b, &Command::TakeControl(b.clone()));
    event_where(&events, "the take-over", |d| {
        *d == EventDetail::Control {
            from: Some(a.clone()),
            to: Some(b.clone()),
            cause: ControlCause::TakeControl,
        }
    });
    status.status_until(TIMEOUT, "control for b", |s| {
        s.controlled_by.as_deref() == Some(b.as_str())
            && s.mode == RobotMode::Walk
            && s.operators.iter().any(|o| o.id == b && o.holds_control)
    });

    // a, no longer in control, may still e-stop it.
    send_as(&op_a, &keys, &a, &Command::Mode(Mode::Estop));
    status.status_until(TIMEOUT, "e-stopped by a", |s| {
        s.mode == RobotMode::Estop && s.estop_latched
    });
    drop(beats_b);
}

#[test]
fn tokenless_and_replayed_heartbeats_renew_nothing() {
    let robot =
        RobotProc::start(RobotSpec::peer(&unique_id("auth-hb")).with_config(&fast_safety()));
    let keys = robot.keys.clone();
    let observer = robot.observe();
    let status = Feed::status(&observer, &keys);
    let script = robot.observe();
    let id = unique_id("script");
    // Without a token: listed, counted, never in control, the watchdog never ok.
    let beats = Heartbeats::start(&script, &keys, &id, false);
    let (_, s) = status.status_until(TIMEOUT, "the tokenless sender listed", |s| {
        s.operators.iter().any(|o| o.id == id && o.heartbeats >= 5)
    });
    assert_eq!((s.controlled_by, s.watchdog), (None, Watchdog::NoOperator));
    drop(beats);
    // With a token, one heartbeat replayed: control once, then the lease lapses.
    let _token = script
        .liveliness()
        .declare_token(keys.operator(&id).expect("id"))
        .wait()
        .expect("token");
    let _replay = Heartbeats::start(&script, &keys, &id, true);
    status.status_until(TIMEOUT, "control for the replayer", |s| {
        s.controlled_by.as_deref() == Some(id.as_str())
    });
    let (_, s) = status.status_until(TIMEOUT, "the lapse", |s| {
        s.watchdog == Watchdog::OperatorLostStand && s.controlled_by.is_none()
    });
    let listed = s.operators.iter().find(|o| o.id == id).expect("listed");
    assert!(listed.stale_heartbeats > 0, "{listed:?}");
}
