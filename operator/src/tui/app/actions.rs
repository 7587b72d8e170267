//! Keys and actions in the reducer: a key becomes an [`Action`] ([`crate::tui::keys`]), and
//! [`App::act`] carries it out. Setpoint, mode and take-control actions become a command in the
//! outbox; the rest change only the dashboard (the robot list, the leg shown, quitting) or go
//! to velocity drive ([`crate::tui::velocity`]). The gamepad goes through the same [`App::act`].

use ratatui::crossterm::event::KeyEvent;
use stoch_protocol::{range, Command, Gait, Mode, Setpoints, Status};

use super::App;
use crate::tui::event::Effect;
use crate::tui::keys::{self, action_for, Action};

impl App {
    /// A key, read as velocity mode reads it while that mode is on.
    pub(super) fn on_key(&mut self, key: KeyEvent) -> Vec<Effect> {
        match action_for(key, self.selector.is_some()) {
            Some(action) if self.velocity.active => self.act(keys::in_velocity_mode(action)),
            Some(action) => self.act(action),
            None => Vec::new(),
        }
    }

    /// Carries out one action; setpoint and mode actions return the command to publish.
    pub fn act(&mut self, action: Action) -> Vec<Effect> {
        match action {
            Action::Gait(_)
            | Action::GaitStep(_)
            | Action::Frequency(_)
            | Action::SetFrequencyHz(_)
            | Action::Turn(_)
            | Action::SetTurn(_)
            | Action::Amplitude(_)
            | Action::SetAmplitude(_)
            | Action::Height(_) => self.ask_setpoint(action),
            Action::Mode(m) => self.ask_mode(m),
            Action::TakeControl => self.ask_control(),
            Action::ToggleVelocity => self.toggle_velocity(),
            Action::Forward(n) => self.velocity_step(n, 0),
            Action::YawRate(n) => self.velocity_step(0, n),
            Action::SetVelocity(v) => self.set_velocity(v),
            Action::Quit if self.hold_quit_for_estop() => Vec::new(),
            Action::Quit => {
                self.quit = true;
                vec![Effect::Quit]
            }
            Action::FreezeForTest => self.freeze_for_test(),
            Action::NextLeg => {
                self.leg = (self.leg + 1) % 4;
                Vec::new()
            }
            Action::ToggleSelector => self.toggle_selector(),
            Action::SelectorMove(n) => self.move_selector(n),
            Action::SelectorChoose => self.choose_from_selector(),
        }
    }

    /// A setpoint action: the setpoints asked for take one step from [`App::base`], and the
    /// command for the setpoint it changed goes out.
    fn ask_setpoint(&mut self, action: Action) -> Vec<Effect> {
        let mut sp = self.base();
        let Some(command) = step_setpoint(&mut sp, action) else {
            return Vec::new();
        };
        self.asked = Some(sp);
        self.send_asked(command)
    }

    pub(super) fn ask_mode(&mut self, mode: Mode) -> Vec<Effect> {
        let Some(robot) = self.robot.clone() else {
            return match mode {
                Mode::Estop => self.estop_undriven(),
                _ => self.send_asked(Command::Mode(mode)),
            };
        };
        self.asked_mode = Some(mode);
        self.watch_estop(&robot, mode);
        self.send_asked(Command::Mode(mode))
    }

    fn ask_control(&mut self) -> Vec<Effect> {
        if self.robot.is_none() {
            self.log_local(self.no_robot_yet());
            return Vec::new();
        }
        let command = self.take_control();
        self.send_asked(command)
    }

    /// Sends a command the operator asked for, leaving velocity drive first if the command
    /// ends it on the robot.
    fn send_asked(&mut self, command: Command) -> Vec<Effect> {
        self.leave_velocity_for(&command);
        self.send_command(command)
    }

    fn freeze_for_test(&mut self) -> Vec<Effect> {
        if !self.test_freeze_key {
            return Vec::new();
        }
        self.log_local("test hook: the event loop freezes now".to_string());
        vec![Effect::FreezeForTest]
    }

