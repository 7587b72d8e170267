//! The one place a `zenoh::Config` is built, from the command-line flags.
//!
//! Order: `--zenoh-config FILE` (if given) is loaded first, then the flags override it. Without a
//! file, the defaults are peer mode and `tcp/127.0.0.1:7447` (the robot's default listener).
//! Multicast scouting is always off: robots are reached through `--connect` (or a router).
//!
//! Security (README.md, section Security; `deploy/zenoh/robot-*.json5`): `--user`/`--password` map
//! to
//! `transport/auth/usrpwd`, and `--tls-ca`/`--tls-cert`/`--tls-key` to the client side of
//! `transport/link/tls` (`root_ca_certificate`, `connect_certificate`, `connect_private_key`,
//! and `enable_mtls`, which makes zenoh present the certificate).

use std::path::PathBuf;

use anyhow::{anyhow, Result};
use serde_json::json;

/// The robot's default listener, and the operator's default `--connect`.
pub const DEFAULT_CONNECT: &str = "tcp/127.0.0.1:7447";

/// Zenoh session mode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum SessionMode {
    /// Talks directly to the peers and routers it connects to (the default).
    #[default]
    Peer,
    /// Goes through one router.
    Client,
}

impl SessionMode {
    fn name(self) -> &'static str {
        match self {
            SessionMode::Peer => "peer",
            SessionMode::Client => "client",
        }
    }
}

/// How to open the Zenoh session: the resolved common flags.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SessionOptions {
    /// `--mode`; `None` means the file's, or peer without a file.
    pub mode: Option<SessionMode>,
    /// `--connect` endpoints; empty means the file's, or [`DEFAULT_CONNECT`] without a file.
    pub connect: Vec<String>,
    /// `--listen` endpoints; empty means the file's, or zenoh's default.
    pub listen: Vec<String>,
    /// `--zenoh-config FILE`.
    pub config_file: Option<PathBuf>,
    /// `--user` / `--password`: zenoh user-password authentication (both or neither).
    pub user: Option<String>,
    pub password: Option<String>,
    /// `--tls-ca FILE`: the CA that signed the robot's TLS certificate (`tls/...` endpoints).
    pub tls_ca: Option<PathBuf>,
    /// `--tls-cert FILE` / `--tls-key FILE`: this client's certificate and key for mutual TLS
    /// (both or neither); the certificate's common name is the role the robot grants.
    pub tls_cert: Option<PathBuf>,
    pub tls_key: Option<PathBuf>,
    /// Gossip scouting (on in zenoh by default); tests switch it off so that parallel tests
    /// never find each other.
    pub gossip: bool,
}

impl SessionOptions {
    /// Peer mode, connecting to `endpoint`, gossip off: what tests and the in-process demo use.
    pub fn loopback(endpoint: impl Into<String>) -> SessionOptions {
        SessionOptions {
            mode: Some(SessionMode::Peer),
            connect: vec![endpoint.into()],
            gossip: false,
            ..SessionOptions::default()
        }
    }

