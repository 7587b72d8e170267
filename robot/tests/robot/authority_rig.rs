//! The real command path (decode, authority, mailbox) into the real loop on the simulated bus,
//! with the loop's reports fed back to the node as the publisher thread does, in simulated time:
//! several operators, their tokens, heartbeats and commands, and no network.

use stoch_hardware::SimHardware;
use stoch_protocol::status::{Event, RobotMode, Status};
use stoch_protocol::{sender_attachment, Command, Format, Heartbeat, Keys, Mode};
use stoch_robot::config::RobotConfig;
use stoch_robot::node::commands::NodeShared;
use stoch_robot::node::events::to_event;
use stoch_robot::runtime::control_loop::{channels, ControlLoop, StampedEvent, TickTiming};
use stoch_robot::runtime::{DesiredState, TickRecord};

pub const RATE_HZ: f64 = 50.0;
pub const DT_NS: u64 = 20_000_000;

pub struct AuthorityRig {
    pub control: ControlLoop,
    pub node: NodeShared,
    records: rtrb::Consumer<TickRecord>,
    loop_events: rtrb::Consumer<StampedEvent>,
    pub now_ns: u64,
    pub last: Option<TickRecord>,
    /// Every event so far, loop and node alike, in the order the publisher would send them.
    pub events: Vec<Event>,
    keys: Keys,
    /// Drain the loop's event ring after each tick (false lets it fill up).
    pub drain_events: bool,
}

impl AuthorityRig {
    pub fn new() -> Self {
        let config = RobotConfig::default();
        let hardware = SimHardware::new(&config.hardware, 121).expect("the simulated robot starts");
        let controller = crate::common::controller();
        let initial = DesiredState {
            setpoints: config.setpoints,
            ..DesiredState::default()
        };
        let (loop_side, ends) = channels(initial);
        let control = ControlLoop::new(
            controller,
            &config.safety,
            RATE_HZ,
            Box::new(hardware),
            loop_side,
        );
        let node = NodeShared::for_robot(ends.mailbox, "stoch");
        node.lock().desired = initial;
        AuthorityRig {
            control,
            node,
            records: ends.records,
            loop_events: ends.events,
            now_ns: 1_000_000_000,
            last: None,
            events: Vec::new(),
            keys: Keys::new("stoch").expect("id"),
            drain_events: true,
        }
    }

    /// Sends `command` as `sender` (its attachment; `None`: anonymous), in postcard.
    pub fn send(&mut self, sender: Option<&str>, command: &Command) {
        let bytes = command.encode(Format::Postcard).expect("encodes");
        let attachment = sender.map(sender_attachment);
        self.node.on_command_at(
            self.now_ns,
            &self.keys.cmd(command.kind()),
            Some(command.encoding(Format::Postcard)),
            attachment.as_deref(),
            &bytes,
        );
        self.collect_node_events();
    }

    pub fn heartbeat(&mut self, operator: &str, seq: u64) {
        let hb = Command::Heartbeat(Heartbeat {
            operator: operator.into(),
            seq,
        });
        self.send(Some(operator), &hb);
    }

    pub fn mode(&mut self, sender: Option<&str>, mode: Mode) {
        self.send(sender, &Command::Mode(mode));
    }

    pub fn token(&mut self, operator: &str, present: bool) {
        self.node.operator_token(operator, present);
        self.collect_node_events();
    }

    fn collect_node_events(&mut self) {
        let pending = std::mem::take(&mut self.node.lock().pending_events);
        self.events.extend(pending);
    }

    /// One tick; the loop's report goes back to the node, as the publisher thread does it.
    pub fn tick(&mut self) {
        self.now_ns += DT_NS;
        self.control.tick(TickTiming {
            now_ns: self.now_ns,
            dt_s: DT_NS as f64 * 1e-9,
        });
        while let Ok(record) = self.records.pop() {
            self.node.lock().last_tick = record.tick;
            self.node.on_loop_status(&record.status);
            self.last = Some(record);
        }
        if self.drain_events {
            while let Ok(stamped) = self.loop_events.pop() {
                self.events.push(to_event(&stamped));
            }
        }
        self.node.flush_rejections(self.now_ns);
        self.collect_node_events();
    }

    pub fn ticks(&mut self, n: usize) {
        (0..n).for_each(|_| self.tick());
    }

    /// `ticks` ticks with a heartbeat from each of `operators` every 5 ticks (10 Hz), their
    /// `seq` continuing from `seq`; returns the next `seq`.
    pub fn run_with_heartbeats(&mut self, operators: &[&str], seq: u64, ticks: u64) -> u64 {
        let mut seq = seq;
        for t in 0..ticks {
            if t % 5 == 0 {
                for op in operators {
                    self.heartbeat(op, seq);
                }
                seq += 1;
            }
            self.tick();
        }
        seq
    }

    /// The `status` the publisher would send now.
    pub fn status(&self) -> Status {
        let last = self.last.as_ref().expect("a tick ran");
        let state = self.node.lock();
        state.status(&last.status, (last.tick, last.stamp_ns)).0
    }

    pub fn mode_now(&self) -> RobotMode {
        self.last.as_ref().expect("a tick ran").status.mode
    }

    /// Stands up and walks for `operator` (token and heartbeats), returning the next `seq`.
    pub fn walking_for(&mut self, operator: &str) -> u64 {
        self.token(operator, true);
        self.heartbeat(operator, 0);
        self.mode(Some(operator), Mode::Walk);
        let seq = self.run_with_heartbeats(&[operator], 1, 150);
        assert_eq!(self.mode_now(), RobotMode::Walk, "{:?}", self.events);
        seq
    }

    pub fn events_since(&self, from: usize) -> &[Event] {
        &self.events[from..]
    }
}
