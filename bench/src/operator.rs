//! Zenoh plumbing for the benchmarks: loopback sessions without scouting, waiting for a robot's
//! liveliness, and a bench operator that keeps robots walking (token, mode, heartbeats).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};
use stoch_protocol::zenoh_qos as qos;
use stoch_protocol::{Command, Format, Heartbeat, Keys, Mode, Qos};
use zenoh::Wait;

/// A port nobody listens on (the OS picks it).
pub fn free_port() -> Result<u16, String> {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .map_err(|e| format!("cannot find a free TCP port on 127.0.0.1: {e}"))
}

/// A session in `mode` (`peer`, `client` or `router`) with no scouting, listening on `listen`
/// and connecting to `connect` only.
pub fn session(
    mode: &str,
    listen: &[String],
    connect: &[String],
) -> Result<zenoh::Session, String> {
    let config = stoch_test_support::try_zenoh_config(mode, listen, connect)?;
    zenoh::open(config)
        .wait()
        .map_err(|e| format!("cannot open a zenoh {mode} session: {e}"))
}

/// Waits until every robot's liveliness token is visible, at most `timeout`.
pub fn wait_for_robots(
    session: &zenoh::Session,
    keys: &[Keys],
    timeout: Duration,
) -> Result<(), String> {
    let deadline = Instant::now() + timeout;
    for k in keys {
        loop {
            if Instant::now() > deadline {
                return Err(format!(
                    "robot {} did not appear within {timeout:?}",
                    k.robot_id()
                ));
            }
            let replies = session
                .liveliness()
                .get(k.alive())
                .timeout(Duration::from_millis(500))
                .wait()
                .map_err(|e| format!("liveliness query failed: {e}"))?;
            if replies
                .recv_timeout(Duration::from_millis(600))
                .ok()
                .flatten()
                .is_some()
            {
                break;
            }
        }
    }
    Ok(())
}

/// Publishes a command in postcard, as the operator does: with its key's quality of service
/// from the protocol's table.
pub fn send(session: &zenoh::Session, keys: &Keys, command: &Command) -> Result<(), String> {
    let bytes = command
        .encode(Format::Postcard)
        .map_err(|e| format!("cannot encode {command:?}: {e}"))?;
    let qos = Qos::of_command(command.kind());
    session
        .put(keys.cmd(command.kind()), bytes)
        .encoding(command.encoding(Format::Postcard))
        .priority(qos::priority(qos))
        .congestion_control(qos::congestion(qos))
        .express(qos.express)
        .wait()
        .map_err(|e| format!("put failed: {e}"))
}

/// Keeps robots walking: operator tokens, `walk`, and heartbeats at 10 Hz until dropped.
pub struct BenchOperator {
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
    _tokens: Vec<zenoh::liveliness::LivelinessToken>,
}

pub const OPERATOR_ID: &str = "bench";

impl BenchOperator {
    pub fn start(session: zenoh::Session, keys: Vec<Keys>) -> Result<Self, String> {
        let mut tokens = Vec::new();
        for k in &keys {
            let key = k.operator(OPERATOR_ID).map_err(|e| e.to_string())?;
            let token = session
                .liveliness()
                .declare_token(key)
                .wait()
                .map_err(|e| format!("cannot declare the operator token: {e}"))?;
            tokens.push(token);
        }
        let stop = Arc::new(AtomicBool::new(false));
        let thread_stop = stop.clone();
        let thread = std::thread::Builder::new()
            .name("bench-operator".into())
            .spawn(move || {
                let mut seq = 0u64;
                while !thread_stop.load(Ordering::Relaxed) {
                    seq += 1;
                    for k in &keys {
                        let beat = Command::Heartbeat(Heartbeat {
                            operator: OPERATOR_ID.into(),
                            seq,
                        });
                        let _ = send(&session, k, &beat);
                        // Ask again every 3 s: a robot that refused (no heartbeat seen yet)
                        // gets another chance; asking a walking robot to walk changes nothing.
                        if seq % 30 == 2 {
                            let _ = send(&session, k, &Command::Mode(Mode::Walk));
                        }
                    }
                    std::thread::sleep(Duration::from_millis(100));
                }
            })
            .map_err(|e| format!("cannot start the operator thread: {e}"))?;
        Ok(BenchOperator {
            stop,
            thread: Some(thread),
            _tokens: tokens,
        })
    }
}

impl Drop for BenchOperator {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
