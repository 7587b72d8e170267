//! Commands in: decode by encoding, validate, check who sent them against who holds control,
//! merge into the desired state, hand to the loop.
//!
//! The merge happens under a mutex that only network threads take; the loop reads the result
//! from the wait-free mailbox, so a slow or hostile sender can never stall a tick.

use super::authority::{self, Control};
use super::events::fault_of;
use super::operators::{Beat, OperatorTable};
use super::rejections::RejectionLimiter;
use crate::runtime::clock::monotonic_now_ns;
use crate::runtime::mailbox::{DesiredState, MailboxWriter};
use crate::runtime::record::LoopStatus;
use crate::safety::OperatorToken;
use std::sync::{Mutex, MutexGuard, OnceLock};
use stoch_protocol::status::{
    ControlCause, Event, EventDetail, EventKind, OperatorChange, RejectReason, Status, Watchdog,
};
use stoch_protocol::{
    decode_command_at, decode_sender, Command, CommandError, DriveMode, Gait, Heartbeat,
};

/// Which gaits of `config` have a velocity map, in `Gait::ALL` order.
fn velocity_gaits(config: &crate::core::config::VelocityConfig) -> [bool; Gait::ALL.len()] {
    Gait::ALL.map(|g| config.maps.contains_key(&g))
}

pub use super::operators::MAX_OPERATORS;

/// What the network side knows and the loop does not need to.
pub struct NodeState {
    pub desired: DesiredState,
    mailbox: MailboxWriter,
    robot_id: String,
    pub operators: OperatorTable,
    pub control: Control,
    pub accepted: u64,
    pub rejected: u64,
    /// Events for the publisher thread (rejections, operator and control changes).
    pub pending_events: Vec<Event>,
    pub last_tick: u64,
    rejections: RejectionLimiter,
    /// Which gaits have a velocity map (accept `cmd/velocity`), in `Gait::ALL` order.
    velocity_gaits: [bool; Gait::ALL.len()],
}

/// The part of `status` about authority that, when it changes, makes `status` go out at once.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct AuthorityKey {
    holder: Option<String>,
    operators: Vec<(String, bool)>,
}

/// Shared between the zenoh callbacks and the publisher thread.
pub struct NodeShared {
    state: Mutex<NodeState>,
    wake: OnceLock<std::thread::Thread>,
}

/// Events kept for the publisher when it falls behind; older ones are dropped.
const MAX_PENDING_EVENTS: usize = 1024;

impl NodeShared {
    /// A node for the default robot id (tests and benchmarks).
    pub fn new(mailbox: MailboxWriter) -> Self {
        NodeShared::for_robot(mailbox, stoch_protocol::DEFAULT_ROBOT_ID)
    }

    /// A node for robot `robot_id` (named in the sentences it sends).
    pub fn for_robot(mailbox: MailboxWriter, robot_id: &str) -> Self {
        NodeShared {
            state: Mutex::new(NodeState {
                desired: DesiredState::default(),
                mailbox,
                robot_id: robot_id.to_string(),
                operators: OperatorTable::default(),
                control: Control::default(),
                accepted: 0,
                rejected: 0,
                pending_events: Vec::new(),
                last_tick: 0,
                rejections: RejectionLimiter::default(),
                velocity_gaits: velocity_gaits(&crate::core::config::VelocityConfig::default()),
            }),
            wake: OnceLock::new(),
        }
    }

