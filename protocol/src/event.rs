//! `events`: one sentence for people, and the same facts as fields so that no client has to
//! parse sentences.

use serde::{Deserialize, Serialize};

use crate::command::CommandError;
use crate::status::{Fault, RobotMode, Watchdog};

/// What an [`Event`] reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EventKind {
    /// A command was rejected; `key` says which.
    Rejected,
    /// A fault was raised.
    Fault,
    /// A fault went away.
    FaultCleared,
    /// The mode changed.
    Mode,
    /// The watchdog changed state.
    Watchdog,
    /// An operator's liveliness token appeared or disappeared.
    Operator,
    /// Anything else worth a line in a log (start-up, shutdown, ...).
    Notice,
    /// Control authority changed hands (taken, handed over, or freed by a lapsed lease).
    Control,
}

/// Why the mode changed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModeCause {
    /// A `cmd/mode` request.
    Request,
    /// The next stage of a transition (a ramp or a stop finished).
    Sequence,
    /// The operator-loss watchdog.
    Watchdog,
    /// A fault.
    Fault,
    /// The robot is shutting down (a signal).
    Shutdown,
}

/// Why a command was rejected (or a mode request refused).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RejectReason {
    /// The key is not a command key.
    NotACommand,
    /// The payload could not be decoded.
    Undecodable,
    OutOfRange,
    NotFinite,
    /// A gait or mode name that does not exist.
    UnknownName,
    /// A heartbeat or take-control with an invalid operator id.
    BadOperator,
    /// The attachment that names the sender is not a valid operator id.
    BadSender,
    /// Another operator holds control (`holder` names it); only `estop` is obeyed from others.
    NotInControl,
    /// A heartbeat whose `seq` did not advance (replayed or duplicated): it renewed nothing.
    StaleHeartbeat,
    /// The operator's liveliness token is not present, so its heartbeats renew nothing and it
    /// cannot take control.
    NoToken,
    /// Taking control needs heartbeats from that operator first (viewers never hold control).
    NoHeartbeats,
    /// A take-control whose attachment names another operator than its payload.
    SenderMismatch,
    /// A summary: `count` more rejections had no event of their own (a flood).
    Suppressed,
    /// Mode refusals by the loop, as in docs/safety.md.
    EstopLatched,
    NoLiveOperator,
    NoMeasuredPose,
    NothingToReset,
    Faulted,
    ShuttingDown,
}

impl RejectReason {
    /// The reason for a command that failed to decode or validate.
    pub fn of(error: &CommandError) -> RejectReason {
        match error {
            CommandError::NotACommand(_) => RejectReason::NotACommand,
            CommandError::Payload { .. } => RejectReason::Undecodable,
            CommandError::OutOfRange { .. } => RejectReason::OutOfRange,
            CommandError::NotFinite { .. } => RejectReason::NotFinite,
            CommandError::UnknownName { .. } => RejectReason::UnknownName,
            CommandError::BadOperator { .. } => RejectReason::BadOperator,
            CommandError::BadSender { .. } | CommandError::UnreadableSender { .. } => {
                RejectReason::BadSender
            }
        }
    }
}

/// What happened to an operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OperatorChange {
    /// Its liveliness token appeared.
    Arrived,
    /// Its liveliness token disappeared (its session ended or timed out).
    Left,
}

/// Why control authority changed hands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControlCause {
    /// Control was free and this operator's heartbeat arrived with its token present.
    FirstHeartbeat,
    /// An explicit `cmd/take-control`.
    TakeControl,
    /// The holder's heartbeats stopped for the watchdog's stand time: the robot stands.
    LeaseLapsed,
    /// The holder's liveliness token went away: the robot stands.
    TokenGone,
}

/// The facts of an event, by kind. JSON: `{"mode": {"from": "walk", "to": "stand", "cause":
/// "watchdog"}}` and so on (one key, the variant's name). Postcard: the variant index, then the
/// fields in order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EventDetail {
    /// For kind `rejected`.
    Rejected {
        /// The command key suffix, e.g. `cmd/frequency` (`cmd` for a summary).
        key: String,
        reason: RejectReason,
        /// The sender, when the command named one (attachment or heartbeat).
        operator: Option<String>,
        /// The operator in control, for `not-in-control`.
        holder: Option<String>,
        /// 1, or the number of rejections a `suppressed` summary stands for.
        count: u64,
    },
    /// For kind `mode`.
    Mode {
        from: RobotMode,
        to: RobotMode,
        cause: ModeCause,
    },
    /// For kinds `fault` and `fault-cleared`.
    Fault { fault: Fault },
    /// For kind `watchdog`.
    Watchdog { from: Watchdog, to: Watchdog },
    /// For kind `operator`.
    Operator {
        operator: String,
        change: OperatorChange,
    },
    /// For kind `control`: the old and the new holder (`None`: control free).
    Control {
        from: Option<String>,
        to: Option<String>,
        cause: ControlCause,
    },
}

/// `events`, when they happen.
///
/// Postcard: fields in this order; `detail` was appended in a later v1 revision.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Event {
    pub tick: u64,
    pub stamp_ns: u64,
    pub kind: EventKind,
    /// One sentence, for humans.
    pub message: String,
    /// For rejections: the key suffix, e.g. `"cmd/frequency"`.
    pub key: Option<String>,
    /// The same facts as fields; `None` for notices.
    #[serde(default)]
    pub detail: Option<EventDetail>,
}

impl Event {
    pub fn new(tick: u64, stamp_ns: u64, kind: EventKind, message: impl Into<String>) -> Event {
        Event {
            tick,
            stamp_ns,
            kind,
            message: message.into(),
            key: None,
            detail: None,
        }
    }

    /// An event with its facts; `key` is filled from a rejection's.
    pub fn with_detail(
        tick: u64,
        stamp_ns: u64,
        kind: EventKind,
        message: impl Into<String>,
        detail: EventDetail,
    ) -> Event {
        let key = match &detail {
            EventDetail::Rejected { key, .. } => Some(key.clone()),
            _ => None,
        };
        Event {
            key,
            detail: Some(detail),
            ..Event::new(tick, stamp_ns, kind, message)
        }
    }

    /// A rejection with its key, reason, sender and holder, and a sentence.
    pub fn rejection(
        tick: u64,
        stamp_ns: u64,
        key: &str,
        reason: RejectReason,
        who: (Option<&str>, Option<&str>),
        message: impl Into<String>,
    ) -> Event {
        let (operator, holder) = who;
        let detail = EventDetail::Rejected {
            key: key.to_string(),
            reason,
            operator: operator.map(str::to_string),
            holder: holder.map(str::to_string),
            count: 1,
        };
        Event::with_detail(tick, stamp_ns, EventKind::Rejected, message, detail)
    }

    /// The event for a command that failed to decode or validate: the error's sentence and key.
    pub fn rejected(tick: u64, stamp_ns: u64, error: &CommandError) -> Event {
        let reason = RejectReason::of(error);
        Event::rejection(
            tick,
            stamp_ns,
            error.key(),
            reason,
            (None, None),
            error.to_string(),
        )
    }
}
