//! What the dashboard has to send, waiting for a publisher: a bounded queue that the event loop
//! fills and hands, one item at a time, to the publisher threads ([`super::lane`]), so that the
//! loop itself never waits on the network.
//!
//! Two lanes: e-stop has its own, so it never waits behind a command whose publish is stuck,
//! and an e-stop also discards what was queued before it (a `reset` or `walk` queued before the
//! e-stop must not follow it out). Every other command and the heartbeat share the commands
//! lane, in order. Each item has a deadline on the dashboard clock: a queued command still
//! waiting at its deadline is dropped and the user told; one already handed over cannot be
//! called back (zenoh's put runs to its end), so the user is told that it is late. An e-stop
//! waiting for its lane (behind an earlier e-stop) is never dropped, only reported late. A heartbeat
//! is offered only when the previous one went out, so a stalled publish stops the heartbeats
//! and the robot's watchdog stops the robot, as for a lost operator.
//!
//! Pure: time is passed in, so the reducer tests drive it.

use std::collections::VecDeque;
use std::time::Duration;

use stoch_protocol::{Command, Heartbeat, Mode};

use super::app::describe;

/// Commands waiting at most; one more is refused (and the user told).
pub const QUEUE_CAPACITY: usize = 16;
/// A command not out this long after its key was pressed is dropped (queued) or reported late
/// (handed over): a frequency step that lands seconds later surprises more than a lost one.
pub const PUBLISH_DEADLINE: Duration = Duration::from_secs(1);

/// A publisher thread.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Lane {
    /// E-stops only.
    Estop,
    /// Setpoints, modes, take-control and the heartbeat, in order.
    Commands,
}

/// One command on its way to a robot.
#[derive(Clone, Debug, PartialEq)]
pub struct Outgoing {
    /// Matches the lane's report ([`Outbox::done`]) to the item.
    pub id: u64,
    pub robot: String,
    pub command: Command,
    /// Dashboard clock.
    pub deadline: Duration,
}

impl Outgoing {
    fn is_heartbeat(&self) -> bool {
        matches!(self.command, Command::Heartbeat(_))
    }
}

/// What a lane is publishing now.
#[derive(Clone, Debug, PartialEq)]
struct InFlight {
    item: Outgoing,
    /// The user was told it is late (told once).
    late_told: bool,
}

/// The queue, the heartbeat slot and what each lane is publishing.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Outbox {
    /// E-stops waiting for their lane, one per robot (a newer one replaces that robot's).
    estops: Vec<Outgoing>,
    queue: VecDeque<Outgoing>,
    heartbeat: Option<Outgoing>,
    estop_lane: Option<InFlight>,
    commands_lane: Option<InFlight>,
    next_id: u64,
    /// Lines for the event log, taken by [`Outbox::take_notices`].
    notices: Vec<String>,
    /// Commands dropped unsent (deadline, full queue, discarded by an e-stop).
    pub dropped: u64,
    /// Heartbeats dropped unsent (their deadline passed in the slot).
    pub heartbeats_dropped: u64,
}

impl Outbox {
    /// Queues `command` for `robot`, due within [`PUBLISH_DEADLINE`] of `now`.
    pub fn push(&mut self, robot: &str, command: Command, now: Duration) {
        let item = self.item(robot, command, now + PUBLISH_DEADLINE);
        if item.command == Command::Mode(Mode::Estop) {
            let discarded = self.queue.len();
            if discarded > 0 {
                self.queue.clear();
                self.dropped += discarded as u64;
                self.notices.push(format!(
                    "e-stop goes first: {discarded} queued command(s) before it discarded"
                ));
            }
            self.set_pending_estop(item);
            return;
        }
        if self.queue.len() >= QUEUE_CAPACITY {
            self.dropped += 1;
            self.notices.push(format!(
                "{} not sent: {QUEUE_CAPACITY} commands are already waiting for the link",
                describe(&item.command)
            ));
            return;
        }
        self.queue.push_back(item);
    }

