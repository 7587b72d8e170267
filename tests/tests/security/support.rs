//! Plumbing of the security tests: the shipped deploy/zenoh files with only their file paths
//! substituted, a robot started in-process on them, client sessions built through the
//! operator's own `SessionOptions`, and bounded waits for what a client can see.
//!
//! Every robot gets its own id and ports; scouting is off everywhere; every wait has a timeout.

use std::path::{Path, PathBuf};
use std::time::Duration;

use stoch_hardware::HardwareKind;
use stoch_operator::session::SessionMode;
use stoch_operator::SessionOptions;
use stoch_protocol::{Keys, Message, Status};
use stoch_robot::config::RobotConfig;
use stoch_robot::launch::{self, RunningRobot};
use tokio::time::Instant;

/// Longest wait for anything that should happen.
pub const TIMEOUT: Duration = Duration::from_secs(10);
/// How long a refused client gets to prove it reached nothing.
pub const REFUSED_WAIT: Duration = Duration::from_millis(2500);
/// How long a command that must take no effect gets to take effect anyway.
pub const NO_EFFECT_WAIT: Duration = Duration::from_millis(1500);

/// A file of the repository's `deploy/zenoh/`.
pub fn deploy_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../deploy/zenoh")
        .join(name)
}

pub use stoch_test_support::{free_port, unique_id};

/// Copies the shipped `deploy/zenoh/<name>` into `dir` with each `(from, to)` replaced. Every
/// `from` must occur in the file, so a test cannot silently stop testing a path.
pub fn substituted_copy(name: &str, dir: &Path, replacements: &[(&str, String)]) -> PathBuf {
    let mut text = std::fs::read_to_string(deploy_file(name)).expect("the shipped config");
    for (from, to) in replacements {
        assert!(
            text.contains(from),
            "deploy/zenoh/{name} no longer mentions {from}"
        );
        text = text.replace(from, to);
    }
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write the config copy");
    path
}

/// The robot's configuration as the README gives it: the given zenoh file, with `[zenoh]`
/// leaving `listen` and `mode` out so that the file's endpoints are the ones used; simulated,
/// no real-time, no scouting.
pub fn robot_config(id: &str, zenoh_file: &Path) -> RobotConfig {
    let mut config = RobotConfig {
        robot_id: id.to_string(),
        ..RobotConfig::default()
    };
    config.realtime.enabled = false;
    config.zenoh.config_file = Some(zenoh_file.to_path_buf());
    config.zenoh.multicast_scouting = Some(false);
    config.zenoh.gossip_scouting = Some(false);
    config
}

/// Starts the robot on the simulated bus, as `stoch-robot` does.
pub fn start_robot(config: &RobotConfig) -> anyhow::Result<RunningRobot> {
    let hardware = launch::open_configured_hardware(config, HardwareKind::Sim)?;
    launch::launch(config, HardwareKind::Sim, hardware)
}

pub async fn stop_robot(robot: RunningRobot) {
    tokio::task::spawn_blocking(move || robot.stop())
        .await
        .expect("join")
        .expect("the robot stops");
}

/// A client of the robot as the operator builds it: peer mode (or `mode`), connecting to
/// `endpoint` only, gossip off.
pub fn client(endpoint: &str, mode: SessionMode) -> SessionOptions {
    SessionOptions {
        mode: Some(mode),
        ..SessionOptions::loopback(endpoint)
    }
}

pub fn with_user(mut options: SessionOptions, user: &str, password: &str) -> SessionOptions {
    options.user = Some(user.into());
    options.password = Some(password.into());
    options
}

/// `--tls-ca`, and `--tls-cert`/`--tls-key` from `dir/<name>.pem` and `.key` when given.
pub fn with_tls(
    mut options: SessionOptions,
    ca: &Path,
    client: Option<(&Path, &str)>,
) -> SessionOptions {
    options.tls_ca = Some(ca.to_path_buf());
    if let Some((dir, name)) = client {
        options.tls_cert = Some(dir.join(format!("{name}.pem")));
        options.tls_key = Some(dir.join(format!("{name}.key")));
    }
    options
}

/// Opens the session; `None` when zenoh refuses to open it at all (a client-mode session
/// whose only endpoint refused it).
pub async fn open(options: &SessionOptions) -> Option<zenoh::Session> {
    let config = options.config().expect("a valid client configuration");
    zenoh::open(config).await.ok()
}

