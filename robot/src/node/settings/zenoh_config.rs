//! The zenoh config built from [`ZenohSettings`]: the config file (or zenoh's defaults) first,
//! then every key the table gives, then the robot's built-in defaults for the keys that neither
//! the table nor a file sets.

use super::{ZenohMode, ZenohSettings};

impl ZenohSettings {
    /// The zenoh configuration these settings describe.
    pub fn to_zenoh_config(&self) -> anyhow::Result<zenoh::Config> {
        let mut config = self.base_config()?;
        let from_file = self.config_file.is_some();
        insert_keys(&mut config, self.keys_to_set(from_file))?;
        // After the mode is in: a peer's and a client's default listeners differ.
        if let Some(endpoints) = self.listen_to_set(&config, from_file) {
            if from_file && endpoints.is_empty() {
                warn_if_the_files_listeners_are_dropped(&config);
            }
            config
                .insert_json5("listen/endpoints", &json_list(&endpoints))
                .map_err(|e| anyhow::anyhow!("zenoh listen endpoints: {e}"))?;
        }
        if !self.connect.is_empty() {
            config
                .insert_json5("connect/endpoints", &json_list(&self.connect))
                .map_err(|e| anyhow::anyhow!("zenoh connect endpoints: {e}"))?;
        }
        Ok(config)
    }

    /// What the table's keys are applied over: the config file, or zenoh's defaults without one.
    fn base_config(&self) -> anyhow::Result<zenoh::Config> {
        match &self.config_file {
            Some(path) => zenoh::Config::from_file(path).map_err(|e| {
                anyhow::anyhow!(
                    "cannot load the zenoh configuration {}: {e}",
                    path.display()
                )
            }),
            None => Ok(zenoh::Config::default()),
        }
    }

    /// The scalar keys to write, as JSON5: the message size bound always (it must hold over
    /// any file), then the mode and the scouting switches.
    fn keys_to_set(&self, from_file: bool) -> Vec<(&'static str, String)> {
        let mut keys = vec![(
            stoch_protocol::ZENOH_MAX_MESSAGE_KEY,
            self.max_message_bytes.to_string(),
        )];
        if let Some(mode) = self.mode_to_set(from_file) {
            // A unit variant serialises to its lowercase name: it cannot fail.
            keys.push(("mode", serde_json::to_string(&mode).unwrap_or_default()));
        }
        for (key, on) in self.scouting_to_set(from_file) {
            keys.push((key, on.to_string()));
        }
        keys
    }

    /// The table's mode, else none over a file (the file's stands), else peer.
    fn mode_to_set(&self, from_file: bool) -> Option<ZenohMode> {
        given_or_built_in(self.mode, from_file, || ZenohMode::Peer)
    }

    /// Each scouting switch the table gives, else none over a file (the file's stands), else
    /// the built-in one: multicast off, gossip on.
    fn scouting_to_set(&self, from_file: bool) -> Vec<(&'static str, bool)> {
        let scouting = [
            ("scouting/multicast/enabled", self.multicast_scouting, false),
            ("scouting/gossip/enabled", self.gossip_scouting, true),
        ];
        scouting
            .into_iter()
            .filter_map(|(key, given, built_in)| {
                given_or_built_in(given, from_file, || built_in).map(|on| (key, on))
            })
            .collect()
    }

    /// The table's listeners, else none over a file (the file's stand), else the built-in ones
    /// for the mode `config` now holds.
    fn listen_to_set(&self, config: &zenoh::Config, from_file: bool) -> Option<Vec<String>> {
        given_or_built_in(self.listen.clone(), from_file, || {
            // A client does not listen unless told to.
            match self.effective_mode(config) {
                ZenohMode::Peer => vec![Self::BUILT_IN_LISTEN.to_string()],
                ZenohMode::Client => Vec::new(),
            }
        })
    }
}

/// Writes each `(key, JSON5 value)` into `config`, stopping at the first one zenoh refuses.
fn insert_keys(config: &mut zenoh::Config, keys: Vec<(&str, String)>) -> anyhow::Result<()> {
    for (key, value) in keys {
        config
            .insert_json5(key, &value)
            .map_err(|e| anyhow::anyhow!("zenoh setting {key} = {value}: {e}"))?;
    }
    Ok(())
}

