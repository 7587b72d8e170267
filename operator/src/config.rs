//! The operator's configuration file (`--config FILE`, TOML). Today it holds the dashboard's
//! `[gamepad]` table; every key is optional, and `operator/default-config.toml` is the whole
//! commented default (a test keeps it equal to [`OperatorConfig::default`]).

use std::path::Path;

use anyhow::{anyhow, Result};
use serde::{Deserialize, Serialize};

use crate::gamepad::GamepadConfig;

/// The commented default configuration, as shipped.
pub const DEFAULT_CONFIG: &str = include_str!("../default-config.toml");

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OperatorConfig {
    pub gamepad: GamepadConfig,
}

impl OperatorConfig {
    /// Parses and checks `text`; `origin` names it in errors (a file name).
    pub fn parse(text: &str, origin: &str) -> Result<OperatorConfig> {
        let config: OperatorConfig =
            toml::from_str(text).map_err(|e| anyhow!("{origin}: {}", e.message().trim_end()))?;
        config
            .gamepad
            .validate()
            .map_err(|e| anyhow!("{origin}: {e}"))?;
        Ok(config)
    }

    /// Reads `path`, or the defaults without one.
    pub fn load(path: Option<&Path>) -> Result<OperatorConfig> {
        let Some(path) = path else {
            return Ok(OperatorConfig::default());
        };
        let text = std::fs::read_to_string(path)
            .map_err(|e| anyhow!("--config: could not read {}: {e}", path.display()))?;
        OperatorConfig::parse(&text, &path.display().to_string())
    }
}
