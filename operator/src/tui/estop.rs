//! An e-stop the dashboard repeats until the robot reports it latched.
//!
//! zenoh gives no word when a put reaches no subscriber. That happens to a put that leaves
//! before the robot's command subscriber has reached this session (just after the dashboard
//! connects, or after the link or the robot comes back), and to one the access control refuses
//! (which no repeat mends: the header's warning then stays up until the operator resets).
//! A lost setpoint shows in the status panel; a lost e-stop must not pass unnoticed. The e-stop
//! latches on the robot until `reset`, so sending it again is harmless: the dashboard repeats it
//! every [`RETRY_EVERY`] until a status from that robot shows the latch, and the header says
//! that it is not confirmed meanwhile.
//!
//! Only a `reset` ends the retries: the operator has changed their mind, and an e-stop repeated
//! after it would undo it. Other modes asked meanwhile do not: whether the robot stands or
//! walks must not depend on whether the first e-stop arrived. Driving another robot ends them
//! too, since the dashboard then hears only that robot's status (the e-stop already queued still
//! goes out); the log says the e-stop went unconfirmed, and quitting asks twice meanwhile.
//!
//! A latched status counts whenever it was sent: one sent before a `reset` asked just before
//! the e-stop could confirm it, leaving a robot that then relaxes (outputs off, not latched)
//! shown as confirmed. The status panel shows the mode it is in either way.
//!
//! Pure: time is passed in.

use std::time::Duration;

use stoch_protocol::{RobotMode, Status};

/// How long the dashboard waits for a status showing the latch before it sends the e-stop
/// again. The robot publishes its status on every change, so a delivered e-stop is confirmed
/// within a round trip; a quarter of a second is several round trips even on a slow Wi-Fi link.
pub const RETRY_EVERY: Duration = Duration::from_millis(250);

/// An e-stop asked for and not yet seen latched.
#[derive(Clone, Debug, PartialEq)]
pub struct EstopWatch {
    /// The robot it was sent to.
    pub robot: String,
    /// When the operator asked for it (dashboard clock).
    pub asked_at: Duration,
    /// How many times it has been handed to the outbox, the first included.
    pub sends: u32,
    /// A quit was held back once for it; the next one goes through.
    pub quit_warned: bool,
    last_sent: Duration,
}

impl EstopWatch {
    /// The operator asked for an e-stop of `robot` at `now`; the first one is being sent.
    pub fn new(robot: &str, now: Duration) -> EstopWatch {
        EstopWatch {
            robot: robot.to_string(),
            asked_at: now,
            sends: 1,
            quit_warned: false,
            last_sent: now,
        }
    }

    /// The operator asked again at `now` (a second press): one more send, the watch goes on.
    pub fn asked_again(&mut self, now: Duration) {
        self.sends += 1;
        self.last_sent = now;
    }

    /// Whether the e-stop is due again at `now`; if it is, it counts as sent.
    pub fn retry_due(&mut self, now: Duration) -> bool {
        if now.saturating_sub(self.last_sent) < RETRY_EVERY {
            return false;
        }
        self.asked_again(now);
        true
    }

    /// Whether `status`, from `robot`, shows this e-stop in force.
    pub fn confirmed_by(&self, robot: &str, status: &Status) -> bool {
        robot == self.robot && (status.estop_latched || status.mode == RobotMode::Estop)
    }

    /// Long enough without a confirmation that the header should say so (the first retry has
    /// gone out); a confirmation within one retry period never shows.
    pub fn overdue(&self) -> bool {
        self.sends > 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(n: u64) -> Duration {
        Duration::from_millis(n)
    }

    #[test]
    fn it_is_due_again_every_retry_period_and_counts_the_sends() {
        let mut watch = EstopWatch::new("dog1", ms(1000));
        assert!(!watch.retry_due(ms(1000)));
        assert!(!watch.retry_due(ms(1249)));
        assert!(!watch.overdue());
        assert!(watch.retry_due(ms(1250)));
        assert!(watch.overdue());
        assert!(!watch.retry_due(ms(1400)));
        // A late turn of the event loop sends once, not once per missed period.
        assert!(watch.retry_due(ms(2000)));
        assert!(!watch.retry_due(ms(2100)));
        assert_eq!(watch.sends, 3);
    }

    #[test]
    fn only_the_same_robot_showing_the_latch_confirms() {
        let watch = EstopWatch::new("dog1", Duration::ZERO);
        let latched = Status {
            mode: RobotMode::Estop,
            estop_latched: true,
            ..Status::default()
        };
        let walking = Status {
            mode: RobotMode::Walk,
            ..Status::default()
        };
        assert!(watch.confirmed_by("dog1", &latched));
        assert!(!watch.confirmed_by("dog2", &latched));
        assert!(!watch.confirmed_by("dog1", &walking));
    }
}
