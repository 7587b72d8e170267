//! The wiring between the loop and its network side: the loop's ends and the network's ends
//! of the mailbox, the telemetry and event rings, and the shutdown flag. Everything here is
//! made once at start-up; the rings are bounded and wait-free, so the loop never allocates
//! or blocks on them. A child module of `control_loop`.

use crate::runtime::mailbox::{mailbox, DesiredState, MailboxReader, MailboxWriter};
use crate::runtime::record::TickRecord;
use crate::safety::LoopEvent;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// An event with the tick and time it happened at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StampedEvent {
    pub tick: u64,
    pub stamp_ns: u64,
    pub event: LoopEvent,
}

/// The loop's ends of its channels.
pub struct LoopChannels {
    pub mailbox: MailboxReader,
    pub records: rtrb::Producer<TickRecord>,
    pub events: rtrb::Producer<StampedEvent>,
    pub shutdown: Arc<AtomicBool>,
    /// Telemetry records dropped because the ring was full.
    pub telemetry_drops: u64,
    /// Loop events dropped: more in one tick than its buffer holds, or the event ring full.
    pub dropped_events: u64,
    /// The network thread to wake after pushing (unpark is a futex wake, no lock).
    pub wake: Option<std::thread::Thread>,
}

/// The network side's ends.
pub struct LoopEnds {
    pub mailbox: MailboxWriter,
    pub records: rtrb::Consumer<TickRecord>,
    pub events: rtrb::Consumer<StampedEvent>,
    pub shutdown: Arc<AtomicBool>,
}

/// Telemetry ring length: 5 s at 50 Hz, half a second at 1 kHz.
pub const RECORD_RING: usize = 512;
const EVENT_RING: usize = 256;

/// Creates the channels between a loop and its network side.
pub fn channels(initial: DesiredState) -> (LoopChannels, LoopEnds) {
    let (mailbox_writer, mailbox_reader) = mailbox(initial);
    let (record_tx, record_rx) = rtrb::RingBuffer::new(RECORD_RING);
    let (event_tx, event_rx) = rtrb::RingBuffer::new(EVENT_RING);
    let shutdown = Arc::new(AtomicBool::new(false));
    let loop_side = LoopChannels {
        mailbox: mailbox_reader,
        records: record_tx,
        events: event_tx,
        shutdown: shutdown.clone(),
        telemetry_drops: 0,
        dropped_events: 0,
        wake: None,
    };
    let net_side = LoopEnds {
        mailbox: mailbox_writer,
        records: record_rx,
        events: event_rx,
        shutdown,
    };
    (loop_side, net_side)
}
