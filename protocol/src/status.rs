//! Status, events and info: built on the network side, so they may allocate.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

use crate::command::CommandError;
use crate::setpoint::{Gait, Mode, Setpoints};
use crate::telemetry::Joint;

/// The robot's state. Like [`Mode`] without `reset`, which is a command only.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RobotMode {
    #[default]
    Relax,
    Stand,
    Walk,
    Sit,
    Estop,
}

impl RobotMode {
    pub const ALL: [RobotMode; 5] = [
        RobotMode::Relax,
        RobotMode::Stand,
        RobotMode::Walk,
        RobotMode::Sit,
        RobotMode::Estop,
    ];

    /// The state a mode command asks for; `None` for `reset`.
    pub const fn from_mode(mode: Mode) -> Option<RobotMode> {
        match mode {
            Mode::Relax => Some(RobotMode::Relax),
            Mode::Stand => Some(RobotMode::Stand),
            Mode::Walk => Some(RobotMode::Walk),
            Mode::Sit => Some(RobotMode::Sit),
            Mode::Estop => Some(RobotMode::Estop),
            Mode::Reset => None,
        }
    }

    pub const fn mode(self) -> Mode {
        match self {
            RobotMode::Relax => Mode::Relax,
            RobotMode::Stand => Mode::Stand,
            RobotMode::Walk => Mode::Walk,
            RobotMode::Sit => Mode::Sit,
            RobotMode::Estop => Mode::Estop,
        }
    }

    /// Same name as the matching [`Mode`].
    pub const fn name(self) -> &'static str {
        self.mode().name()
    }
}

impl From<RobotMode> for Mode {
    fn from(m: RobotMode) -> Mode {
        m.mode()
    }
}

impl fmt::Display for RobotMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The operator-loss watchdog (DESIGN.md section 5).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Watchdog {
    /// An operator is present and its heartbeat is fresh.
    Ok,
    /// No operator has been seen since start (or since it was last released).
    #[default]
    NoOperator,
    /// The operator was lost: the robot stopped stepping and stands.
    OperatorLostStand,
    /// Still nobody after the second timeout: the robot sat down.
    OperatorLostSit,
}

impl Watchdog {
    /// The wire name, as serde writes it: `ok`, `no-operator`, `operator-lost-stand`,
    /// `operator-lost-sit`.
    pub const fn name(self) -> &'static str {
        match self {
            Watchdog::Ok => "ok",
            Watchdog::NoOperator => "no-operator",
            Watchdog::OperatorLostStand => "operator-lost-stand",
            Watchdog::OperatorLostSit => "operator-lost-sit",
        }
    }
}

/// A fault. On the wire it is a string such as `"servo-board"` or `"stuck-joint:fl-knee"`;
/// strings this build does not know decode as [`Fault::Other`], so new faults never break old
/// clients.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Fault {
    /// Repeated PCA9685 failures (leads to `estop`): `"servo-board"`.
    ServoBoard,
    /// Encoder parity or status error: `"encoder:<joint>"`.
    Encoder(Joint),
    /// Commanded and measured angles disagree beyond the bound: `"stuck-joint:<joint>"`.
    StuckJoint(Joint),
    /// The IMU stopped answering: `"imu-lost"`.
    ImuLost,
    /// The control loop overran repeatedly: `"loop-overrun"`.
    LoopOverrun,
    /// Any other fault name.
    Other(String),
}

impl Fault {
    /// Parses a fault name; never fails.
    pub fn from_name(name: &str) -> Fault {
        let joint = |prefix: &str| name.strip_prefix(prefix).and_then(Joint::from_name);
        match name {
            "servo-board" => Fault::ServoBoard,
            "imu-lost" => Fault::ImuLost,
            "loop-overrun" => Fault::LoopOverrun,
            _ => match (joint("encoder:"), joint("stuck-joint:")) {
                (Some(j), _) => Fault::Encoder(j),
                (_, Some(j)) => Fault::StuckJoint(j),
                _ => Fault::Other(name.to_string()),
            },
        }
    }
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::ServoBoard => f.write_str("servo-board"),
            Fault::Encoder(j) => write!(f, "encoder:{j}"),
            Fault::StuckJoint(j) => write!(f, "stuck-joint:{j}"),
            Fault::ImuLost => f.write_str("imu-lost"),
            Fault::LoopOverrun => f.write_str("loop-overrun"),
            Fault::Other(s) => f.write_str(s),
        }
    }
}

