//! The dashboard's state and its pure reducer, [`App::apply`].
//!
//! Time is injected: every event carries the dashboard clock (time since it started), so the
//! reducer and the rendering are deterministic and testable.

use std::collections::BTreeMap;
use std::time::Duration;

use ratatui::crossterm::event::KeyEvent;
use stoch_protocol::{
    range, Command, CommandKind, CpgFrame, Event, EventKind, ImuFrame, JointsFrame, LimitsFrame,
    LoopHealth, Message, Mode, Setpoints, Status,
};

use super::keys::{self, action_for, Action};
use super::ring::Ring;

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
    /// The clock moved.
    Tick {
        now: Duration,
    },
}

/// What the I/O shell must do after an event.
#[derive(Clone, Debug, PartialEq)]
pub enum Effect {
    /// Publish to the selected robot.
    Publish(Command),
    /// Subscribe to this robot (and drop the previous one).
    SelectRobot(String),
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
    pub joint_history: Ring<JointSample>,
    /// Foot (x, y) per leg, after the filter.
    pub foot_history: Ring<[(f64, f64); 4]>,
    /// Foot (x, y) targets per leg.
    pub target_history: Ring<[(f64, f64); 4]>,
    /// Roll, pitch, yaw, rad.
    pub imu_history: Ring<[f64; 3]>,
    pub lateness_history: Ring<f64>,
    pub log: Ring<LogLine>,
    /// Leg shown in the joint plot, 0 to 3.
    pub leg: usize,
    /// Samples dropped between zenoh and the dashboard (the shell counts them).
    pub dropped: u64,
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
            joint_history: Ring::new(RING, GAP),
            foot_history: Ring::new(RING, GAP),
            target_history: Ring::new(RING, GAP),
            imu_history: Ring::new(RING, GAP),
            lateness_history: Ring::new(64, Duration::ZERO),
            log: Ring::new(200, Duration::ZERO),
            leg: 0,
            dropped: 0,
            quit: false,
        }
    }

    /// The reducer: updates the state and says what the shell must do.
    pub fn apply(&mut self, event: AppEvent) -> Vec<Effect> {
        match event {
            AppEvent::Key(key) => match action_for(key, self.selector.is_some()) {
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
            AppEvent::Tick { now } => {
                self.now = self.now.max(now);
                Vec::new()
            }
        }
    }

    fn log_local(&mut self, text: String) {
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
        if self.robot.is_none() && alive {
            return self.select(robot);
        }
        Vec::new()
    }

    /// Switches to `robot`, clearing what was shown of the previous one.
    fn select(&mut self, robot: String) -> Vec<Effect> {
        let fresh = App::new(self.operator.clone(), Some(robot.clone()));
        let keep_log = std::mem::replace(&mut self.log, fresh.log.clone());
        let (robots, now, leg, dropped) = (self.robots.clone(), self.now, self.leg, self.dropped);
        *self = App {
            robots,
            now,
            leg,
            dropped,
            log: keep_log,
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
            Message::Command(_) | Message::Info(_) => {}
        }
    }

    fn on_event(&mut self, event: Event, at: Duration) {
        if event.kind == EventKind::Rejected {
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
    fn base(&self) -> Setpoints {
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
            Action::Mode(m) => {
                self.asked_mode = Some(m);
                Command::Mode(m)
            }
            Action::Quit => {
                self.quit = true;
                return vec![Effect::Quit];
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
        if !matches!(command.kind(), CommandKind::Mode) {
            self.asked = Some(sp);
        }
        if self.robot.is_none() {
            self.log_local("no robot to command yet: waiting for one to appear".to_string());
            return Vec::new();
        }
        self.last_sent = Some((self.now, describe(&command)));
        vec![Effect::Publish(command)]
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
