//! How each key travels: its Zenoh priority, whether it is express, and what a full queue does
//! to it. One table, [`Qos::of`], which the robot and the operator both map to zenoh's types
//! (this crate does not depend on zenoh); `docs/architecture.md` ("Priorities and slow
//! readers") explains the choice.
//!
//! What zenoh 1.x does with these (zenoh-transport's transmission pipeline):
//!
//! - Every transport (one per peer, router or client link) has one queue per priority, of 2
//!   batches of up to 64 KiB by default. Its transmit task always takes the highest-priority
//!   batch ready, so a message at a higher priority overtakes whatever lower-priority messages
//!   are still queued for that peer. It cannot overtake bytes already in the TCP socket.
//!   Order is kept only within one priority.
//! - A publication goes to each matching transport in turn, from the publishing thread.
//!   With [`Congestion::Block`], a full queue makes the publisher wait (up to 5 s, then zenoh
//!   closes that transport), so one stuck reader would stall every other reader of the same
//!   publisher. With [`Congestion::Drop`], it waits at most 1 ms, then drops the message for
//!   that transport only and marks that queue congested, so the next messages for it drop at
//!   once until it drains: a slow reader loses its own frames and nobody else's.
//! - An express message takes a batch of its own and leaves at once. A message that is not
//!   express joins the batch being filled, which the transmit task takes as soon as it is free,
//!   so it costs no latency on an idle link; under back-pressure many small messages share one
//!   batch. That is what keeps a healthy reader at zero loss with [`Congestion::Drop`] through
//!   the machine's stalls: the two batches of a queue hold hundreds of ticks of telemetry, where
//!   express frames (one batch each) filled them after two frames and then dropped.

use crate::keys::{CommandKind, TelemetryKind};
use crate::schema::Schema;
use crate::Format;

/// Zenoh's data priorities, highest first (zenoh's own `Control` level is for its protocol).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Priority {
    RealTime,
    InteractiveHigh,
    InteractiveLow,
    DataHigh,
    Data,
    DataLow,
    Background,
}

/// What a publication does when the peer's queue at its priority is full.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Congestion {
    /// Wait for room: never lost, but a stuck peer holds the publisher.
    Block,
    /// Drop for that peer only, after at most zenoh's `wait_before_drop` (1 ms).
    Drop,
}

/// The quality of service of one key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Qos {
    pub priority: Priority,
    /// Sent at once in a batch of its own rather than batched with others.
    pub express: bool,
    pub congestion: Congestion,
}

/// `cmd/mode`, which carries `estop`: the highest priority, so an e-stop passes every queued
/// setpoint and every frame of telemetry on any link; all modes share it so that `estop` then
/// `reset` (or `walk`) keep their order. Blocking: an operator never loses a mode change to a
/// full queue, and only the operator's own publishing task waits (never its event loop).
pub const MODE: Qos = Qos {
    priority: Priority::RealTime,
    express: true,
    congestion: Congestion::Block,
};

/// Setpoints, heartbeats and `cmd/take-control`: below `cmd/mode`, above all data, one
/// priority so that a setpoint and the heartbeat after it arrive in order. Blocking, for the
/// same reason as [`MODE`]: they are a few bytes a second, and a queue that stays full means
/// the link is gone (zenoh then closes it, and the robot's watchdog stops the robot).
pub const COMMAND: Qos = Qos {
    priority: Priority::InteractiveHigh,
    express: true,
    congestion: Congestion::Block,
};

/// `status` and `events`: what confirms or rejects a command, so above telemetry (a rejection
/// or the mode change of an e-stop passes queued telemetry on a slow link). Dropping, because
/// the robot's one publisher thread serves every reader: a reader that stops reading loses its
/// own status, and status is republished every second.
pub const STATUS: Qos = Qos {
    priority: Priority::DataHigh,
    express: false,
    congestion: Congestion::Drop,
};

/// Postcard telemetry, every tick: dropping per reader, batched under back-pressure.
pub const TELEMETRY: Qos = Qos {
    priority: Priority::Data,
    express: false,
    congestion: Congestion::Drop,
};

/// The JSON mirror of telemetry (`json/telemetry/...`): the same frames, several times larger,
/// for tools; below the postcard frames so that on a congested link those go first.
pub const TELEMETRY_MIRROR: Qos = Qos {
    priority: Priority::DataLow,
    express: false,
    congestion: Congestion::Drop,
};

impl Qos {
    /// The table: how `schema` travels in `format` (the JSON mirror of telemetry differs).
    pub const fn of(schema: Schema, format: Format) -> Qos {
        match (schema, format) {
            (Schema::Command(CommandKind::Mode), _) => MODE,
            // Every other command (setpoints, heartbeat, take-control, any added later).
            (Schema::Command(_), _) => COMMAND,
            (Schema::Status | Schema::Events | Schema::Info, _) => STATUS,
            (Schema::Telemetry(_), Format::Json) => TELEMETRY_MIRROR,
            (Schema::Telemetry(_), Format::Postcard) => TELEMETRY,
        }
    }

    /// A command key's quality of service (the same in either format).
    pub const fn of_command(kind: CommandKind) -> Qos {
        Qos::of(Schema::Command(kind), Format::Postcard)
    }

    /// A telemetry key's quality of service in `format`.
    pub const fn of_telemetry(kind: TelemetryKind, format: Format) -> Qos {
        Qos::of(Schema::Telemetry(kind), format)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_command_outranks_every_reply_and_frame() {
        let data: Vec<Qos> = Schema::all()
            .filter(|s| !matches!(s, Schema::Command(_)))
            .flat_map(|s| [Qos::of(s, Format::Postcard), Qos::of(s, Format::Json)])
            .collect();
        for kind in CommandKind::ALL {
            let command = Qos::of_command(kind);
            assert_eq!(command.congestion, Congestion::Block, "{kind:?}");
            assert!(command.express, "{kind:?}");
            for d in &data {
                assert!(command.priority < d.priority, "{kind:?} against {d:?}");
            }
        }
    }

    #[test]
    fn the_mode_key_carrying_estop_is_alone_at_the_top() {
        for kind in CommandKind::ALL {
            let expected = kind == CommandKind::Mode;
            assert_eq!(
                Qos::of_command(kind).priority == Priority::RealTime,
                expected
            );
        }
    }

    #[test]
    fn everything_the_robot_publishes_drops_per_reader_and_batches() {
        for schema in Schema::all().filter(|s| !matches!(s, Schema::Command(_))) {
            for format in [Format::Postcard, Format::Json] {
                let qos = Qos::of(schema, format);
                assert_eq!(qos.congestion, Congestion::Drop, "{schema} {format:?}");
                assert!(!qos.express, "{schema} {format:?}");
            }
        }
        for kind in TelemetryKind::ALL {
            let (postcard, json) = (
                Qos::of_telemetry(kind, Format::Postcard),
                Qos::of_telemetry(kind, Format::Json),
            );
            assert!(STATUS.priority < postcard.priority && postcard.priority < json.priority);
        }
    }
}
