//! Zenoh settings of the robot: from the `[zenoh]` table, a zenoh config file, and flags.

use crate::core::config::ConfigError;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

mod zenoh_config;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum ZenohMode {
    #[default]
    Peer,
    Client,
}

/// The `[zenoh]` table.
///
/// `mode`, `listen` and the two scouting switches are optional: a key left out takes its value
/// from `config_file` when one is given (or zenoh's own default for what the file leaves out),
/// and the robot's built-in default otherwise ([`ZenohSettings::BUILT_IN_LISTEN`], peer mode,
/// multicast off, gossip on). A key that is given always wins over the file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ZenohSettings {
    pub mode: Option<ZenohMode>,
    /// Endpoints to listen on, e.g. `tcp/0.0.0.0:7447` to accept operators over Wi-Fi; `[]`
    /// listens nowhere (usual for a robot in client mode, which is the default there).
    pub listen: Option<Vec<String>>,
    /// Endpoints (routers or peers) to connect to; empty leaves the file's (or none).
    pub connect: Vec<String>,
    /// A zenoh configuration file (JSON5) applied first; the keys given here override it.
    pub config_file: Option<PathBuf>,
    /// Mirror everything published as JSON under `stoch/<id>/json/...`.
    pub json_mirror: bool,
    /// Multicast scouting finds peers on the LAN; off by default so the robot only talks to
    /// the endpoints it is given.
    pub multicast_scouting: Option<bool>,
    /// Gossip scouting (peers telling each other about peers).
    pub gossip_scouting: Option<bool>,
    /// The largest message zenoh may reassemble from a peer (`transport/link/rx/
    /// max_message_size`); zenoh does it before any payload check or access rule applies, so
    /// this bound is applied over any `config_file`.
    pub max_message_bytes: usize,
    /// When another robot with this id is already on the network: wait for it to leave
    /// (true) instead of refusing to start (false, the default).
    pub wait_if_id_taken: bool,
    /// In client mode, how long to wait between attempts to reach a router that is not up
    /// yet, s. The robot keeps trying (and says so) rather than exiting.
    pub connect_retry_s: f64,
}

/// The allowed range of `zenoh.max_message_bytes`.
pub const MAX_MESSAGE_BYTES_RANGE: std::ops::RangeInclusive<usize> =
    stoch_protocol::MAX_PAYLOAD_BYTES..=16 * 1024 * 1024;

impl Default for ZenohSettings {
    fn default() -> Self {
        ZenohSettings {
            mode: None,
            listen: None,
            connect: Vec::new(),
            config_file: None,
            json_mirror: true,
            multicast_scouting: None,
            gossip_scouting: None,
            max_message_bytes: stoch_protocol::MAX_ZENOH_MESSAGE_BYTES,
            wait_if_id_taken: false,
            connect_retry_s: 2.0,
        }
    }
}

/// The allowed range of `zenoh.connect_retry_s`.
pub const CONNECT_RETRY_S_RANGE: std::ops::RangeInclusive<f64> = 0.1..=60.0;

impl ZenohSettings {
    /// Where a peer-mode robot listens when neither this table nor a config file says.
    pub const BUILT_IN_LISTEN: &'static str = "tcp/127.0.0.1:7447";

    /// Listens only on `endpoints`, with multicast and gossip scouting off: a robot that talks
    /// to exactly the sessions it is given (tests, the demo, benchmarks).
    pub fn listen_only(&mut self, endpoints: Vec<String>) {
        self.listen = Some(endpoints);
        self.multicast_scouting = Some(false);
        self.gossip_scouting = Some(false);
    }

    /// The mode the session will run in: this table's, else the config file's, else peer.
    pub fn effective_mode(&self, config: &zenoh::Config) -> ZenohMode {
        if let Some(mode) = self.mode {
            return mode;
        }
        match config.get_json("mode").ok().as_deref() {
            Some("\"client\"") => ZenohMode::Client,
            _ => ZenohMode::Peer,
        }
    }

