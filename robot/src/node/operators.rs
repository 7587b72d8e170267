//! Operators as the network side knows them: their liveliness tokens
//! `stoch/<id>/operators/<op-id>` and their heartbeats' sequence numbers.
//!
//! An operator counts only while its token is present, and a heartbeat counts only if its `seq`
//! advances; this table decides both, and counts the gaps (lost heartbeats) and the repeats
//! (stale ones). Control authority and the lease's timing are elsewhere ([`super::authority`],
//! and the loop's watchdog).

use super::commands::NodeShared;
use std::sync::Arc;
use stoch_protocol::status::{OperatorState, MAX_OPERATORS_IN_STATUS};
use stoch_protocol::Keys;
use zenoh::sample::SampleKind;
use zenoh::Wait;

/// Operators tracked at once; more are ignored until some leave.
pub const MAX_OPERATORS: usize = 64;

/// A heartbeat `seq` lower than the last one is taken as the operator having restarted (its
/// counter began again) only after this long without an accepted heartbeat from it, so that a
/// heartbeat replayed forever renews nothing more than once.
pub const RESTART_AFTER_NS: u64 = 1_000_000_000;

/// One operator.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OperatorEntry {
    pub id: String,
    pub token_present: bool,
    last_seq: Option<u64>,
    last_accepted_ns: u64,
    pub heartbeats: u64,
    pub lost_heartbeats: u64,
    pub stale_heartbeats: u64,
    /// Heartbeats accepted since its token (last) appeared: taking control needs one.
    pub heartbeats_with_token: u64,
    /// A tokenless heartbeat was already reported for it (one event, not one per heartbeat).
    pub warned_tokenless: bool,
}

impl OperatorEntry {
    fn new(id: &str, token_present: bool) -> Self {
        OperatorEntry {
            id: id.to_string(),
            token_present,
            last_seq: None,
            last_accepted_ns: 0,
            heartbeats: 0,
            lost_heartbeats: 0,
            stale_heartbeats: 0,
            heartbeats_with_token: 0,
            warned_tokenless: false,
        }
    }

    fn state(&self, holds_control: bool) -> OperatorState {
        OperatorState {
            id: self.id.clone(),
            token_present: self.token_present,
            heartbeats: self.heartbeats,
            lost_heartbeats: self.lost_heartbeats,
            stale_heartbeats: self.stale_heartbeats,
            holds_control,
        }
    }
}

/// What one heartbeat amounted to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Beat {
    /// Its `seq` advanced (or the operator restarted); `token_present` says whether it counts.
    Fresh { token_present: bool },
    /// Its `seq` did not advance past `last`: a replay or a duplicate.
    Stale { last: u64 },
    /// The table is full: not tracked, counts for nothing.
    Untracked,
}

/// Every operator the robot knows, bounded by [`MAX_OPERATORS`].
#[derive(Clone, Debug, Default)]
pub struct OperatorTable {
    entries: Vec<OperatorEntry>,
}

impl OperatorTable {
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    pub fn get(&self, id: &str) -> Option<&OperatorEntry> {
        self.entries.iter().find(|e| e.id == id)
    }

    fn get_mut(&mut self, id: &str) -> Option<&mut OperatorEntry> {
        self.entries.iter_mut().find(|e| e.id == id)
    }

    pub fn token_present(&self, id: &str) -> bool {
        self.get(id).is_some_and(|e| e.token_present)
    }

    /// Makes room for an operator with a token by forgetting a tokenless one (not `keep`).
    fn make_room(&mut self, keep: Option<&str>) -> bool {
        if self.entries.len() < MAX_OPERATORS {
            return true;
        }
        let evictable = self
            .entries
            .iter()
            .enumerate()
            .filter(|(_, e)| !e.token_present && Some(e.id.as_str()) != keep)
            .min_by_key(|(_, e)| e.last_accepted_ns)
            .map(|(i, _)| i);
        match evictable {
            Some(i) => {
                self.entries.swap_remove(i);
                true
            }
            None => false,
        }
    }

