//! Fixed-size ring buffers of timestamped samples for the plots.

use std::collections::VecDeque;
use std::time::Duration;

/// Keeps at most `capacity` samples, and at most one per `min_gap`, so that a fast robot
/// (1 kHz) still fills the buffer with the last several seconds, not the last fraction of one.
#[derive(Clone, Debug, PartialEq)]
pub struct Ring<T> {
    items: VecDeque<(Duration, T)>,
    capacity: usize,
    min_gap: Duration,
}

impl<T> Ring<T> {
    pub fn new(capacity: usize, min_gap: Duration) -> Ring<T> {
        Ring {
            items: VecDeque::with_capacity(capacity),
            capacity: capacity.max(1),
            min_gap,
        }
    }

    /// Adds a sample taken at `at`; skipped if it comes sooner than `min_gap` after the last one.
    pub fn push(&mut self, at: Duration, item: T) {
        if let Some((last, _)) = self.items.back() {
            if at < *last + self.min_gap {
                return;
            }
        }
        if self.items.len() == self.capacity {
            self.items.pop_front();
        }
        self.items.push_back((at, item));
    }

    pub fn len(&self) -> usize {
        self.items.len()
    }

    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    pub fn last(&self) -> Option<&(Duration, T)> {
        self.items.back()
    }

    /// Oldest first.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = &(Duration, T)> + '_ {
        self.items.iter()
    }

    /// The samples taken at or after `since`, oldest first.
    pub fn since(&self, since: Duration) -> impl Iterator<Item = &(Duration, T)> + '_ {
        self.items.iter().filter(move |(t, _)| *t >= since)
    }

    pub fn clear(&mut self) {
        self.items.clear();
    }
}