    /// The setpoints the next step starts from.
    pub(in crate::tui) fn base(&self) -> Setpoints {
        self.asked
            .or_else(|| self.status.as_ref().map(Status::setpoints))
            .unwrap_or_default()
    }

    /// Queues `command` for the driven robot (or says why there is none).
    pub(in crate::tui) fn send_command(&mut self, command: Command) -> Vec<Effect> {
        let Some(robot) = self.robot.clone() else {
            self.log_local(self.no_robot_yet());
            return Vec::new();
        };
        self.last_sent = Some((self.now, describe(&command)));
        self.outbox.push(&robot, command, self.now);
        self.log_notices();
        Vec::new()
    }
}

/// Applies a setpoint action to `sp` and returns the command for the setpoint it changed;
/// `None` for an action that is not a setpoint's.
fn step_setpoint(sp: &mut Setpoints, action: Action) -> Option<Command> {
    let command = match action {
        Action::Gait(g) => {
            sp.gait = g;
            Command::Gait(g)
        }
        Action::Frequency(n) => {
            sp.frequency_hz = stepped(
                sp.frequency_hz,
                n,
                keys::FREQUENCY_STEP,
                range::FREQUENCY_HZ,
            );
            Command::Frequency(sp.frequency_hz)
        }
        Action::Turn(n) => {
            sp.turn = stepped(sp.turn, n, keys::TURN_STEP, range::TURN);
            Command::Turn(sp.turn)
        }
        Action::Amplitude(n) => {
            sp.amplitude = stepped(sp.amplitude, n, keys::AMPLITUDE_STEP, range::AMPLITUDE);
            Command::Amplitude(sp.amplitude)
        }
        Action::Height(n) => {
            sp.height_m = stepped(sp.height_m, n, keys::HEIGHT_STEP, range::HEIGHT_M);
            Command::Height(sp.height_m)
        }
        Action::GaitStep(n) => {
            let count = Gait::ALL.len() as i64;
            let index = (sp.gait.index() as i64 + i64::from(n)).rem_euclid(count);
            sp.gait = Gait::ALL[index as usize];
            Command::Gait(sp.gait)
        }
        Action::SetAmplitude(v) => {
            sp.amplitude = clamp_to(v, range::AMPLITUDE, sp.amplitude);
            Command::Amplitude(sp.amplitude)
        }
        Action::SetFrequencyHz(v) => {
            sp.frequency_hz = clamp_to(v, range::FREQUENCY_HZ, sp.frequency_hz);
            Command::Frequency(sp.frequency_hz)
        }
        Action::SetTurn(v) => {
            sp.turn = clamp_to(v, range::TURN, sp.turn);
            Command::Turn(sp.turn)
        }
        // Named, not `_`, so that a new action is a compile error here until it is placed.
        Action::Mode(_)
        | Action::ToggleVelocity
        | Action::Forward(_)
        | Action::YawRate(_)
        | Action::SetVelocity(_)
        | Action::Quit
        | Action::NextLeg
        | Action::ToggleSelector
        | Action::SelectorMove(_)
        | Action::SelectorChoose
        | Action::TakeControl
        | Action::FreezeForTest => return None,
    };
    Some(command)
}

/// `v` moved `n` steps of `step`, kept inside `r`.
fn stepped(v: f64, n: i8, step: f64, r: std::ops::RangeInclusive<f64>) -> f64 {
    keys::step(v, n, step, *r.start(), *r.end())
}

/// `v` inside `r` (the robot rejects values outside); a non-finite `v` keeps `current`.
fn clamp_to(v: f64, r: std::ops::RangeInclusive<f64>, current: f64) -> f64 {
    if v.is_finite() {
        v.clamp(*r.start(), *r.end())
    } else {
        current
    }
}

/// `cmd/frequency 2.1`, for the header.
pub fn describe(command: &Command) -> String {
    format!(
        "{} {}",
        command.kind().suffix(),
        crate::send::shown_value(command)
    )
}
