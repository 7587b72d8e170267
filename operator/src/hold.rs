//! `stoch-operator hold`: a headless operator for scripts and tests. It finds the robot (like
//! `send`), holds the operator token `stoch/<id>/operators/<op-id>` and heartbeats at
//! `--heartbeat-hz` until stopped; with `--walk` it asks the robot to walk once the robot follows
//! it. It prints one line when it holds the robot. When it stops, the token goes away and the
//! robot's watchdog stops and stands it.

use std::future::Future;
use std::io::Write;
use std::time::Duration;

use anyhow::{anyhow, Result};
use stoch_protocol::{Command, EventKind, Keys, Message, Mode, RobotMode, Status, Watchdog};
use tokio::sync::{mpsc, watch};
use tokio::time::Instant;
use zenoh::Session;

use crate::link::{declare_operator_token, find_robot, publish, subscribe_status_and_events};
use crate::session::SessionOptions;
use crate::tui::shell::heartbeat_loop;
use crate::tui::HEARTBEAT_HZ;

/// Options of `hold`.
#[derive(Clone, Debug)]
pub struct HoldOptions {
    pub session: SessionOptions,
    pub robot: Option<String>,
    /// The operator id of the heartbeat and the token.
    pub operator: String,
    /// 10 to 20 Hz.
    pub heartbeat_hz: f64,
    /// Send `mode walk` once the robot follows this operator.
    pub walk: bool,
    /// For discovery, and again for each confirmation.
    pub timeout: Duration,
    /// Stop after this long; `None` holds until the `stop` future resolves.
    pub duration: Option<Duration>,
}

impl HoldOptions {
    fn validate(&self) -> Result<()> {
        stoch_protocol::validate_operator_id(&self.operator)
            .map_err(|e| anyhow!("--operator: {e}"))?;
        if !HEARTBEAT_HZ.contains(&self.heartbeat_hz) {
            return Err(anyhow!(
                "--heartbeat-hz: {} is out of range; allowed 10 to 20 Hz",
                self.heartbeat_hz
            ));
        }
        Ok(())
    }
}

/// Aborts the heartbeat task when dropped, whichever way `hold` ends.
struct AbortOnDrop(tokio::task::JoinHandle<()>);

impl Drop for AbortOnDrop {
    fn drop(&mut self) {
        self.0.abort();
    }
}

/// Runs `hold`, writing the one "holding" line to `out`, until `duration` ends or `stop`
/// resolves (the binary passes SIGINT/SIGTERM).
pub async fn hold(
    options: &HoldOptions,
    out: &mut (dyn Write + Send),
    stop: impl Future<Output = ()>,
) -> Result<()> {
    options.validate()?;
    let session = options.session.open().await?;
    let result = hold_on(&session, options, out, stop).await;
    let _ = session.close().await;
    result
}

async fn hold_on(
    session: &Session,
    options: &HoldOptions,
    out: &mut (dyn Write + Send),
    stop: impl Future<Output = ()>,
) -> Result<()> {
    let settle = Duration::from_millis(300);
    let robot = find_robot(session, options.robot.as_deref(), options.timeout, settle).await?;
    let keys = Keys::new(&robot)?;
    let (subscriptions, mut messages) = subscribe_status_and_events(session, &keys).await?;
    let _token = declare_operator_token(session, &keys, &options.operator).await?;
    let (_robot_tx, robot_rx) = watch::channel(Some(robot.clone()));
    let _heartbeat = AbortOnDrop(tokio::spawn(heartbeat_loop(
        session.clone(),
        options.operator.clone(),
        options.heartbeat_hz,
        robot_rx,
        |e| tracing::warn!("{e}"),
    )));
    let wait = Wait {
        robot: &robot,
        timeout: options.timeout,
    };
    let op = options.operator.as_str();
    wait.status(&mut messages, "follow this operator", None, |s| {
        s.watchdog == Watchdog::Ok && s.active_operator.as_deref() == Some(op)
    })
    .await?;
    if options.walk {
        let walk = Command::Mode(Mode::Walk);
        publish(session, &keys, &walk).await?;
        let refused = Some(walk.kind().suffix());
        wait.status(&mut messages, "walk", refused, |s| {
            s.mode == RobotMode::Walk
        })
        .await?;
    }
    // Nothing more to read: a frozen or slow holder should cost the robot nothing.
    drop(subscriptions);
    let walking = if options.walk { ", walking" } else { "" };
    writeln!(
        out,
        "holding robot {robot} as operator {op} ({} Hz heartbeat{walking}); stop with Ctrl-C or SIGTERM",
        options.heartbeat_hz
    )?;
    out.flush()?;
    match options.duration {
        Some(d) => tokio::select! {
            _ = tokio::time::sleep(d) => {}
            _ = stop => {}
        },
        None => stop.await,
    }
    Ok(())
}

/// Waiting for the robot's status to show something, with a deadline.
struct Wait<'a> {
    robot: &'a str,
    timeout: Duration,
}

impl Wait<'_> {
    /// Until a status satisfies `done`; a rejection on the key `refused` (e.g. `cmd/mode` for a
    /// refused walk) fails.
    async fn status(
        &self,
        messages: &mut mpsc::UnboundedReceiver<Message>,
        what: &str,
        refused: Option<&str>,
        done: impl Fn(&Status) -> bool,
    ) -> Result<()> {
        let deadline = Instant::now() + self.timeout;
        let mut last: Option<Status> = None;
        while let Ok(Some(message)) = tokio::time::timeout_at(deadline, messages.recv()).await {
            match message {
                Message::Status(s) if done(&s) => return Ok(()),
                Message::Status(s) => last = Some(s),
                Message::Event(e)
                    if e.kind == EventKind::Rejected
                        && refused.is_some()
                        && e.key.as_deref() == refused =>
                {
                    return Err(anyhow!("robot {} refused: {}", self.robot, e.message));
                }
                _ => {}
            }
        }
        let shown = match last {
            Some(s) => format!(
                "its status shows {}, watchdog {}, operator {}",
                crate::send::describe_status(&s),
                crate::watchdog_name(s.watchdog),
                s.active_operator.as_deref().unwrap_or("none")
            ),
            None => "it sent no status".to_string(),
        };
        Err(anyhow!(
            "robot {} did not {what} within {} s; {shown}",
            self.robot,
            self.timeout.as_secs_f64()
        ))
    }
}
