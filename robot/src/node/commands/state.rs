//! The network side's shared state: [`NodeState`] (the desired state being merged, the
//! operators, who holds control, the counters and the events waiting for the publisher) behind
//! one mutex in [`NodeShared`], which the zenoh callbacks and the publisher thread share.
//!
//! Only network threads take that mutex; the loop reads the merged result from the wait-free
//! mailbox, so a slow or hostile sender can never stall a tick. Commands are handled in
//! [`super`] (`commands.rs`), changes of who holds control in `control_handover.rs`.

use crate::node::authority::Control;
use crate::node::events::fault_of;
use crate::node::operators::OperatorTable;
use crate::node::rejections::RejectionLimiter;
use crate::runtime::clock::monotonic_now_ns;
use crate::runtime::mailbox::{DesiredState, MailboxWriter};
use crate::runtime::record::LoopStatus;
use std::sync::{Mutex, MutexGuard, OnceLock};
use stoch_protocol::status::{Event, EventDetail, EventKind, Status};
use stoch_protocol::{DriveMode, Gait};

/// Which gaits of `config` have a velocity map, in `Gait::ALL` order.
fn velocity_gaits(config: &crate::core::config::VelocityConfig) -> [bool; Gait::ALL.len()] {
    Gait::ALL.map(|g| config.maps.contains_key(&g))
}

/// What the network side knows and the loop does not need to.
pub struct NodeState {
    pub desired: DesiredState,
    mailbox: MailboxWriter,
    pub(super) robot_id: String,
    pub operators: OperatorTable,
    pub control: Control,
    pub accepted: u64,
    pub rejected: u64,
    /// Events for the publisher thread (rejections, operator and control changes).
    pub pending_events: Vec<Event>,
    pub last_tick: u64,
    pub(super) rejections: RejectionLimiter,
    /// Which gaits have a velocity map (accept `cmd/velocity`), in `Gait::ALL` order.
    pub(super) velocity_gaits: [bool; Gait::ALL.len()],
}

/// The part of `status` about authority that, when it changes, makes `status` go out at once.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct AuthorityKey {
    holder: Option<String>,
    operators: Vec<(String, bool)>,
}

/// Shared between the zenoh callbacks and the publisher thread.
pub struct NodeShared {
    state: Mutex<NodeState>,
    wake: OnceLock<std::thread::Thread>,
}

/// Events kept for the publisher when it falls behind; older ones are dropped.
const MAX_PENDING_EVENTS: usize = 1024;

impl NodeShared {
    /// A node for the default robot id (tests and benchmarks).
    pub fn new(mailbox: MailboxWriter) -> Self {
        NodeShared::for_robot(mailbox, stoch_protocol::DEFAULT_ROBOT_ID)
    }

    /// A node for robot `robot_id` (named in the sentences it sends).
    pub fn for_robot(mailbox: MailboxWriter, robot_id: &str) -> Self {
        NodeShared {
            state: Mutex::new(NodeState {
                desired: DesiredState::default(),
                mailbox,
                robot_id: robot_id.to_string(),
                operators: OperatorTable::default(),
                control: Control::default(),
                accepted: 0,
                rejected: 0,
                pending_events: Vec::new(),
                last_tick: 0,
                rejections: RejectionLimiter::default(),
                velocity_gaits: velocity_gaits(&crate::core::config::VelocityConfig::default()),
            }),
            wake: OnceLock::new(),
        }
    }

    /// Takes which gaits accept `cmd/velocity` from the robot's `[control.velocity]`.
    pub fn set_velocity_maps(&self, config: &crate::core::config::VelocityConfig) {
        self.lock().velocity_gaits = velocity_gaits(config);
    }

    pub(in crate::node) fn set_wake(&self, thread: std::thread::Thread) {
        let _ = self.wake.set(thread);
    }

    /// The state, even if a callback panicked while holding it (the data stays consistent:
    /// every update is a few assignments).
    pub fn lock(&self) -> MutexGuard<'_, NodeState> {
        self.state
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    pub(super) fn wake_publisher(&self) {
        if let Some(thread) = self.wake.get() {
            thread.unpark();
        }
    }
}

impl NodeState {
    pub fn robot_id(&self) -> &str {
        &self.robot_id
    }

    /// The operator holding control, if any.
    pub fn controlled_by(&self) -> Option<&str> {
        self.control.holder()
    }

    /// `status` for the loop's report at `(tick, stamp_ns)`, and what of it decides whether it
    /// changed (the counters do not, or every hostile command would republish it).
    pub fn status(&self, report: &LoopStatus, at: (u64, u64)) -> (Status, AuthorityKey) {
        let holder = self.control.holder().map(str::to_string);
        let operators = self.operators.states(holder.as_deref());
        let key = AuthorityKey {
            holder: holder.clone(),
            operators: operators
                .iter()
                .map(|o| (o.id.clone(), o.token_present))
                .collect(),
        };
        let mut status = Status {
            tick: at.0,
            stamp_ns: at.1,
            mode: report.mode,
            estop_latched: report.estop_latched,
            faults: report.faults.iter().map(fault_of).collect(),
            watchdog: report.watchdog,
            active_operator: holder.clone(),
            rejected_commands: self.rejected,
            accepted_commands: self.accepted,
            controlled_by: holder,
            applied: report.applied,
            operators,
            dropped_events: report.dropped_events,
            drive_mode: if report.velocity.is_some() {
                DriveMode::Velocity
            } else {
                DriveMode::Setpoints
            },
            velocity: report.velocity,
            ..Status::default()
        };
        status.set_setpoints(report.setpoints);
        (status, key)
    }

    /// How many operators are tracked (bounded by [`MAX_OPERATORS`](crate::node::operators::MAX_OPERATORS)).
    pub fn tracked_operators(&self) -> usize {
        self.operators.len()
    }

    pub(super) fn publish(&mut self) {
        self.desired.holder_epoch = self.control.epoch();
        let desired = self.desired;
        self.mailbox.publish(desired);
    }

    pub(super) fn push_event(&mut self, event: Event) {
        if self.pending_events.len() < MAX_PENDING_EVENTS {
            self.pending_events.push(event);
        }
    }

    pub(super) fn event(&mut self, kind: EventKind, message: String, detail: EventDetail) {
        let event = Event::with_detail(self.last_tick, monotonic_now_ns(), kind, message, detail);
        self.push_event(event);
    }
}
