//! Gaits, modes and the setpoints an operator commands.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::ops::RangeInclusive;
use std::str::FromStr;

/// The gaits of the gait table (docs/control-law.md, section Gait table), in table order (the
/// operator's keys `1`-`8`).
///
/// On the wire: postcard encodes the table index as a varint, JSON the kebab-case name.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum Gait {
    #[default]
    Trot,
    Bound,
    Walk,
    Gallop,
    // serde's kebab-case would say "modified-trot1"; the wire name is `name()`'s.
    #[serde(rename = "modified-trot-1", alias = "modified-trot1")]
    ModifiedTrot1,
    #[serde(rename = "modified-trot-2", alias = "modified-trot2")]
    ModifiedTrot2,
    Pace,
    Pronk,
}

impl Gait {
    /// Every gait, in table order; `Gait::ALL[g.index()] == g`.
    pub const ALL: [Gait; 8] = [
        Gait::Trot,
        Gait::Bound,
        Gait::Walk,
        Gait::Gallop,
        Gait::ModifiedTrot1,
        Gait::ModifiedTrot2,
        Gait::Pace,
        Gait::Pronk,
    ];

    /// The wire name, e.g. `"modified-trot-1"`.
    pub const fn name(self) -> &'static str {
        match self {
            Gait::Trot => "trot",
            Gait::Bound => "bound",
            Gait::Walk => "walk",
            Gait::Gallop => "gallop",
            Gait::ModifiedTrot1 => "modified-trot-1",
            Gait::ModifiedTrot2 => "modified-trot-2",
            Gait::Pace => "pace",
            Gait::Pronk => "pronk",
        }
    }

    /// Position in the table, 0 to 7.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The list of names, for error messages.
    pub fn names() -> String {
        Gait::ALL.map(Gait::name).join(", ")
    }
}

/// A name that is not one of the allowed ones.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} \"{given}\"; allowed: {allowed}")]
pub struct UnknownName {
    pub what: &'static str,
    pub given: String,
    pub allowed: String,
}

impl FromStr for Gait {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Gait::ALL
            .into_iter()
            .find(|g| g.name() == s)
            .ok_or_else(|| UnknownName {
                what: "gait",
                given: s.to_string(),
                allowed: Gait::names(),
            })
    }
}

impl fmt::Display for Gait {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Robot modes (docs/safety.md). `Reset` is a command only: it clears a latched e-stop.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    Relax,
    Stand,
    Walk,
    Sit,
    Estop,
    Reset,
}

impl Mode {
    /// Every mode, in declaration order (the postcard variant index).
    pub const ALL: [Mode; 6] = [
        Mode::Relax,
        Mode::Stand,
        Mode::Walk,
        Mode::Sit,
        Mode::Estop,
        Mode::Reset,
    ];

    /// The wire name, e.g. `"estop"`.
    pub const fn name(self) -> &'static str {
        match self {
            Mode::Relax => "relax",
            Mode::Stand => "stand",
            Mode::Walk => "walk",
            Mode::Sit => "sit",
            Mode::Estop => "estop",
            Mode::Reset => "reset",
        }
    }
}

impl Mode {
    /// Position in [`Mode::ALL`], which is also the postcard variant index.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The list of names, for error messages.
    pub fn names() -> String {
        Mode::ALL.map(Mode::name).join(", ")
    }
}

impl FromStr for Mode {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Mode::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| UnknownName {
                what: "mode",
                given: s.to_string(),
                allowed: Mode::names(),
            })
    }
}

impl fmt::Display for Mode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Allowed command ranges (protocol/PROTOCOL.md, section 3), inclusive.
pub mod range {
    use super::RangeInclusive;
    pub const FREQUENCY_HZ: RangeInclusive<f64> = 0.0..=3.0;
    pub const AMPLITUDE: RangeInclusive<f64> = -1.0..=1.0;
    pub const TURN: RangeInclusive<f64> = -1.0..=1.0;
    pub const HEIGHT_M: RangeInclusive<f64> = 0.16..=0.22;
    /// `cmd/velocity`'s `forward_m_s`, m/s; negative walks backwards.
    pub const VELOCITY_FORWARD_M_S: RangeInclusive<f64> = -0.6..=0.6;
    /// `cmd/velocity`'s `yaw_rate_rad_s`, rad/s; positive turns left.
    pub const VELOCITY_YAW_RATE_RAD_S: RangeInclusive<f64> = -1.0..=1.0;
}

/// The walking setpoints in force: what the control core follows each tick.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Setpoints {
    pub gait: Gait,
    /// Stride frequency, Hz, 0.0 to 3.0.
    pub frequency_hz: f64,
    /// Stride scale, -1.0 to 1.0; negative walks backwards.
    pub amplitude: f64,
    /// -1.0 full right to 1.0 full left.
    pub turn: f64,
    /// Standing hip height, m, 0.16 to 0.22.
    pub height_m: f64,
}

impl Default for Setpoints {
    /// Trot at 2 Hz, full stride, straight, at the nominal 0.20 m height.
    fn default() -> Self {
        Setpoints {
            gait: Gait::Trot,
            frequency_hz: 2.0,
            amplitude: 1.0,
            turn: 0.0,
            height_m: 0.20,
        }
    }
}

impl Setpoints {
    /// Checks every field against [`range`], exactly as the matching commands are checked.
    pub fn validate(&self) -> Result<(), crate::CommandError> {
        use crate::Command;
        [
            Command::Frequency(self.frequency_hz),
            Command::Amplitude(self.amplitude),
            Command::Turn(self.turn),
            Command::Height(self.height_m),
        ]
        .iter()
        .try_for_each(Command::validate)
    }

    /// The field of this struct (and of a `[setpoints]` configuration table) that a setpoint
    /// command kind sets, e.g. `frequency_hz` for `cmd/frequency`.
    pub fn field_name(kind: crate::CommandKind) -> &'static str {
        use crate::CommandKind;
        match kind {
            CommandKind::Gait => "gait",
            CommandKind::Frequency => "frequency_hz",
            CommandKind::Amplitude => "amplitude",
            CommandKind::Turn => "turn",
            CommandKind::Height => "height_m",
            CommandKind::Mode => "mode",
            CommandKind::Heartbeat => "heartbeat",
            CommandKind::TakeControl => "take_control",
            CommandKind::Velocity => "velocity",
        }
    }

    /// Applies a setpoint command (gait, frequency, amplitude, turn, height) and returns `true`;
    /// returns `false` and changes nothing for `mode`, `heartbeat` and `take-control`, which are
    /// not setpoints, and for `velocity`, which sets none of these fields (the robot derives
    /// frequency, amplitude and turn from it while in velocity drive mode).
    /// The caller validates first ([`crate::decode_command`] already has).
    pub fn apply(&mut self, command: &crate::Command) -> bool {
        use crate::Command;
        match *command {
            Command::Gait(gait) => self.gait = gait,
            Command::Frequency(v) => self.frequency_hz = v,
            Command::Amplitude(v) => self.amplitude = v,
            Command::Turn(v) => self.turn = v,
            Command::Height(v) => self.height_m = v,
            Command::Mode(_)
            | Command::Heartbeat(_)
            | Command::TakeControl(_)
            | Command::Velocity(_) => return false,
        }
        true
    }
}
