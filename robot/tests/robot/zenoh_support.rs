//! Zenoh test plumbing: a unique port and robot id per test, no multicast or gossip
//! scouting, waiting for the robot's liveliness before the first send, timeouts everywhere.

use std::time::Duration;
use stoch_hardware::HardwareKind;
use stoch_protocol::{Command, Format, Keys};
use stoch_robot::config::RobotConfig;
use stoch_robot::launch::{self, RunningRobot};
use zenoh::Wait;

pub const TIMEOUT: Duration = Duration::from_secs(10);

pub use stoch_test_support::{free_port, unique_id};

pub fn robot_config(id: &str, port: u16) -> RobotConfig {
    let mut config = RobotConfig {
        robot_id: id.to_string(),
        ..RobotConfig::default()
    };
    config.realtime.enabled = false;
    config
        .zenoh
        .listen_only(vec![format!("tcp/127.0.0.1:{port}")]);
    config
}

pub fn start_robot(config: &RobotConfig) -> RunningRobot {
    let hardware =
        launch::open_configured_hardware(config, HardwareKind::Sim).expect("sim hardware");
    launch::launch(config, HardwareKind::Sim, hardware).expect("the robot starts")
}

/// A peer session connected to the robot's port only.
pub fn client(port: u16) -> zenoh::Session {
    let config =
        stoch_test_support::zenoh_config("peer", &[], &[stoch_test_support::endpoint(port)]);
    zenoh::open(config)
        .wait()
        .expect("the client session opens")
}

/// Blocks until the robot's liveliness token is visible to `session`.
pub fn wait_for_robot(session: &zenoh::Session, keys: &Keys) {
    let deadline = std::time::Instant::now() + TIMEOUT;
    while std::time::Instant::now() < deadline {
        let replies = session
            .liveliness()
            .get(keys.alive())
            .timeout(Duration::from_millis(500))
            .wait()
            .expect("liveliness query");
        if replies
            .recv_timeout(Duration::from_millis(600))
            .ok()
            .flatten()
            .is_some()
        {
            return;
        }
    }
    panic!("robot {} never appeared", keys.robot_id());
}

/// Publishes a command in postcard, as the operator does.
pub fn send(session: &zenoh::Session, keys: &Keys, command: &Command) {
    let bytes = command.encode(Format::Postcard).expect("encodes");
    session
        .put(keys.cmd(command.kind()), bytes)
        .encoding(command.encoding(Format::Postcard))
        .congestion_control(zenoh::qos::CongestionControl::Block)
        .wait()
        .expect("put");
}

/// Publishes raw bytes with an encoding string to a key.
pub fn send_raw(session: &zenoh::Session, key: &str, encoding: Option<&str>, bytes: Vec<u8>) {
    // Block, not zenoh's default drop-after-1-ms: a test's one put must not vanish under load.
    let put = session
        .put(key, bytes)
        .congestion_control(zenoh::qos::CongestionControl::Block);
    match encoding {
        Some(e) => put.encoding(e).wait(),
        None => put.wait(),
    }
    .expect("put");
}