/// `listen = []` over a file that has listeners silently makes the robot unreachable, which is
/// rarely what was meant: say so.
fn warn_if_the_files_listeners_are_dropped(config: &zenoh::Config) {
    let in_file = config.get_json("listen/endpoints").unwrap_or_default();
    if in_file.contains('/') {
        tracing::warn!(
            "zenoh.listen = [] replaces the endpoints of the config file ({in_file}): \
             the robot listens nowhere; leave listen out to use the file's"
        );
    }
}

/// What a key is set to: the table's value, else nothing over a config file (the file's
/// stands), else the built-in one.
fn given_or_built_in<T>(
    given: Option<T>,
    from_file: bool,
    built_in: impl FnOnce() -> T,
) -> Option<T> {
    given.or_else(|| (!from_file).then(built_in))
}

/// The endpoints as the JSON5 list zenoh's `*/endpoints` keys take.
fn json_list(items: &[String]) -> String {
    serde_json::to_string(items).unwrap_or_else(|_| "[]".into())
}

#[cfg(test)]
mod tests {
    use super::super::tests::with_file;
    use super::*;

    fn json(config: &zenoh::Config, key: &str) -> String {
        config.get_json(key).expect("a zenoh key")
    }

    #[test]
    fn a_config_files_listen_and_scouting_are_not_overridden_by_the_built_in_defaults() {
        let file = r#"{ listen: { endpoints: ["tcp/127.0.0.1:7999"] },
                        scouting: { gossip: { enabled: false }, multicast: { enabled: true } } }"#;
        let (_dir, settings) = with_file(file, ZenohSettings::default());
        let config = settings.to_zenoh_config().expect("valid");
        assert!(json(&config, "listen/endpoints").contains("tcp/127.0.0.1:7999"));
        assert_eq!(json(&config, "scouting/gossip/enabled"), "false");
        assert_eq!(json(&config, "scouting/multicast/enabled"), "true");
    }

    #[test]
    fn keys_given_in_the_table_win_over_the_config_file() {
        let file = r#"{ mode: "client", listen: { endpoints: ["tcp/127.0.0.1:7999"] },
                        scouting: { gossip: { enabled: true } } }"#;
        let given = ZenohSettings {
            mode: Some(ZenohMode::Peer),
            listen: Some(vec!["tcp/127.0.0.1:7001".into()]),
            gossip_scouting: Some(false),
            ..ZenohSettings::default()
        };
        let (_dir, settings) = with_file(file, given);
        let config = settings.to_zenoh_config().expect("valid");
        assert_eq!(json(&config, "mode"), "\"peer\"");
        let listen = json(&config, "listen/endpoints");
        assert!(
            listen.contains("7001") && !listen.contains("7999"),
            "{listen}"
        );
        assert_eq!(json(&config, "scouting/gossip/enabled"), "false");
    }

    #[test]
    fn without_a_file_a_peer_listens_on_loopback_and_a_client_nowhere() {
        let peer = ZenohSettings::default().to_zenoh_config().expect("valid");
        assert!(json(&peer, "listen/endpoints").contains(ZenohSettings::BUILT_IN_LISTEN));
        assert_eq!(json(&peer, "scouting/multicast/enabled"), "false");
        assert_eq!(json(&peer, "scouting/gossip/enabled"), "true");
        let client = ZenohSettings {
            mode: Some(ZenohMode::Client),
            ..ZenohSettings::default()
        };
        let config = client.to_zenoh_config().expect("valid");
        assert!(!json(&config, "listen/endpoints").contains("tcp/"));
        assert_eq!(client.effective_mode(&config), ZenohMode::Client);
    }

    #[test]
    fn the_mode_comes_from_the_file_when_the_table_leaves_it_out() {
        let (_dir, settings) = with_file(r#"{ mode: "client" }"#, ZenohSettings::default());
        let config = settings.to_zenoh_config().expect("valid");
        assert_eq!(settings.effective_mode(&config), ZenohMode::Client);
    }
}
