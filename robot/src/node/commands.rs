//! Commands in: decode by encoding, validate, merge into the desired state, hand to the loop.
//!
//! The merge happens under a mutex that only network threads take; the loop reads the result
//! from the wait-free mailbox, so a slow or hostile sender can never stall a tick.

use crate::runtime::clock::monotonic_now_ns;
use crate::runtime::mailbox::{DesiredState, MailboxWriter};
use crate::safety::OperatorToken;
use std::collections::BTreeSet;
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};
use stoch_protocol::status::Event;
use stoch_protocol::{decode_command_at, Command, CommandError, Keys};
use zenoh::Wait;

/// What the network side knows and the loop does not need to.
pub struct NodeState {
    pub desired: DesiredState,
    mailbox: MailboxWriter,
    pub active_operator: Option<String>,
    operators_alive: BTreeSet<String>,
    operators_seen: BTreeSet<String>,
    pub accepted: u64,
    pub rejected: u64,
    /// Events for the publisher thread (rejections, operator changes).
    pub pending_events: Vec<Event>,
    pub last_tick: u64,
    rejections: RejectionLimiter,
}

/// Rejection events are limited to a burst per second, so a flood of bad commands cannot
/// become a flood of events; the rest are counted and summarised in one event when the next
/// window opens (the total is always in `status.rejected_commands`).
#[derive(Debug, Default)]
struct RejectionLimiter {
    window_start_ns: u64,
    in_window: u32,
    suppressed: u64,
}

const REJECTION_EVENTS_PER_S: u32 = 20;

impl RejectionLimiter {
    /// True if this rejection gets its own event.
    fn admit(&mut self, now_ns: u64) -> bool {
        if now_ns >= self.window_start_ns + 1_000_000_000 {
            self.window_start_ns = now_ns;
            self.in_window = 0;
        }
        self.in_window += 1;
        if self.in_window > REJECTION_EVENTS_PER_S {
            self.suppressed += 1;
            return false;
        }
        true
    }

    /// The summary of what the last windows suppressed, once.
    fn summary(&mut self, tick: u64, now_ns: u64) -> Option<Event> {
        if self.suppressed == 0 {
            return None;
        }
        let message = format!("{} more commands were rejected without an event of their own (more than {REJECTION_EVENTS_PER_S} a second)", self.suppressed);
        self.suppressed = 0;
        Some(Event {
            key: Some("cmd".into()),
            ..Event::new(
                tick,
                now_ns,
                stoch_protocol::status::EventKind::Rejected,
                message,
            )
        })
    }
}

/// Shared between the zenoh callbacks and the publisher thread.
pub struct NodeShared {
    state: Mutex<NodeState>,
    wake: OnceLock<std::thread::Thread>,
}

/// Events kept for the publisher when it falls behind; older ones are dropped.
const MAX_PENDING_EVENTS: usize = 1024;

impl NodeShared {
    pub fn new(mailbox: MailboxWriter) -> Self {
        NodeShared {
            state: Mutex::new(NodeState {
                desired: DesiredState::default(),
                mailbox,
                active_operator: None,
                operators_alive: BTreeSet::new(),
                operators_seen: BTreeSet::new(),
                accepted: 0,
                rejected: 0,
                pending_events: Vec::new(),
                last_tick: 0,
                rejections: RejectionLimiter::default(),
            }),
            wake: OnceLock::new(),
        }
    }

    pub(super) fn set_wake(&self, thread: std::thread::Thread) {
        let _ = self.wake.set(thread);
    }

    /// The state, even if a callback panicked while holding it (the data stays consistent:
    /// every update is a few assignments).
    pub fn lock(&self) -> MutexGuard<'_, NodeState> {
        self.state
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    fn wake_publisher(&self) {
        if let Some(thread) = self.wake.get() {
            thread.unpark();
        }
    }

    /// Handles one command sample.
    pub fn on_command(&self, key: &str, encoding: Option<&str>, payload: &[u8]) {
        let received_ns = monotonic_now_ns();
        let decoded = decode_command_at(key, encoding, payload);
        let mut state = self.lock();
        match decoded {
            Ok(command) => state.accept(command, received_ns),
            Err(error) => {
                state.reject(&error);
                drop(state);
                self.wake_publisher();
            }
        }
    }

    /// Records an operator token appearing or disappearing.
    pub fn operator_token(&self, operator: &str, present: bool) {
        let mut state = self.lock();
        if present {
            state.operators_seen.insert(operator.to_string());
            state.operators_alive.insert(operator.to_string());
        } else {
            state.operators_alive.remove(operator);
        }
        if state.active_operator.as_deref() == Some(operator) {
            let token = state.token_of(operator);
            state.desired.operator_token = token;
            state.publish();
        }
    }
}

impl NodeState {
    fn token_of(&self, operator: &str) -> OperatorToken {
        if self.operators_alive.contains(operator) {
            OperatorToken::Present
        } else if self.operators_seen.contains(operator) {
            OperatorToken::Gone
        } else {
            OperatorToken::Unknown
        }
    }

    fn publish(&mut self) {
        let desired = self.desired;
        self.mailbox.publish(desired);
    }

    fn accept(&mut self, command: Command, received_ns: u64) {
        match &command {
            Command::Heartbeat(heartbeat) => {
                if self.active_operator.as_deref() != Some(heartbeat.operator.as_str()) {
                    self.active_operator = Some(heartbeat.operator.clone());
                }
                self.desired.heartbeats += 1;
                self.desired.operator_token = self.token_of(&heartbeat.operator);
            }
            Command::Mode(mode) => {
                self.desired.mode_request = Some(*mode);
                self.desired.mode_request_seq += 1;
            }
            setpoint => {
                self.desired.setpoints.apply(setpoint);
            }
        }
        if !matches!(command, Command::Heartbeat(_)) {
            self.accepted += 1;
            self.desired.command_seq += 1;
            self.desired.command_received_ns = received_ns;
        }
        self.publish();
    }

    fn reject(&mut self, error: &CommandError) {
        self.rejected += 1;
        tracing::debug!("rejected a command: {error}");
        let now_ns = monotonic_now_ns();
        if !self.rejections.admit(now_ns) {
            return;
        }
        if let Some(summary) = self.rejections.summary(self.last_tick, now_ns) {
            self.pending_events.push(summary);
        }
        if self.pending_events.len() < MAX_PENDING_EVENTS {
            self.pending_events
                .push(Event::rejected(self.last_tick, now_ns, error));
        }
    }
}

/// Subscribes to `stoch/<id>/cmd/**`.
pub fn declare(
    session: &zenoh::Session,
    keys: &Keys,
    shared: Arc<NodeShared>,
) -> zenoh::Result<zenoh::pubsub::Subscriber<()>> {
    session
        .declare_subscriber(keys.cmd_all())
        .callback(move |sample| {
            let encoding = sample.encoding().to_string();
            let payload = sample.payload().to_bytes();
            shared.on_command(
                sample.key_expr().as_str(),
                Some(encoding.as_str()),
                &payload,
            );
        })
        .wait()
}
