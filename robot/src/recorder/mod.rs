//! The flight recorder: the last minute of the loop's inputs and outputs, written to a file
//! when something goes wrong (e-stop, a fault), at SIGTERM and on request, and replayed offline
//! bit for bit (docs/recorder.md).
//!
//! - The loop (`capture`, a child of `runtime::control_loop`) pushes one [`frame::TickFrame`]
//!   per tick and a [`frame::LoopSnapshot`] keyframe every second into wait-free rings: no
//!   allocation, no lock, a full ring drops and counts.
//! - The recorder thread ([`writer`]) drains them into [`history::History`], a ring
//!   preallocated at start-up for 60 s, watches for triggers, and writes files.
//! - [`format`](mod@format) is the file: versioned, checksummed, with the configuration the robot ran.
//! - [`replay`] rebuilds the loop from that configuration and keyframe, feeds the recorded
//!   inputs back, and checks every output.

pub mod format;
pub mod frame;
pub mod history;
pub mod replay;
pub mod sim_record;
pub mod writer;

use frame::{LoopSnapshot, TickFrame};

/// How much the recorder keeps, s.
pub const WINDOW_S: f64 = 60.0;
/// A keyframe every this long, s: a recording starts at most this much before its window.
pub const KEYFRAME_EVERY_S: f64 = 1.0;
/// How much the rings between the loop and the recorder thread hold, s: the thread may be
/// descheduled this long without a frame being lost.
const TAP_S: f64 = 2.0;

/// The loop's end of the recorder's rings.
pub struct RecorderTap {
    pub(crate) frames: rtrb::Producer<TickFrame>,
    pub(crate) keyframes: rtrb::Producer<LoopSnapshot>,
    pub(crate) keyframe_every_ticks: u64,
    /// Frames and keyframes dropped because a ring was full.
    pub(crate) dropped: u64,
}

/// The recorder thread's end.
pub struct RecorderFeed {
    pub frames: rtrb::Consumer<TickFrame>,
    pub keyframes: rtrb::Consumer<LoopSnapshot>,
}

/// Ticks in `seconds` at `rate_hz`, at least one.
pub fn ticks_in(seconds: f64, rate_hz: f64) -> usize {
    (seconds * rate_hz).ceil().max(1.0) as usize
}

/// Creates the rings between a loop running at `rate_hz` and its recorder.
pub fn tap(rate_hz: f64) -> (RecorderTap, RecorderFeed) {
    let (frames_tx, frames_rx) = rtrb::RingBuffer::new(ticks_in(TAP_S, rate_hz).max(64));
    let keyframes_ring = (TAP_S / KEYFRAME_EVERY_S).ceil() as usize + 2;
    let (keys_tx, keys_rx) = rtrb::RingBuffer::new(keyframes_ring);
    let tap = RecorderTap {
        frames: frames_tx,
        keyframes: keys_tx,
        keyframe_every_ticks: ticks_in(KEYFRAME_EVERY_S, rate_hz) as u64,
        dropped: 0,
    };
    let feed = RecorderFeed {
        frames: frames_rx,
        keyframes: keys_rx,
    };
    (tap, feed)
}
