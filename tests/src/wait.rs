//! Waiting on the wire: a robot's liveliness before the first send, decoded subscriptions whose
//! every receive has a deadline, and publishing commands as the operator does.

use std::sync::mpsc::{self, Receiver};
use std::time::{Duration, Instant};

use stoch_protocol::{decode, Command, Format, Keys, Message, Status};
use zenoh::{Session, Wait};

use crate::TIMEOUT;

/// Blocks until `session` sees the robot's liveliness token `stoch/<id>/alive`.
pub fn wait_for_robot(session: &Session, keys: &Keys) {
    let deadline = Instant::now() + TIMEOUT;
    while Instant::now() < deadline {
        let replies = session
            .liveliness()
            .get(keys.alive())
            .timeout(Duration::from_millis(500))
            .wait()
            .unwrap_or_else(|e| panic!("liveliness query: {e}"));
        if let Ok(Some(reply)) = replies.recv_timeout(Duration::from_millis(600)) {
            if reply.result().is_ok() {
                return;
            }
        }
    }
    panic!(
        "robot {} never appeared within {TIMEOUT:?}",
        keys.robot_id()
    );
}

/// One decoded sample and when it arrived.
#[derive(Clone, Debug)]
pub struct Received {
    pub at: Instant,
    pub key: String,
    pub message: Message,
}

/// A subscription whose samples are decoded by the protocol's one decoder and queued (never
/// blocking zenoh); a sample that does not decode fails the test when it is received.
pub struct Feed {
    rx: Receiver<Result<Received, String>>,
    _subscriber: zenoh::pubsub::Subscriber<()>,
}

impl Feed {
    pub fn new(session: &Session, key_expr: &str) -> Feed {
        let (tx, rx) = mpsc::channel();
        let subscriber = session
            .declare_subscriber(key_expr)
            .callback(move |sample| {
                let key = sample.key_expr().as_str().to_string();
                let encoding = sample.encoding().to_string();
                let payload = sample.payload().to_bytes();
                let item = decode(&key, Some(&encoding), &payload)
                    .map(|message| Received {
                        at: Instant::now(),
                        key: key.clone(),
                        message,
                    })
                    .map_err(|e| format!("{key}: {e}"));
                let _ = tx.send(item);
            })
            .wait()
            .unwrap_or_else(|e| panic!("subscribe to {key_expr}: {e}"));
        Feed {
            rx,
            _subscriber: subscriber,
        }
    }

    /// The robot's status.
    pub fn status(session: &Session, keys: &Keys) -> Feed {
        Feed::new(session, &keys.status())
    }

    /// The next message before `deadline`, if any.
    pub fn next(&self, deadline: Instant) -> Option<Received> {
        let left = deadline.saturating_duration_since(Instant::now());
        match self.rx.recv_timeout(left) {
            Ok(Ok(received)) => Some(received),
            Ok(Err(e)) => panic!("a sample did not decode: {e}"),
            Err(_) => None,
        }
    }

    /// Everything queued now.
    pub fn drain(&self) -> Vec<Received> {
        std::iter::from_fn(|| self.next(Instant::now())).collect()
    }

    /// The first message within `timeout` for which `pick` returns something; panics naming
    /// `what` otherwise.
    pub fn until<T>(
        &self,
        timeout: Duration,
        what: &str,
        mut pick: impl FnMut(&Received) -> Option<T>,
    ) -> (Instant, T) {
        let deadline = Instant::now() + timeout;
        let mut last = None;
        while let Some(received) = self.next(deadline) {
            if let Some(found) = pick(&received) {
                return (received.at, found);
            }
            last = Some(received.message);
        }
        panic!("no {what} within {timeout:?}; last message {last:?}");
    }

    /// The first status within `timeout` that satisfies `wanted`.
    pub fn status_until(
        &self,
        timeout: Duration,
        what: &str,
        mut wanted: impl FnMut(&Status) -> bool,
    ) -> (Instant, Status) {
        self.until(timeout, what, |r| match &r.message {
            Message::Status(s) if wanted(s) => Some(s.clone()),
            _ => None,
        })
    }
}

/// Publishes a command in postcard, as the operator does.
pub fn send(session: &Session, keys: &Keys, command: &Command) {
    let bytes = command
        .encode(Format::Postcard)
        .unwrap_or_else(|e| panic!("{command:?} encodes: {e}"));
    put(
        session,
        &keys.cmd(command.kind()),
        Some(command.encoding(Format::Postcard)),
        bytes,
    );
}

/// Publishes raw bytes on `key`, with an encoding string or none.
pub fn put(session: &Session, key: &str, encoding: Option<&str>, bytes: Vec<u8>) {
    // Block, not zenoh's default drop-after-1-ms: a test's one put must not vanish under load.
    let put = session
        .put(key, bytes)
        .congestion_control(zenoh::qos::CongestionControl::Block);
    match encoding {
        Some(e) => put.encoding(e).wait(),
        None => put.wait(),
    }
    .unwrap_or_else(|e| panic!("put on {key}: {e}"));
}

/// A liveliness token seen from one session: when it appeared (`true`) or went away (`false`).
pub struct TokenWatch {
    rx: Receiver<(Instant, bool)>,
    _subscriber: zenoh::pubsub::Subscriber<()>,
}

impl TokenWatch {
    /// Watches `key` (with history: a token already there shows as appearing).
    pub fn new(session: &Session, key: &str) -> TokenWatch {
        let (tx, rx) = mpsc::channel();
        let subscriber = session
            .liveliness()
            .declare_subscriber(key)
            .history(true)
            .callback(move |sample| {
                let present = sample.kind() == zenoh::sample::SampleKind::Put;
                let _ = tx.send((Instant::now(), present));
            })
            .wait()
            .unwrap_or_else(|e| panic!("liveliness subscriber on {key}: {e}"));
        TokenWatch {
            rx,
            _subscriber: subscriber,
        }
    }

    /// The next change before `deadline`, if any.
    pub fn next(&self, deadline: Instant) -> Option<(Instant, bool)> {
        let left = deadline.saturating_duration_since(Instant::now());
        self.rx.recv_timeout(left).ok()
    }

    /// When the token next reaches `present`; panics after `timeout`.
    pub fn until(&self, timeout: Duration, present: bool) -> Instant {
        let deadline = Instant::now() + timeout;
        while let Some((at, now_present)) = self.next(deadline) {
            if now_present == present {
                return at;
            }
        }
        let what = if present { "appear" } else { "go away" };
        panic!("the token did not {what} within {timeout:?}");
    }
}
