//! Operator presence tokens as the node sees them: ids validated like heartbeat ids, at most
//! `MAX_OPERATORS` tracked, and operators that are gone forgotten unless they hold control
//! (whose loss the watchdog must still see).

use stoch_protocol::Watchdog;
use stoch_robot::node::commands::{NodeShared, MAX_OPERATORS};
use stoch_robot::runtime::control_loop::channels;
use stoch_robot::runtime::record::LoopStatus;
use stoch_robot::runtime::DesiredState;
use stoch_robot::safety::OperatorToken;

fn node() -> NodeShared {
    let (_loop_side, ends) = channels(DesiredState::default());
    NodeShared::new(ends.mailbox)
}

fn heartbeat(node: &NodeShared, operator: &str, seq: u64) {
    let json = format!("{{\"operator\":\"{operator}\",\"seq\":{seq}}}");
    node.on_command(
        "stoch/stoch/cmd/heartbeat",
        Some("application/json"),
        json.as_bytes(),
    );
}

#[test]
fn churning_tokens_leave_nothing_behind() {
    let node = node();
    for n in 0..15_000 {
        let id = format!("op-{n}");
        node.operator_token(&id, true);
        node.operator_token(&id, false);
    }
    assert_eq!(node.lock().tracked_operators(), 0);
}

#[test]
fn invalid_ids_are_ignored_and_present_tokens_are_bounded() {
    let node = node();
    for bad in ["BAD!", "", "a/b", &"x".repeat(200)] {
        node.operator_token(bad, true);
    }
    assert_eq!(node.lock().tracked_operators(), 0);
    for n in 0..1000 {
        node.operator_token(&format!("op-{n}"), true);
    }
    assert_eq!(node.lock().tracked_operators(), MAX_OPERATORS);
}

#[test]
fn the_holder_is_remembered_after_its_token_goes_until_control_is_free() {
    let node = node();
    node.operator_token("laptop", true);
    heartbeat(&node, "laptop", 1);
    assert_eq!(node.lock().controlled_by(), Some("laptop"));
    node.operator_token("laptop", false);
    // Still known as gone (not unknown): the watchdog stops the robot at once.
    assert_eq!(node.lock().tracked_operators(), 1);
    assert_eq!(node.lock().desired.operator_token, OperatorToken::Gone);
    // A tokenless heartbeat under another id takes nothing.
    heartbeat(&node, "tablet", 1);
    assert_eq!(node.lock().controlled_by(), Some("laptop"));
    // The loop reports the lapse of laptop's lease: control is free and laptop is forgotten.
    let epoch = node.lock().desired.holder_epoch;
    node.on_loop_status(&LoopStatus {
        watchdog: Watchdog::OperatorLostStand,
        holder_epoch: epoch,
        ..LoopStatus::default()
    });
    assert_eq!(node.lock().controlled_by(), None);
    assert_eq!(node.lock().operators.get("laptop"), None);
}
