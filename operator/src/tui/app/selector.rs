//! The robot list: robots coming and going (their liveliness tokens), the selector the
//! operator chooses in (key `o`, Up/Down, Enter), and switching the driven robot. Which robot
//! is driven unasked, and when, is [`crate::tui::drive`]'s rule.

use std::time::Duration;

use super::App;
use crate::tui::event::Effect;

impl App {
    /// A robot's liveliness token appeared or went away.
    pub(super) fn on_presence(&mut self, robot: String, alive: bool, at: Duration) -> Vec<Effect> {
        self.now = self.now.max(at);
        let was = self.robots.insert(robot.clone(), alive);
        if was != Some(alive) {
            let verb = if alive { "is present" } else { "went away" };
            self.log_local(format!("robot {robot} {verb}"));
        }
        if self.robot.as_deref() == Some(robot.as_str()) {
            self.link.alive = alive;
            return Vec::new();
        }
        if self.robot.is_none() {
            self.offer_choice();
        }
        Vec::new()
    }

    /// Switches to `robot`, clearing what was shown of the previous one; what was queued for it
    /// is dropped, except an e-stop, and the heartbeat sequence goes on.
    pub(in crate::tui) fn select(&mut self, robot: String) -> Vec<Effect> {
        self.stop_watching_estop(&format!("robot {robot} is driven now"));
        let fresh = App::new(self.operator.clone(), Some(robot.clone()));
        let keep_log = std::mem::replace(&mut self.log, fresh.log.clone());
        let mut outbox = std::mem::take(&mut self.outbox);
        outbox.drop_commands();
        let (robots, now, leg, dropped) = (self.robots.clone(), self.now, self.leg, self.dropped);
        *self = App {
            robots,
            now,
            leg,
            dropped,
            log: keep_log,
            outbox,
            heartbeat: self.heartbeat.clone(),
            test_freeze_key: self.test_freeze_key,
            gamepad: std::mem::take(&mut self.gamepad),
            ..fresh
        };
        self.link.alive = self.robots.get(&robot).copied().unwrap_or(false);
        self.log_local(format!("driving robot {robot}"));
        vec![Effect::SelectRobot(robot)]
    }

    /// Opens the selector on the driven robot's row (the first row if none), or closes it.
    pub(super) fn toggle_selector(&mut self) -> Vec<Effect> {
        let current = self
            .robot
            .as_ref()
            .and_then(|r| self.robots.keys().position(|k| k == r));
        self.selector = match self.selector {
            Some(_) => None,
            None => Some(current.unwrap_or(0)),
        };
        Vec::new()
    }

    /// Moves the selector's highlight `n` rows, wrapping around.
    pub(super) fn move_selector(&mut self, n: i8) -> Vec<Effect> {
        let count = self.robots.len().max(1);
        if let Some(i) = self.selector.as_mut() {
            *i = (*i + count).saturating_add_signed(isize::from(n)) % count;
        }
        Vec::new()
    }

    /// Closes the selector and drives the highlighted robot, unless it is already driven.
    pub(super) fn choose_from_selector(&mut self) -> Vec<Effect> {
        let chosen = self
            .selector
            .take()
            .and_then(|i| self.robots.keys().nth(i).cloned());
        match chosen {
            Some(r) if self.robot.as_deref() != Some(r.as_str()) => self.select(r),
            _ => Vec::new(),
        }
    }
}
