//! The gamepad in the dashboard's reducer: [`PadControl`] is the reducer's memory of the pad,
//! and `App::on_gamepad` / `App::on_gamepad_tick` carry out what [`super::map`] and the
//! [`StickLimiter`] ask, through the same [`App::act`] as the keys.
//!
//! The heartbeat rule applies to the pad as to the dashboard: a pad that goes away (unplugged,
//! out of radio range, its reader silent for `stale_after_ms`) while the robot walks makes the
//! dashboard send `stand`, so the robot does not keep walking on the last stick position.

use std::time::Duration;

use stoch_protocol::{Mode, RobotMode};

use super::config::{GamepadConfig, PadAction};
use super::mapping::{
    map, stick_targets, velocity_target, PadIntent, StickLimiter, StickSetpoint, VelocityLimiter,
};
use super::PadState;
use crate::tui::app::{App, Effect};
use crate::tui::keys::Action;

/// What the reducer keeps of the gamepad.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PadControl {
    pub config: GamepadConfig,
    /// The last state reported ([`PadState::DISCONNECTED`] before any and after a loss).
    pub state: PadState,
    /// When the last report of a connected pad arrived (dashboard clock).
    pub last_report: Option<Duration>,
    limiter: StickLimiter,
    velocity_limiter: VelocityLimiter,
    /// The drive mode the limiters' memory is for: a change of mode (the button, or `v`)
    /// starts both from rest again.
    velocity_mode: bool,
}

impl PadControl {
    pub fn new(config: GamepadConfig) -> PadControl {
        PadControl {
            config,
            ..PadControl::default()
        }
    }

    /// Whether a pad is connected and heard from: the help line shows its mapping then.
    pub fn connected(&self) -> bool {
        self.state.connected
    }
}

impl App {
    /// Whether the robot walks or is about to (walk asked and it is not sitting, relaxed or
    /// stopped): a lost pad then means `stand`. A robot at rest is left at rest.
    fn walking_or_about_to(&self) -> bool {
        let mode = self.status.as_ref().map(|s| s.mode);
        mode == Some(RobotMode::Walk)
            || (self.asked_mode == Some(Mode::Walk)
                && !matches!(
                    mode,
                    Some(RobotMode::Relax | RobotMode::Sit | RobotMode::Estop)
                ))
    }

    /// A report from the device reader.
    pub fn on_gamepad(&mut self, state: PadState, at: Duration) -> Vec<Effect> {
        self.now = self.now.max(at);
        let previous = self.gamepad.state;
        self.gamepad.state = state;
        self.gamepad.last_report = state.connected.then_some(at);
        let mut effects = Vec::new();
        for intent in map(&self.gamepad.config, &previous, &state) {
            match intent {
                PadIntent::Press(PadAction::Mode(Mode::Estop)) => {
                    // Alone: nothing from the same report follows an e-stop.
                    return self.act(Action::Mode(Mode::Estop));
                }
                PadIntent::Press(action) => effects.extend(self.act(button_action(action))),
                PadIntent::Lost => return self.pad_lost("the gamepad disconnected"),
            }
        }
        effects.extend(self.pad_sticks());
        effects
    }

    /// The frame clock: a connected pad not heard from for `stale_after_ms` counts as lost, and
    /// stick values the rate limit held back go out.
    pub fn on_gamepad_tick(&mut self) -> Vec<Effect> {
        let Some(last) = self.gamepad.last_report else {
            return Vec::new();
        };
        let stale = Duration::from_millis(self.gamepad.config.stale_after_ms);
        if self.now.saturating_sub(last) > stale {
            let why = format!("the gamepad sent nothing for {} ms", stale.as_millis());
            return self.pad_lost(&why);
        }
        self.pad_sticks()
    }

    /// Stick setpoints are held back while the link is stalled (a publish past its deadline):
    /// piling them up behind it would only fill the queue, and the last position goes out once
    /// the link moves again. Buttons (and the e-stop, on its own lane) are not held.
    fn pad_sticks(&mut self) -> Vec<Effect> {
        if !self.gamepad.state.connected || self.outbox.stalled(self.now) {
            return Vec::new();
        }
        if self.gamepad.velocity_mode != self.velocity.active {
            self.gamepad.velocity_mode = self.velocity.active;
            self.gamepad.limiter.reset();
            self.gamepad.velocity_limiter.reset();
        }
        if self.velocity.active {
            let target = velocity_target(&self.gamepad.config, &self.gamepad.state);
            let now = self.now;
            let PadControl {
                config,
                velocity_limiter,
                ..
            } = &mut self.gamepad;
            return match velocity_limiter.admit(config, target, now) {
                Some(v) => self.act(Action::SetVelocity(v)),
                None => Vec::new(),
            };
        }
        let targets = stick_targets(&self.gamepad.config, &self.gamepad.state);
        let now = self.now;
        let PadControl {
            config, limiter, ..
        } = &mut self.gamepad;
        let setpoints = limiter.admit(config, targets, now);
        setpoints
            .into_iter()
            .flat_map(|s| self.act(stick_action(s)))
            .collect()
    }

    fn pad_lost(&mut self, why: &str) -> Vec<Effect> {
        self.gamepad.state = PadState::DISCONNECTED;
        self.gamepad.last_report = None;
        self.gamepad.limiter.reset();
        self.gamepad.velocity_limiter.reset();
        // An e-stop still being repeated is what the operator asked for: a stand sent over it
        // would be refused by a latched robot, or race the repeat on one the e-stop missed.
        if self.estop.is_some() || !self.walking_or_about_to() {
            return Vec::new();
        }
        self.log_local(format!("{why} while walking: sending stand"));
        self.act(Action::Mode(Mode::Stand))
    }
}

fn button_action(a: PadAction) -> Action {
    match a {
        PadAction::Mode(m) => Action::Mode(m),
        PadAction::Gait(g) => Action::Gait(g),
        PadAction::GaitStep(n) => Action::GaitStep(n),
        PadAction::Height(n) => Action::Height(n),
        PadAction::ToggleVelocity => Action::ToggleVelocity,
    }
}

fn stick_action(s: StickSetpoint) -> Action {
    match s {
        StickSetpoint::Amplitude(v) => Action::SetAmplitude(v),
        StickSetpoint::FrequencyHz(v) => Action::SetFrequencyHz(v),
        StickSetpoint::Turn(v) => Action::SetTurn(v),
    }
}
