//! The `[gamepad]` table of the operator's configuration file: which stick drives what, how far,
//! how often, and what each button does. Every key is optional; the defaults are
//! [`GamepadConfig::default`] (and `operator/default-config.toml`, kept equal by a test).

use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};
use stoch_protocol::{range, Gait, Mode};

use super::Button;

/// Which stick's sideways axis turns the robot.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TurnStick {
    /// The right stick sideways (the left stick is then forward/back only).
    #[default]
    Right,
    /// The left stick sideways: one thumb drives speed and turn.
    Left,
}

/// What a button does. In the file: `walk`, `stand`, `sit`, `relax`, `estop`, `reset`,
/// `next-gait`, `previous-gait`, `height-up`, `height-down`, `velocity-mode`, or `gait:<name>`
/// (e.g. `gait:trot`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum PadAction {
    Mode(Mode),
    Gait(Gait),
    /// +1 the next gait of the gait table, -1 the previous one.
    GaitStep(i8),
    /// +1 or -1 height steps (as PageUp/PageDown).
    Height(i8),
    /// Velocity drive mode on or off (as the `v` key): the sticks then set speed and yaw rate.
    ToggleVelocity,
}

impl PadAction {
    /// The words of the help line, e.g. `walk` or `gait trot`.
    pub fn describe(self) -> String {
        match self {
            PadAction::Mode(Mode::Estop) => "E-STOP".to_string(),
            PadAction::Mode(m) => m.name().to_string(),
            PadAction::Gait(g) => format!("gait {}", g.name()),
            PadAction::GaitStep(1) => "next gait".to_string(),
            PadAction::GaitStep(_) => "prev gait".to_string(),
            PadAction::Height(1) => "height+".to_string(),
            PadAction::Height(_) => "height-".to_string(),
            PadAction::ToggleVelocity => "velocity mode".to_string(),
        }
    }
}

const ACTION_WORDS: &str = "walk, stand, sit, relax, estop, reset, next-gait, previous-gait, \
                            height-up, height-down, velocity-mode, gait:<name>";

impl FromStr for PadAction {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if let Some(name) = s.strip_prefix("gait:") {
            return Gait::from_str(name)
                .map(PadAction::Gait)
                .map_err(|e| e.to_string());
        }
        Ok(match s {
            "next-gait" => PadAction::GaitStep(1),
            "previous-gait" => PadAction::GaitStep(-1),
            "height-up" => PadAction::Height(1),
            "height-down" => PadAction::Height(-1),
            "velocity-mode" => PadAction::ToggleVelocity,
            _ => match Mode::from_str(s) {
                Ok(m) => PadAction::Mode(m),
                Err(_) => return Err(format!("unknown action \"{s}\"; allowed: {ACTION_WORDS}")),
            },
        })
    }
}

impl TryFrom<String> for PadAction {
    type Error = String;
    fn try_from(s: String) -> Result<Self, String> {
        s.parse()
    }
}

impl fmt::Display for PadAction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PadAction::Mode(m) => f.write_str(m.name()),
            PadAction::Gait(g) => write!(f, "gait:{}", g.name()),
            PadAction::GaitStep(1) => f.write_str("next-gait"),
            PadAction::GaitStep(_) => f.write_str("previous-gait"),
            PadAction::Height(1) => f.write_str("height-up"),
            PadAction::Height(_) => f.write_str("height-down"),
            PadAction::ToggleVelocity => f.write_str("velocity-mode"),
        }
    }
}

impl From<PadAction> for String {
    fn from(a: PadAction) -> String {
        a.to_string()
    }
}

/// How the dashboard reads a gamepad.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GamepadConfig {
    /// Look for a gamepad at all (`false`: keyboard only, no device reader).
    pub enabled: bool,
    /// Stick travel ignored around the centre, 0 to 0.5 of full travel: worn sticks rest a few
    /// percent off centre, and that must not walk the robot.
    pub dead_zone: f64,
    /// The stick whose sideways axis turns: `right` or `left`.
    pub turn_stick: TurnStick,
    /// Frequency just outside the dead zone and at full forward (or back) travel, Hz, within
    /// 0 to 3 (the default is the advisory band of most gaits).
    pub frequency_range_hz: [f64; 2],
    /// Amplitude at full travel, 0 to 1 (negative when pulled back).
    pub max_amplitude: f64,
    /// Turn at full sideways travel, 0 to 1.
    pub max_turn: f64,
    /// Velocity drive mode: forward speed at full forward (or back) travel of the left stick,
    /// m/s, 0 to 0.6 (the wire's maximum).
    pub max_forward_m_s: f64,
    /// Velocity drive mode: yaw rate at full sideways travel of the turning stick, rad/s, 0 to
    /// 1.0 (the wire's maximum); right is negative.
    pub max_yaw_rate_rad_s: f64,
    /// Shortest time between two stick commands of one setpoint, 20 to 1000 ms: a thumb moving
    /// the stick would otherwise send a command per gamepad event. Letting go of the stick is
    /// sent at once.
    pub update_interval_ms: u64,
    /// A connected pad not heard from for this long counts as disconnected, 100 to 5000 ms (the
    /// device reader reports every 50 ms; the robot's own watchdog stands it after 500 ms).
    pub stale_after_ms: u64,
    /// Button → action. Given in the file, it replaces the whole default table; it must bind
    /// `estop` to a button.
    pub buttons: BTreeMap<Button, PadAction>,
}