    /// A token appeared (`present`) or went. Returns false when nothing changed (unknown id
    /// going, the same token again, or no room). A token that (re)appears starts the operator's
    /// sequence afresh: a new session counts from its own start. An operator whose token went is
    /// forgotten unless it is `keep` (the holder, whose loss the loop must still see).
    pub fn token(&mut self, id: &str, present: bool, keep: Option<&str>) -> bool {
        match (self.get_mut(id), present) {
            (Some(e), true) if e.token_present => false,
            (Some(e), true) => {
                e.token_present = true;
                e.last_seq = None;
                e.heartbeats_with_token = 0;
                e.warned_tokenless = false;
                true
            }
            (Some(e), false) if !e.token_present => false,
            (Some(e), false) => {
                e.token_present = false;
                if keep != Some(id) {
                    self.forget(id);
                }
                true
            }
            (None, true) => {
                if !self.make_room(keep) {
                    tracing::debug!("ignored an operator token: {MAX_OPERATORS} are tracked");
                    return false;
                }
                self.entries.push(OperatorEntry::new(id, true));
                true
            }
            (None, false) => false,
        }
    }

    /// Forgets an operator (e.g. a holder whose token is gone, once control is free).
    pub fn forget(&mut self, id: &str) {
        self.entries.retain(|e| e.id != id);
    }

    /// Forgets `id` if its token is not present.
    pub fn forget_if_gone(&mut self, id: &str) {
        if !self.token_present(id) {
            self.forget(id);
        }
    }

    /// One heartbeat of `id` with sequence number `seq`, received at `now_ns` (monotonic).
    pub fn heartbeat(&mut self, id: &str, seq: u64, now_ns: u64) -> Beat {
        if self.get(id).is_none() {
            if self.entries.len() >= MAX_OPERATORS {
                return Beat::Untracked;
            }
            self.entries.push(OperatorEntry::new(id, false));
        }
        let Some(e) = self.get_mut(id) else {
            return Beat::Untracked;
        };
        let fresh = match e.last_seq {
            None => true,
            Some(last) if seq > last => {
                e.lost_heartbeats = e.lost_heartbeats.saturating_add(seq - last - 1);
                true
            }
            Some(last) if seq < last => {
                now_ns.saturating_sub(e.last_accepted_ns) >= RESTART_AFTER_NS
            }
            Some(_) => false,
        };
        if !fresh {
            e.stale_heartbeats += 1;
            return Beat::Stale {
                last: e.last_seq.unwrap_or_default(),
            };
        }
        e.last_seq = Some(seq);
        e.last_accepted_ns = now_ns;
        e.heartbeats += 1;
        if e.token_present {
            e.heartbeats_with_token += 1;
        }
        Beat::Fresh {
            token_present: e.token_present,
        }
    }

    /// Marks that a tokenless heartbeat of `id` was reported; true the first time.
    pub fn warn_tokenless(&mut self, id: &str) -> bool {
        match self.get_mut(id) {
            Some(e) if !e.warned_tokenless => {
                e.warned_tokenless = true;
                true
            }
            _ => false,
        }
    }

    /// What `status` lists: the holder first, then operators with a token, then the others, at
    /// most [`MAX_OPERATORS_IN_STATUS`].
    pub fn states(&self, holder: Option<&str>) -> Vec<OperatorState> {
        let rank = |e: &OperatorEntry| match (Some(e.id.as_str()) == holder, e.token_present) {
            (true, _) => 0,
            (false, true) => 1,
            (false, false) => 2,
        };
        let mut listed: Vec<&OperatorEntry> = self.entries.iter().collect();
        listed.sort_by(|a, b| rank(a).cmp(&rank(b)).then_with(|| a.id.cmp(&b.id)));
        listed
            .into_iter()
            .take(MAX_OPERATORS_IN_STATUS)
            .map(|e| e.state(Some(e.id.as_str()) == holder))
            .collect()
    }
}

