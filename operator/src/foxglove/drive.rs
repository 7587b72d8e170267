//! The bridge as an operator, with `--allow-teleop` only: its token and heartbeats exist while
//! teleop messages keep coming, and go away [`TELEOP_HOLD`] after the last one, so the robot's
//! watchdog stands it when Foxglove stops sending (a closed tab, a lost link).

use std::time::Duration;

use stoch_protocol::{Command, Heartbeat, Keys};
use tokio::time::Instant;
use zenoh::liveliness::LivelinessToken;
use zenoh::Session;

use super::teleop::{commands_from_client, TELEOP_HOLD};
use crate::link::{declare_operator_token, publish};

/// Heartbeats every this long while driving (20 Hz, as the dashboard).
const HEARTBEAT_EVERY: Duration = Duration::from_millis(50);

pub struct Teleop {
    session: Session,
    keys: Keys,
    operator: String,
    token: Option<LivelinessToken>,
    last_message: Option<Instant>,
    last_heartbeat: Option<Instant>,
    seq: u64,
}

impl Teleop {
    pub fn new(session: Session, keys: Keys, operator: String) -> Teleop {
        Teleop {
            session,
            keys,
            operator,
            token: None,
            last_message: None,
            last_heartbeat: None,
            seq: 0,
        }
    }

    /// One client message: its commands go to the robot, after the token and a first heartbeat
    /// so the robot follows this operator.
    pub async fn on_client_message(&mut self, topic: &str, schema: &str, payload: &[u8]) {
        let commands = match commands_from_client(topic, schema, payload) {
            Ok(c) => c,
            Err(e) => {
                tracing::warn!("foxglove: {e}");
                return;
            }
        };
        self.last_message = Some(Instant::now());
        if self.token.is_none() {
            match declare_operator_token(&self.session, &self.keys, &self.operator).await {
                Ok(token) => self.token = Some(token),
                Err(e) => {
                    tracing::warn!("foxglove teleop: {e:#}");
                    return;
                }
            }
            tracing::info!(
                "foxglove teleop: driving robot {} as operator {}",
                self.keys.robot_id(),
                self.operator
            );
        }
        self.heartbeat().await;
        for command in commands {
            if let Err(e) = publish(&self.session, &self.keys, &command).await {
                tracing::warn!("foxglove teleop: {e:#}");
            }
        }
    }

    /// Called often: heartbeats while driving, release once teleop went quiet.
    pub async fn keep_alive(&mut self) {
        let Some(last) = self.last_message else {
            return;
        };
        if last.elapsed() > TELEOP_HOLD {
            self.release();
            return;
        }
        if self
            .last_heartbeat
            .is_none_or(|t| t.elapsed() >= HEARTBEAT_EVERY)
        {
            self.heartbeat().await;
        }
    }

    /// Drops the token: the robot stops following this operator and stands.
    pub fn release(&mut self) {
        if self.token.take().is_some() {
            tracing::info!("foxglove teleop: released robot {}", self.keys.robot_id());
        }
        self.last_message = None;
    }

    async fn heartbeat(&mut self) {
        let hb = Command::Heartbeat(Heartbeat {
            operator: self.operator.clone(),
            seq: self.seq,
        });
        self.seq += 1;
        self.last_heartbeat = Some(Instant::now());
        if let Err(e) = publish(&self.session, &self.keys, &hb).await {
            tracing::warn!("foxglove teleop heartbeat: {e:#}");
        }
    }
}
