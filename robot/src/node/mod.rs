//! The Zenoh node: everything the robot says and hears on the network (protocol/PROTOCOL.md;
//! threads and channels in docs/architecture.md).
//!
//! - commands on `cmd/**` are decoded by their encoding, validated, merged into the desired
//!   state and handed to the loop through the mailbox; every rejection becomes an event;
//! - a publisher thread drains the loop's telemetry ring and publishes every key (postcard,
//!   and the JSON mirror under `json/`), plus status on change and at 1 Hz;
//! - the `info` queryable, the robot's liveliness token, and the operators' tokens watched.
//!
//! None of this runs on the control thread.

pub mod authority;
pub mod command_subscribers;
pub mod commands;
pub mod events;
pub mod operators;
pub mod publisher;
pub mod queryable;
pub mod rejections;
pub mod settings;

pub use settings::{ZenohMode, ZenohSettings};

use crate::runtime::control_loop::LoopEnds;
use commands::NodeShared;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use stoch_protocol::status::Info;
use stoch_protocol::Keys;
use zenoh::Wait;

/// A running node. Dropping it stops the publisher thread and undeclares everything.
pub struct RobotNode {
    session: zenoh::Session,
    stop: Arc<AtomicBool>,
    publisher: Option<std::thread::JoinHandle<()>>,
    _commands: command_subscribers::CommandSubscribers,
    _operators: zenoh::pubsub::Subscriber<()>,
    _info: queryable::InfoQueryables,
    _alive: zenoh::liveliness::LivelinessToken,
    pub shared: Arc<NodeShared>,
}

impl RobotNode {
    /// Declares everything on `session` and starts the publisher thread.
    ///
    /// Returns the node and the thread the loop should wake after each tick.
    pub fn start(
        session: zenoh::Session,
        keys: Keys,
        ends: LoopEnds,
        info: Info,
        json_mirror: bool,
    ) -> zenoh::Result<(RobotNode, std::thread::Thread)> {
        let LoopEnds {
            mailbox,
            records,
            events,
            shutdown: _,
        } = ends;
        let shared = Arc::new(NodeShared::for_robot(mailbox, keys.robot_id()));
        let publishers = publisher::Publishers::declare(&session, &keys, json_mirror)?;
        let stop = Arc::new(AtomicBool::new(false));
        let thread_stop = stop.clone();
        let thread_shared = shared.clone();
        let publisher = std::thread::Builder::new()
            .name("stoch-telemetry".into())
            .spawn(move || publisher::run(publishers, records, events, thread_shared, thread_stop))
            .map_err(|e| zenoh::Error::from(format!("cannot start the telemetry thread: {e}")))?;
        let wake = publisher.thread().clone();
        shared.set_wake(wake.clone());
        let commands = command_subscribers::declare(&session, &keys, shared.clone())?;
        let operators = operators::declare(&session, &keys, shared.clone())?;
        let info = queryable::declare(&session, &keys, info)?;
        let alive = session.liveliness().declare_token(keys.alive()).wait()?;
        tracing::info!("robot {} is on the network", keys.robot_id());
        Ok((
            RobotNode {
                session,
                stop,
                publisher: Some(publisher),
                _commands: commands,
                _operators: operators,
                _info: info,
                _alive: alive,
                shared,
            },
            wake,
        ))
    }

    pub fn session(&self) -> &zenoh::Session {
        &self.session
    }

    /// Publishes what remains, then closes the session.
    pub fn shutdown(mut self) {
        self.stop_publisher();
        if let Err(e) = self.session.close().wait() {
            tracing::warn!("closing the zenoh session failed: {e}");
        }
    }

    fn stop_publisher(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(handle) = self.publisher.take() {
            handle.thread().unpark();
            if handle.join().is_err() {
                tracing::error!("the telemetry thread panicked");
            }
        }
    }
}

impl Drop for RobotNode {
    fn drop(&mut self) {
        self.stop_publisher();
    }
}
