//! Who holds control, as it changes: operators' tokens appearing and going, heartbeats (the
//! first one while control is free takes it; the holder's renew the lease),
//! `cmd/take-control`, and the loop reporting that the holder's lease lapsed. Each change is
//! an event for the publisher and, when the loop must know, a new desired state in the
//! mailbox. All of it runs on network threads under the node's mutex, never on the loop.

use super::state::{NodeShared, NodeState};
use crate::node::authority;
use crate::node::operators::Beat;
use crate::runtime::record::LoopStatus;
use crate::safety::OperatorToken;
use stoch_protocol::status::{
    ControlCause, Event, EventDetail, EventKind, OperatorChange, RejectReason, Watchdog,
};
use stoch_protocol::Heartbeat;

impl NodeShared {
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
}

impl NodeState {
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

    /// A heartbeat counts only if its `seq` advances and its operator's token is present; the
    /// first such heartbeat while control is free takes control; only the holder's renew the
    /// lease (the loop's watchdog times them).
    pub(super) fn heartbeat(&mut self, heartbeat: &Heartbeat, now_ns: u64) {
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
    pub(super) fn take_control(&mut self, operator: &str, sender: Option<&str>, now_ns: u64) {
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
}