impl Serialize for Fault {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for Fault {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Fault, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = Fault;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a fault name")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Fault, E> {
                Ok(Fault::from_name(v))
            }
        }
        d.deserialize_str(V)
    }
}

/// `status`, on change and 1 Hz.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Status {
    pub tick: u64,
    pub stamp_ns: u64,
    pub mode: RobotMode,
    /// `reset` is needed before the robot moves again.
    pub estop_latched: bool,
    /// The setpoints in force, flattened (see [`Status::setpoints`]).
    pub gait: Gait,
    pub frequency_hz: f64,
    pub amplitude: f64,
    pub turn: f64,
    pub height_m: f64,
    /// Active faults.
    pub faults: Vec<Fault>,
    pub watchdog: Watchdog,
    /// The operator whose heartbeat the watchdog follows.
    pub active_operator: Option<String>,
    /// Commands rejected since start (decode, range, unknown name, ...).
    pub rejected_commands: u64,
    /// Commands accepted since start.
    pub accepted_commands: u64,
}

impl Status {
    /// The setpoints in force.
    pub fn setpoints(&self) -> Setpoints {
        Setpoints {
            gait: self.gait,
            frequency_hz: self.frequency_hz,
            amplitude: self.amplitude,
            turn: self.turn,
            height_m: self.height_m,
        }
    }

    pub fn set_setpoints(&mut self, sp: Setpoints) {
        self.gait = sp.gait;
        self.frequency_hz = sp.frequency_hz;
        self.amplitude = sp.amplitude;
        self.turn = sp.turn;
        self.height_m = sp.height_m;
    }
}

/// What an [`Event`] reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EventKind {
    /// A command was rejected; `key` says which.
    Rejected,
    /// A fault was raised.
    Fault,
    /// A fault went away.
    FaultCleared,
    /// The mode changed.
    Mode,
    /// The watchdog changed state.
    Watchdog,
    /// An operator appeared or disappeared.
    Operator,
    /// Anything else worth a line in a log (start-up, shutdown, ...).
    Notice,
}

/// `events`, when they happen.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Event {
    pub tick: u64,
    pub stamp_ns: u64,
    pub kind: EventKind,
    /// One sentence, for humans.
    pub message: String,
    /// For rejections: the key suffix, e.g. `"cmd/frequency"`.
    pub key: Option<String>,
}

impl Event {
    pub fn new(tick: u64, stamp_ns: u64, kind: EventKind, message: impl Into<String>) -> Event {
        Event {
            tick,
            stamp_ns,
            kind,
            message: message.into(),
            key: None,
        }
    }

    /// The event for a rejected command: the error's sentence and key.
    pub fn rejected(tick: u64, stamp_ns: u64, error: &CommandError) -> Event {
        Event {
            key: Some(error.key().to_string()),
            ..Event::new(tick, stamp_ns, EventKind::Rejected, error.to_string())
        }
    }
}

/// `info`, the queryable's reply.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Info {
    pub robot_id: String,
    /// Version of the `stoch-robot` build.
    pub robot_version: String,
    /// [`crate::PROTOCOL_VERSION`] of the robot's build.
    pub protocol_version: u32,
    /// Running against the simulated bus.
    pub sim: bool,
    /// Loop rate, Hz.
    pub rate_hz: f64,
    /// The effective configuration, as TOML text.
    pub config_toml: String,
}

impl Info {
    /// Fills `protocol_version` with this crate's.
    pub fn new(
        robot_id: impl Into<String>,
        robot_version: impl Into<String>,
        sim: bool,
        rate_hz: f64,
        config_toml: impl Into<String>,
    ) -> Info {
        Info {
            robot_id: robot_id.into(),
            robot_version: robot_version.into(),
            protocol_version: crate::PROTOCOL_VERSION,
            sim,
            rate_hz,
            config_toml: config_toml.into(),
        }
    }
}
