//! Control authority, heartbeats and what the robot reports, in simulated time: the lease is
//! timed by the loop's clock, tokens and sequence numbers decide what counts, and only the
//! holder drives (anyone may e-stop).

use super::authority_rig::{AuthorityRig, DT_NS};
use stoch_protocol::status::{
    ControlCause, EventDetail, EventKind, OperatorChange, RejectReason, RobotMode, Watchdog,
};
use stoch_protocol::{Command, Mode};

/// The watchdog's default stand time, in ticks at 50 Hz.
const STAND_TICKS: u64 = 25;

fn control_changes(
    rig: &AuthorityRig,
    from: usize,
) -> Vec<(Option<String>, Option<String>, ControlCause)> {
    rig.events_since(from)
        .iter()
        .filter_map(|e| match &e.detail {
            Some(EventDetail::Control { from, to, cause }) => {
                assert_eq!(e.kind, EventKind::Control);
                Some((from.clone(), to.clone(), *cause))
            }
            _ => None,
        })
        .collect()
}

fn rejections(rig: &AuthorityRig, from: usize) -> Vec<(RejectReason, String)> {
    rig.events_since(from)
        .iter()
        .filter_map(|e| match &e.detail {
            Some(EventDetail::Rejected { reason, .. }) => Some((*reason, e.message.clone())),
            _ => None,
        })
        .collect()
}

fn some(s: &str) -> Option<String> {
    Some(s.to_string())
}

#[test]
fn the_first_operator_with_a_token_and_heartbeats_takes_free_control() {
    let mut rig = AuthorityRig::new();
    rig.tick();
    rig.token("laptop-a", true);
    let arrived = rig.events.iter().any(|e| {
        e.detail
            == Some(EventDetail::Operator {
                operator: "laptop-a".into(),
                change: OperatorChange::Arrived,
            })
    });
    assert!(arrived, "an operator event: {:?}", rig.events);
    assert_eq!(
        rig.status().controlled_by,
        None,
        "a token alone holds nothing"
    );
    rig.run_with_heartbeats(&["laptop-a"], 0, 10);
    let s = rig.status();
    assert_eq!(s.controlled_by.as_deref(), Some("laptop-a"));
    assert_eq!(s.active_operator, s.controlled_by);
    assert_eq!(s.watchdog, Watchdog::Ok);
    assert_eq!(
        control_changes(&rig, 0),
        [(None, some("laptop-a"), ControlCause::FirstHeartbeat)]
    );
    let op = &s.operators[0];
    assert!(
        op.holds_control && op.token_present && op.heartbeats == 2,
        "{op:?}"
    );
}

#[test]
fn another_operators_setpoints_are_rejected_naming_the_holder_and_change_nothing() {
    let mut rig = AuthorityRig::new();
    let seq = rig.walking_for("laptop-a");
    rig.token("tablet", true);
    let before = rig.status();
    let mark = rig.events.len();
    rig.send(Some("tablet"), &Command::Frequency(0.5));
    rig.send(None, &Command::Turn(0.9));
    rig.mode(Some("tablet"), Mode::Sit);
    rig.run_with_heartbeats(&["laptop-a", "tablet"], seq, 20);
    let after = rig.status();
    assert_eq!(after.setpoints(), before.setpoints(), "nothing changed");
    assert_eq!(after.mode, RobotMode::Walk);
    assert_eq!(after.controlled_by.as_deref(), Some("laptop-a"));
    assert_eq!(after.rejected_commands, before.rejected_commands + 3);
    let rejected = rejections(&rig, mark);
    assert_eq!(rejected.len(), 3, "{rejected:?}");
    assert!(rejected
        .iter()
        .all(|(r, _)| *r == RejectReason::NotInControl));
    assert_eq!(
        rejected[0].1,
        "cmd/frequency: stoch is controlled by laptop-a; take control to drive it"
    );
    assert!(
        rejected[1].1.contains("named no operator"),
        "{}",
        rejected[1].1
    );
    let holder_named = rig.events_since(mark).iter().all(|e| match &e.detail {
        Some(EventDetail::Rejected { holder, .. }) => holder.as_deref() == Some("laptop-a"),
        _ => true,
    });
    assert!(holder_named);
    // The holder's own commands still act.
    rig.send(Some("laptop-a"), &Command::Frequency(1.0));
    rig.tick();
    assert_eq!(rig.status().frequency_hz, 1.0);
}

