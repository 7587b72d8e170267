//! Mode requests from the network to the loop: none is lost to a later one, and an e-stop
//! always takes effect at the next tick.
//!
//! The mailbox carries state, not a queue, so "the latest request" alone would let `stand`
//! overwrite an `estop` (or `walk` a `sit`, or a flood of `stand` a `reset`) that arrived
//! before the same tick. Instead the state keeps, for each mode, the sequence number of its
//! latest request: the loop replays every mode requested since the last tick in arrival order.
//! Only repeats of one mode collapse, into the latest, which changes nothing. Replaying stops
//! after an `estop`, so the robot is e-stopped for at least one tick; what came after it
//! (a `reset`, say) is handled at the next tick.

use stoch_protocol::Mode;

const MODES: usize = Mode::ALL.len();

/// The network side's record of mode requests (part of the mailbox's state).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ModeRequests {
    /// Mode commands received so far.
    pub count: u64,
    /// For each mode (by [`Mode::index`]), the `count` at its latest request; 0 if none.
    pub latest_seq: [u64; MODES],
}

impl ModeRequests {
    /// Records a request.
    pub fn push(&mut self, mode: Mode) {
        self.count += 1;
        self.latest_seq[mode.index()] = self.count;
    }
}

/// The requests to handle this tick, in arrival order (at most one per mode).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TakenRequests {
    modes: [Option<Mode>; MODES],
    len: usize,
}

impl TakenRequests {
    fn push(&mut self, mode: Mode) {
        if let Some(slot) = self.modes.get_mut(self.len) {
            *slot = Some(mode);
            self.len += 1;
        }
    }

    /// A single request (e.g. the configured start mode).
    pub fn one(mode: Mode) -> Self {
        let mut taken = TakenRequests::default();
        taken.push(mode);
        taken
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn iter(&self) -> impl Iterator<Item = Mode> + '_ {
        self.modes[..self.len].iter().flatten().copied()
    }
}

/// The loop's memory of which requests it has handled.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ModeRequestReader {
    handled_seq: u64,
}

impl ModeRequestReader {
    /// The requests that arrived since the last call, in order, up to and including the first
    /// `estop` among them. Never allocates.
    pub fn take(&mut self, requests: &ModeRequests) -> TakenRequests {
        let mut pending = [(u64::MAX, Mode::Relax); MODES];
        let mut n = 0;
        for mode in Mode::ALL {
            let seq = requests.latest_seq[mode.index()];
            if seq > self.handled_seq {
                pending[n] = (seq, mode);
                n += 1;
            }
        }
        let pending = &mut pending[..n];
        pending.sort_unstable_by_key(|(seq, _)| *seq);
        let mut taken = TakenRequests::default();
        for &(seq, mode) in pending.iter() {
            taken.push(mode);
            self.handled_seq = seq;
            if mode == Mode::Estop {
                break;
            }
        }
        taken
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sent(modes: &[Mode]) -> ModeRequests {
        let mut requests = ModeRequests::default();
        modes.iter().for_each(|m| requests.push(*m));
        requests
    }

    fn taken(reader: &mut ModeRequestReader, requests: &ModeRequests) -> Vec<Mode> {
        reader.take(requests).iter().collect()
    }

    #[test]
    fn an_estop_followed_by_stand_is_handled_first_and_alone() {
        let requests = sent(&[Mode::Estop, Mode::Stand]);
        let mut reader = ModeRequestReader::default();
        assert_eq!(taken(&mut reader, &requests), [Mode::Estop]);
        assert_eq!(taken(&mut reader, &requests), [Mode::Stand]);
        assert!(reader.take(&requests).is_empty());
    }

    #[test]
    fn a_reset_after_a_flood_of_stand_is_not_lost() {
        let mut requests = sent(&[Mode::Reset]);
        (0..100).for_each(|_| requests.push(Mode::Stand));
        let mut reader = ModeRequestReader::default();
        assert_eq!(taken(&mut reader, &requests), [Mode::Reset, Mode::Stand]);
    }

    #[test]
    fn sit_then_walk_are_both_handled_in_order() {
        let requests = sent(&[Mode::Sit, Mode::Walk]);
        let mut reader = ModeRequestReader::default();
        assert_eq!(taken(&mut reader, &requests), [Mode::Sit, Mode::Walk]);
    }

    #[test]
    fn repeats_collapse_into_the_latest() {
        let requests = sent(&[Mode::Stand, Mode::Walk, Mode::Stand]);
        let mut reader = ModeRequestReader::default();
        assert_eq!(taken(&mut reader, &requests), [Mode::Walk, Mode::Stand]);
    }

    #[test]
    fn requests_before_an_estop_come_with_it_and_later_ones_wait() {
        let requests = sent(&[Mode::Walk, Mode::Estop, Mode::Reset, Mode::Stand]);
        let mut reader = ModeRequestReader::default();
        assert_eq!(taken(&mut reader, &requests), [Mode::Walk, Mode::Estop]);
        assert_eq!(taken(&mut reader, &requests), [Mode::Reset, Mode::Stand]);
    }
}
