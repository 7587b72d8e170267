//! Driving from a gamepad: what a pad looks like to the dashboard ([`PadState`]), the mapping
//! from it to dashboard actions ([`mapping`], pure and tested), its configuration ([`config`],
//! the `[gamepad]` table of the operator's configuration file), how the dashboard's reducer
//! carries it out ([`dashboard`], where the disconnection rule lives), and the device reader
//! ([`device`], a plain thread on `gilrs`, only with the `gamepad` cargo feature).
//!
//! The pure parts build without the feature, so a build without libudev (a cross-build, a
//! minimal container) keeps the same mapping and tests, and simply never sees a gamepad.

pub mod config;
pub mod dashboard;
#[cfg(feature = "gamepad")]
pub mod device;
pub mod mapping;

use serde::{Deserialize, Serialize};

pub use config::{GamepadConfig, PadAction, TurnStick};
pub use dashboard::PadControl;
pub use mapping::{
    map, stick_targets, velocity_target, PadIntent, StickLimiter, StickSetpoint, StickTargets,
    VelocityLimiter,
};

/// The buttons the mapping knows, named by position (as gilrs and SDL do), not by the letters
/// printed on one brand's pad: `south` is A on an Xbox pad and Cross on a PlayStation one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Button {
    South,
    East,
    North,
    West,
    LeftBumper,
    RightBumper,
    LeftTrigger,
    RightTrigger,
    Select,
    Start,
    Mode,
    LeftThumb,
    RightThumb,
    DpadUp,
    DpadDown,
    DpadLeft,
    DpadRight,
}

impl Button {
    pub const ALL: [Button; 17] = [
        Button::South,
        Button::East,
        Button::North,
        Button::West,
        Button::LeftBumper,
        Button::RightBumper,
        Button::LeftTrigger,
        Button::RightTrigger,
        Button::Select,
        Button::Start,
        Button::Mode,
        Button::LeftThumb,
        Button::RightThumb,
        Button::DpadUp,
        Button::DpadDown,
        Button::DpadLeft,
        Button::DpadRight,
    ];

    /// The configuration key, e.g. `left-bumper`.
    pub const fn name(self) -> &'static str {
        match self {
            Button::South => "south",
            Button::East => "east",
            Button::North => "north",
            Button::West => "west",
            Button::LeftBumper => "left-bumper",
            Button::RightBumper => "right-bumper",
            Button::LeftTrigger => "left-trigger",
            Button::RightTrigger => "right-trigger",
            Button::Select => "select",
            Button::Start => "start",
            Button::Mode => "mode",
            Button::LeftThumb => "left-thumb",
            Button::RightThumb => "right-thumb",
            Button::DpadUp => "dpad-up",
            Button::DpadDown => "dpad-down",
            Button::DpadLeft => "dpad-left",
            Button::DpadRight => "dpad-right",
        }
    }

    /// The short label on the help line, as printed on the common (Xbox-layout) pads.
    pub const fn label(self) -> &'static str {
        match self {
            Button::South => "A",
            Button::East => "B",
            Button::North => "Y",
            Button::West => "X",
            Button::LeftBumper => "LB",
            Button::RightBumper => "RB",
            Button::LeftTrigger => "LT",
            Button::RightTrigger => "RT",
            Button::Select => "Back",
            Button::Start => "Start",
            Button::Mode => "Guide",
            Button::LeftThumb => "L3",
            Button::RightThumb => "R3",
            Button::DpadUp => "D-Up",
            Button::DpadDown => "D-Down",
            Button::DpadLeft => "D-Left",
            Button::DpadRight => "D-Right",
        }
    }

    const fn bit(self) -> u32 {
        1 << (self as u32)
    }
}

/// A set of buttons, as a bit mask (the state is `Copy` and compares cheaply).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Buttons(u32);

impl Buttons {
    pub const NONE: Buttons = Buttons(0);

    pub fn of(buttons: &[Button]) -> Buttons {
        Buttons(buttons.iter().fold(0, |m, b| m | b.bit()))
    }

    pub fn contains(self, button: Button) -> bool {
        self.0 & button.bit() != 0
    }

    pub fn insert(&mut self, button: Button) {
        self.0 |= button.bit();
    }

    /// The buttons held in `self` that were not held in `before`, in [`Button::ALL`] order.
    pub fn pressed_since(self, before: Buttons) -> impl Iterator<Item = Button> {
        let new = self.0 & !before.0;
        Button::ALL.into_iter().filter(move |b| new & b.bit() != 0)
    }
}

/// One gamepad as the dashboard sees it at one moment: the sticks (-1 to 1; y up is positive,
/// x right is positive, as gilrs reports them) and the buttons held. A pad that is not
/// connected has centred sticks and no buttons.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PadState {
    pub connected: bool,
    pub left_x: f32,
    pub left_y: f32,
    pub right_x: f32,
    pub right_y: f32,
    pub buttons: Buttons,
}

impl PadState {
    /// No pad: what the dashboard assumes before any arrives and after one goes away.
    pub const DISCONNECTED: PadState = PadState {
        connected: false,
        left_x: 0.0,
        left_y: 0.0,
        right_x: 0.0,
        right_y: 0.0,
        buttons: Buttons::NONE,
    };
}
