//! The dashboard's state and its pure reducer, [`App::apply`].
//!
//! Time is injected: every event carries the dashboard clock (time since it started), so the
//! reducer and the rendering are deterministic and testable.

use std::collections::BTreeMap;
use std::time::Duration;

use ratatui::crossterm::event::KeyEvent;
use stoch_protocol::Gait;
use stoch_protocol::{
    range, Command, CommandKind, CpgFrame, Event, EventKind, ImuFrame, JointsFrame, LimitsFrame,
    LoopHealth, Message, Mode, OdometryFrame, Setpoints, Status,
};

use super::authority::Control;
use super::body::BodyView;
use super::keys::{self, action_for, Action};
use super::lane::Published;
use super::outbox::{HeartbeatClock, Outbox};
use super::ring::Ring;
use super::velocity::VelocityDrive;
use crate::gamepad::{PadControl, PadState};

/// How far back the plots look.
pub const HISTORY: Duration = Duration::from_secs(10);
/// Telemetry older than this marks the link stale.
pub const STALE_AFTER: Duration = Duration::from_secs(1);
const RING: usize = 700;
const GAP: Duration = Duration::from_millis(15);

/// Everything the dashboard reacts to.
// Telemetry frames are plain fixed-size data (a few hundred bytes); the channel is bounded, so
// keeping them inline costs little and saves an allocation per sample.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum AppEvent {
    Key(KeyEvent),
    /// A decoded sample from `robot`, received at `at`.
    Message {
        robot: String,
        message: Message,
        at: Duration,
    },
    /// A robot's liveliness token appeared or went away.
    Presence {
        robot: String,
        alive: bool,
        at: Duration,
    },
    /// An `info?brief` round trip: `None` when it timed out.
    Rtt {
        robot: String,
        rtt: Option<Duration>,
        at: Duration,
    },
    /// A line for the event log from the operator side (a publish failed, ...).
    Notice {
        text: String,
        at: Duration,
    },
    /// A gamepad report from the device reader (`crate::gamepad::device`).
    Gamepad {
        state: PadState,
        at: Duration,
    },
    /// The clock moved: sent by the event loop itself, so heartbeats (handed over on ticks)
    /// stop when the loop stops turning.
    Tick {
        now: Duration,
    },
    /// A publisher lane finished an item.
    Published {
        done: Published,
        at: Duration,
    },
}

/// What the I/O shell must do after an event. Commands are not effects: they wait in
/// [`App::outbox`], which the shell drains into its publisher lanes.
#[derive(Clone, Debug, PartialEq)]
pub enum Effect {
    /// Subscribe to this robot (and drop the previous one).
    SelectRobot(String),
    /// Test hook (see [`App::test_freeze_key`]): block the event loop for good, as a hung
    /// terminal would.
    FreezeForTest,
    Quit,
}

/// Who wrote an event-log line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogSource {
    Robot(EventKind),
    /// The dashboard itself.
    Local,
}

