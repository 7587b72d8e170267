//! Control authority as the dashboard shows it: who holds the driven robot (from `status`'s
//! `controlled_by` and from `control` events, whichever is newer), the take-control key, and
//! the robot's refusals that name the holder.
//!
//! The dashboard does not guess: it holds control only when the robot says so. Setpoint keys
//! still send while another operator holds control (the robot refuses them with a sentence
//! naming the holder, which the log and the header show); e-stop is obeyed from anyone.

use stoch_protocol::{Command, Event, EventDetail, RejectReason, Status};

use super::app::App;

/// Control of the driven robot, as last reported.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Control {
    /// The holder; `None` is free (or not yet known: see `known`).
    pub holder: Option<String>,
    /// A status or a control event has said who holds it.
    pub known: bool,
    /// The robot's last refusal of one of this dashboard's commands because another operator
    /// holds control: its sentence, shown until control changes.
    pub refused: Option<String>,
}

impl App {
    /// This dashboard holds control of the driven robot.
    pub fn holds_control(&self) -> bool {
        self.control.holder.as_deref() == Some(self.operator.as_str())
    }

    pub(super) fn control_from_status(&mut self, status: &Status) {
        self.set_holder(status.controlled_by.clone());
    }

    fn set_holder(&mut self, holder: Option<String>) {
        if self.control.holder != holder {
            self.control.refused = None;
        }
        self.control.holder = holder;
        self.control.known = true;
    }

    /// A `control` event, or a rejection that names the holder.
    pub(super) fn control_from_event(&mut self, event: &Event) {
        match &event.detail {
            Some(EventDetail::Control { to, .. }) => self.set_holder(to.clone()),
            Some(EventDetail::Rejected {
                reason: RejectReason::NotInControl,
                operator,
                holder,
                ..
            }) if operator.as_deref() == Some(self.operator.as_str()) => {
                self.set_holder(holder.clone());
                self.control.refused = Some(event.message.clone());
            }
            _ => {}
        }
    }

    /// A rejection of a command this dashboard sent (or of one with no sender named: the robot
    /// could not tell, so it may be ours). Others' rejections are only logged.
    pub(super) fn rejection_is_ours(&self, event: &Event) -> bool {
        match &event.detail {
            Some(EventDetail::Rejected { operator, .. }) => {
                operator.as_ref().is_none_or(|o| o == &self.operator)
            }
            _ => true,
        }
    }

    /// The take-control command, with a line saying what is asked.
    pub(super) fn take_control(&mut self) -> Command {
        let text = match (&self.control.holder, self.holds_control()) {
            (_, true) => "this dashboard already holds control; asking again".to_string(),
            (Some(holder), false) => format!("taking control from {holder}"),
            (None, false) => "taking control".to_string(),
        };
        self.log_local(text);
        Command::TakeControl(self.operator.clone())
    }
}