    /// Queues `robot`'s e-stop again (an unconfirmed one's repeat, [`crate::tui::estop`]).
    /// Unlike [`Outbox::push`] it discards nothing: what is queued now was asked after the first
    /// e-stop, which already cleared what came before it.
    pub fn repeat_estop(&mut self, robot: &str, now: Duration) {
        let item = self.item(robot, Command::Mode(Mode::Estop), now + PUBLISH_DEADLINE);
        self.set_pending_estop(item);
    }

    /// One pending e-stop per robot is enough: a newer one replaces it with a later deadline.
    /// Another robot's waits beside it (after a switch of robot).
    fn set_pending_estop(&mut self, item: Outgoing) {
        match self.estops.iter_mut().find(|e| e.robot == item.robot) {
            Some(pending) => *pending = item,
            None => self.estops.push(item),
        }
    }

    /// True when a new heartbeat may be offered: none is waiting or being published.
    pub fn heartbeat_idle(&self) -> bool {
        let in_flight = self
            .commands_lane
            .as_ref()
            .is_some_and(|f| f.item.is_heartbeat());
        self.heartbeat.is_none() && !in_flight
    }

    /// Offers a heartbeat, which goes out after the queued commands; refused (false) unless
    /// [`Outbox::heartbeat_idle`].
    pub fn offer_heartbeat(
        &mut self,
        robot: &str,
        heartbeat: Heartbeat,
        deadline: Duration,
    ) -> bool {
        if !self.heartbeat_idle() {
            return false;
        }
        self.heartbeat = Some(self.item(robot, Command::Heartbeat(heartbeat), deadline));
        true
    }

    /// The next item for `lane` if the lane is free, now marked as being published by it.
    /// Queued items past their deadline are dropped first.
    pub fn take(&mut self, lane: Lane, now: Duration) -> Option<Outgoing> {
        self.expire(now);
        let item = match lane {
            Lane::Estop if self.estop_lane.is_none() && !self.estops.is_empty() => {
                Some(self.estops.remove(0))
            }
            Lane::Commands if self.commands_lane.is_none() => {
                self.queue.pop_front().or_else(|| self.heartbeat.take())
            }
            _ => None,
        }?;
        let flight = Some(InFlight {
            item: item.clone(),
            late_told: false,
        });
        match lane {
            Lane::Estop => self.estop_lane = flight,
            Lane::Commands => self.commands_lane = flight,
        }
        Some(item)
    }

    /// A lane finished item `id`: `error` is why it was not sent.
    pub fn done(&mut self, lane: Lane, id: u64, error: Option<String>, now: Duration) {
        let slot = match lane {
            Lane::Estop => &mut self.estop_lane,
            Lane::Commands => &mut self.commands_lane,
        };
        let Some(flight) = slot.take_if(|f| f.item.id == id) else {
            return;
        };
        let what = describe(&flight.item.command);
        match error {
            Some(e) => self.notices.push(format!("{what} not sent: {e}")),
            None if flight.late_told => {
                let late = now.saturating_sub(flight.item.deadline) + PUBLISH_DEADLINE;
                self.notices.push(format!(
                    "{what} went out after all, {:.1} s after it was asked for",
                    late.as_secs_f64()
                ));
            }
            None => {}
        }
    }

    /// The clock moved: drops what is past its deadline and tells the user about late
    /// publishes.
    pub fn tick(&mut self, now: Duration) {
        self.expire(now);
        for flight in [&mut self.estop_lane, &mut self.commands_lane]
            .into_iter()
            .flatten()
        {
            if flight.late_told || now < flight.item.deadline {
                continue;
            }
            flight.late_told = true;
            let what = describe(&flight.item.command);
            self.notices.push(format!(
                "{what} is not out after {:.1} s: the link is stalled; heartbeats have stopped, \
                 so the robot's watchdog stops it",
                PUBLISH_DEADLINE.as_secs_f64()
            ));
        }
    }

    fn expire(&mut self, now: Duration) {
        while let Some(front) = self.queue.front() {
            // The queue is in deadline order (all items have the same deadline after push).
            if front.deadline > now {
                break;
            }
            let what = describe(&front.command);
            self.queue.pop_front();
            self.dropped += 1;
            self.notices.push(format!(
                "{what} dropped: not sent within {:.1} s (the link is stalled)",
                PUBLISH_DEADLINE.as_secs_f64()
            ));
        }
        if self.heartbeat.as_ref().is_some_and(|h| h.deadline <= now) {
            self.heartbeat = None;
            self.heartbeats_dropped += 1;
        }
    }

