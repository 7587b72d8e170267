//! An e-stop is never lost to a later mode command: the real command path (decode, merge into
//! the desired state, mailbox) into the real loop, with commands racing between two ticks.

use proptest::prelude::*;
use stoch_hardware::SimHardware;
use stoch_protocol::status::RobotMode;
use stoch_protocol::Mode;
use stoch_robot::config::RobotConfig;
use stoch_robot::node::commands::NodeShared;
use stoch_robot::runtime::control_loop::{channels, ControlLoop, TickTiming};
use stoch_robot::runtime::{DesiredState, TickRecord};
use stoch_robot::safety::events::RefusalReason;
use stoch_robot::safety::LoopEvent;

const DT_S: f64 = 0.02;

/// A loop fed through the node's command handler, as the Zenoh subscriber feeds it.
struct CommandRig {
    control: ControlLoop,
    node: NodeShared,
    records: rtrb::Consumer<TickRecord>,
    events: rtrb::Consumer<stoch_robot::runtime::control_loop::StampedEvent>,
    shutdown: std::sync::Arc<std::sync::atomic::AtomicBool>,
    now_ns: u64,
    last: Option<TickRecord>,
    seen: Vec<LoopEvent>,
}

impl CommandRig {
    fn new() -> Self {
        let config = RobotConfig::default();
        let hardware = SimHardware::new(&config.hardware, 121).expect("sim");
        let controller = crate::common::controller();
        let initial = DesiredState {
            setpoints: config.setpoints,
            ..DesiredState::default()
        };
        let (loop_side, ends) = channels(initial);
        let control = ControlLoop::new(
            controller,
            &config.safety,
            50.0,
            Box::new(hardware),
            loop_side,
        );
        let node = NodeShared::new(ends.mailbox);
        // The operator's liveliness token: without it, its heartbeats would renew nothing.
        node.operator_token("test", true);
        CommandRig {
            control,
            node,
            records: ends.records,
            events: ends.events,
            shutdown: ends.shutdown,
            now_ns: 1_000_000_000,
            last: None,
            seen: Vec::new(),
        }
    }

    fn mode(&self, mode: Mode) {
        let json = format!("\"{mode}\"");
        // From the operator whose heartbeats hold control.
        self.node.on_command_from(
            "stoch/stoch/cmd/mode",
            Some("application/json"),
            Some(b"test"),
            json.as_bytes(),
        );
    }

    fn heartbeat(&self, seq: u64) {
        let json = format!("{{\"operator\":\"test\",\"seq\":{seq}}}");
        self.node.on_command(
            "stoch/stoch/cmd/heartbeat",
            Some("application/json"),
            json.as_bytes(),
        );
    }

    fn tick(&mut self) -> bool {
        self.now_ns += (DT_S * 1e9) as u64;
        let keep = self.control.tick(TickTiming {
            now_ns: self.now_ns,
            dt_s: DT_S,
        });
        while let Ok(r) = self.records.pop() {
            self.last = Some(r);
        }
        while let Ok(e) = self.events.pop() {
            self.seen.push(e.event);
        }
        keep
    }

    fn current(&self) -> RobotMode {
        self.last.as_ref().expect("a tick ran").status.mode
    }

    fn stand_up(&mut self) {
        self.mode(Mode::Stand);
        for _ in 0..200 {
            self.tick();
        }
        assert_eq!(self.current(), RobotMode::Stand);
    }

    fn reset(&mut self) {
        self.mode(Mode::Reset);
        self.tick();
        assert_eq!(self.current(), RobotMode::Relax);
    }
}

#[test]
fn estop_then_stand_before_the_next_tick_estops_every_time() {
    let mut rig = CommandRig::new();
    let mut lost = 0;
    for _ in 0..50 {
        rig.stand_up();
        rig.mode(Mode::Estop);
        rig.mode(Mode::Stand);
        rig.tick();
        if rig.current() != RobotMode::Estop {
            lost += 1;
        } else {
            // The stand that followed is refused by the latch on the next tick.
            rig.tick();
            assert_eq!(rig.current(), RobotMode::Estop);
            rig.reset();
        }
    }
    assert_eq!(lost, 0, "e-stops lost of 50");
    assert!(rig.seen.iter().any(|e| matches!(
        e,
        LoopEvent::RequestRefused {
            requested: Mode::Stand,
            why: RefusalReason::EstopLatched,
            ..
        }
    )));
}

