//! The tick's events: gathered into a fixed buffer while the tick runs (no allocation), then
//! stamped and pushed into the wait-free event ring at its end, dropping and counting what
//! does not fit. A child module of `control_loop`, so it reads the loop's private state
//! without widening its interface.

use super::{ControlLoop, StampedEvent};
use crate::safety::LoopEvent;

/// Events of one tick, gathered without allocating.
pub(super) struct EventBuffer {
    events: [Option<LoopEvent>; 32],
    pub(super) len: usize,
    /// Events that did not fit (counted in `dropped_events`).
    pub(super) overflow: u64,
}

impl EventBuffer {
    pub(super) fn new() -> Self {
        EventBuffer {
            events: [None; 32],
            len: 0,
            overflow: 0,
        }
    }

    pub(super) fn push(&mut self, event: LoopEvent) {
        match self.events.get_mut(self.len) {
            Some(slot) => {
                *slot = Some(event);
                self.len += 1;
            }
            None => self.overflow += 1,
        }
    }
}

impl ControlLoop {
    pub(super) fn push_events(&mut self, stamp_ns: u64, events: &EventBuffer) {
        self.channels.dropped_events += events.overflow;
        for event in events.events[..events.len].iter().flatten() {
            let stamped = StampedEvent {
                tick: self.tick,
                stamp_ns,
                event: *event,
            };
            if self.channels.events.push(stamped).is_err() {
                self.channels.dropped_events += 1;
            }
        }
    }
}
