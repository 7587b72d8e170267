//! The device reader: a plain thread that owns the `gilrs` context (it is not `Send` on every
//! platform), drains its events and reports the chosen pad's [`PadState`] every
//! [`REPORT_EVERY`] while one is connected, and once more when it goes away. The reports go
//! through a callback that must not block (the dashboard's is a `try_send` into its event
//! channel), so a slow or stuck device can delay only this thread, never the event loop.
//!
//! Without a gamepad nothing is reported and one line is logged (at info); gamepads plugged in
//! later are picked up.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use gilrs::{Axis, EventType, GamepadId, Gilrs};

use super::{Button, Buttons, PadState};

/// How often a connected pad's state is reported: well inside the reducer's stale limit, and
/// fast enough that the stick rate limit, not the reader, sets the command rate.
pub const REPORT_EVERY: Duration = Duration::from_millis(50);

const BUTTONS: [(gilrs::Button, Button); 17] = [
    (gilrs::Button::South, Button::South),
    (gilrs::Button::East, Button::East),
    (gilrs::Button::North, Button::North),
    (gilrs::Button::West, Button::West),
    // gilrs calls the bumpers triggers, and the analogue triggers triggers 2.
    (gilrs::Button::LeftTrigger, Button::LeftBumper),
    (gilrs::Button::RightTrigger, Button::RightBumper),
    (gilrs::Button::LeftTrigger2, Button::LeftTrigger),
    (gilrs::Button::RightTrigger2, Button::RightTrigger),
    (gilrs::Button::Select, Button::Select),
    (gilrs::Button::Start, Button::Start),
    (gilrs::Button::Mode, Button::Mode),
    (gilrs::Button::LeftThumb, Button::LeftThumb),
    (gilrs::Button::RightThumb, Button::RightThumb),
    (gilrs::Button::DPadUp, Button::DpadUp),
    (gilrs::Button::DPadDown, Button::DpadDown),
    (gilrs::Button::DPadLeft, Button::DpadLeft),
    (gilrs::Button::DPadRight, Button::DpadRight),
];

fn snapshot(gilrs: &Gilrs, id: GamepadId) -> PadState {
    let Some(pad) = gilrs.connected_gamepad(id) else {
        return PadState::DISCONNECTED;
    };
    let mut buttons = Buttons::NONE;
    for (theirs, ours) in BUTTONS {
        if pad.is_pressed(theirs) {
            buttons.insert(ours);
        }
    }
    PadState {
        connected: true,
        left_x: pad.value(Axis::LeftStickX),
        left_y: pad.value(Axis::LeftStickY),
        right_x: pad.value(Axis::RightStickX),
        right_y: pad.value(Axis::RightStickY),
        buttons,
    }
}

/// Reports [`PadState::DISCONNECTED`] when dropped after a connected report, so a reader that
/// ends (or panics) does not leave the dashboard driving on its last stick position.
struct Reporter<R: Fn(PadState)> {
    report: R,
    connected: bool,
}

impl<R: Fn(PadState)> Reporter<R> {
    fn send(&mut self, state: PadState) {
        if state.connected || self.connected {
            (self.report)(state);
        }
        self.connected = state.connected;
    }
}

impl<R: Fn(PadState)> Drop for Reporter<R> {
    fn drop(&mut self) {
        if self.connected {
            (self.report)(PadState::DISCONNECTED);
        }
    }
}

/// Starts the reader; it ends soon after `stop` is set. `report` gets the pad's state, `notice`
/// a sentence for the dashboard's event log (a pad connected or went away). Neither may block.
pub fn spawn(
    report: impl Fn(PadState) + Send + 'static,
    notice: impl Fn(String) + Send + 'static,
    stop: Arc<AtomicBool>,
) -> std::io::Result<JoinHandle<()>> {
    std::thread::Builder::new()
        .name("gamepad".to_string())
        .spawn(move || run(report, notice, &stop))
}

fn run(report: impl Fn(PadState), notice: impl Fn(String), stop: &AtomicBool) {
    let mut gilrs = match Gilrs::new() {
        Ok(g) => g,
        Err(gilrs::Error::NotImplemented(_)) => {
            tracing::info!("gamepads are not supported on this platform: keyboard only");
            return;
        }
        Err(e) => {
            tracing::warn!("gamepads cannot be read ({e}): keyboard only");
            return;
        }
    };
    let mut reporter = Reporter {
        report,
        connected: false,
    };
    let mut active = first_connected(&gilrs, &notice);
    if active.is_none() {
        tracing::info!("no gamepad connected: keyboard only until one is plugged in");
    }
    while !stop.load(Ordering::Relaxed) {
        let until = Instant::now() + REPORT_EVERY;
        loop {
            let left = until.saturating_duration_since(Instant::now());
            let Some(event) = gilrs.next_event_blocking(Some(left)) else {
                break;
            };
            match event.event {
                EventType::Disconnected if Some(event.id) == active => {
                    let name = gilrs.gamepad(event.id).name().to_string();
                    notice(format!("gamepad {name} disconnected"));
                    reporter.send(PadState::DISCONNECTED);
                    // Another pad still connected drives from now on (from rest).
                    active = first_connected(&gilrs, &notice);
                }
                EventType::Connected if active.is_none() => {
                    active = first_connected(&gilrs, &notice);
                }
                _ => {}
            }
            if left.is_zero() {
                break;
            }
        }
        if let Some(id) = active {
            reporter.send(snapshot(&gilrs, id));
        }
    }
}

fn first_connected(gilrs: &Gilrs, notice: &impl Fn(String)) -> Option<GamepadId> {
    let mut pads = gilrs.gamepads();
    let (id, pad) = pads.next()?;
    let others = pads.count();
    let also = match others {
        0 => String::new(),
        n => format!(" ({n} more connected; this one drives)"),
    };
    let text = format!("gamepad {} connected{also}", pad.name());
    tracing::info!("{text}");
    notice(text);
    Some(id)
}