/// Whether the session has a link to anyone (a peer or a router).
pub async fn linked(session: &zenoh::Session) -> bool {
    let info = session.info();
    info.peers_zid().await.next().is_some() || info.routers_zid().await.next().is_some()
}

/// Whether the robot's liveliness token becomes visible within `within`.
pub async fn sees_robot(session: &zenoh::Session, keys: &Keys, within: Duration) -> bool {
    let deadline = Instant::now() + within;
    while Instant::now() < deadline {
        let replies = session
            .liveliness()
            .get(keys.alive())
            .timeout(Duration::from_millis(400))
            .await
            .expect("liveliness query");
        let reply = tokio::time::timeout(Duration::from_millis(500), replies.recv_async()).await;
        if let Ok(Ok(reply)) = reply {
            if reply.result().is_ok() {
                return true;
            }
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    false
}

/// Asserts that a client was refused: either zenoh would not open the session, or it opened
/// without a link and never saw the robot.
pub async fn assert_refused(what: &str, options: &SessionOptions, keys: &Keys) {
    let Some(session) = open(options).await else {
        return;
    };
    let seen = sees_robot(&session, keys, REFUSED_WAIT).await;
    let has_link = linked(&session).await;
    session.close().await.expect("close");
    assert!(!seen, "{what}: the robot's liveliness token was visible");
    assert!(!has_link, "{what}: the session has a link to the robot");
}

/// The next message on `key` that `pick` accepts, within `within`.
pub async fn next_message<T>(
    session: &zenoh::Session,
    key: &str,
    within: Duration,
    pick: impl Fn(Message) -> Option<T>,
) -> Option<T> {
    let subscriber = session.declare_subscriber(key).await.expect("subscriber");
    let deadline = Instant::now() + within;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        let sample = match tokio::time::timeout(left, subscriber.recv_async()).await {
            Ok(Ok(sample)) => sample,
            _ => return None,
        };
        if let Ok(incoming) = stoch_operator::link::decode_sample(&sample) {
            if let Some(value) = pick(incoming.message) {
                return Some(value);
            }
        }
    }
}

/// The robot's next status (it publishes one at least every second).
pub async fn status(session: &zenoh::Session, keys: &Keys) -> Status {
    next_message(session, &keys.status(), TIMEOUT, |m| match m {
        Message::Status(s) => Some(s),
        _ => None,
    })
    .await
    .expect("a status within the timeout")
}

/// A status published after `at_least` has passed (so it reflects what happened before).
pub async fn status_after(session: &zenoh::Session, keys: &Keys, at_least: Duration) -> Status {
    tokio::time::sleep(at_least).await;
    status(session, keys).await
}

/// Whether a telemetry frame (postcard) and its JSON mirror arrive.
pub async fn receives_telemetry(session: &zenoh::Session, keys: &Keys) -> bool {
    let postcard = next_message(session, &keys.telemetry_all(), TIMEOUT, |m| match m {
        Message::Joints(_) | Message::Cpg(_) | Message::Imu(_) => Some(()),
        _ => None,
    })
    .await;
    let json = next_message(session, &keys.json_telemetry_all(), TIMEOUT, Some).await;
    postcard.is_some() && json.is_some()
}

/// Whether an `info` query is answered.
pub async fn answers_info(session: &zenoh::Session, keys: &Keys) -> bool {
    // Asked again until TIMEOUT: on a loaded machine the robot's queryable can be declared, or
    // its route reach this session, after its liveliness token and telemetry do, and a query
    // that meets no queryable ends at once with no reply.
    let deadline = Instant::now() + TIMEOUT;
    while Instant::now() < deadline {
        if info_reply(session, keys).await {
            return true;
        }
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    false
}

/// One `info` query: whether its first reply is the robot's `Info`.
async fn info_reply(session: &zenoh::Session, keys: &Keys) -> bool {
    let replies = session
        .get(keys.info())
        .timeout(Duration::from_secs(3))
        .await
        .expect("query");
    match tokio::time::timeout(Duration::from_secs(4), replies.recv_async()).await {
        Ok(Ok(reply)) => match reply.result() {
            Ok(sample) => matches!(
                stoch_operator::link::decode_sample(sample).map(|i| i.message),
                Ok(Message::Info(_))
            ),
            Err(_) => false,
        },
        _ => false,
    }
}
