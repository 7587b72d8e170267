//! The e-stop's repeats in the reducer ([`crate::tui::estop`] says why): asking for an e-stop
//! starts watching for the latch, the clock sends it again while the latch is not seen, a
//! status showing it ends the watch, and asking for another mode or driving another robot
//! abandons it, saying so.

use std::time::Duration;

use stoch_protocol::{Command, Mode, Status};

use super::App;
use crate::tui::estop::{EstopWatch, RETRY_EVERY};

impl App {
    /// The operator asked for `mode` of the driven robot, `robot`.
    pub(super) fn watch_estop(&mut self, robot: &str, mode: Mode) {
        if mode == Mode::Estop {
            self.estop = Some(EstopWatch::new(robot, self.now));
        } else {
            self.stop_watching_estop(&format!("{mode} was asked for"));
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
            self.log_local(format!(
                "e-stop not confirmed by {robot} after {:.2} s: sending it again every {:.2} s \
                 until its status shows the latch",
                RETRY_EVERY.as_secs_f64(),
                RETRY_EVERY.as_secs_f64()
            ));
        }
        self.outbox.push(&robot, Command::Mode(Mode::Estop), now);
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
}
