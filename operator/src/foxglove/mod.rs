//! `stoch-operator foxglove`: the robot in Foxglove, live, over the Foxglove WebSocket protocol
//! (the official SDK's server), and the same 3D channels for `record`.
//!
//! Channels: [`TRANSFORMS_TOPIC`] (`foxglove.FrameTransforms`), [`SCENE_TOPIC`]
//! (`foxglove.SceneUpdate`), [`LOG_TOPIC`] (`foxglove.Log`, the robot's events), and the
//! robot's telemetry, status and events as JSON with JSON schemas on `stoch/<id>/<suffix>`, as
//! `record` writes them (so plots and layouts work on both). See [`scene`] for what is drawn.
//!
//! The bridge is one more subscriber to the robot (the same subscriptions as `record`): it
//! adds no load to the robot's control loop, and nothing is encoded for Foxglove while no client
//! subscribes. Commands only with `--allow-teleop` ([`teleop`]).

pub mod bridge;
pub mod cli;
mod draw;
mod drive;
pub mod model;
pub mod scene;
pub mod teleop;

pub use bridge::{serve, BridgeOptions, BridgeReport};
pub use model::{fetch_info, model_from_config_toml};
pub use scene::{SceneBuilder, SceneOutput};

use foxglove::schemas::{log, Log};
use stoch_protocol::{Event, EventKind};

/// The transforms channel.
pub const TRANSFORMS_TOPIC: &str = "viz/transforms";
/// The scene channel.
pub const SCENE_TOPIC: &str = "viz/scene";
/// The robot's events as Foxglove log lines.
pub const LOG_TOPIC: &str = "viz/log";
/// The WebSocket port Foxglove connects to by default.
pub const DEFAULT_PORT: u16 = 8765;

/// A robot event as a Foxglove log line (faults and rejections are warnings).
pub fn event_log(robot: &str, event: &Event, stamp_unix_ns: u64) -> Log {
    let level = match event.kind {
        EventKind::Fault | EventKind::Rejected => log::Level::Warning,
        _ => log::Level::Info,
    };
    Log {
        timestamp: Some(draw::timestamp(stamp_unix_ns)),
        level: level as i32,
        message: event.message.clone(),
        name: format!(
            "stoch/{robot}/events/{}",
            crate::event_kind_name(event.kind)
        ),
        file: String::new(),
        line: 0,
    }
}
