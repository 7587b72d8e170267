//! The robot's configuration file: one TOML file for everything.
//!
//! Sections arrive with the rooms that use them; unknown keys are errors, so a typo is caught.

use crate::core::config::{parse_toml, ConfigError};
use crate::core::ControlConfig;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The whole file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotConfig {
    /// Robot id, `[a-z0-9][a-z0-9_-]{0,31}`; keys are `stoch/<id>/...`.
    pub robot_id: String,
    /// Control loop rate, Hz, 10 to 1000.
    pub rate_hz: f64,
    pub control: ControlConfig,
}

impl Default for RobotConfig {
    fn default() -> Self {
        RobotConfig {
            robot_id: "stoch".into(),
            rate_hz: 50.0,
            control: ControlConfig::default(),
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
        let text = std::fs::read_to_string(path).map_err(|e| {
            anyhow::anyhow!("cannot read the configuration file {}: {e}", path.display())
        })?;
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
        self.control.validate("control.")
    }
}
