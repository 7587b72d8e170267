//! The e-stop's repeats in the reducer ([`crate::tui::estop`] says why): asking for an e-stop
//! starts watching for the latch, the clock sends it again while the latch is not seen, a
//! status showing it ends the watch, and only a `reset` (or driving another robot) abandons
//! it, saying so. An e-stop asked while no robot is driven goes to every robot present.

use std::time::Duration;

use stoch_protocol::{Command, Mode, Status};

use super::App;
use crate::tui::estop::EstopWatch;
use crate::tui::event::Effect;

impl App {
    /// The operator asked for `mode` of the driven robot, `robot`. Only a reset ends the
    /// repeats: a `stand` or `walk` pressed while the e-stop is unconfirmed must not depend on
    /// whether the first e-stop happened to arrive (a latched robot refuses them).
    pub(super) fn watch_estop(&mut self, robot: &str, mode: Mode) {
        match mode {
            Mode::Estop => match self.estop.as_mut().filter(|w| w.robot == robot) {
                Some(watch) => watch.asked_again(self.now),
                None => self.estop = Some(EstopWatch::new(robot, self.now)),
            },
            Mode::Reset => {
                self.outbox.cancel_estop(robot);
                self.stop_watching_estop("reset was asked for");
            }
            other if self.estop.is_some() => self.log_local(format!(
                "{other} asked while the e-stop of {robot} is not confirmed: the e-stop is still \
                 repeated (R resets it)"
            )),
            _ => {}
        }
    }

    /// Ends an unconfirmed e-stop's repeats because of `why`, telling the operator.
    pub(in crate::tui) fn stop_watching_estop(&mut self, why: &str) {
        if let Some(watch) = self.estop.take() {
            self.log_local(format!(
                "e-stop of {} NOT confirmed after {} send(s): no longer repeated, because {why}",
                watch.robot, watch.sends
            ));
        }
    }

    /// The clock moved to `now`: the e-stop goes out again if it is still not confirmed.
    pub(in crate::tui) fn repeat_estop(&mut self, now: Duration) {
        let Some(watch) = self.estop.as_mut() else {
            return;
        };
        if !watch.retry_due(now) {
            return;
        }
        let (robot, first_retry) = (watch.robot.clone(), watch.sends == 2);
        if first_retry {
            let waited = now.saturating_sub(watch.asked_at).as_secs_f64();
            self.log_local(format!(
                "e-stop not confirmed by {robot} after {waited:.2} s: sending it again every \
                 {:.2} s until its status shows the latch",
                crate::tui::estop::RETRY_EVERY.as_secs_f64()
            ));
        }
        self.outbox.repeat_estop(&robot, now);
    }

    /// A status from `robot`, received at `at`: if it shows the latch, the e-stop is in force.
    pub(super) fn confirm_estop(&mut self, robot: &str, status: &Status, at: Duration) {
        let Some(watch) = self.estop.take_if(|w| w.confirmed_by(robot, status)) else {
            return;
        };
        let after = at.saturating_sub(watch.asked_at).as_secs_f64();
        let sends = match watch.sends {
            1 => String::new(),
            n => format!(", sent {n} times"),
        };
        self.log_local(format!(
            "e-stop confirmed: {robot} reports it latched {after:.2} s after it was asked{sends}"
        ));
    }

    /// An e-stop asked while no robot is driven (before the only robot's settle time ends, or
    /// with several present and none chosen): the key must not do nothing. The only robot is
    /// driven at once and stopped, with repeats; several are each sent one e-stop, which the
    /// dashboard cannot confirm, since it hears only the driven robot's status.
    pub(super) fn estop_undriven(&mut self) -> Vec<Effect> {
        let alive: Vec<String> = self
            .robots
            .iter()
            .filter(|(_, alive)| **alive)
            .map(|(r, _)| r.clone())
            .collect();
        match alive.as_slice() {
            [] => {
                self.log_local("e-stop: no robot present to stop".to_string());
                Vec::new()
            }
            [only] => {
                let mut effects = self.select(only.clone());
                effects.extend(self.ask_mode(Mode::Estop));
                effects
            }
            several => {
                for robot in several {
                    self.outbox
                        .push(robot, Command::Mode(Mode::Estop), self.now);
                }
                self.log_local(format!(
                    "e-stop sent to every robot present ({}); none is driven, so it cannot be \
                     confirmed here: choose one (o) to see its status",
                    several.join(", ")
                ));
                self.log_notices();
                Vec::new()
            }
        }
    }

    /// Whether quitting must wait for a second `q`: an e-stop is still unconfirmed, and quitting
    /// would end its repeats. Asks once; the next quit goes through.
    pub(super) fn hold_quit_for_estop(&mut self) -> bool {
        let Some(watch) = self.estop.as_mut().filter(|w| !w.quit_warned) else {
            return false;
        };
        watch.quit_warned = true;
        let robot = watch.robot.clone();
        self.log_local(format!(
            "the e-stop of {robot} is not confirmed: quitting ends its repeats; press q again to \
             quit anyway"
        ));
        true
    }
}