/// Watches every operator token of this robot (with history: tokens already there count).
pub fn declare(
    session: &zenoh::Session,
    keys: &Keys,
    shared: Arc<NodeShared>,
) -> zenoh::Result<zenoh::pubsub::Subscriber<()>> {
    let prefix = format!(
        "{}/",
        keys.operators_all()
            .trim_end_matches("/*")
            .trim_end_matches("/**")
    );
    session
        .liveliness()
        .declare_subscriber(keys.operators_all())
        .history(true)
        .callback(move |sample| {
            let key = sample.key_expr().as_str();
            let Some(operator) = key.strip_prefix(&prefix) else {
                return;
            };
            let present = sample.kind() == SampleKind::Put;
            shared.operator_token(operator, present);
        })
        .wait()
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: u64 = 1_000_000_000;

    #[test]
    fn gaps_are_lost_and_repeats_are_stale() {
        let mut t = OperatorTable::default();
        t.token("a", true, None);
        let fresh = Beat::Fresh {
            token_present: true,
        };
        assert_eq!(t.heartbeat("a", 5, 0), fresh);
        assert_eq!(t.heartbeat("a", 6, S / 10), fresh);
        assert_eq!(t.heartbeat("a", 9, S / 5), fresh);
        assert_eq!(t.heartbeat("a", 9, S / 4), Beat::Stale { last: 9 });
        assert_eq!(t.heartbeat("a", 7, S / 3), Beat::Stale { last: 9 });
        let e = t.get("a").expect("tracked");
        assert_eq!(
            (e.heartbeats, e.lost_heartbeats, e.stale_heartbeats),
            (3, 2, 2)
        );
    }

    #[test]
    fn a_replay_forever_renews_at_most_once_a_restart_is_heard_again() {
        let mut t = OperatorTable::default();
        t.token("a", true, None);
        t.heartbeat("a", 100, 0);
        // The same heartbeat, replayed every 50 ms for 5 s: never fresh.
        let replays =
            (1..100).filter(|i| matches!(t.heartbeat("a", 100, i * S / 20), Beat::Fresh { .. }));
        assert_eq!(replays.count(), 0);
        // An older one replayed forever: fresh once (a "restart"), then stale.
        let mut t = OperatorTable::default();
        t.token("a", true, None);
        t.heartbeat("a", 100, 0);
        let fresh = (0..100)
            .filter(|i| matches!(t.heartbeat("a", 7, 2 * S + i * S / 20), Beat::Fresh { .. }))
            .count();
        assert_eq!(fresh, 1);
        // A real restart after a pause counts from its own start, without counting losses.
        let mut t = OperatorTable::default();
        t.token("a", true, None);
        t.heartbeat("a", 100, 0);
        assert!(matches!(t.heartbeat("a", 0, S / 2), Beat::Stale { .. }));
        assert!(matches!(t.heartbeat("a", 1, 2 * S), Beat::Fresh { .. }));
        assert!(matches!(t.heartbeat("a", 2, 2 * S + 1), Beat::Fresh { .. }));
        assert_eq!(t.get("a").map(|e| e.lost_heartbeats), Some(0));
    }

    #[test]
    fn a_new_token_starts_the_sequence_afresh() {
        let mut t = OperatorTable::default();
        t.token("a", true, None);
        t.heartbeat("a", 50, 0);
        t.token("a", false, Some("a"));
        t.token("a", true, Some("a"));
        assert!(matches!(t.heartbeat("a", 0, 1), Beat::Fresh { .. }));
    }

    #[test]
    fn tokenless_heartbeats_are_tracked_but_do_not_count() {
        let mut t = OperatorTable::default();
        assert_eq!(
            t.heartbeat("script", 1, 0),
            Beat::Fresh {
                token_present: false
            }
        );
        assert_eq!(t.get("script").map(|e| e.heartbeats_with_token), Some(0));
        assert!(t.warn_tokenless("script"));
        assert!(!t.warn_tokenless("script"), "reported once");
    }

    #[test]
    fn tokens_take_room_from_tokenless_senders_never_the_reverse() {
        let mut t = OperatorTable::default();
        for n in 0..MAX_OPERATORS {
            t.heartbeat(&format!("s{n}"), 1, n as u64);
        }
        assert_eq!(t.heartbeat("one-more", 1, 0), Beat::Untracked);
        for n in 0..MAX_OPERATORS {
            assert!(t.token(&format!("t{n}"), true, None));
        }
        assert!(!t.token("too-many", true, None));
        assert_eq!(t.len(), MAX_OPERATORS);
        assert!(t.states(None).iter().all(|s| s.token_present));
        assert_eq!(t.states(None).len(), MAX_OPERATORS_IN_STATUS);
    }

    #[test]
    fn the_holder_is_listed_first_and_kept_after_its_token_goes() {
        let mut t = OperatorTable::default();
        for id in ["b", "a", "c"] {
            t.token(id, true, None);
        }
        t.token("c", false, Some("c"));
        let listed: Vec<(String, bool, bool)> = t
            .states(Some("c"))
            .into_iter()
            .map(|s| (s.id, s.token_present, s.holds_control))
            .collect();
        assert_eq!(
            listed,
            [
                ("c".to_string(), false, true),
                ("a".to_string(), true, false),
                ("b".to_string(), true, false)
            ]
        );
        t.token("a", false, Some("c"));
        assert!(t.get("a").is_none(), "a non-holder that left is forgotten");
    }
}
