//! Gamepad state → dashboard actions, pure: [`map`] turns button presses and the loss of the pad
//! into intents, [`stick_targets`] turns the sticks into setpoints, and [`StickLimiter`] decides
//! which stick setpoints are worth a command (on a grid, with hysteresis, at a bounded rate),
//! with the time passed in. In velocity drive mode [`velocity_target`] and [`VelocityLimiter`]
//! do the same for the one `cmd/velocity`. Nothing here does I/O or reads a clock.

use std::time::Duration;

use stoch_protocol::{range, Mode, VelocityCommand};

use super::config::{GamepadConfig, PadAction, TurnStick};
use super::{Button, Buttons, PadState};

/// Grid of the stick amplitude and turn: finer than the keyboard's 0.1, coarse enough that a
/// thumb resting on a stick does not stream commands.
pub const STICK_STEP: f64 = 0.05;
/// Grid of the stick frequency, Hz.
pub const STICK_FREQUENCY_STEP_HZ: f64 = 0.05;
/// Grid of the stick forward speed in velocity drive mode, m/s (the keys step 0.05).
pub const STICK_FORWARD_STEP_M_S: f64 = 0.02;
/// Grid of the stick yaw rate in velocity drive mode, rad/s (the keys step 0.1).
pub const STICK_YAW_RATE_STEP_RAD_S: f64 = 0.05;
/// A stick value must move this many grid steps from the value last sent before it is sent
/// again (except back to rest, or to full travel): a stick hovering on a grid line would
/// otherwise flip between two values.
const HYSTERESIS_STEPS: f64 = 0.75;

/// What one change of pad state asks of the dashboard.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PadIntent {
    /// A bound button was pressed: carry out its action (as the matching key would).
    Press(PadAction),
    /// The pad went away; the dashboard decides what that means for a walking robot.
    Lost,
}

/// A setpoint a stick asks for, on the stick grid and inside the wire's range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StickSetpoint {
    Amplitude(f64),
    FrequencyHz(f64),
    Turn(f64),
}

/// The intents of going from `previous` to `current`: one per newly pressed bound button (in
/// button order), the e-stop alone if it is among them, and [`PadIntent::Lost`] when the pad
/// disconnects. Buttons already held when a pad connects do nothing, except the e-stop.
pub fn map(config: &GamepadConfig, previous: &PadState, current: &PadState) -> Vec<PadIntent> {
    if !current.connected {
        return if previous.connected {
            vec![PadIntent::Lost]
        } else {
            Vec::new()
        };
    }
    let before = if previous.connected {
        previous.buttons
    } else {
        current.buttons
    };
    // The e-stop compares with what was held while connected, so one held as the pad connects
    // still stops the robot.
    let held_before = if previous.connected {
        previous.buttons
    } else {
        Buttons::NONE
    };
    let estop = PadAction::Mode(Mode::Estop);
    let estop_pressed = config
        .buttons
        .iter()
        .any(|(b, a)| *a == estop && current.buttons.contains(*b) && !held_before.contains(*b));
    if estop_pressed {
        return vec![PadIntent::Press(estop)];
    }
    current
        .buttons
        .pressed_since(before)
        .filter_map(|b: Button| config.buttons.get(&b).copied())
        .map(PadIntent::Press)
        .collect()
}

/// The setpoints the sticks ask for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StickTargets {
    pub amplitude: f64,
    pub frequency_hz: f64,
    pub turn: f64,
}

/// One axis with the dead zone taken out and the rest rescaled to 0..1 of travel, so that the
/// first step outside the dead zone is a small one. Out-of-range or non-finite readings count
/// as full travel or centre.
pub fn shape(value: f32, dead_zone: f64) -> f64 {
    // Rounded to a millionth, far below a stick's resolution, so that the f32 reading 0.15
    // (0.1500000059 as f64) is on the dead zone's edge, not past it.
    let v = (f64::from(value) * 1e6).round() / 1e6;
    if !v.is_finite() {
        return 0.0;
    }
    let a = v.abs().min(1.0);
    if a <= dead_zone {
        return 0.0;
    }
    v.signum() * (a - dead_zone) / (1.0 - dead_zone)
}