    /// Checks that the bounds are in range and the endpoints parse, before zenoh sees them; the
    /// error names the first key that is wrong.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !CONNECT_RETRY_S_RANGE.contains(&self.connect_retry_s) {
            return Err(ConfigError::invalid(
                "zenoh.connect_retry_s",
                self.connect_retry_s.to_string(),
                &format!(
                    "{} to {} s",
                    CONNECT_RETRY_S_RANGE.start(),
                    CONNECT_RETRY_S_RANGE.end()
                ),
            ));
        }
        if !MAX_MESSAGE_BYTES_RANGE.contains(&self.max_message_bytes) {
            return Err(ConfigError::invalid(
                "zenoh.max_message_bytes",
                self.max_message_bytes.to_string(),
                &format!(
                    "{} to {} bytes",
                    MAX_MESSAGE_BYTES_RANGE.start(),
                    MAX_MESSAGE_BYTES_RANGE.end()
                ),
            ));
        }
        self.validate_endpoints()
    }

    /// Every `listen` and `connect` endpoint parses as a zenoh endpoint.
    fn validate_endpoints(&self) -> Result<(), ConfigError> {
        for (key, endpoints) in [
            ("zenoh.listen", self.listen.as_deref().unwrap_or_default()),
            ("zenoh.connect", self.connect.as_slice()),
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
}

/// Why the configuration is open to the network, if it is: a listener beyond loopback with
/// neither user/password authentication, an access-control list, nor mutual TLS on it. In that
/// setup anyone who reaches the port can command the robot and publish fake status.
pub fn exposure_warning(config: &zenoh::Config) -> Option<String> {
    let get = |key: &str| {
        config
            .get_json(key)
            .ok()
            .and_then(|text| serde_json::from_str::<serde_json::Value>(&text).ok())
            .unwrap_or(serde_json::Value::Null)
    };
    let set = |value: serde_json::Value| !value.is_null() && value != serde_json::json!(false);
    let usrpwd =
        set(get("transport/auth/usrpwd/user")) || set(get("transport/auth/usrpwd/dictionary_file"));
    let acl = get("access_control/enabled") == serde_json::json!(true);
    let mtls = get("transport/link/tls/enable_mtls") == serde_json::json!(true);
    if usrpwd || acl {
        return None;
    }
    let mut endpoints = Vec::new();
    let listen = get("listen/endpoints");
    // Zenoh allows a list or a per-mode map of lists; only this mode's entry applies.
    let listen = match (&listen, get("mode")) {
        (serde_json::Value::Object(map), serde_json::Value::String(mode)) => {
            map.get(&mode).cloned().unwrap_or_default()
        }
        _ => listen,
    };
    collect_strings(&listen, &mut endpoints);
    let open: Vec<&String> = endpoints
        .iter()
        .filter(|e| !(is_loopback_endpoint(e) || (mtls && e.starts_with("tls/"))))
        .collect();
    (!open.is_empty()).then(|| {
        format!(
            "the robot listens on {} with no authentication and no access control: anyone who \
             can reach it can command the robot and publish fake status; use \
             deploy/zenoh/robot-usrpwd-acl.json5 or robot-mtls.json5 on a shared network",
            open.iter()
                .map(|e| e.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )
    })
}

/// Every string in a JSON value (zenoh allows a list or a per-mode map of lists).
fn collect_strings(value: &serde_json::Value, out: &mut Vec<String>) {
    match value {
        serde_json::Value::String(s) => out.push(s.clone()),
        serde_json::Value::Array(items) => items.iter().for_each(|v| collect_strings(v, out)),
        serde_json::Value::Object(map) => map.values().for_each(|v| collect_strings(v, out)),
        _ => {}
    }
}

/// True for `proto/127.x.x.x:port`, `proto/localhost:port` and `proto/[::1]:port`.
pub fn is_loopback_endpoint(endpoint: &str) -> bool {
    let address = endpoint.split_once('/').map_or(endpoint, |(_, rest)| rest);
    let address = address.split(['?', '#']).next().unwrap_or(address);
    let host = match address.rsplit_once(':') {
        Some((host, _port)) => host,
        None => address,
    };
    let host = host.trim_start_matches('[').trim_end_matches(']');
    host == "localhost"
        || host
            .parse::<std::net::IpAddr>()
            .is_ok_and(|ip| ip.is_loopback())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config_with(listen: &[&str], extra: &[(&str, &str)]) -> zenoh::Config {
        let settings = ZenohSettings {
            listen: Some(listen.iter().map(|s| s.to_string()).collect()),
            ..ZenohSettings::default()
        };
        let mut config = settings.to_zenoh_config().expect("valid");
        for (key, value) in extra {
            config.insert_json5(key, value).expect("valid key");
        }
        config
    }

    #[test]
    fn loopback_endpoints_are_recognised() {
        assert!(is_loopback_endpoint("tcp/127.0.0.1:7447"));
        assert!(is_loopback_endpoint("tcp/127.3.2.1:7447"));
        assert!(is_loopback_endpoint("tcp/[::1]:7447"));
        assert!(is_loopback_endpoint("tcp/localhost:7447"));
        assert!(!is_loopback_endpoint("tcp/0.0.0.0:7447"));
        assert!(!is_loopback_endpoint("tcp/[::]:7447"));
        assert!(!is_loopback_endpoint("tls/192.168.1.4:7447"));
    }

    #[test]
    fn the_default_is_not_exposed() {
        assert_eq!(
            exposure_warning(&config_with(&["tcp/127.0.0.1:7447"], &[])),
            None
        );
    }

    /// A zenoh config file with `text` as its whole content, and settings that use it.
    pub(super) fn with_file(
        text: &str,
        settings: ZenohSettings,
    ) -> (tempfile::TempDir, ZenohSettings) {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("zenoh.json5");
        std::fs::write(&path, text).expect("write");
        let settings = ZenohSettings {
            config_file: Some(path),
            ..settings
        };
        (dir, settings)
    }

    #[test]
    fn zenohs_own_default_listener_in_peer_mode_counts_as_wide() {
        // A file that leaves `listen` out leaves zenoh's default: every interface, for a peer.
        let (_dir, settings) = with_file("{}", ZenohSettings::default());
        let config = settings.to_zenoh_config().expect("valid");
        assert!(exposure_warning(&config).is_some());
    }

    #[test]
    fn an_empty_listen_list_listens_nowhere() {
        assert_eq!(exposure_warning(&config_with(&[], &[])), None);
    }

    #[test]
    fn listening_widely_without_authentication_warns() {
        let warning = exposure_warning(&config_with(&["tcp/0.0.0.0:7447"], &[]));
        assert!(warning.is_some_and(|w| w.contains("tcp/0.0.0.0:7447")));
    }

    #[test]
    fn user_password_or_an_acl_or_mtls_silences_the_warning() {
        let wide = ["tcp/0.0.0.0:7447"];
        let usrpwd = [("transport/auth/usrpwd/dictionary_file", "\"/etc/c\"")];
        assert_eq!(exposure_warning(&config_with(&wide, &usrpwd)), None);
        let acl = [("access_control/enabled", "true")];
        assert_eq!(exposure_warning(&config_with(&wide, &acl)), None);
        let mtls = [("transport/link/tls/enable_mtls", "true")];
        assert_eq!(
            exposure_warning(&config_with(&["tls/0.0.0.0:7447"], &mtls)),
            None
        );
    }

    #[test]
    fn the_message_size_limit_is_set_and_validated() {
        let config = ZenohSettings::default().to_zenoh_config().expect("valid");
        let limit = config
            .get_json(stoch_protocol::ZENOH_MAX_MESSAGE_KEY)
            .expect("set");
        assert_eq!(limit, stoch_protocol::MAX_ZENOH_MESSAGE_BYTES.to_string());
        let huge = ZenohSettings {
            max_message_bytes: 1 << 30,
            ..ZenohSettings::default()
        };
        let error = huge.validate().expect_err("refused").to_string();
        assert!(error.contains("zenoh.max_message_bytes"), "{error}");
    }
}
