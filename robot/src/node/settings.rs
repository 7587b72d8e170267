//! Zenoh settings of the robot: from the `[zenoh]` table, a zenoh config file, and flags.

use crate::core::config::ConfigError;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum ZenohMode {
    #[default]
    Peer,
    Client,
}

/// The `[zenoh]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ZenohSettings {
    pub mode: ZenohMode,
    /// Endpoints to listen on, e.g. `tcp/0.0.0.0:7447` to accept operators over Wi-Fi.
    pub listen: Vec<String>,
    /// Endpoints (routers or peers) to connect to.
    pub connect: Vec<String>,
    /// A zenoh configuration file (JSON5) applied first; the keys above override it.
    pub config_file: Option<PathBuf>,
    /// Mirror everything published as JSON under `stoch/<id>/json/...`.
    pub json_mirror: bool,
    /// Multicast scouting finds peers on the LAN; off by default so the robot only talks to
    /// the endpoints it is given.
    pub multicast_scouting: bool,
    /// Gossip scouting (peers telling each other about peers).
    pub gossip_scouting: bool,
}

impl Default for ZenohSettings {
    fn default() -> Self {
        ZenohSettings {
            mode: ZenohMode::Peer,
            listen: vec!["tcp/127.0.0.1:7447".into()],
            connect: Vec::new(),
            config_file: None,
            json_mirror: true,
            multicast_scouting: false,
            gossip_scouting: true,
        }
    }
}

fn json_list(items: &[String]) -> String {
    serde_json::to_string(items).unwrap_or_else(|_| "[]".into())
}

impl ZenohSettings {
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (key, endpoints) in [
            ("zenoh.listen", &self.listen),
            ("zenoh.connect", &self.connect),
        ] {
            for endpoint in endpoints {
                if endpoint.parse::<zenoh::config::EndPoint>().is_err() {
                    return Err(ConfigError::invalid(
                        key,
                        format!("\"{endpoint}\""),
                        "zenoh endpoints such as \"tcp/127.0.0.1:7447\"",
                    ));
                }
            }
        }
        Ok(())
    }

    /// The zenoh configuration these settings describe.
    pub fn to_zenoh_config(&self) -> anyhow::Result<zenoh::Config> {
        let mut config = match &self.config_file {
            Some(path) => zenoh::Config::from_file(path).map_err(|e| {
                anyhow::anyhow!(
                    "cannot load the zenoh configuration {}: {e}",
                    path.display()
                )
            })?,
            None => zenoh::Config::default(),
        };
        let mode = match self.mode {
            ZenohMode::Peer => "\"peer\"",
            ZenohMode::Client => "\"client\"",
        };
        let settings = [
            ("mode", mode.to_string()),
            (
                "scouting/multicast/enabled",
                self.multicast_scouting.to_string(),
            ),
            ("scouting/gossip/enabled", self.gossip_scouting.to_string()),
        ];
        for (key, value) in settings {
            config
                .insert_json5(key, &value)
                .map_err(|e| anyhow::anyhow!("zenoh setting {key} = {value}: {e}"))?;
        }
        if !self.listen.is_empty() {
            config
                .insert_json5("listen/endpoints", &json_list(&self.listen))
                .map_err(|e| anyhow::anyhow!("zenoh listen endpoints: {e}"))?;
        }
        if !self.connect.is_empty() {
            config
                .insert_json5("connect/endpoints", &json_list(&self.connect))
                .map_err(|e| anyhow::anyhow!("zenoh connect endpoints: {e}"))?;
        }
        Ok(config)
    }
}