    /// Takes which gaits accept `cmd/velocity` from the robot's `[control.velocity]`.
    pub fn set_velocity_maps(&self, config: &crate::core::config::VelocityConfig) {
        self.lock().velocity_gaits = velocity_gaits(config);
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

    /// Records an operator token appearing or disappearing (ids validated like heartbeat ids).
    pub fn operator_token(&self, operator: &str, present: bool) {
        if stoch_protocol::validate_operator_id(operator).is_err() {
            tracing::debug!("ignored an operator token with an invalid id");
            return;
        }
        let changed = self.lock().token(operator, present);
        if changed {
            self.wake_publisher();
        }
    }

    /// What the loop reported at a tick: frees control when the holder's lease lapsed.
    pub fn on_loop_status(&self, status: &LoopStatus) {
        self.lock().lapse(status);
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
    pub fn robot_id(&self) -> &str {
        &self.robot_id
    }

    /// The operator holding control, if any.
    pub fn controlled_by(&self) -> Option<&str> {
        self.control.holder()
    }

    /// `status` for the loop's report at `(tick, stamp_ns)`, and what of it decides whether it
    /// changed (the counters do not, or every hostile command would republish it).
    pub fn status(&self, report: &LoopStatus, at: (u64, u64)) -> (Status, AuthorityKey) {
        let holder = self.control.holder().map(str::to_string);
        let operators = self.operators.states(holder.as_deref());
        let key = AuthorityKey {
            holder: holder.clone(),
            operators: operators
                .iter()
                .map(|o| (o.id.clone(), o.token_present))
                .collect(),
        };
        let mut status = Status {
            tick: at.0,
            stamp_ns: at.1,
            mode: report.mode,
            estop_latched: report.estop_latched,
            faults: report.faults.iter().map(fault_of).collect(),
            watchdog: report.watchdog,
            active_operator: holder.clone(),
            rejected_commands: self.rejected,
            accepted_commands: self.accepted,
            controlled_by: holder,
            applied: report.applied,
            operators,
            dropped_events: report.dropped_events,
            drive_mode: if report.velocity.is_some() {
                DriveMode::Velocity
            } else {
                DriveMode::Setpoints
            },
            velocity: report.velocity,
            ..Status::default()
        };
        status.set_setpoints(report.setpoints);
        (status, key)
    }

    /// How many operators are tracked (bounded by [`MAX_OPERATORS`]).
    pub fn tracked_operators(&self) -> usize {
        self.operators.len()
    }

    fn publish(&mut self) {
        self.desired.holder_epoch = self.control.epoch();
        let desired = self.desired;
        self.mailbox.publish(desired);
    }

    fn push_event(&mut self, event: Event) {
        if self.pending_events.len() < MAX_PENDING_EVENTS {
            self.pending_events.push(event);
        }
    }

    fn event(&mut self, kind: EventKind, message: String, detail: EventDetail) {
        let event = Event::with_detail(self.last_tick, monotonic_now_ns(), kind, message, detail);
        self.push_event(event);
    }

    fn token(&mut self, operator: &str, present: bool) -> bool {
        let holder = self.control.holder().map(str::to_string);
        if !self.operators.token(operator, present, holder.as_deref()) {
            return false;
        }
        let (change, what) = if present {
            (
                OperatorChange::Arrived,
                "arrived (its liveliness token appeared)",
            )
        } else {
            (
                OperatorChange::Left,
                "left (its liveliness token went away)",
            )
        };
        let detail = EventDetail::Operator {
            operator: operator.to_string(),
            change,
        };
        self.event(
            EventKind::Operator,
            format!("operator {operator} {what}"),
            detail,
        );
        if holder.as_deref() == Some(operator) {
            self.desired.operator_token = if present {
                OperatorToken::Present
            } else {
                OperatorToken::Gone
            };
            self.publish();
        }
        true
    }

    fn change_control(&mut self, to: Option<&str>, cause: ControlCause) {
        let from = self.control.set(to);
        let message = authority::change_sentence(from.as_deref(), to, cause);
        tracing::info!("{message}");
        let detail = EventDetail::Control {
            from: from.clone(),
            to: to.map(str::to_string),
            cause,
        };
        self.event(EventKind::Control, message, detail);
        if let Some(previous) = from.as_deref() {
            self.operators.forget_if_gone(previous);
        }
        self.desired.operator_token = match to {
            Some(_) => OperatorToken::Present,
            None => OperatorToken::Unknown,
        };
    }

    /// The loop judged the lease of the holder of `status.holder_epoch`: if it lapsed and that
    /// holder still holds control, control is free (the loop is already standing the robot).
    fn lapse(&mut self, status: &LoopStatus) {
        let lapsed = matches!(
            status.watchdog,
            Watchdog::OperatorLostStand | Watchdog::OperatorLostSit
        );
        if !lapsed || status.holder_epoch != self.control.epoch() {
            return;
        }
        let Some(holder) = self.control.holder().map(str::to_string) else {
            return;
        };
        let cause = if self.operators.token_present(&holder) {
            ControlCause::LeaseLapsed
        } else {
            ControlCause::TokenGone
        };
        self.change_control(None, cause);
        self.publish();
    }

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

    fn count_accepted(&mut self, now_ns: u64) {
        self.accepted += 1;
        self.desired.command_seq += 1;
        self.desired.command_received_ns = now_ns;
        self.publish();
    }

    /// A heartbeat counts only if its `seq` advances and its operator's token is present; the
    /// first such heartbeat while control is free takes control; only the holder's renew the
    /// lease (the loop's watchdog times them).
    fn heartbeat(&mut self, heartbeat: &Heartbeat, now_ns: u64) {
        let operator = heartbeat.operator.as_str();
        let key = stoch_protocol::CommandKind::Heartbeat.suffix();
        match self.operators.heartbeat(operator, heartbeat.seq, now_ns) {
            Beat::Untracked => {}
            Beat::Stale { last } => {
                let message = format!(
                    "{key}: seq {} from {operator} does not advance past {last}: a replayed or \
                     duplicated heartbeat renews nothing",
                    heartbeat.seq
                );
                let holder = self.control.holder().map(str::to_string);
                let who = (Some(operator), holder.as_deref());
                self.reject(now_ns, key, RejectReason::StaleHeartbeat, who, message);
            }
            Beat::Fresh {
                token_present: false,
            } => {
                self.rejected += 1;
                if self.operators.warn_tokenless(operator) {
                    let message = format!(
                        "{key}: heartbeats from {operator} renew nothing: its liveliness token \
                         stoch/{}/operators/{operator} is not present",
                        self.robot_id
                    );
                    let event = Event::rejection(
                        self.last_tick,
                        now_ns,
                        key,
                        RejectReason::NoToken,
                        (Some(operator), self.control.holder()),
                        message,
                    );
                    self.push_event(event);
                }
            }
            Beat::Fresh {
                token_present: true,
            } => {
                if self.control.holder().is_none() {
                    self.change_control(Some(operator), ControlCause::FirstHeartbeat);
                }
                if self.control.is_held_by(operator) {
                    self.desired.heartbeats += 1;
                    self.desired.operator_token = OperatorToken::Present;
                    self.publish();
                }
            }
        }
    }

    /// `cmd/take-control`: the named operator (with its token, after a heartbeat) takes control
    /// at once; the take-over renews the lease.
    fn take_control(&mut self, operator: &str, sender: Option<&str>, now_ns: u64) {
        let key = stoch_protocol::CommandKind::TakeControl.suffix();
        let holder = self.control.holder().map(str::to_string);
        let who = (Some(operator), holder.as_deref());
        let no_token = || {
            format!(
                "{key}: {operator} cannot take control: its liveliness token \
                 stoch/{}/operators/{operator} is not present",
                self.robot_id
            )
        };
        let entry = self.operators.get(operator);
        let refusal = match (
            sender,
            entry.map(|e| (e.token_present, e.heartbeats_with_token)),
        ) {
            (Some(s), _) if s != operator => Some((
                RejectReason::SenderMismatch,
                format!("{key}: sent by {s} for {operator}; an operator takes control for itself"),
            )),
            (_, None) | (_, Some((false, _))) => Some((RejectReason::NoToken, no_token())),
            (_, Some((true, 0))) => Some((
                RejectReason::NoHeartbeats,
                format!(
                    "{key}: {operator} cannot take control before its heartbeats arrive \
                     (viewers never hold control)"
                ),
            )),
            _ => None,
        };
        if let Some((reason, message)) = refusal {
            return self.reject(now_ns, key, reason, who, message);
        }
        if !self.control.is_held_by(operator) {
            self.change_control(Some(operator), ControlCause::TakeControl);
            self.desired.heartbeats += 1;
        }
        self.count_accepted(now_ns);
    }

    fn reject_error(&mut self, error: &CommandError, now_ns: u64) {
        tracing::debug!("rejected a command: {error}");
        let event = Event::rejected(self.last_tick, now_ns, error);
        self.limit(now_ns, event);
    }

    fn reject(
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
