//! Status, events and info: built on the network side, so they may allocate.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

use crate::setpoint::{Gait, Mode, Setpoints};
use crate::telemetry::Joint;
use crate::velocity::{DriveMode, VelocityCommand};

pub use crate::event::{
    ControlCause, Event, EventDetail, EventKind, ModeCause, OperatorChange, RejectReason,
};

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

/// The operator-loss watchdog (docs/safety.md, section Staged watchdog).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Watchdog {
    /// An operator holds control and its heartbeats are fresh (its lease is renewed).
    Ok,
    /// No operator has held control since start.
    #[default]
    NoOperator,
    /// The holder's lease lapsed (no heartbeat for the stand time, or its token went): the robot
    /// stopped stepping and stands, and control is free.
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

/// Most operators listed in [`Status::operators`] (the holder first, then those with a token).
pub const MAX_OPERATORS_IN_STATUS: usize = 16;

/// What the robot knows of one operator (one entry of [`Status::operators`]).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct OperatorState {
    pub id: String,
    /// Its liveliness token `stoch/<id>/operators/<op-id>` is present: only then do its
    /// heartbeats count.
    pub token_present: bool,
    /// Heartbeats accepted (their `seq` advanced).
    pub heartbeats: u64,
    /// Heartbeats never received: the sum of the gaps in `seq`.
    pub lost_heartbeats: u64,
    /// Heartbeats whose `seq` did not advance (replayed or duplicated): they renewed nothing.
    pub stale_heartbeats: u64,
    /// This operator holds control authority.
    pub holds_control: bool,
}

/// `status`, on change and 1 Hz.
///
/// Postcard: fields in this order; `controlled_by` to `dropped_events` were appended in a
/// second v1 revision, `drive_mode` and `velocity` in a third.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Status {
    pub tick: u64,
    pub stamp_ns: u64,
    pub mode: RobotMode,
    /// `reset` is needed before the robot moves again.
    pub estop_latched: bool,
    /// The setpoints asked for, flattened (see [`Status::setpoints`]); what the loop actually
    /// uses is [`Status::applied`].
    pub gait: Gait,
    pub frequency_hz: f64,
    pub amplitude: f64,
    pub turn: f64,
    pub height_m: f64,
    /// Active faults.
    pub faults: Vec<Fault>,
    pub watchdog: Watchdog,
    /// Same as [`Status::controlled_by`], kept for clients of the first v1 revision.
    pub active_operator: Option<String>,
    /// Commands rejected since start (decode, range, unknown name, not in control, ...).
    pub rejected_commands: u64,
    /// Commands accepted since start.
    pub accepted_commands: u64,
    /// The operator holding control authority, or `None` when control is free.
    #[serde(default)]
    pub controlled_by: Option<String>,
    /// The setpoints the loop applied at this tick: during a stop (watchdog, `stand` from walk)
    /// frequency and amplitude are 0 while the asked ones stay; outside `walk` frequency,
    /// amplitude and turn are 0 and the height is the one the pose ramps to (the sit height
    /// while sitting).
    #[serde(default)]
    pub applied: Setpoints,
    /// The operators the robot knows of (at most [`MAX_OPERATORS_IN_STATUS`]).
    #[serde(default)]
    pub operators: Vec<OperatorState>,
    /// Loop events (mode changes, faults, ...) dropped since start because a tick produced more
    /// than its event ring could take; their effects happened, only the report is missing.
    #[serde(default)]
    pub dropped_events: u64,
    /// How the robot chooses frequency, amplitude and turn: from the explicit setpoints, or to
    /// track [`Status::velocity`]. Absent from older JSON, which reads as `setpoints`.
    #[serde(default)]
    pub drive_mode: DriveMode,
    /// The `cmd/velocity` in force while [`Status::drive_mode`] is `velocity`; `None` otherwise.
    #[serde(default)]
    pub velocity: Option<VelocityCommand>,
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