#[test]
fn any_operators_estop_acts_at_the_next_tick() {
    let mut rig = AuthorityRig::new();
    rig.walking_for("laptop-a");
    rig.token("tablet", true);
    rig.mode(Some("tablet"), Mode::Estop);
    rig.tick();
    assert_eq!(rig.mode_now(), RobotMode::Estop);
    // Only the holder may reset it.
    rig.mode(Some("tablet"), Mode::Reset);
    rig.tick();
    assert_eq!(rig.mode_now(), RobotMode::Estop);
    rig.mode(Some("laptop-a"), Mode::Reset);
    rig.tick();
    assert_eq!(rig.mode_now(), RobotMode::Relax);
}

#[test]
fn take_control_hands_over_at_once_and_is_reported() {
    let mut rig = AuthorityRig::new();
    let seq = rig.walking_for("laptop-a");
    rig.token("tablet", true);
    let mark = rig.events.len();
    rig.send(Some("tablet"), &Command::TakeControl("tablet".into()));
    assert_eq!(
        rejections(&rig, mark)[0].0,
        RejectReason::NoHeartbeats,
        "a viewer cannot take control"
    );
    let seq = rig.run_with_heartbeats(&["laptop-a", "tablet"], seq, 5);
    rig.send(Some("tablet"), &Command::TakeControl("tablet".into()));
    let seq = rig.run_with_heartbeats(&["laptop-a", "tablet"], seq, 30);
    let s = rig.status();
    assert_eq!(s.controlled_by.as_deref(), Some("tablet"));
    assert_eq!(s.mode, RobotMode::Walk, "the new holder keeps it walking");
    assert_eq!(s.watchdog, Watchdog::Ok);
    assert_eq!(
        control_changes(&rig, mark),
        [(some("laptop-a"), some("tablet"), ControlCause::TakeControl)]
    );
    // Now laptop-a is the one refused, and its heartbeats renew nothing: tablet's lease
    // lapses (the robot stops), then laptop-a's next heartbeat takes the free control.
    rig.send(Some("laptop-a"), &Command::Frequency(0.3));
    rig.tick();
    assert_ne!(rig.status().frequency_hz, 0.3);
    let mark = rig.events.len();
    let _ = rig.run_with_heartbeats(&["laptop-a"], seq, STAND_TICKS + 5);
    assert_eq!(
        control_changes(&rig, mark),
        [
            (some("tablet"), None, ControlCause::LeaseLapsed),
            (None, some("laptop-a"), ControlCause::FirstHeartbeat)
        ]
    );
    let stopping = rig.events_since(mark).iter().any(|e| {
        e.detail
            == Some(EventDetail::Watchdog {
                from: Watchdog::Ok,
                to: Watchdog::OperatorLostStand,
            })
    });
    assert!(
        stopping,
        "the lapse stopped the walk: {:?}",
        rig.events_since(mark)
    );
}

#[test]
fn take_control_needs_the_token_and_its_own_name() {
    let mut rig = AuthorityRig::new();
    rig.walking_for("laptop-a");
    let mark = rig.events.len();
    rig.heartbeat("script", 1);
    rig.send(None, &Command::TakeControl("script".into()));
    rig.token("tablet", true);
    rig.heartbeat("tablet", 1);
    rig.send(Some("laptop-a"), &Command::TakeControl("tablet".into()));
    let reasons: Vec<RejectReason> = rejections(&rig, mark).iter().map(|r| r.0).collect();
    assert_eq!(
        reasons,
        [
            RejectReason::NoToken,
            RejectReason::NoToken,
            RejectReason::SenderMismatch
        ]
    );
    rig.tick();
    assert_eq!(rig.status().controlled_by.as_deref(), Some("laptop-a"));
}

#[test]
fn the_lease_lapses_on_the_loops_clock_and_control_becomes_free() {
    let mut rig = AuthorityRig::new();
    rig.walking_for("laptop-a");
    let mark = rig.events.len();
    // A last heartbeat, then none: Ok for the stand time (less a tick), then the stop.
    rig.heartbeat("laptop-a", 10_000);
    rig.ticks(STAND_TICKS as usize - 2);
    assert_eq!(rig.status().watchdog, Watchdog::Ok);
    assert_eq!(rig.status().controlled_by.as_deref(), Some("laptop-a"));
    rig.ticks(3);
    let s = rig.status();
    assert_eq!(s.watchdog, Watchdog::OperatorLostStand);
    assert_eq!(s.controlled_by, None);
    assert_eq!(
        control_changes(&rig, mark),
        [(some("laptop-a"), None, ControlCause::LeaseLapsed)]
    );
    // The applied stride goes to zero while the asked one stays.
    assert_eq!(s.frequency_hz, 2.0);
    assert_eq!((s.applied.frequency_hz, s.applied.amplitude), (0.0, 0.0));
    rig.ticks(200);
    assert_eq!(rig.mode_now(), RobotMode::Stand);
    // Free: another operator takes it with its first heartbeat.
    rig.token("tablet", true);
    rig.run_with_heartbeats(&["tablet"], 0, 5);
    assert_eq!(rig.status().controlled_by.as_deref(), Some("tablet"));
    assert_eq!(rig.status().watchdog, Watchdog::Ok);
}