    /// Drops the queued commands and the heartbeat, not what lanes are publishing, when the
    /// robot changes. Pending e-stops stay: switching to another robot must not call back an
    /// e-stop asked of the previous one.
    pub fn drop_commands(&mut self) {
        self.dropped += self.queue.len() as u64;
        self.queue.clear();
        self.heartbeat = None;
    }

    /// Drops `robot`'s pending e-stop (a repeat waiting for a busy lane) when its `reset` is
    /// asked: it would otherwise follow the reset out and latch the robot again.
    pub fn cancel_estop(&mut self, robot: &str) {
        self.estops.retain(|e| e.robot != robot);
    }

    /// Forgets everything queued, e-stops included (not what lanes are publishing): for tests
    /// that start from an empty outbox. The dashboard itself uses [`Outbox::drop_commands`].
    pub fn clear(&mut self) {
        let discarded = self.queue.len() + self.estops.len();
        self.dropped += discarded as u64;
        self.queue.clear();
        self.estops.clear();
        self.heartbeat = None;
    }

    /// Everything waiting, in the order it goes out (e-stop first, the heartbeat last).
    pub fn queued(&self) -> impl Iterator<Item = &Outgoing> {
        self.estops
            .iter()
            .chain(self.queue.iter())
            .chain(self.heartbeat.iter())
    }

    /// What `lane` is publishing now.
    pub fn in_flight(&self, lane: Lane) -> Option<&Outgoing> {
        match lane {
            Lane::Estop => self.estop_lane.as_ref().map(|f| &f.item),
            Lane::Commands => self.commands_lane.as_ref().map(|f| &f.item),
        }
    }

    /// A lane has been publishing one item past its deadline: the link is stalled.
    pub fn stalled(&self, now: Duration) -> bool {
        [&self.estop_lane, &self.commands_lane]
            .into_iter()
            .flatten()
            .any(|f| now >= f.item.deadline)
    }

    /// The log lines gathered since the last call.
    pub fn take_notices(&mut self) -> Vec<String> {
        std::mem::take(&mut self.notices)
    }

    fn item(&mut self, robot: &str, command: Command, deadline: Duration) -> Outgoing {
        self.next_id += 1;
        Outgoing {
            id: self.next_id,
            robot: robot.to_string(),
            command,
            deadline,
        }
    }
}

/// When heartbeats are due, and their sequence numbers. A beat is due once per period; one that
/// cannot be handed over (the previous one is not out) is held until it can, never doubled up.
#[derive(Clone, Debug, PartialEq)]
pub struct HeartbeatClock {
    pub period: Duration,
    next_at: Duration,
    /// The next heartbeat's sequence number: 0 first, then one more per heartbeat handed over.
    pub seq: u64,
}

impl HeartbeatClock {
    /// `hz` is checked by the options (10 to 20 Hz); anything else is clamped into that range.
    pub fn new(hz: f64) -> HeartbeatClock {
        let hz = if hz.is_finite() {
            hz.clamp(*super::HEARTBEAT_HZ.start(), *super::HEARTBEAT_HZ.end())
        } else {
            *super::HEARTBEAT_HZ.start()
        };
        HeartbeatClock {
            period: Duration::from_secs_f64(1.0 / hz),
            next_at: Duration::ZERO,
            seq: 0,
        }
    }

    /// True when a heartbeat is due at `now`.
    pub fn due(&self, now: Duration) -> bool {
        now >= self.next_at
    }

    /// A heartbeat was handed over at `now`: the next is due one period after the last due
    /// time (or after `now`, when more than a period was missed).
    pub fn sent(&mut self, now: Duration) -> u64 {
        let seq = self.seq;
        self.seq += 1;
        let next = self.next_at + self.period;
        self.next_at = if next <= now { now + self.period } else { next };
        seq
    }

    /// A heartbeat's deadline: stale after two periods.
    pub fn deadline(&self, now: Duration) -> Duration {
        now + 2 * self.period
    }
}
