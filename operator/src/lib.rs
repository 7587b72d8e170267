//! `stoch-operator`: the ratatui dashboard ([`tui`]), the headless subcommands ([`send`],
//! [`watch`], [`record`]) and what they share: the zenoh session ([`session`]) and the wire
//! helpers ([`link`]). Keys, payloads and codecs all come from `stoch-protocol`.
//!
//! The `demo` subcommand (cargo feature `demo`, on by default) starts a simulated robot
//! in-process and then calls [`tui::run_dashboard`] (or [`tui::dashboard`] from async code) with
//! [`session::SessionOptions::loopback`]. It is the only part of the operator that links the
//! robot and hardware crates; everything else speaks to a robot through `stoch-protocol` only.

pub mod certs;
pub mod cli;
pub mod config;
#[cfg(feature = "demo")]
pub mod demo;
pub mod fetch_recording;
pub mod foxglove;
pub mod gamepad;
pub mod hold;
pub mod link;
pub mod record;
pub mod refusals;
pub mod schemas;
pub mod send;
pub mod session;
pub mod signals;
pub mod tui;
pub mod watch;

pub use session::SessionOptions;
pub use tui::{dashboard, run_dashboard, DashboardOptions};

use stoch_protocol::{EventKind, Watchdog};

/// The wire name of a watchdog state, e.g. `operator-lost-stand`.
pub fn watchdog_name(w: Watchdog) -> &'static str {
    w.name()
}

/// The wire name of an event kind, e.g. `fault-cleared`.
pub fn event_kind_name(k: EventKind) -> &'static str {
    match k {
        EventKind::Rejected => "rejected",
        EventKind::Fault => "fault",
        EventKind::FaultCleared => "fault-cleared",
        EventKind::Mode => "mode",
        EventKind::Watchdog => "watchdog",
        EventKind::Operator => "operator",
        EventKind::Notice => "notice",
        EventKind::Control => "control",
    }
}
