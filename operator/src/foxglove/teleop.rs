//! Commands from Foxglove, with `--allow-teleop` only. Two client channels are understood:
//!
//! - the Teleop panel's `geometry_msgs/Twist` (JSON `{"linear": {"x": ..}, "angular": {"z": ..}}`)
//!   on any topic: `linear.x` becomes the stride amplitude and `angular.z` the turn (each clamped
//!   to −1..1); a non-zero twist asks for walk, an all-zero one for stand;
//! - [`COMMAND_TOPIC`], JSON `{"key": "<gait|frequency|amplitude|turn|height|mode>", "value": ..}`
//!   (the Publish panel), decoded and range-checked by the protocol's own [`decode_command`].
//!
//! The bridge is then an operator like the dashboard: its own id, its token and heartbeats, held
//! only while teleop messages keep coming ([`TELEOP_HOLD`]); when they stop, the token goes away
//! and the robot's watchdog stands it. The robot applies its own authority rules and validation.

use std::time::Duration;

use serde::Deserialize;
use serde_json::Value;
use stoch_protocol::{decode_command, Command, CommandKind, Mode};

/// Client topic for raw commands.
pub const COMMAND_TOPIC: &str = "stoch/cmd";
/// How long after the last teleop message the bridge keeps its token and heartbeats (the
/// Teleop panel publishes at 1 Hz by default while a direction is held).
pub const TELEOP_HOLD: Duration = Duration::from_millis(1200);

#[derive(Deserialize, Default)]
#[serde(default)]
struct Vector {
    x: f64,
    z: f64,
}

#[derive(Deserialize)]
struct Twist {
    #[serde(default)]
    linear: Vector,
    #[serde(default)]
    angular: Vector,
}

#[derive(Deserialize)]
struct RawCommand {
    key: String,
    value: Value,
}

/// The commands one client message asks for, in order, or a sentence saying why none.
pub fn commands_from_client(
    topic: &str,
    schema_name: &str,
    payload: &[u8],
) -> Result<Vec<Command>, String> {
    if topic == COMMAND_TOPIC {
        return raw_command(payload).map(|c| vec![c]);
    }
    if schema_name.ends_with("Twist") {
        let twist: Twist = serde_json::from_slice(payload)
            .map_err(|e| format!("{topic}: not a JSON geometry_msgs/Twist: {e}"))?;
        return Ok(twist_commands(twist.linear.x, twist.angular.z));
    }
    Err(format!(
        "{topic}: only {COMMAND_TOPIC} and geometry_msgs/Twist channels become commands"
    ))
}

/// A twist as amplitude, turn and the mode it implies.
pub fn twist_commands(forward: f64, turn: f64) -> Vec<Command> {
    let clamp = |v: f64| {
        if v.is_finite() {
            v.clamp(-1.0, 1.0)
        } else {
            0.0
        }
    };
    let (forward, turn) = (clamp(forward), clamp(turn));
    if forward == 0.0 && turn == 0.0 {
        return vec![Command::Mode(Mode::Stand)];
    }
    vec![
        Command::Amplitude(forward),
        Command::Turn(turn),
        Command::Mode(Mode::Walk),
    ]
}

fn raw_command(payload: &[u8]) -> Result<Command, String> {
    let raw: RawCommand = serde_json::from_slice(payload)
        .map_err(|e| format!("{COMMAND_TOPIC}: expected {{\"key\": .., \"value\": ..}}: {e}"))?;
    let kind = CommandKind::ALL
        .into_iter()
        .find(|k| k.name() == raw.key && *k != CommandKind::Heartbeat)
        .ok_or_else(|| {
            format!(
                "{COMMAND_TOPIC}: unknown key {:?}; one of gait, frequency, amplitude, turn, height, mode, velocity",
                raw.key
            )
        })?;
    let value = raw.value.to_string();
    decode_command(kind, Some("application/json"), value.as_bytes()).map_err(|e| e.to_string())
}