#[test]
fn an_estop_inside_a_flood_of_stand_is_never_lost() {
    let mut rig = CommandRig::new();
    for trial in 0..20 {
        for _ in 0..(trial * 7) {
            rig.mode(Mode::Stand);
        }
        rig.mode(Mode::Estop);
        for _ in 0..100 {
            rig.mode(Mode::Stand);
            rig.mode(Mode::Walk);
        }
        rig.tick();
        assert_eq!(rig.current(), RobotMode::Estop, "trial {trial}");
        rig.tick();
        rig.reset();
    }
}

#[test]
fn sit_then_walk_in_one_tick_are_both_acted_on() {
    let mut rig = CommandRig::new();
    rig.heartbeat(1);
    rig.stand_up();
    rig.heartbeat(2);
    rig.mode(Mode::Sit);
    rig.mode(Mode::Walk);
    rig.tick();
    // Sit began, then walk turned it back into standing up to walk.
    assert!(rig.seen.iter().any(|e| matches!(
        e,
        LoopEvent::ModeChanged {
            to: RobotMode::Sit,
            ..
        }
    )));
    for seq in 3..303 {
        rig.heartbeat(seq);
        rig.tick();
    }
    assert_eq!(rig.current(), RobotMode::Walk);
}

#[test]
fn a_reset_followed_by_a_flood_of_stand_is_not_lost() {
    let mut rig = CommandRig::new();
    rig.mode(Mode::Estop);
    rig.tick();
    assert_eq!(rig.current(), RobotMode::Estop);
    rig.mode(Mode::Reset);
    for _ in 0..200 {
        rig.mode(Mode::Stand);
    }
    rig.tick();
    assert_eq!(rig.current(), RobotMode::Stand);
}

#[test]
fn once_shutdown_starts_only_estop_is_obeyed() {
    let mut rig = CommandRig::new();
    rig.heartbeat(1);
    rig.stand_up();
    rig.shutdown
        .store(true, std::sync::atomic::Ordering::SeqCst);
    let mut modes = Vec::new();
    let mut ticks = 0;
    let mut seq = 2;
    loop {
        let keep = rig.tick();
        let mode = rig.current();
        if modes.last() != Some(&mode) {
            modes.push(mode);
        }
        if !keep {
            break;
        }
        ticks += 1;
        assert!(ticks < 1000, "the shutdown never finished");
        rig.heartbeat(seq);
        seq += 1;
        rig.mode(Mode::Walk);
    }
    assert_eq!(modes, vec![RobotMode::Sit, RobotMode::Relax], "modes seen");
    assert!(rig.seen.iter().any(|e| matches!(
        e,
        LoopEvent::RequestRefused {
            requested: Mode::Walk,
            why: RefusalReason::ShuttingDown,
            ..
        }
    )));
}

#[test]
fn an_estop_during_shutdown_is_obeyed_at_once() {
    let mut rig = CommandRig::new();
    rig.stand_up();
    rig.shutdown
        .store(true, std::sync::atomic::Ordering::SeqCst);
    rig.tick();
    assert_eq!(rig.current(), RobotMode::Sit);
    rig.mode(Mode::Estop);
    rig.mode(Mode::Reset);
    let keep = rig.tick();
    assert_eq!(rig.current(), RobotMode::Estop);
    assert!(!keep, "an e-stopped robot may exit at once");
}

fn any_mode() -> impl Strategy<Value = Mode> {
    prop_oneof![
        Just(Mode::Relax),
        Just(Mode::Stand),
        Just(Mode::Walk),
        Just(Mode::Sit),
        Just(Mode::Estop),
        Just(Mode::Reset),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Over random bursts of mode commands between ticks: a burst containing an e-stop leaves
    /// the robot e-stopped after the next tick, and it stays so until a reset sent later.
    #[test]
    fn no_burst_of_commands_loses_an_estop(
        bursts in proptest::collection::vec(proptest::collection::vec(any_mode(), 0..6), 1..40)
    ) {
        let mut rig = CommandRig::new();
        let mut seq = 0;
        for burst in &bursts {
            seq += 1;
            rig.heartbeat(seq);
            for mode in burst {
                rig.mode(*mode);
            }
            rig.tick();
            if burst.contains(&Mode::Estop) {
                prop_assert_eq!(rig.current(), RobotMode::Estop, "burst {:?}", burst);
            }
            // Drain what the burst left for the following tick, then check the latch holds
            // unless a reset came after the burst's last e-stop.
            let last_estop = burst.iter().rposition(|m| *m == Mode::Estop);
            let reset_after = last_estop.is_some_and(|i| burst[i + 1..].contains(&Mode::Reset));
            rig.tick();
            if last_estop.is_some() && !reset_after {
                prop_assert_eq!(rig.current(), RobotMode::Estop, "burst {:?}", burst);
            }
            if rig.current() == RobotMode::Estop {
                rig.reset();
            }
        }
    }
}
