//! Keys → [`Action`]s (pure). [`crate::tui::App::act`] turns an action into the command to
//! publish.

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use stoch_protocol::{Gait, Mode, VelocityCommand};

/// Frequency step per Up/Down, Hz.
pub const FREQUENCY_STEP: f64 = 0.1;
/// Turn step per Left/Right.
pub const TURN_STEP: f64 = 0.1;
/// Amplitude step per `+`/`-`.
pub const AMPLITUDE_STEP: f64 = 0.1;
/// Height step per PageUp/PageDown, m.
pub const HEIGHT_STEP: f64 = 0.01;

/// What a key asks for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    Gait(Gait),
    /// +1 or -1 steps.
    Frequency(i8),
    /// +1 is left.
    Turn(i8),
    Amplitude(i8),
    Height(i8),
    Mode(Mode),
    /// The next (+1) or previous (-1) gait of the gait table (gamepad).
    GaitStep(i8),
    /// Absolute setpoints from a gamepad stick, clamped to the wire's ranges.
    SetAmplitude(f64),
    SetFrequencyHz(f64),
    SetTurn(f64),
    /// Enter or leave velocity drive mode (`v`).
    ToggleVelocity,
    /// Velocity mode: +1 or -1 forward speed steps (Up/Down).
    Forward(i8),
    /// Velocity mode: +1 or -1 yaw rate steps; +1 (Left) turns left.
    YawRate(i8),
    /// Velocity mode: an absolute velocity from the gamepad's sticks.
    SetVelocity(VelocityCommand),
    Quit,
    /// Show the next leg's joints in the joint plot.
    NextLeg,
    /// Open or close the robot selector.
    ToggleSelector,
    /// Move the selector's highlight.
    SelectorMove(i8),
    /// Choose the highlighted robot.
    SelectorChoose,
    /// Take control of the driven robot (`cmd/take-control`).
    TakeControl,
    /// Test-only (hidden, off unless the dashboard was started with
    /// `STOCH_OPERATOR_TEST_FREEZE=1`): freeze the event loop.
    FreezeForTest,
}

/// The key → action table. With the robot selector open, Up/Down/Enter move and choose in it;
/// the e-stop keys (Esc, `x`) work everywhere.
pub fn action_for(key: KeyEvent, selector_open: bool) -> Option<Action> {
    if key.kind == KeyEventKind::Release {
        return None;
    }
    let ctrl = key.modifiers.contains(KeyModifiers::CONTROL);
    if selector_open {
        match key.code {
            KeyCode::Up => return Some(Action::SelectorMove(-1)),
            KeyCode::Down => return Some(Action::SelectorMove(1)),
            KeyCode::Enter => return Some(Action::SelectorChoose),
            _ => {}
        }
    }
    Some(match key.code {
        KeyCode::Char('c') if ctrl => Action::Quit,
        KeyCode::Char(c @ '1'..='8') => {
            let index = usize::from(c as u8 - b'1');
            Action::Gait(Gait::ALL[index])
        }
        KeyCode::Up => Action::Frequency(1),
        KeyCode::Down => Action::Frequency(-1),
        KeyCode::Left => Action::Turn(1),
        KeyCode::Right => Action::Turn(-1),
        KeyCode::Char('+' | '=') => Action::Amplitude(1),
        KeyCode::Char('-' | '_') => Action::Amplitude(-1),
        KeyCode::PageUp => Action::Height(1),
        KeyCode::PageDown => Action::Height(-1),
        KeyCode::Enter => Action::Mode(Mode::Walk),
        KeyCode::Char(' ') => Action::Mode(Mode::Stand),
        KeyCode::Char('s') => Action::Mode(Mode::Sit),
        KeyCode::Char('r') => Action::Mode(Mode::Relax),
        KeyCode::Esc | KeyCode::Char('x' | 'X') => Action::Mode(Mode::Estop),
        KeyCode::Char('R') => Action::Mode(Mode::Reset),
        KeyCode::Char('q' | 'Q') => Action::Quit,
        KeyCode::Tab => Action::NextLeg,
        KeyCode::Char('o') => Action::ToggleSelector,
        KeyCode::Char('t') => Action::TakeControl,
        KeyCode::Char('v') => Action::ToggleVelocity,
        KeyCode::Char('Z') => Action::FreezeForTest,
        _ => return None,
    })
}

/// In velocity mode the arrows set speed and yaw rate instead of frequency and turn.
pub fn in_velocity_mode(action: Action) -> Action {
    match action {
        Action::Frequency(n) => Action::Forward(n),
        Action::Turn(n) => Action::YawRate(n),
        other => other,
    }
}

/// `value + steps × step`, rounded to the step's grid and clamped to `[min, max]`.
pub fn step(value: f64, steps: i8, step: f64, min: f64, max: f64) -> f64 {
    let grid = ((value + f64::from(steps) * step) / step).round() * step;
    // Round off the binary noise of the grid, e.g. 0.21000000000000002.
    let cleaned = (grid * 1e9).round() / 1e9;
    cleaned.clamp(min, max)
}

/// The help bar's entries in velocity mode, where the arrows differ: (keys, what they do).
pub const HELP_VELOCITY_ARROWS: [(&str, &str); 2] = [("Up/Down", "speed"), ("Left/Right", "yaw")];

/// The help bar's entries: (keys, what they do).
pub const HELP: [(&str, &str); 16] = [
    ("1-8", "gait"),
    ("Up/Down", "freq"),
    ("Left/Right", "turn"),
    ("+/-", "amp"),
    ("PgUp/PgDn", "height"),
    ("Enter", "walk"),
    ("Space", "stand"),
    ("s", "sit"),
    ("r", "relax"),
    ("Esc/x", "E-STOP"),
    ("R", "reset"),
    ("Tab", "leg"),
    ("t", "take control"),
    ("v", "velocity mode"),
    ("o", "robots"),
    ("q", "quit"),
];