impl Default for GamepadConfig {
    fn default() -> Self {
        let buttons = [
            (Button::East, PadAction::Mode(Mode::Estop)),
            (Button::Start, PadAction::Mode(Mode::Walk)),
            (Button::South, PadAction::Mode(Mode::Stand)),
            (Button::West, PadAction::Mode(Mode::Sit)),
            (Button::Select, PadAction::Mode(Mode::Reset)),
            (Button::North, PadAction::Gait(Gait::Trot)),
            (Button::LeftBumper, PadAction::GaitStep(-1)),
            (Button::RightBumper, PadAction::GaitStep(1)),
            (Button::DpadUp, PadAction::Height(1)),
            (Button::DpadDown, PadAction::Height(-1)),
            (Button::LeftTrigger, PadAction::ToggleVelocity),
        ];
        GamepadConfig {
            enabled: true,
            dead_zone: 0.15,
            turn_stick: TurnStick::Right,
            frequency_range_hz: [1.0, 2.5],
            max_amplitude: 1.0,
            max_turn: 1.0,
            max_forward_m_s: *range::VELOCITY_FORWARD_M_S.end(),
            max_yaw_rate_rad_s: *range::VELOCITY_YAW_RATE_RAD_S.end(),
            update_interval_ms: 100,
            stale_after_ms: 500,
            buttons: buttons.into_iter().collect(),
        }
    }
}

/// `key: value is out of range; allowed min to max unit`.
fn check(key: &str, value: f64, min: f64, max: f64, unit: &str) -> Result<(), String> {
    if value.is_finite() && (min..=max).contains(&value) {
        return Ok(());
    }
    Err(format!(
        "`gamepad.{key}`: {value} is out of range; allowed {min} to {max}{unit}"
    ))
}

impl GamepadConfig {
    /// Checks every value against what the mapping and the robot accept.
    pub fn validate(&self) -> Result<(), String> {
        check("dead_zone", self.dead_zone, 0.0, 0.5, "")?;
        let f = range::FREQUENCY_HZ;
        let [lo, hi] = self.frequency_range_hz;
        check("frequency_range_hz[0]", lo, *f.start(), *f.end(), " Hz")?;
        check("frequency_range_hz[1]", hi, *f.start(), *f.end(), " Hz")?;
        if lo > hi {
            return Err(format!(
                "`gamepad.frequency_range_hz`: [{lo}, {hi}] goes down; give the low frequency first"
            ));
        }
        check(
            "max_amplitude",
            self.max_amplitude,
            0.0,
            *range::AMPLITUDE.end(),
            "",
        )?;
        check("max_turn", self.max_turn, 0.0, *range::TURN.end(), "")?;
        check(
            "max_forward_m_s",
            self.max_forward_m_s,
            0.0,
            *range::VELOCITY_FORWARD_M_S.end(),
            " m/s",
        )?;
        check(
            "max_yaw_rate_rad_s",
            self.max_yaw_rate_rad_s,
            0.0,
            *range::VELOCITY_YAW_RATE_RAD_S.end(),
            " rad/s",
        )?;
        check(
            "update_interval_ms",
            self.update_interval_ms as f64,
            20.0,
            1000.0,
            " ms",
        )?;
        check(
            "stale_after_ms",
            self.stale_after_ms as f64,
            100.0,
            5000.0,
            " ms",
        )?;
        if !self
            .buttons
            .values()
            .any(|a| *a == PadAction::Mode(Mode::Estop))
        {
            return Err(
                "`gamepad.buttons`: no button is bound to `estop`; a gamepad that drives \
                        the robot must be able to stop it (e.g. east = \"estop\")"
                    .to_string(),
            );
        }
        Ok(())
    }

    /// The help line's gamepad entries: the sticks, then the e-stop, then the other buttons.
    pub fn help(&self) -> Vec<(String, String)> {
        let turn = match self.turn_stick {
            TurnStick::Right => "RS left/right",
            TurnStick::Left => "LS left/right",
        };
        let mut entries = vec![
            ("LS fwd/back".to_string(), "speed".to_string()),
            (turn.to_string(), "turn".to_string()),
        ];
        let (estop, others): (Vec<_>, Vec<_>) = self
            .buttons
            .iter()
            .partition(|(_, a)| **a == PadAction::Mode(Mode::Estop));
        for (button, action) in estop.into_iter().chain(others) {
            entries.push((button.label().to_string(), action.describe()));
        }
        entries
    }
}