fn on_grid(v: f64, step: f64) -> f64 {
    ((v / step).round() * step * 1e9).round() / 1e9
}

fn clamp_to(v: f64, r: std::ops::RangeInclusive<f64>) -> f64 {
    v.clamp(*r.start(), *r.end())
}

/// The raw (off-grid) setpoints of the sticks: forward/back of the left stick is amplitude
/// (pulled back walks backwards) and frequency (from the low end of the configured band just
/// outside the dead zone to its top at full travel, the low end at rest); the configured stick's
/// sideways axis is the turn (right is negative, as on the wire). Clamped to the wire's ranges.
pub fn stick_targets(config: &GamepadConfig, state: &PadState) -> StickTargets {
    let forward = shape(state.left_y, config.dead_zone);
    let sideways = match config.turn_stick {
        TurnStick::Right => state.right_x,
        TurnStick::Left => state.left_x,
    };
    let right = shape(sideways, config.dead_zone);
    let [lo, hi] = config.frequency_range_hz;
    StickTargets {
        amplitude: clamp_to(forward * config.max_amplitude, range::AMPLITUDE),
        frequency_hz: clamp_to(lo + forward.abs() * (hi - lo), range::FREQUENCY_HZ),
        turn: clamp_to(-right * config.max_turn, range::TURN),
    }
}

/// The velocity the sticks ask for in velocity drive mode: forward/back of the left stick is the
/// forward speed (full travel is `max_forward_m_s`, pulled back walks backwards), the configured
/// turning stick's sideways axis the yaw rate (full travel is `max_yaw_rate_rad_s`; right is
/// negative, as on the wire). Dead zone as for [`stick_targets`]; clamped to the wire's ranges.
pub fn velocity_target(config: &GamepadConfig, state: &PadState) -> VelocityCommand {
    let forward = shape(state.left_y, config.dead_zone);
    let sideways = match config.turn_stick {
        TurnStick::Right => state.right_x,
        TurnStick::Left => state.left_x,
    };
    let right = shape(sideways, config.dead_zone);
    VelocityCommand {
        forward_m_s: clamp_to(
            forward * config.max_forward_m_s,
            range::VELOCITY_FORWARD_M_S,
        ),
        yaw_rate_rad_s: clamp_to(
            -right * config.max_yaw_rate_rad_s,
            range::VELOCITY_YAW_RATE_RAD_S,
        ),
    }
    .without_negative_zero()
}

/// One setpoint's memory: what the stick last sent, and when.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Channel {
    sent: Option<f64>,
    at: Option<Duration>,
}

impl Channel {
    /// The value to send now, if any. `rest` is the value at a centred stick: a stick that has
    /// not moved since the pad connected sends nothing (the keyboard's setpoints stand), and
    /// going back to rest is sent at once, whatever the rate limit.
    fn admit(
        &mut self,
        raw: f64,
        rest: f64,
        step: f64,
        ends: [f64; 2],
        now: Duration,
        every: Duration,
    ) -> Option<f64> {
        let (value, at_rest) = self.worth_sending(raw, rest, step, ends)?;
        let too_soon = self.at.is_some_and(|t| now.saturating_sub(t) < every);
        if too_soon && !at_rest {
            return None;
        }
        self.sent = Some(value);
        self.at = Some(now);
        Some(value)
    }

    /// The value `raw` stands for, and whether it is the rest value, if it is worth a command
    /// (the rate limit aside): on the grid, past the hysteresis, not what was last sent.
    fn worth_sending(&self, raw: f64, rest: f64, step: f64, ends: [f64; 2]) -> Option<(f64, bool)> {
        let same = |a: f64, b: f64| (a - b).abs() < 1e-9;
        let value = if same(raw, rest) {
            rest
        } else {
            on_grid(raw, step).clamp(ends[0], ends[1])
        };
        let at_rest = same(value, rest);
        match self.sent {
            Some(last) if same(last, value) => return None,
            None if at_rest => return None,
            Some(last) => {
                let at_end = same(value, ends[0]) || same(value, ends[1]);
                if !at_rest && !at_end && (raw - last).abs() < HYSTERESIS_STEPS * step {
                    return None;
                }
            }
            None => {}
        }
        Some((value, at_rest))
    }
}