#[derive(Clone, Debug, PartialEq)]
pub struct LogLine {
    pub at: Duration,
    pub source: LogSource,
    pub text: String,
}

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
            only_robot_since: None,
            test_freeze_key: false,
            gamepad: PadControl::default(),
            quit: false,
        }
    }

    /// The reducer: updates the state and says what the shell must do.
    pub fn apply(&mut self, event: AppEvent) -> Vec<Effect> {
        match event {
            AppEvent::Key(key) => match action_for(key, self.selector.is_some()) {
                Some(action) if self.velocity.active => self.act(keys::in_velocity_mode(action)),
                Some(action) => self.act(action),
                None => Vec::new(),
            },
            AppEvent::Message { robot, message, at } => {
                self.now = self.now.max(at);
                if self.robot.as_deref() == Some(robot.as_str()) {
                    self.on_message(message, at);
                }
                Vec::new()
            }
            AppEvent::Presence { robot, alive, at } => self.on_presence(robot, alive, at),
            AppEvent::Rtt { robot, rtt, at } => {
                self.now = self.now.max(at);
                if self.robot.as_deref() == Some(robot.as_str()) {
                    self.link.rtt_timed_out = rtt.is_none();
                    if rtt.is_some() {
                        self.link.rtt = rtt;
                    }
                }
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

    fn on_presence(&mut self, robot: String, alive: bool, at: Duration) -> Vec<Effect> {
        self.now = self.now.max(at);
        let was = self.robots.insert(robot.clone(), alive);
        if was != Some(alive) {
            let verb = if alive { "is present" } else { "went away" };
            self.log_local(format!("robot {robot} {verb}"));
        }
        if self.robot.as_deref() == Some(robot.as_str()) {
            self.link.alive = alive;
            return Vec::new();
        }
        if self.robot.is_none() {
            self.offer_choice();
        }
        Vec::new()
    }

    /// Switches to `robot`, clearing what was shown of the previous one; what was queued for it
    /// is dropped, the heartbeat sequence goes on.
    pub(super) fn select(&mut self, robot: String) -> Vec<Effect> {
        let fresh = App::new(self.operator.clone(), Some(robot.clone()));
        let keep_log = std::mem::replace(&mut self.log, fresh.log.clone());
        let mut outbox = std::mem::take(&mut self.outbox);
        outbox.clear();
        let (robots, now, leg, dropped) = (self.robots.clone(), self.now, self.leg, self.dropped);
        *self = App {
            robots,
            now,
            leg,
            dropped,
            log: keep_log,
            outbox,
            heartbeat: self.heartbeat.clone(),
            test_freeze_key: self.test_freeze_key,
            gamepad: std::mem::take(&mut self.gamepad),
            ..fresh
        };
        self.link.alive = self.robots.get(&robot).copied().unwrap_or(false);
        self.log_local(format!("driving robot {robot}"));
        vec![Effect::SelectRobot(robot)]
    }

    fn on_message(&mut self, message: Message, at: Duration) {
        let telemetry = |link: &mut Link| link.last_telemetry = Some(at);
        match message {
            Message::Status(status) => {
                self.link.last_status = Some(at);
                if self.asked.is_none() {
                    self.asked = Some(status.setpoints());
                }
                self.control_from_status(&status);
                self.status = Some(status);
            }
            Message::Event(event) => self.on_event(event, at),
            Message::Joints(j) => {
                telemetry(&mut self.link);
                let target = j.joints.map(|s| s.target_rad);
                let measured = j.joints.map(|s| s.measured_rad);
                self.joint_history.push(at, (target, measured));
                self.joints = Some(j);
            }
            Message::Cpg(c) => {
                telemetry(&mut self.link);
                let feet = std::array::from_fn(|i| (c.foot_x_m[i], c.foot_y_m[i]));
                let targets = std::array::from_fn(|i| (c.foot_target_x_m[i], c.foot_target_y_m[i]));
                self.foot_history.push(at, feet);
                self.target_history.push(at, targets);
                self.cpg = Some(c);
            }
            Message::Imu(i) => {
                telemetry(&mut self.link);
                self.imu_history
                    .push(at, [i.roll_rad, i.pitch_rad, i.yaw_rad]);
                self.imu = Some(i);
            }
            Message::Limits(l) => {
                telemetry(&mut self.link);
                self.limits = Some(l);
            }
            Message::Loop(h) => {
                telemetry(&mut self.link);
                self.lateness_history.push(at, h.lateness_p99_us);
                self.loop_health = Some(h);
            }
            Message::Body(b) => {
                telemetry(&mut self.link);
                self.body.push(at, b);
            }
            Message::Odometry(o) => {
                telemetry(&mut self.link);
                self.odometry = Some(o);
            }
            Message::Command(_) | Message::Info(_) => {}
        }
    }

    fn on_event(&mut self, event: Event, at: Duration) {
        self.control_from_event(&event);
        if event.kind == EventKind::Rejected && self.rejection_is_ours(&event) {
            if event.key.as_deref() == Some("cmd/velocity") {
                self.velocity_refused();
            }
            // What was asked for did not happen: show what is in force again.
            if let (Some(asked), Some(status)) = (self.asked.as_mut(), self.status.as_ref()) {
                let in_force = status.setpoints();
                match event.key.as_deref() {
                    Some("cmd/gait") => asked.gait = in_force.gait,
                    Some("cmd/frequency") => asked.frequency_hz = in_force.frequency_hz,
                    Some("cmd/amplitude") => asked.amplitude = in_force.amplitude,
                    Some("cmd/turn") => asked.turn = in_force.turn,
                    Some("cmd/height") => asked.height_m = in_force.height_m,
                    _ => {}
                }
            }
        }
        let line = LogLine {
            at,
            source: LogSource::Robot(event.kind),
            text: event.message,
        };
        self.log.push(at, line);
    }

    /// The setpoints the next step starts from.
    pub(super) fn base(&self) -> Setpoints {
        self.asked
            .or_else(|| self.status.as_ref().map(Status::setpoints))
            .unwrap_or_default()
    }

    /// Carries out one action; setpoint and mode actions return the command to publish.
    pub fn act(&mut self, action: Action) -> Vec<Effect> {
        let mut sp = self.base();
        let command = match action {
            Action::Gait(g) => {
                sp.gait = g;
                Command::Gait(g)
            }
            Action::Frequency(n) => {
                let r = range::FREQUENCY_HZ;
                sp.frequency_hz = keys::step(
                    sp.frequency_hz,
                    n,
                    keys::FREQUENCY_STEP,
                    *r.start(),
                    *r.end(),
                );
                Command::Frequency(sp.frequency_hz)
            }
            Action::Turn(n) => {
                let r = range::TURN;
                sp.turn = keys::step(sp.turn, n, keys::TURN_STEP, *r.start(), *r.end());
                Command::Turn(sp.turn)
            }
            Action::Amplitude(n) => {
                let r = range::AMPLITUDE;
                sp.amplitude =
                    keys::step(sp.amplitude, n, keys::AMPLITUDE_STEP, *r.start(), *r.end());
                Command::Amplitude(sp.amplitude)
            }
            Action::Height(n) => {
                let r = range::HEIGHT_M;
                sp.height_m = keys::step(sp.height_m, n, keys::HEIGHT_STEP, *r.start(), *r.end());
                Command::Height(sp.height_m)
            }
            Action::GaitStep(n) => {
                let count = Gait::ALL.len() as i64;
                let index = (sp.gait.index() as i64 + i64::from(n)).rem_euclid(count);
                sp.gait = Gait::ALL[index as usize];
                Command::Gait(sp.gait)
            }
            Action::SetAmplitude(v) => {
                sp.amplitude = clamp_to(v, range::AMPLITUDE, sp.amplitude);
                Command::Amplitude(sp.amplitude)
            }
            Action::SetFrequencyHz(v) => {
                sp.frequency_hz = clamp_to(v, range::FREQUENCY_HZ, sp.frequency_hz);
                Command::Frequency(sp.frequency_hz)
            }
            Action::SetTurn(v) => {
                sp.turn = clamp_to(v, range::TURN, sp.turn);
                Command::Turn(sp.turn)
            }
            Action::Mode(m) => {
                self.asked_mode = Some(m);
                Command::Mode(m)
            }
            Action::ToggleVelocity => return self.toggle_velocity(),
            Action::Forward(n) => return self.velocity_step(n, 0),
            Action::YawRate(n) => return self.velocity_step(0, n),
            Action::SetVelocity(v) => return self.set_velocity(v),
            Action::TakeControl if self.robot.is_some() => self.take_control(),
            Action::TakeControl => {
                self.log_local(self.no_robot_yet());
                return Vec::new();
            }
            Action::Quit => {
                self.quit = true;
                return vec![Effect::Quit];
            }
            Action::FreezeForTest => {
                if !self.test_freeze_key {
                    return Vec::new();
                }
                self.log_local("test hook: the event loop freezes now".to_string());
                return vec![Effect::FreezeForTest];
            }
            Action::NextLeg => {
                self.leg = (self.leg + 1) % 4;
                return Vec::new();
            }
            Action::ToggleSelector => {
                let current = self
                    .robot
                    .as_ref()
                    .and_then(|r| self.robots.keys().position(|k| k == r));
                self.selector = match self.selector {
                    Some(_) => None,
                    None => Some(current.unwrap_or(0)),
                };
                return Vec::new();
            }
            Action::SelectorMove(n) => {
                let count = self.robots.len().max(1);
                if let Some(i) = self.selector.as_mut() {
                    *i = (*i + count).saturating_add_signed(isize::from(n)) % count;
                }
                return Vec::new();
            }
            Action::SelectorChoose => {
                let chosen = self
                    .selector
                    .take()
                    .and_then(|i| self.robots.keys().nth(i).cloned());
                return match chosen {
                    Some(r) if self.robot.as_deref() != Some(r.as_str()) => self.select(r),
                    _ => Vec::new(),
                };
            }
        };
        if !matches!(command.kind(), CommandKind::Mode | CommandKind::TakeControl) {
            self.asked = Some(sp);
        }
        self.leave_velocity_for(&command);
        self.send_command(command)
    }

    /// Queues `command` for the driven robot (or says why there is none).
    pub(super) fn send_command(&mut self, command: Command) -> Vec<Effect> {
        let Some(robot) = self.robot.clone() else {
            self.log_local(self.no_robot_yet());
            return Vec::new();
        };
        self.last_sent = Some((self.now, describe(&command)));
        self.outbox.push(&robot, command, self.now);
        self.log_notices();
        Vec::new()
    }
}

/// `v` inside `r` (the robot rejects values outside); a non-finite `v` keeps `current`.
fn clamp_to(v: f64, r: std::ops::RangeInclusive<f64>, current: f64) -> f64 {
    if v.is_finite() {
        v.clamp(*r.start(), *r.end())
    } else {
        current
    }
}

/// `cmd/frequency 2.1`, for the header.
pub fn describe(command: &Command) -> String {
    format!(
        "{} {}",
        command.kind().suffix(),
        crate::send::shown_value(command)
    )
}
