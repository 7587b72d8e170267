//! A property over random sequences of tokens, heartbeats and commands from three operators
//! (and anonymous senders), through the real command path and loop: never two holders, a holder
//! always took control with its token present, an e-stop from anyone always acts at the next
//! tick, and a command from anyone but the holder never changes the setpoints.

use super::authority_rig::AuthorityRig;
use proptest::prelude::*;
use stoch_protocol::status::RobotMode;
use stoch_protocol::{Command, Mode};

const OPERATORS: [&str; 3] = ["a", "b", "c"];

#[derive(Clone, Debug)]
enum Step {
    Token(usize, bool),
    /// A heartbeat whose seq moves by 0 (a replay), 1 or 3 (two lost).
    Heartbeat(usize, u64),
    /// A frequency from an operator (or anonymous: 3).
    Frequency(usize, f64),
    Mode(usize, Mode),
    TakeControl(usize),
    Ticks(usize),
}

fn step() -> impl Strategy<Value = Step> {
    let who = 0..4usize;
    let op = 0..3usize;
    prop_oneof![
        1 => (op.clone(), any::<bool>()).prop_map(|(o, p)| Step::Token(o, p)),
        3 => (op.clone(), prop::sample::select(vec![0u64, 1, 1, 1, 3])).prop_map(|(o, d)| Step::Heartbeat(o, d)),
        1 => (who.clone(), 0.0f64..3.0).prop_map(|(w, f)| Step::Frequency(w, f)),
        1 => (who, prop::sample::select(Mode::ALL.to_vec())).prop_map(|(w, m)| Step::Mode(w, m)),
        1 => op.prop_map(Step::TakeControl),
        2 => (1usize..40).prop_map(Step::Ticks),
    ]
}

fn sender(who: usize) -> Option<&'static str> {
    OPERATORS.get(who).copied()
}

fn check_holders(rig: &AuthorityRig, tokens: &[bool; 3]) -> Result<(), TestCaseError> {
    let state = rig.node.lock();
    let holder = state.controlled_by().map(str::to_string);
    let listed = state.operators.states(holder.as_deref());
    let holders: Vec<&str> = listed
        .iter()
        .filter(|o| o.holds_control)
        .map(|o| o.id.as_str())
        .collect();
    prop_assert!(holders.len() <= 1, "two holders: {holders:?}");
    prop_assert_eq!(holders.first().copied(), holder.as_deref());
    if let Some(h) = &holder {
        let i = OPERATORS
            .iter()
            .position(|o| o == h)
            .expect("a known operator");
        // A holder whose token went stays named only until the loop's next report frees it.
        prop_assert!(
            tokens[i] || state.desired.operator_token == stoch_robot::safety::OperatorToken::Gone
        );
    }
    Ok(())
}

fn run(steps: &[Step]) -> Result<(), TestCaseError> {
    let mut rig = AuthorityRig::new();
    rig.tick();
    let mut seqs = [0u64; 3];
    let mut tokens = [false; 3];
    for step in steps {
        let before = rig.node.lock().controlled_by().map(str::to_string);
        match step {
            Step::Token(o, present) => {
                rig.token(OPERATORS[*o], *present);
                tokens[*o] = *present;
            }
            Step::Heartbeat(o, delta) => {
                seqs[*o] += delta;
                rig.heartbeat(OPERATORS[*o], seqs[*o]);
            }
            Step::Frequency(w, hz) => {
                let asked = rig.node.lock().desired.setpoints;
                rig.send(sender(*w), &Command::Frequency(*hz));
                let now = rig.node.lock().desired.setpoints;
                let allowed = before.is_none() || before.as_deref() == sender(*w);
                if !allowed {
                    prop_assert_eq!(now, asked, "a non-holder's setpoint was applied");
                } else {
                    prop_assert_eq!(now.frequency_hz, *hz);
                }
            }
            Step::Mode(w, mode) => {
                rig.mode(sender(*w), *mode);
                if *mode == Mode::Estop {
                    rig.tick();
                    prop_assert_eq!(rig.mode_now(), RobotMode::Estop, "an e-stop was not obeyed");
                }
            }
            Step::TakeControl(o) => {
                let id = OPERATORS[*o];
                rig.send(Some(id), &Command::TakeControl(id.into()));
                let after = rig.node.lock().controlled_by().map(str::to_string);
                if after.as_deref() == Some(id) && before.as_deref() != Some(id) {
                    prop_assert!(tokens[*o], "{id} took control without its token");
                }
            }
            Step::Ticks(n) => rig.ticks(*n),
        }
        let after = rig.node.lock().controlled_by().map(str::to_string);
        if let Some(h) = after.as_deref().filter(|h| before.as_deref() != Some(*h)) {
            let i = OPERATORS.iter().position(|o| *o == h).expect("known");
            prop_assert!(tokens[i], "{h} took control without its token");
        }
        check_holders(&rig, &tokens)?;
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn authority_holds_over_random_operators(steps in prop::collection::vec(step(), 1..80)) {
        run(&steps)?;
    }
}
