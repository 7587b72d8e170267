//! Rejection events are limited to a burst per second, so a flood of bad commands cannot become a
//! flood of events; the rest are counted and summarised in one event once the window they fell
//! in has closed: at the next rejection, or from the publisher thread's timer within about a
//! second after the flood stops (the total is always in `status.rejected_commands`).

use stoch_protocol::status::{Event, EventDetail, EventKind, RejectReason};

/// Rejections per second that get an event of their own.
pub const REJECTION_EVENTS_PER_S: u32 = 20;

const WINDOW_NS: u64 = 1_000_000_000;

#[derive(Debug, Default)]
pub struct RejectionLimiter {
    window_start_ns: u64,
    in_window: u32,
    suppressed: u64,
}

impl RejectionLimiter {
    /// True if a rejection at `now_ns` gets its own event.
    pub fn admit(&mut self, now_ns: u64) -> bool {
        if now_ns >= self.window_start_ns.saturating_add(WINDOW_NS) {
            self.window_start_ns = now_ns;
            self.in_window = 0;
        }
        self.in_window += 1;
        if self.in_window > REJECTION_EVENTS_PER_S {
            self.suppressed += 1;
            return false;
        }
        true
    }

    /// The summary of what was suppressed, once; only when the window that suppressed the last
    /// one has closed by `now_ns` (so a flood still going on is summarised once a second).
    pub fn summary(&mut self, tick: u64, now_ns: u64) -> Option<Event> {
        let closed = now_ns >= self.window_start_ns.saturating_add(WINDOW_NS);
        if self.suppressed == 0 || !closed {
            return None;
        }
        let count = std::mem::take(&mut self.suppressed);
        let message = format!(
            "{count} more commands were rejected without an event of their own (more than \
             {REJECTION_EVENTS_PER_S} a second)"
        );
        let detail = EventDetail::Rejected {
            key: "cmd".into(),
            reason: RejectReason::Suppressed,
            operator: None,
            holder: None,
            count,
        };
        Some(Event::with_detail(
            tick,
            now_ns,
            EventKind::Rejected,
            message,
            detail,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: u64 = 1_000_000;

    #[test]
    fn a_flood_is_summarised_within_a_second_after_it_stops() {
        let mut l = RejectionLimiter::default();
        let admitted = (0..100).filter(|i| l.admit(1000 * MS + i * MS)).count();
        assert_eq!(admitted, REJECTION_EVENTS_PER_S as usize);
        assert!(
            l.summary(0, 1500 * MS).is_none(),
            "its window is still open"
        );
        let summary = l.summary(0, 2000 * MS).expect("the window closed");
        assert!(summary.message.starts_with("80 more commands"));
        assert!(matches!(
            summary.detail,
            Some(EventDetail::Rejected {
                count: 80,
                reason: RejectReason::Suppressed,
                ..
            })
        ));
        assert!(l.summary(0, 9000 * MS).is_none(), "once");
    }
}
