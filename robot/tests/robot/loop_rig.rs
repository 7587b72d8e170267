//! A whole control loop on the simulated bus with an injected clock and mailbox: the real
//! loop, drivers and safety code, with no network and no wall-clock time.

use stoch_hardware::sim::{Fault, SimBus};
use stoch_hardware::SimHardware;
use stoch_protocol::status::{RobotMode, Watchdog};
use stoch_protocol::{Mode, Setpoints};
use stoch_robot::config::RobotConfig;
use stoch_robot::core::Controller;
use stoch_robot::runtime::control_loop::{
    channels, ControlLoop, LoopEnds, StampedEvent, TickTiming,
};
use stoch_robot::runtime::{DesiredState, TickRecord};
use stoch_robot::safety::{LoopEvent, OperatorToken};

pub const RATE_HZ: f64 = 50.0;
pub const DT_S: f64 = 1.0 / RATE_HZ;

pub struct LoopRig {
    pub control: ControlLoop,
    pub ends: LoopEnds,
    pub desired: DesiredState,
    pub bus: SimBus,
    pub now_ns: u64,
    pub records: Vec<TickRecord>,
    pub events: Vec<StampedEvent>,
    heartbeat_every: Option<u64>,
}

impl LoopRig {
    pub fn new() -> Self {
        Self::with_config(RobotConfig::default())
    }

    pub fn with_config(config: RobotConfig) -> Self {
        let hardware = SimHardware::new(&config.hardware, 121).expect("the simulated robot starts");
        let bus = hardware.bus().clone();
        let controller = Controller::new(&config.control).expect("valid");
        let desired = DesiredState {
            setpoints: config.setpoints,
            ..DesiredState::default()
        };
        let (loop_side, ends) = channels(desired);
        let control = ControlLoop::new(
            controller,
            &config.safety,
            RATE_HZ,
            Box::new(hardware),
            loop_side,
        );
        LoopRig {
            control,
            ends,
            desired,
            bus,
            now_ns: 1_000_000_000,
            records: Vec::new(),
            events: Vec::new(),
            heartbeat_every: None,
        }
    }

    fn publish(&mut self) {
        self.ends.mailbox.publish(self.desired);
    }

    pub fn mode(&mut self, mode: Mode) {
        self.desired.mode_requests.push(mode);
        self.publish();
    }

    pub fn setpoints(&mut self, setpoints: Setpoints) {
        self.desired.setpoints = setpoints;
        self.desired.command_seq += 1;
        self.publish();
    }

    /// Sends a heartbeat every `ticks` ticks from now on (None stops them: the operator froze).
    pub fn heartbeats(&mut self, every_ticks: Option<u64>) {
        self.heartbeat_every = every_ticks;
        self.desired.operator_token = OperatorToken::Present;
        self.heartbeat();
    }

    pub fn heartbeat(&mut self) {
        self.desired.heartbeats += 1;
        self.publish();
    }

    pub fn token(&mut self, token: OperatorToken) {
        self.desired.operator_token = token;
        self.publish();
    }

    pub fn inject(&self, fault: Fault) {
        self.bus.lock().inject(fault);
    }

    pub fn clear(&self, fault: Fault) {
        self.bus.lock().clear(fault);
    }

    /// Runs `n` ticks; returns false if the loop asked to stop.
    pub fn run(&mut self, n: usize) -> bool {
        for _ in 0..n {
            if let Some(every) = self.heartbeat_every {
                if (self.records.len() as u64).is_multiple_of(every) {
                    self.heartbeat();
                }
            }
            self.now_ns += (DT_S * 1e9) as u64;
            let keep = self.control.tick(TickTiming {
                now_ns: self.now_ns,
                dt_s: DT_S,
            });
            while let Ok(r) = self.ends.records.pop() {
                self.records.push(r);
            }
            while let Ok(e) = self.ends.events.pop() {
                self.events.push(e);
            }
            if !keep {
                return false;
            }
        }
        true
    }

    /// Runs until `done` holds for the latest record, at most `max_ticks`; returns the ticks run.
    pub fn run_until(&mut self, max_ticks: usize, done: impl Fn(&TickRecord) -> bool) -> usize {
        for n in 1..=max_ticks {
            self.run(1);
            if self.records.last().is_some_and(&done) {
                return n;
            }
        }
        panic!(
            "condition not reached within {max_ticks} ticks; last status {:?}",
            self.last().status
        );
    }

    pub fn last(&self) -> &TickRecord {
        self.records.last().expect("at least one tick ran")
    }

    pub fn current_mode(&self) -> RobotMode {
        self.last().status.mode
    }

    pub fn watchdog(&self) -> Watchdog {
        self.last().status.watchdog
    }

    pub fn saw(&self, wanted: impl Fn(&LoopEvent) -> bool) -> bool {
        self.events.iter().any(|e| wanted(&e.event))
    }

    /// Stands up with a live operator and starts walking.
    pub fn walking(mut self) -> Self {
        self.heartbeats(Some(5));
        self.mode(Mode::Walk);
        self.run_until(400, |r| r.status.mode == RobotMode::Walk);
        self
    }
}
