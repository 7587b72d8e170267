//! The robot's configuration file: one TOML file for everything.
//!
//! Sections arrive with the rooms that use them; unknown keys are errors, so a typo is caught.

use crate::calibrate::CalibrationSettings;
use crate::core::config::{parse_toml, ConfigError};
use crate::core::ControlConfig;
use crate::node::ZenohSettings;
use crate::safety::SafetyConfig;
use serde::{Deserialize, Serialize};
use std::path::Path;
use stoch_hardware::HardwareConfig;
use stoch_protocol::Setpoints;

/// The commented default configuration (`stoch-robot --print-default-config`). A test checks
/// that it parses to exactly [`RobotConfig::default`], so the two cannot drift apart.
pub const DEFAULT_CONFIG_TOML: &str = include_str!("../default-config.toml");

/// The whole file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotConfig {
    /// Robot id, `[a-z0-9][a-z0-9_-]{0,31}`; keys are `stoch/<id>/...`.
    pub robot_id: String,
    /// Control loop rate, Hz, 10 to 1000.
    pub rate_hz: f64,
    /// Real-time priority and locked memory for the loop thread, where permitted.
    pub realtime: RealtimeConfig,
    /// The setpoints in force at start-up.
    pub setpoints: Setpoints,
    pub control: ControlConfig,
    pub safety: SafetyConfig,
    pub hardware: HardwareConfig,
    pub calibration: CalibrationSettings,
    pub zenoh: ZenohSettings,
}

/// `[realtime]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RealtimeConfig {
    /// Try SCHED_FIFO and mlockall (logged and skipped when not permitted).
    pub enabled: bool,
    /// SCHED_FIFO priority of the loop thread, 1 to 99.
    pub priority: i32,
}

impl Default for RealtimeConfig {
    fn default() -> Self {
        RealtimeConfig {
            enabled: true,
            priority: 80,
        }
    }
}

impl Default for RobotConfig {
    fn default() -> Self {
        RobotConfig {
            robot_id: "stoch".into(),
            rate_hz: 50.0,
            realtime: RealtimeConfig::default(),
            setpoints: Setpoints::default(),
            control: ControlConfig::default(),
            safety: SafetyConfig::default(),
            hardware: HardwareConfig::default(),
            calibration: CalibrationSettings::default(),
            zenoh: ZenohSettings::default(),
        }
    }
}

impl RobotConfig {
    /// Parses and validates a configuration document.
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let config: RobotConfig = parse_toml(text)?;
        config.validate()?;
        Ok(config)
    }

    /// Reads and validates a configuration file; the error names the file and the key.
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let text = read_limited(path, MAX_CONFIG_BYTES)?;
        Self::from_toml(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
    }

    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(self.rate_hz.is_finite() && (10.0..=1000.0).contains(&self.rate_hz)) {
            return Err(ConfigError::invalid(
                "rate_hz",
                self.rate_hz,
                "a loop rate from 10 to 1000 Hz",
            ));
        }
        if let Err(e) = stoch_protocol::validate_robot_id(&self.robot_id) {
            return Err(ConfigError::invalid(
                "robot_id",
                format!("\"{}\"", self.robot_id),
                &e.to_string(),
            ));
        }
        if !(1..=99).contains(&self.realtime.priority) {
            return Err(ConfigError::invalid(
                "realtime.priority",
                self.realtime.priority,
                "a SCHED_FIFO priority from 1 to 99",
            ));
        }
        if let Err(e) = self.setpoints.validate() {
            return Err(setpoint_error(&e));
        }
        self.control.validate("control.")?;
        self.safety
            .validate(self.control.limits.servo_max_speed_deg_s)?;
        self.hardware.validate().map_err(|message| ConfigError {
            key: "hardware".into(),
            message,
        })?;
        self.calibration.validate()?;
        self.zenoh.validate()
    }
}

/// A configuration file is a few KB; anything past this is not one (e.g. `/dev/zero`).
pub const MAX_CONFIG_BYTES: u64 = 1024 * 1024;

/// Reads a text file of at most `limit` bytes, without reading more than that.
pub fn read_limited(path: &Path, limit: u64) -> anyhow::Result<String> {
    use std::io::Read;
    let cannot = |e: &dyn std::fmt::Display| {
        anyhow::anyhow!("cannot read the configuration file {}: {e}", path.display())
    };
    let file = std::fs::File::open(path).map_err(|e| cannot(&e))?;
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| cannot(&e))?;
    if bytes.len() as u64 > limit {
        anyhow::bail!(
            "the configuration file {} is larger than {} KiB; is it the right file?",
            path.display(),
            limit / 1024
        );
    }
    String::from_utf8(bytes).map_err(|_| cannot(&"it is not UTF-8 text"))
}

/// A `[setpoints]` error named by its configuration key (`setpoints.frequency_hz`), not by
/// the wire key of the matching command.
fn setpoint_error(e: &stoch_protocol::CommandError) -> ConfigError {
    use stoch_protocol::CommandError;
    let field = match e {
        CommandError::OutOfRange { kind, .. }
        | CommandError::NotFinite { kind, .. }
        | CommandError::Payload { kind, .. }
        | CommandError::UnknownName { kind, .. } => Setpoints::field_name(*kind),
        _ => "setpoints",
    };
    let text = e.to_string();
    let prefix = format!("{}: ", e.key());
    ConfigError {
        key: format!("setpoints.{field}"),
        message: text.strip_prefix(&prefix).unwrap_or(&text).to_string(),
    }
}
