//! The staged operator-loss watchdog (docs/safety.md, section Staged watchdog). It lives in the
//! control loop: the network side only counts heartbeats and reports the operator's liveliness
//! token; the loop's own clock decides when the operator is lost: when the lease of the operator
//! in control lapses.

use stoch_protocol::status::Watchdog;

/// What the network side knows of the active operator's liveliness token.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum OperatorToken {
    /// No token seen for this operator (e.g. a script sending heartbeats without one).
    #[default]
    Unknown,
    Present,
    /// The token was there and disappeared: the operator's session ended.
    Gone,
}

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OperatorWatchdog {
    stand_after_s: f64,
    sit_after_s: f64,
    seen_heartbeats: u64,
    last_heartbeat_s: Option<f64>,
    /// When the loss began: the later of the last heartbeat and the token's loss.
    lost_since_s: Option<f64>,
    state: Watchdog,
}

impl OperatorWatchdog {
    pub fn new(stand_after_s: f64, sit_after_s: f64) -> Self {
        OperatorWatchdog {
            stand_after_s,
            sit_after_s,
            seen_heartbeats: 0,
            last_heartbeat_s: None,
            lost_since_s: None,
            state: Watchdog::NoOperator,
        }
    }

    pub fn state(&self) -> Watchdog {
        self.state
    }

    /// Updates with the loop time, the network side's count of heartbeats that renewed the
    /// holder's lease, and the holder's token state; returns the new state.
    ///
    /// The lease lapses when no renewal came for `stand_after_s` or the token is gone, and once
    /// lapsed it stays lapsed until a renewal: control going free (the token then reads
    /// `Unknown`) or a token coming back renews nothing by itself.
    pub fn update(&mut self, now_s: f64, heartbeats: u64, token: OperatorToken) -> Watchdog {
        let counted = heartbeats != self.seen_heartbeats;
        self.seen_heartbeats = heartbeats;
        if counted && token != OperatorToken::Gone {
            self.last_heartbeat_s = Some(now_s);
            self.lost_since_s = None;
        }
        let Some(last_s) = self.last_heartbeat_s else {
            self.state = Watchdog::NoOperator;
            return self.state;
        };
        let silent = now_s - last_s >= self.stand_after_s;
        if self.lost_since_s.is_none() && !silent && token != OperatorToken::Gone {
            self.state = Watchdog::Ok;
            return self.state;
        }
        let since = *self
            .lost_since_s
            .get_or_insert(if silent { last_s } else { now_s });
        self.state = if now_s - since >= self.sit_after_s {
            Watchdog::OperatorLostSit
        } else {
            Watchdog::OperatorLostStand
        };
        self.state
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stages_follow_the_silence() {
        let mut w = OperatorWatchdog::new(0.5, 10.0);
        assert_eq!(
            w.update(0.0, 0, OperatorToken::Unknown),
            Watchdog::NoOperator
        );
        assert_eq!(w.update(1.0, 1, OperatorToken::Present), Watchdog::Ok);
        assert_eq!(w.update(1.49, 1, OperatorToken::Present), Watchdog::Ok);
        assert_eq!(
            w.update(1.5, 1, OperatorToken::Present),
            Watchdog::OperatorLostStand
        );
        assert_eq!(
            w.update(10.99, 1, OperatorToken::Present),
            Watchdog::OperatorLostStand
        );
        assert_eq!(
            w.update(11.0, 1, OperatorToken::Present),
            Watchdog::OperatorLostSit
        );
        assert_eq!(
            w.update(12.0, 2, OperatorToken::Present),
            Watchdog::Ok,
            "a new heartbeat recovers"
        );
    }

    #[test]
    fn a_vanished_token_is_a_loss_at_once() {
        let mut w = OperatorWatchdog::new(0.5, 10.0);
        w.update(0.0, 1, OperatorToken::Present);
        assert_eq!(
            w.update(0.1, 2, OperatorToken::Gone),
            Watchdog::OperatorLostStand
        );
        assert_eq!(
            w.update(10.2, 3, OperatorToken::Gone),
            Watchdog::OperatorLostSit,
            "heartbeats without a token do not count"
        );
    }

    #[test]
    fn a_lapsed_lease_is_renewed_only_by_a_heartbeat() {
        let mut w = OperatorWatchdog::new(0.5, 10.0);
        w.update(0.0, 1, OperatorToken::Present);
        w.update(0.1, 1, OperatorToken::Gone);
        // Control went free (no holder: Unknown), then the token came back: still lapsed.
        assert_eq!(
            w.update(0.2, 1, OperatorToken::Unknown),
            Watchdog::OperatorLostStand
        );
        assert_eq!(
            w.update(0.3, 1, OperatorToken::Present),
            Watchdog::OperatorLostStand
        );
        assert_eq!(w.update(0.4, 2, OperatorToken::Present), Watchdog::Ok);
    }
}
