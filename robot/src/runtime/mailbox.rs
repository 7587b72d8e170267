//! The one-slot "latest commands" mailbox from the network side to the loop.
//!
//! A triple buffer: the writer never waits for the reader and the reader never waits for the
//! writer, and reading the latest value is a few atomic operations with no allocation.

use super::mode_requests::ModeRequests;
use crate::core::velocity::VelocityTarget;
use crate::safety::OperatorToken;
use stoch_protocol::Setpoints;

/// Everything the operators have asked for, as one value the loop reads each tick.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DesiredState {
    /// The validated setpoints in force.
    pub setpoints: Setpoints,
    /// Every mode requested, in a form that loses none to a later one (see
    /// [`super::mode_requests`]).
    pub mode_requests: ModeRequests,
    /// Heartbeats that renewed the holder's lease so far: the holder's own (seq advancing, token
    /// present) and each take-over (the loop's watchdog times the gaps itself).
    pub heartbeats: u64,
    /// The token of the operator holding control (`Unknown` while control is free).
    pub operator_token: OperatorToken,
    /// Changes whenever control changes hands; the loop reports the one it judged, so that a
    /// lapse it saw is applied only to the holder it was about.
    pub holder_epoch: u64,
    /// Count of accepted commands, and when the last one arrived (monotonic ns), so latency
    /// from arrival to the tick that applies it can be measured.
    pub command_seq: u64,
    pub command_received_ns: u64,
    /// `cmd/velocity` in force: velocity drive chooses frequency, amplitude and turn (the
    /// setpoints' own are then unused). `None`: setpoints drive.
    pub velocity: Option<VelocityTarget>,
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
