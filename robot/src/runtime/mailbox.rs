//! The one-slot "latest commands" mailbox from the network side to the loop.
//!
//! A triple buffer: the writer never waits for the reader and the reader never waits for the
//! writer, and reading the latest value is a few atomic operations with no allocation.

use crate::safety::OperatorToken;
use stoch_protocol::{Mode, Setpoints};

/// Everything the operators have asked for, as one value the loop reads each tick.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DesiredState {
    /// The validated setpoints in force.
    pub setpoints: Setpoints,
    /// The latest mode request and its sequence number; the loop acts once per new number.
    pub mode_request: Option<Mode>,
    pub mode_request_seq: u64,
    /// Heartbeats received so far (the loop's watchdog times the gaps itself).
    pub heartbeats: u64,
    pub operator_token: OperatorToken,
    /// Count of accepted commands, and when the last one arrived (monotonic ns), so latency
    /// from arrival to the tick that applies it can be measured.
    pub command_seq: u64,
    pub command_received_ns: u64,
}

/// The network side's end.
pub struct MailboxWriter {
    input: triple_buffer::Input<DesiredState>,
}

/// The loop's end.
pub struct MailboxReader {
    output: triple_buffer::Output<DesiredState>,
}

/// A new mailbox holding `initial`.
pub fn mailbox(initial: DesiredState) -> (MailboxWriter, MailboxReader) {
    let (input, output) = triple_buffer::TripleBuffer::new(&initial).split();
    (MailboxWriter { input }, MailboxReader { output })
}

impl MailboxWriter {
    pub fn publish(&mut self, state: DesiredState) {
        self.input.write(state);
    }
}

impl MailboxReader {
    /// The latest state published (or the previous one if nothing new arrived).
    pub fn latest(&mut self) -> DesiredState {
        *self.output.read()
    }
}