    /// Builds the `zenoh::Config`.
    pub fn config(&self) -> Result<zenoh::Config> {
        let mut config = match &self.config_file {
            Some(path) => zenoh::Config::from_file(path).map_err(|e| {
                anyhow!(
                    "could not load the zenoh configuration {}: {e}",
                    path.display()
                )
            })?,
            None => zenoh::Config::default(),
        };
        let no_file = self.config_file.is_none();
        let mut set = |key: &str, value: serde_json::Value| -> Result<()> {
            config
                .insert_json5(key, &value.to_string())
                .map_err(|e| anyhow!("zenoh configuration {key} = {value}: {e}"))
        };
        match (self.mode, no_file) {
            (Some(mode), _) => set("mode", json!(mode.name()))?,
            (None, true) => set("mode", json!(SessionMode::Peer.name()))?,
            (None, false) => {}
        }
        if !self.connect.is_empty() {
            set("connect/endpoints", json!(self.connect))?;
        } else if no_file {
            set("connect/endpoints", json!([DEFAULT_CONNECT]))?;
        }
        if !self.listen.is_empty() {
            set("listen/endpoints", json!(self.listen))?;
        }
        set("scouting/multicast/enabled", json!(false))?;
        // Zenoh would reassemble up to 1 GiB from any peer before any check applies.
        set(
            stoch_protocol::ZENOH_MAX_MESSAGE_KEY,
            json!(stoch_protocol::MAX_ZENOH_MESSAGE_BYTES),
        )?;
        if !self.gossip {
            set("scouting/gossip/enabled", json!(false))?;
        }
        match (&self.user, &self.password) {
            (Some(user), Some(password)) => {
                set("transport/auth/usrpwd/user", json!(user))?;
                set("transport/auth/usrpwd/password", json!(password))?;
            }
            (None, None) => {}
            _ => {
                return Err(anyhow!(
                    "--user and --password go together; give both or neither"
                ))
            }
        }
        // Zenoh reads the files only when it opens a TLS link, and then says little: check here.
        let path = |flag: &str, p: &PathBuf| -> Result<serde_json::Value> {
            if p.is_file() {
                Ok(json!(p.to_string_lossy()))
            } else {
                Err(anyhow!("{flag} {}: there is no such file", p.display()))
            }
        };
        if let Some(ca) = &self.tls_ca {
            set(
                "transport/link/tls/root_ca_certificate",
                path("--tls-ca", ca)?,
            )?;
        }
        match (&self.tls_cert, &self.tls_key) {
            (Some(cert), Some(key)) => {
                set(
                    "transport/link/tls/connect_certificate",
                    path("--tls-cert", cert)?,
                )?;
                set(
                    "transport/link/tls/connect_private_key",
                    path("--tls-key", key)?,
                )?;
                set("transport/link/tls/enable_mtls", json!(true))?;
            }
            (None, None) => {}
            _ => {
                return Err(anyhow!(
                    "--tls-cert and --tls-key go together; give both or neither"
                ))
            }
        }
        Ok(config)
    }

    /// Opens the session.
    pub async fn open(&self) -> Result<zenoh::Session> {
        let config = self.config()?;
        zenoh::open(config).await.map_err(|e| {
            anyhow!(
                "could not open a zenoh session ({e}); check --connect {} and --zenoh-config",
                self.connect_shown()
            )
        })
    }

    fn connect_shown(&self) -> String {
        if self.connect.is_empty() {
            DEFAULT_CONNECT.to_string()
        } else {
            self.connect.join(",")
        }
    }
}

/// The default operator id: the hostname, sanitised to the id rule `[a-z0-9][a-z0-9_-]{0,31}`,
/// or `operator` when nothing is left.
pub fn default_operator_id() -> String {
    sanitize_id(&gethostname::gethostname().to_string_lossy())
}

/// Lower-cases, maps other characters to `-`, drops a bad first character, cuts to 32 bytes.
pub fn sanitize_id(raw: &str) -> String {
    let mapped: String = raw
        .trim()
        .chars()
        .map(|c| c.to_ascii_lowercase())
        .map(|c| match c {
            'a'..='z' | '0'..='9' | '_' | '-' => c,
            _ => '-',
        })
        .collect();
    let trimmed = mapped.trim_start_matches(['-', '_']);
    let cut: String = trimmed
        .chars()
        .take(stoch_protocol::keys::MAX_ID_LEN)
        .collect();
    let cut = cut.trim_end_matches(['-', '_']).to_string();
    if stoch_protocol::validate_operator_id(&cut).is_ok() {
        cut
    } else {
        "operator".to_string()
    }
}

/// Context helper: a zenoh error as an `anyhow::Error` with a sentence in front.
pub(crate) fn zerr(what: &str, e: impl std::fmt::Display) -> anyhow::Error {
    anyhow!("{what}: {e}")
}
