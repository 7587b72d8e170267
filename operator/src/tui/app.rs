//! The dashboard's state and its pure reducer, [`App::apply`].
//!
//! Time is injected: every event carries the dashboard clock (time since it started), so the
//! reducer and the rendering are deterministic and testable.
//!
//! The reducer's parts are each an `impl App` of their own: keys and commands in
//! `app/actions.rs`, what the robots send in `app/telemetry.rs`, the robot list in
//! `app/selector.rs`, the e-stop's repeats in `app/estop_retry.rs`; beside this file, the
//! events and effects in `event.rs` and the event
//! loop's turn in `drive.rs`.

use std::collections::BTreeMap;
use std::time::Duration;

use stoch_protocol::{CpgFrame, ImuFrame, JointsFrame, LimitsFrame, LoopHealth, Mode};
use stoch_protocol::{OdometryFrame, Setpoints, Status};

// The reducer's other parts, each an `impl App` of its own: children of `app`, so what they
// share with it (`pub(super)`) stays inside it.
mod actions;
mod estop_retry;
mod selector;
mod telemetry;

use super::authority::Control;
use super::body::BodyView;
use super::estop::EstopWatch;
pub use super::event::{AppEvent, Effect, LogLine, LogSource};
use super::outbox::{HeartbeatClock, Outbox};
use super::ring::Ring;
use super::velocity::VelocityDrive;
use crate::gamepad::PadControl;
pub use actions::describe;

/// How far back the plots look.
pub const HISTORY: Duration = Duration::from_secs(10);
/// Telemetry older than this marks the link stale.
pub const STALE_AFTER: Duration = Duration::from_secs(1);
const RING: usize = 700;
const GAP: Duration = Duration::from_millis(15);

/// One joints sample for the plot: (target, measured) per joint, rad.
pub type JointSample = ([f64; 8], [f64; 8]);

/// The link to the selected robot.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Link {
    pub alive: bool,
    pub last_telemetry: Option<Duration>,
    pub last_status: Option<Duration>,
    pub rtt: Option<Duration>,
    /// The last round trip timed out.
    pub rtt_timed_out: bool,
}

/// The dashboard's whole state.
#[derive(Clone, Debug, PartialEq)]
pub struct App {
    pub operator: String,
    pub now: Duration,
    /// Robots seen, and whether their token is alive.
    pub robots: BTreeMap<String, bool>,
    /// The robot being driven.
    pub robot: Option<String>,
    /// The robot selector's highlighted row, when it is open.
    pub selector: Option<usize>,
    pub link: Link,
    /// What the operator asked for; starts from the robot's status when first seen.
    pub asked: Option<Setpoints>,
    pub asked_mode: Option<Mode>,
    /// The last command sent, for the header.
    pub last_sent: Option<(Duration, String)>,
    pub status: Option<Status>,
    pub joints: Option<JointsFrame>,
    pub cpg: Option<CpgFrame>,
    pub imu: Option<ImuFrame>,
    pub limits: Option<LimitsFrame>,
    pub loop_health: Option<LoopHealth>,
    /// The robot's own estimate of its motion (`telemetry/odometry`).
    pub odometry: Option<OdometryFrame>,
    /// Velocity drive mode (key `v`) and the velocity asked for.
    pub velocity: VelocityDrive,
    pub joint_history: Ring<JointSample>,
    /// Foot (x, y) per leg, after the filter.
    pub foot_history: Ring<[(f64, f64); 4]>,
    /// Foot (x, y) targets per leg.
    pub target_history: Ring<[(f64, f64); 4]>,
    /// Roll, pitch, yaw, rad.
    pub imu_history: Ring<[f64; 3]>,
    pub lateness_history: Ring<f64>,
    /// Simulation ground truth (`telemetry/body`); empty for a real robot.
    pub body: BodyView,
    pub log: Ring<LogLine>,
    /// Leg shown in the joint plot, 0 to 3.
    pub leg: usize,
    /// Samples dropped between zenoh and the dashboard (the shell counts them).
    pub dropped: u64,
    /// Who holds control of the driven robot.
    pub control: Control,
    /// Commands waiting for (or being published by) the publisher lanes.
    pub outbox: Outbox,
    /// When heartbeats are due, and their sequence.
    pub heartbeat: HeartbeatClock,
    /// An e-stop asked for and not yet reported latched: repeated until it is.
    pub estop: Option<EstopWatch>,
    /// When the only robot present was first seen, none being named: it is driven once it has
    /// been the only one for [`super::drive::ONLY_ROBOT_SETTLE`].
    pub only_robot_since: Option<Duration>,
    /// Test-only: the hidden key `Z` freezes the event loop (`STOCH_OPERATOR_TEST_FREEZE=1`).
    pub test_freeze_key: bool,
    /// The gamepad's mapping and what the reducer remembers of it.
    pub gamepad: PadControl,
    pub quit: bool,
}

impl App {
    /// A new dashboard for `operator`; `robot` pins the robot to drive (`--robot`).
    pub fn new(operator: impl Into<String>, robot: Option<String>) -> App {
        App {
            operator: operator.into(),
            now: Duration::ZERO,
            robots: BTreeMap::new(),
            robot,
            selector: None,
            link: Link::default(),
            asked: None,
            asked_mode: None,
            last_sent: None,
            status: None,
            joints: None,
            cpg: None,
            imu: None,
            limits: None,
            loop_health: None,
            odometry: None,
            velocity: VelocityDrive::default(),
            joint_history: Ring::new(RING, GAP),
            foot_history: Ring::new(RING, GAP),
            target_history: Ring::new(RING, GAP),
            imu_history: Ring::new(RING, GAP),
            lateness_history: Ring::new(64, Duration::ZERO),
            body: BodyView::default(),
            log: Ring::new(200, Duration::ZERO),
            leg: 0,
            dropped: 0,
            control: Control::default(),
            outbox: Outbox::default(),
            heartbeat: HeartbeatClock::new(*super::HEARTBEAT_HZ.start()),
            estop: None,
            only_robot_since: None,
            test_freeze_key: false,
            gamepad: PadControl::default(),
            quit: false,
        }
    }

    /// The reducer: updates the state and says what the shell must do.
    pub fn apply(&mut self, event: AppEvent) -> Vec<Effect> {
        match event {
            AppEvent::Key(key) => self.on_key(key),
            AppEvent::Message { robot, message, at } => {
                self.on_message(&robot, message, at);
                Vec::new()
            }
            AppEvent::Presence { robot, alive, at } => self.on_presence(robot, alive, at),
            AppEvent::Rtt { robot, rtt, at } => {
                self.on_rtt(&robot, rtt, at);
                Vec::new()
            }
            AppEvent::Notice { text, at } => {
                self.now = self.now.max(at);
                self.log_local(text);
                Vec::new()
            }
            AppEvent::Gamepad { state, at } => self.on_gamepad(state, at),
            AppEvent::Tick { now } => {
                let mut effects = self.on_tick(now);
                effects.extend(self.on_gamepad_tick());
                effects
            }
            AppEvent::Published { done, at } => {
                self.now = self.now.max(at);
                self.outbox.done(done.lane, done.id, done.error, self.now);
                self.log_notices();
                Vec::new()
            }
        }
    }

    pub(crate) fn log_local(&mut self, text: String) {
        let line = LogLine {
            at: self.now,
            source: LogSource::Local,
            text,
        };
        self.log.push(self.now, line);
    }
}
