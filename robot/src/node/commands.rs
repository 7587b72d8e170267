//! Commands in: decode by encoding, validate, check who sent them against who holds control,
//! merge into the desired state, hand to the loop.
//!
//! The merge happens under a mutex that only network threads take; the loop reads the result
//! from the wait-free mailbox, so a slow or hostile sender can never stall a tick.
//!
//! The state they merge into is [`NodeState`] (`commands/state.rs`); the authority commands (heartbeats
//! and `cmd/take-control`) change who holds control in `commands/control_handover.rs`.

use super::authority;
use crate::runtime::clock::monotonic_now_ns;
use stoch_protocol::status::{Event, EventKind, RejectReason};
use stoch_protocol::{decode_command_at, decode_sender, Command, CommandError, Gait};

// Children of `commands`, so what they share with it (`pub(super)`) stays inside it.
mod control_handover;
mod state;

pub use super::operators::MAX_OPERATORS;
pub use state::{AuthorityKey, NodeShared, NodeState};

impl NodeShared {
    /// Handles one command sample without an attachment (an anonymous sender).
    pub fn on_command(&self, key: &str, encoding: Option<&str>, payload: &[u8]) {
        self.on_command_from(key, encoding, None, payload);
    }

    /// Handles one command sample; `attachment` names the sender (see `decode_sender`).
    pub fn on_command_from(
        &self,
        key: &str,
        encoding: Option<&str>,
        attachment: Option<&[u8]>,
        payload: &[u8],
    ) {
        self.on_command_at(monotonic_now_ns(), key, encoding, attachment, payload);
    }

    /// [`NodeShared::on_command_from`] at a given monotonic time (tests inject it).
    pub fn on_command_at(
        &self,
        now_ns: u64,
        key: &str,
        encoding: Option<&str>,
        attachment: Option<&[u8]>,
        payload: &[u8],
    ) {
        let decoded = decode_command_at(key, encoding, payload).and_then(|command| {
            let sender = decode_sender(command.kind(), attachment)?;
            Ok((command, sender))
        });
        let events_before = {
            let mut state = self.lock();
            let before = state.pending_events.len();
            match decoded {
                Ok((command, sender)) => state.accept(command, sender, now_ns),
                Err(error) => state.reject_error(&error, now_ns),
            }
            before != state.pending_events.len()
        };
        if events_before {
            self.wake_publisher();
        }
    }

    /// The publisher thread's timer: a flood's summary once its window has closed.
    pub fn flush_rejections(&self, now_ns: u64) {
        let mut state = self.lock();
        let tick = state.last_tick;
        if let Some(summary) = state.rejections.summary(tick, now_ns) {
            state.push_event(summary);
        }
    }
}

impl NodeState {
    fn accept(&mut self, command: Command, sender: Option<String>, now_ns: u64) {
        match command {
            Command::Heartbeat(heartbeat) => return self.heartbeat(&heartbeat, now_ns),
            Command::TakeControl(operator) => {
                return self.take_control(&operator, sender.as_deref(), now_ns)
            }
            _ => {}
        }
        if let Err(holder) = self.control.permits(&command, sender.as_deref()) {
            let holder = holder.to_string();
            let key = command.kind().suffix();
            let message =
                authority::not_in_control(&self.robot_id, key, &holder, sender.as_deref());
            let who = (sender.as_deref(), Some(holder.as_str()));
            return self.reject(now_ns, key, RejectReason::NotInControl, who, message);
        }
        match &command {
            Command::Mode(mode) => self.desired.mode_requests.push(*mode),
            Command::Velocity(v) => {
                let gait = self.desired.setpoints.gait;
                if !self.velocity_gaits[gait.index()] {
                    let key = command.kind().suffix();
                    let message = format!(
                        "{key}: the {gait} gait has no velocity map; switch to a gait that has \
                         one ({}) or send frequency, amplitude and turn",
                        self.velocity_gait_names()
                    );
                    let holder = self.control.holder().map(str::to_string);
                    let who = (sender.as_deref(), holder.as_deref());
                    return self.reject(now_ns, key, RejectReason::OutOfRange, who, message);
                }
                self.desired.velocity = Some(*v);
            }
            setpoint => {
                self.desired.setpoints.apply(setpoint);
                self.leave_velocity_if(setpoint);
            }
        }
        self.count_accepted(now_ns);
    }

    fn velocity_gait_names(&self) -> String {
        let names: Vec<&str> = Gait::ALL
            .iter()
            .filter(|g| self.velocity_gaits[g.index()])
            .map(|g| g.name())
            .collect();
        if names.is_empty() {
            "none is configured".to_string()
        } else {
            names.join(", ")
        }
    }

    /// An explicit frequency, amplitude or turn returns to setpoints drive; a switch to a gait
    /// without a velocity map does too, with a notice.
    fn leave_velocity_if(&mut self, setpoint: &Command) {
        if self.desired.velocity.is_none() {
            return;
        }
        match setpoint {
            Command::Frequency(_) | Command::Amplitude(_) | Command::Turn(_) => {
                self.desired.velocity = None;
            }
            Command::Gait(gait) if !self.velocity_gaits[gait.index()] => {
                self.desired.velocity = None;
                let message = format!(
                    "cmd/gait: the {gait} gait has no velocity map; back to setpoints drive \
                     (frequency {} Hz, amplitude {}, turn {})",
                    self.desired.setpoints.frequency_hz,
                    self.desired.setpoints.amplitude,
                    self.desired.setpoints.turn
                );
                let event = Event::new(
                    self.last_tick,
                    monotonic_now_ns(),
                    EventKind::Notice,
                    message,
                );
                self.push_event(event);
            }
            _ => {}
        }
    }

    pub(super) fn count_accepted(&mut self, now_ns: u64) {
        self.accepted += 1;
        self.desired.command_seq += 1;
        self.desired.command_received_ns = now_ns;
        self.publish();
    }

    fn reject_error(&mut self, error: &CommandError, now_ns: u64) {
        tracing::debug!("rejected a command: {error}");
        let event = Event::rejected(self.last_tick, now_ns, error);
        self.limit(now_ns, event);
    }

    pub(super) fn reject(
        &mut self,
        now_ns: u64,
        key: &str,
        reason: RejectReason,
        who: (Option<&str>, Option<&str>),
        message: String,
    ) {
        tracing::debug!("rejected a command: {message}");
        let event = Event::rejection(self.last_tick, now_ns, key, reason, who, message);
        self.limit(now_ns, event);
    }

    /// Counts a rejection and sends its event unless a flood is being limited.
    fn limit(&mut self, now_ns: u64, event: Event) {
        self.rejected += 1;
        if let Some(summary) = self.rejections.summary(self.last_tick, now_ns) {
            self.push_event(summary);
        }
        if self.rejections.admit(now_ns) {
            self.push_event(event);
        }
    }
}
