//! What goes into the reducer ([`AppEvent`]), what comes out for the I/O shell ([`Effect`]),
//! and the lines of the event log ([`LogLine`]).

use std::time::Duration;

use ratatui::crossterm::event::KeyEvent;
use stoch_protocol::{EventKind, Message};

use super::lane::Published;
use crate::gamepad::PadState;

/// Everything the dashboard reacts to.
// Telemetry frames are plain fixed-size data (a few hundred bytes); the channel is bounded, so
// keeping them inline costs little and saves an allocation per sample.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum AppEvent {
    Key(KeyEvent),
    /// A decoded sample from `robot`, received at `at`.
    Message {
        robot: String,
        message: Message,
        at: Duration,
    },
    /// A robot's liveliness token appeared or went away.
    Presence {
        robot: String,
        alive: bool,
        at: Duration,
    },
    /// An `info?brief` round trip: `None` when it timed out.
    Rtt {
        robot: String,
        rtt: Option<Duration>,
        at: Duration,
    },
    /// A line for the event log from the operator side (a publish failed, ...).
    Notice {
        text: String,
        at: Duration,
    },
    /// A gamepad report from the device reader (`crate::gamepad::device`).
    Gamepad {
        state: PadState,
        at: Duration,
    },
    /// The clock moved: sent by the event loop itself, so heartbeats (handed over on ticks)
    /// stop when the loop stops turning.
    Tick {
        now: Duration,
    },
    /// A publisher lane finished an item.
    Published {
        done: Published,
        at: Duration,
    },
}

/// What the I/O shell must do after an event. Commands are not effects: they wait in
/// [`App::outbox`](super::App::outbox), which the shell drains into its publisher lanes.
#[derive(Clone, Debug, PartialEq)]
pub enum Effect {
    /// Subscribe to this robot (and drop the previous one).
    SelectRobot(String),
    /// Test hook (see [`App::test_freeze_key`](super::App::test_freeze_key)): block the event
    /// loop for good, as a hung terminal would.
    FreezeForTest,
    Quit,
}

/// Who wrote an event-log line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogSource {
    Robot(EventKind),
    /// The dashboard itself.
    Local,
}

#[derive(Clone, Debug, PartialEq)]
pub struct LogLine {
    pub at: Duration,
    pub source: LogSource,
    pub text: String,
}
