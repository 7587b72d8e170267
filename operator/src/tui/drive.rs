//! Which robot the dashboard drives, and what the event loop does on each turn: hand over the
//! heartbeat, age the outbox.
//!
//! Robot choice: a `--robot` given is driven as soon as it is present. Without one, a robot
//! that has been the only one seen for [`ONLY_ROBOT_SETTLE`] is driven (what `send` and `hold`
//! do too), and the log says so. As soon as a second robot is seen before a choice, the
//! dashboard drives none: it opens the robot list and waits for the operator to choose one.
//! "Driving" means holding the operator token and heartbeating; nothing moves until a key asks.

use std::time::Duration;

use stoch_protocol::Heartbeat;

use super::app::{App, Effect};

/// How long the only robot seen must stay the only one before it is driven unasked.
pub const ONLY_ROBOT_SETTLE: Duration = Duration::from_secs(1);

impl App {
    /// One turn of the event loop at `now`.
    pub(super) fn on_tick(&mut self, now: Duration) -> Vec<Effect> {
        self.now = self.now.max(now);
        let now = self.now;
        self.outbox.tick(now);
        self.repeat_estop(now);
        if let Some(robot) = self.robot.clone() {
            if self.heartbeat.due(now) && self.outbox.heartbeat_idle() {
                let heartbeat = Heartbeat {
                    operator: self.operator.clone(),
                    seq: self.heartbeat.seq,
                };
                let deadline = self.heartbeat.deadline(now);
                if self.outbox.offer_heartbeat(&robot, heartbeat, deadline) {
                    self.heartbeat.sent(now);
                }
            }
        }
        self.log_notices();
        self.choose_the_only_robot()
    }

    /// Moves the outbox's notices to the log.
    pub(super) fn log_notices(&mut self) {
        for notice in self.outbox.take_notices() {
            self.log_local(notice);
        }
    }

    /// A robot appeared or went while none is driven.
    pub(super) fn offer_choice(&mut self) {
        let alive = self.robots.values().filter(|a| **a).count();
        if self.robots.len() == 1 && alive == 1 {
            self.only_robot_since.get_or_insert(self.now);
            return;
        }
        self.only_robot_since = None;
        if alive >= 2 && self.selector.is_none() {
            self.selector = Some(0);
            self.log_local(format!(
                "{alive} robots present: choose one to drive (Up/Down, Enter)"
            ));
        }
    }

    fn choose_the_only_robot(&mut self) -> Vec<Effect> {
        let Some(since) = self.only_robot_since else {
            return Vec::new();
        };
        if self.robot.is_some() || self.now < since + ONLY_ROBOT_SETTLE {
            return Vec::new();
        }
        self.only_robot_since = None;
        let only = self
            .robots
            .iter()
            .find(|(_, alive)| **alive)
            .map(|(r, _)| r.clone());
        match only {
            Some(robot) if self.robots.len() == 1 => {
                let effects = self.select(robot.clone());
                self.log_local(format!(
                    "{robot} is the only robot present, so this dashboard drives it \
                     (o: robots, q: quit)"
                ));
                effects
            }
            _ => Vec::new(),
        }
    }

    /// Why a key did nothing while no robot is driven.
    pub(super) fn no_robot_yet(&self) -> String {
        let alive = self.robots.values().filter(|a| **a).count();
        match alive {
            0 => "no robot to command yet: waiting for one to appear".to_string(),
            _ => "no robot chosen yet: press o, then Up/Down and Enter to choose one".to_string(),
        }
    }
}
