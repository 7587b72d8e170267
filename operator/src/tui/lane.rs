//! Publisher threads: each takes one [`Outgoing`] at a time from its event loop and publishes it.
//!
//! Plain threads, not tokio tasks: zenoh's `put` does its work, blocking back-pressure included,
//! inside the call (its future is ready-made), so a put stuck on a stalled link would otherwise
//! hold a runtime worker, or the event loop itself. The loop hands items over with `try_send`
//! (never waits) and hears back on an unbounded channel (at most one report per lane in flight).

use std::sync::mpsc::{sync_channel, SyncSender, TrySendError};

use anyhow::{anyhow, Result};
use stoch_protocol::Keys;
use tokio::sync::mpsc::UnboundedSender;
use zenoh::Session;

use super::outbox::{Lane, Outgoing};

/// A lane finished an item: `error` says why it was not sent.
#[derive(Clone, Debug, PartialEq)]
pub struct Published {
    pub lane: Lane,
    pub id: u64,
    pub error: Option<String>,
}

/// One publisher thread; dropping it lets the thread end after its current item.
pub struct LaneThread {
    lane: Lane,
    tx: SyncSender<Outgoing>,
    report: UnboundedSender<Published>,
}

impl LaneThread {
    /// Starts the thread; `publish` sends one item, `report` hears every outcome.
    pub fn spawn<P>(
        lane: Lane,
        publish: P,
        report: UnboundedSender<Published>,
    ) -> Result<LaneThread>
    where
        P: Fn(&Outgoing) -> Result<()> + Send + 'static,
    {
        let (tx, rx) = sync_channel::<Outgoing>(1);
        let reports = report.clone();
        std::thread::Builder::new()
            .name(format!("stoch-publish-{lane:?}").to_lowercase())
            .spawn(move || {
                while let Ok(item) = rx.recv() {
                    let error = publish(&item).err().map(|e| format!("{e:#}"));
                    if let Some(e) = &error {
                        tracing::warn!("publish on the {lane:?} lane failed: {e}");
                    }
                    let done = Published {
                        lane,
                        id: item.id,
                        error,
                    };
                    if reports.send(done).is_err() {
                        return;
                    }
                }
            })
            .map_err(|e| anyhow!("could not start the publisher thread: {e}"))?;
        Ok(LaneThread { lane, tx, report })
    }

    /// Hands `item` over without waiting. The outbox hands over one item per lane at a time,
    /// so the slot is free; if the thread is gone, the item is reported as not sent.
    pub fn hand_over(&self, item: Outgoing) {
        let id = item.id;
        let error = match self.tx.try_send(item) {
            Ok(()) => return,
            Err(TrySendError::Full(_)) => "the publisher is still busy (a bug: one at a time)",
            Err(TrySendError::Disconnected(_)) => "the publisher thread has stopped",
        };
        let _ = self.report.send(Published {
            lane: self.lane,
            id,
            error: Some(error.to_string()),
        });
    }
}

/// Publishes items on `session` through [`crate::link::publish_as`], naming `operator` as the
/// sender, from a plain thread, with `runtime` running the (ready-made) future.
pub fn zenoh_publisher(
    session: Session,
    runtime: tokio::runtime::Handle,
    operator: String,
) -> impl Fn(&Outgoing) -> Result<()> + Send + Clone + 'static {
    move |item| {
        let keys = Keys::new(&item.robot)?;
        let sender = Some(operator.as_str());
        runtime.block_on(crate::link::publish_as(
            &session,
            &keys,
            &item.command,
            sender,
        ))
    }
}

/// Both lanes of a dashboard (or of `hold`).
pub struct Lanes {
    pub estop: LaneThread,
    pub commands: LaneThread,
}

impl Lanes {
    pub fn spawn<P>(publish: P, report: UnboundedSender<Published>) -> Result<Lanes>
    where
        P: Fn(&Outgoing) -> Result<()> + Send + Clone + 'static,
    {
        Ok(Lanes {
            estop: LaneThread::spawn(Lane::Estop, publish.clone(), report.clone())?,
            commands: LaneThread::spawn(Lane::Commands, publish, report)?,
        })
    }

    /// Hands each free lane its next item from `outbox`.
    pub fn pump(&self, outbox: &mut super::outbox::Outbox, now: std::time::Duration) {
        for (lane, thread) in [(Lane::Estop, &self.estop), (Lane::Commands, &self.commands)] {
            if let Some(item) = outbox.take(lane, now) {
                thread.hand_over(item);
            }
        }
    }
}