/// Decides when the sticks' velocity becomes a `cmd/velocity`: each axis on its grid with the
/// same hysteresis as the setpoints, a command when either axis is worth one (carrying both),
/// at most one per `update_interval_ms`, letting go of both (zero) at once, and nothing for
/// sticks that have stayed at rest.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VelocityLimiter {
    forward: Channel,
    yaw: Channel,
    at: Option<Duration>,
}

impl VelocityLimiter {
    /// Forgets what was sent (the pad went away, or the drive mode changed).
    pub fn reset(&mut self) {
        *self = VelocityLimiter::default();
    }

    /// The velocity to send for `target` at `now`, if any; one held back by the rate limit is
    /// sent by a later call once the interval has passed.
    pub fn admit(
        &mut self,
        config: &GamepadConfig,
        target: VelocityCommand,
        now: Duration,
    ) -> Option<VelocityCommand> {
        let f = config.max_forward_m_s;
        let y = config.max_yaw_rate_rad_s;
        let forward =
            self.forward
                .worth_sending(target.forward_m_s, 0.0, STICK_FORWARD_STEP_M_S, [-f, f]);
        let yaw = self.yaw.worth_sending(
            target.yaw_rate_rad_s,
            0.0,
            STICK_YAW_RATE_STEP_RAD_S,
            [-y, y],
        );
        if forward.is_none() && yaw.is_none() {
            return None;
        }
        let value =
            |new: Option<(f64, bool)>, c: &Channel| new.map_or(c.sent.unwrap_or(0.0), |(v, _)| v);
        let command = VelocityCommand {
            forward_m_s: value(forward, &self.forward),
            yaw_rate_rad_s: value(yaw, &self.yaw),
        }
        .without_negative_zero();
        let at_rest = command == VelocityCommand::ZERO;
        let every = Duration::from_millis(config.update_interval_ms);
        let too_soon = self.at.is_some_and(|t| now.saturating_sub(t) < every);
        if too_soon && !at_rest {
            return None;
        }
        self.forward.sent = Some(command.forward_m_s);
        self.yaw.sent = Some(command.yaw_rate_rad_s);
        self.at = Some(now);
        Some(command)
    }
}

/// Decides which stick setpoints become commands, per setpoint (amplitude, frequency, turn).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StickLimiter {
    amplitude: Channel,
    frequency: Channel,
    turn: Channel,
}

impl StickLimiter {
    /// Forgets what was sent (the pad went away): the next pad starts at rest.
    pub fn reset(&mut self) {
        *self = StickLimiter::default();
    }

    /// The setpoint actions for `targets` at `now`, in the order amplitude, frequency, turn. A
    /// value held back by the rate limit is sent by a later call (the dashboard calls on every
    /// pad report and every frame) once the interval has passed.
    pub fn admit(
        &mut self,
        config: &GamepadConfig,
        targets: StickTargets,
        now: Duration,
    ) -> Vec<StickSetpoint> {
        let every = Duration::from_millis(config.update_interval_ms);
        let amp = config.max_amplitude;
        let [lo, hi] = config.frequency_range_hz;
        let mut out = Vec::new();
        if let Some(v) =
            self.amplitude
                .admit(targets.amplitude, 0.0, STICK_STEP, [-amp, amp], now, every)
        {
            out.push(StickSetpoint::Amplitude(v));
        }
        if let Some(v) = self.frequency.admit(
            targets.frequency_hz,
            lo,
            STICK_FREQUENCY_STEP_HZ,
            [lo, hi],
            now,
            every,
        ) {
            out.push(StickSetpoint::FrequencyHz(v));
        }
        let turn = config.max_turn;
        if let Some(v) = self
            .turn
            .admit(targets.turn, 0.0, STICK_STEP, [-turn, turn], now, every)
        {
            out.push(StickSetpoint::Turn(v));
        }
        out
    }
}
