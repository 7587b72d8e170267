//! `stoch-operator hold`: a headless operator for scripts and tests. It finds the robot (like
//! `send`), holds the operator token `stoch/<id>/operators/<op-id>` and heartbeats at
//! `--heartbeat-hz` until stopped; with `--walk` it asks the robot to walk once the robot follows
//! it. It prints one line when it holds the robot. When it stops, the token goes away and the
//! robot's watchdog stops and stands it.
//!
//! Like the dashboard, its heartbeats are handed over by its own loop ([`Beat::run`]) to a
//! publisher thread, one when the previous one went out: a stalled loop or a stalled publish
//! stops them.

use std::future::Future;
use std::io::Write;
use std::time::Duration;

use anyhow::{anyhow, Result};
use stoch_protocol::{
    Command, EventKind, Heartbeat, Keys, Message, Mode, RobotMode, Status, Watchdog,
};
use tokio::sync::mpsc;
use tokio::time::Instant;
use zenoh::Session;

use crate::link::{declare_operator_token, find_robot, subscribe_status_and_events};
use crate::session::SessionOptions;
use crate::tui::lane::{zenoh_publisher, Lanes, Published};
use crate::tui::outbox::{HeartbeatClock, Outbox};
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

/// `hold`'s loop: on each of its ticks it hands a heartbeat to the publisher thread, when the
/// previous one went out.
pub struct Beat {
    robot: String,
    operator: String,
    clock: HeartbeatClock,
    outbox: Outbox,
    lanes: Lanes,
    reports: mpsc::UnboundedReceiver<Published>,
    ticks: tokio::time::Interval,
    start: Instant,
}

impl Beat {
    /// Heartbeats as `operator` to `robot` at `hz`, published on `session`.
    pub fn new(session: &Session, robot: &str, operator: &str, hz: f64) -> Result<Beat> {
        let (report_tx, reports) = mpsc::unbounded_channel();
        let publisher = zenoh_publisher(
            session.clone(),
            tokio::runtime::Handle::current(),
            operator.to_string(),
        );
        let clock = HeartbeatClock::new(hz);
        let mut ticks = tokio::time::interval(clock.period);
        ticks.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
        Ok(Beat {
            robot: robot.to_string(),
            operator: operator.to_string(),
            clock,
            outbox: Outbox::default(),
            lanes: Lanes::spawn(publisher, report_tx)?,
            reports,
            ticks,
            start: Instant::now(),
        })
    }

    fn now(&self) -> Duration {
        self.start.elapsed()
    }

    /// Queues a command (after the heartbeat in flight, if any).
    pub fn send(&mut self, command: Command) {
        let now = self.now();
        self.outbox.push(&self.robot, command, now);
    }

    /// Runs `work` to its end, turning the loop (and so heartbeating) meanwhile.
    pub async fn run<F: Future>(&mut self, work: F) -> F::Output {
        tokio::pin!(work);
        loop {
            let now = self.now();
            self.lanes.pump(&mut self.outbox, now);
            tokio::select! {
                out = &mut work => return out,
                _ = self.ticks.tick() => self.turn(),
                Some(done) = self.reports.recv() => {
                    let now = self.now();
                    self.outbox.done(done.lane, done.id, done.error, now);
                }
            }
            for notice in self.outbox.take_notices() {
                tracing::warn!("{notice}");
            }
        }
    }

    fn turn(&mut self) {
        let now = self.now();
        self.outbox.tick(now);
        if self.clock.due(now) && self.outbox.heartbeat_idle() {
            let heartbeat = Heartbeat {
                operator: self.operator.clone(),
                seq: self.clock.seq,
            };
            let deadline = self.clock.deadline(now);
            if self
                .outbox
                .offer_heartbeat(&self.robot, heartbeat, deadline)
            {
                self.clock.sent(now);
            }
        }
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
    let mut beat = Beat::new(session, &robot, &options.operator, options.heartbeat_hz)?;
    let wait = Wait {
        robot: &robot,
        timeout: options.timeout,
    };
    let op = options.operator.as_str();
    let follows = wait.status(&mut messages, "follow this operator", None, |s| {
        s.watchdog == Watchdog::Ok && s.active_operator.as_deref() == Some(op)
    });
    beat.run(follows).await?;
    if options.walk {
        let walk = Command::Mode(Mode::Walk);
        let refused = Some(walk.kind().suffix());
        beat.send(walk);
        let walking = wait.status(&mut messages, "walk", refused, |s| {
            s.mode == RobotMode::Walk
        });
        beat.run(walking).await?;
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
    let until_stopped = async {
        match options.duration {
            Some(d) => tokio::select! {
                _ = tokio::time::sleep(d) => {}
                _ = stop => {}
            },
            None => stop.await,
        }
    };
    beat.run(until_stopped).await;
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