/// The hostile run: the walking operator is killed (its token goes) and a script keeps sending
/// heartbeats under its id without a token. The robot stands within the stand time anyway.
#[test]
fn tokenless_heartbeats_renew_nothing() {
    let mut rig = AuthorityRig::new();
    let seq = rig.walking_for("laptop-a");
    let mark = rig.events.len();
    rig.token("laptop-a", false);
    rig.run_with_heartbeats(&["laptop-a"], seq, 2);
    let s = rig.status();
    assert_eq!(s.watchdog, Watchdog::OperatorLostStand);
    assert_eq!(s.controlled_by, None);
    assert_eq!(
        control_changes(&rig, mark),
        [(some("laptop-a"), None, ControlCause::TokenGone)]
    );
    let seq = rig.run_with_heartbeats(&["laptop-a"], seq + 2, 300);
    assert_eq!(rig.mode_now(), RobotMode::Stand);
    assert_eq!(rig.status().controlled_by, None, "no token, no control");
    let no_token = rejections(&rig, mark)
        .iter()
        .filter(|r| r.0 == RejectReason::NoToken)
        .count();
    // Once as the holder whose token went, once more as a new tokenless sender after control
    // was freed; never once per heartbeat.
    assert!((1..=2).contains(&no_token), "reported {no_token} times");
    // A script with no token at all never starts a walk either.
    rig.heartbeat("script", seq);
    rig.mode(Some("script"), Mode::Walk);
    rig.ticks(5);
    assert_eq!(rig.mode_now(), RobotMode::Stand);
}

#[test]
fn a_replayed_heartbeat_renews_nothing() {
    let mut rig = AuthorityRig::new();
    let seq = rig.walking_for("laptop-a");
    let last = seq - 1;
    // The last heartbeat, replayed at 10 Hz for 10 s.
    for t in 0..500u64 {
        if t % 5 == 0 {
            rig.heartbeat("laptop-a", last);
        }
        rig.tick();
        if t == STAND_TICKS + 2 {
            assert_eq!(rig.status().watchdog, Watchdog::OperatorLostStand);
        }
    }
    let s = rig.status();
    assert!(
        matches!(s.mode, RobotMode::Stand | RobotMode::Sit),
        "{:?}",
        s.mode
    );
    assert_eq!(s.controlled_by, None);
    let op = s
        .operators
        .iter()
        .find(|o| o.id == "laptop-a")
        .expect("listed");
    assert_eq!(op.stale_heartbeats, 100);
    assert!(!op.holds_control);
}

#[test]
fn gaps_in_seq_are_counted_as_lost() {
    let mut rig = AuthorityRig::new();
    rig.token("laptop-a", true);
    for seq in [0, 1, 2, 5, 6, 10] {
        rig.heartbeat("laptop-a", seq);
        rig.tick();
    }
    let op = rig.status().operators[0].clone();
    assert_eq!(
        (op.heartbeats, op.lost_heartbeats, op.stale_heartbeats),
        (6, 5, 0)
    );
}

#[test]
fn a_flood_summary_goes_out_within_a_second_after_the_flood() {
    let mut rig = AuthorityRig::new();
    rig.tick();
    for _ in 0..200 {
        rig.send(None, &Command::Frequency(9.0));
    }
    let flood_end_ns = rig.now_ns;
    let summary_at = (0..100).find_map(|_| {
        rig.tick();
        rig.events
            .iter()
            .any(|e| {
                matches!(
                    e.detail,
                    Some(EventDetail::Rejected {
                        reason: RejectReason::Suppressed,
                        count: 180,
                        ..
                    })
                )
            })
            .then_some(rig.now_ns)
    });
    let after_ns = summary_at.expect("a summary") - flood_end_ns;
    assert!(
        after_ns <= 1_000_000_000 + DT_NS,
        "{after_ns} ns after the flood"
    );
}

#[test]
fn events_dropped_in_a_full_ring_are_counted() {
    let mut rig = AuthorityRig::new();
    rig.drain_events = false;
    rig.tick();
    // One mode change per tick (estop, reset, ...) and nobody reading the event ring.
    for n in 0..600 {
        let mode = if n % 2 == 0 { Mode::Estop } else { Mode::Reset };
        rig.mode(None, mode);
        rig.tick();
    }
    let dropped = rig.status().dropped_events;
    // The last tick's own drop shows in the next report.
    assert!(dropped >= 600 - 256 - 1, "dropped {dropped}");
}
