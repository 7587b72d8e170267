//! The dashboard's velocity drive mode (key `v`): Up/Down set the forward speed and Left/Right
//! the yaw rate, each change one `cmd/velocity`; the robot then picks frequency, amplitude and
//! turn itself to track it (protocol/PROTOCOL.md, "Velocity drive mode").
//!
//! Entering sends a velocity at once, so the robot's drive mode follows the dashboard's: the one
//! the robot already tracks if it is in velocity mode, else, while it walks, its odometry's
//! estimate on the key grid (the robot carries on at about the speed it had instead of
//! stopping), else zero. Leaving sends the explicit frequency and turn asked for, which puts the
//! robot back in setpoints mode. An explicit frequency, amplitude or turn (the `+`/`-` keys)
//! also leaves, as it does on the robot, and so does a `cmd/velocity` the robot refuses.

use stoch_protocol::{range, Command, DriveMode, OdometryFrame, RobotMode, VelocityCommand};

use super::app::{App, Effect};
use super::keys;

/// Forward speed step per Up/Down, m/s.
pub const FORWARD_STEP_M_S: f64 = 0.05;
/// Yaw rate step per Left/Right, rad/s (Left is positive: turning left).
pub const YAW_RATE_STEP_RAD_S: f64 = 0.1;

/// What the dashboard keeps of velocity mode.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VelocityDrive {
    /// Arrows (and the gamepad's sticks) set the velocity instead of frequency and turn.
    pub active: bool,
    /// The velocity asked for: the last one sent in this mode.
    pub asked: VelocityCommand,
}

/// `v` clamped to the wire's ranges and put on the key grid.
pub fn on_key_grid(v: VelocityCommand) -> VelocityCommand {
    let f = range::VELOCITY_FORWARD_M_S;
    let y = range::VELOCITY_YAW_RATE_RAD_S;
    let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
    VelocityCommand {
        forward_m_s: keys::step(
            finite(v.forward_m_s),
            0,
            FORWARD_STEP_M_S,
            *f.start(),
            *f.end(),
        ),
        yaw_rate_rad_s: keys::step(
            finite(v.yaw_rate_rad_s),
            0,
            YAW_RATE_STEP_RAD_S,
            *y.start(),
            *y.end(),
        ),
    }
    .without_negative_zero()
}

/// The odometry's velocity as a command (forward and yaw rate; the sideways part has no command).
pub fn estimate(o: &OdometryFrame) -> VelocityCommand {
    VelocityCommand {
        forward_m_s: o.velocity_m_s[0],
        yaw_rate_rad_s: o.yaw_rate_rad_s,
    }
}

impl App {
    /// `v`: enter or leave velocity mode.
    pub(super) fn toggle_velocity(&mut self) -> Vec<Effect> {
        if self.robot.is_none() {
            // No robot to follow the mode: it would only look engaged.
            self.log_local(self.no_robot_yet());
            return Vec::new();
        }
        if self.velocity.active {
            self.velocity.active = false;
            self.log_local(
                "setpoints mode: Up/Down frequency, Left/Right turn (sending them puts the robot \
                 back in setpoints drive)"
                    .to_string(),
            );
            let sp = self.base();
            let mut effects = self.send_command(Command::Frequency(sp.frequency_hz));
            effects.extend(self.send_command(Command::Turn(sp.turn)));
            return effects;
        }
        self.velocity = VelocityDrive {
            active: true,
            asked: self.velocity_to_start_from(),
        };
        self.log_local(
            "velocity mode: Up/Down forward speed, Left/Right yaw rate (v: back to setpoints)"
                .to_string(),
        );
        self.send_command(Command::Velocity(self.velocity.asked))
    }

    /// What entering velocity mode asks for first (see the module's documentation).
    fn velocity_to_start_from(&self) -> VelocityCommand {
        let status = self.status.as_ref();
        if let Some(v) = status
            .filter(|s| s.drive_mode == DriveMode::Velocity)
            .and_then(|s| s.velocity)
        {
            return on_key_grid(v);
        }
        let walking = status.is_some_and(|s| s.mode == RobotMode::Walk);
        match (&self.odometry, walking) {
            (Some(o), true) => on_key_grid(estimate(o)),
            _ => VelocityCommand::ZERO,
        }
    }

    /// Up/Down (`forward` steps) and Left/Right (`yaw` steps) in velocity mode.
    pub(super) fn velocity_step(&mut self, forward: i8, yaw: i8) -> Vec<Effect> {
        let f = range::VELOCITY_FORWARD_M_S;
        let y = range::VELOCITY_YAW_RATE_RAD_S;
        let v = self.velocity.asked;
        self.velocity.asked = VelocityCommand {
            forward_m_s: keys::step(
                v.forward_m_s,
                forward,
                FORWARD_STEP_M_S,
                *f.start(),
                *f.end(),
            ),
            yaw_rate_rad_s: keys::step(
                v.yaw_rate_rad_s,
                yaw,
                YAW_RATE_STEP_RAD_S,
                *y.start(),
                *y.end(),
            ),
        }
        .without_negative_zero();
        self.send_command(Command::Velocity(self.velocity.asked))
    }

    /// An absolute velocity (the gamepad's sticks), clamped to the wire's ranges; only in
    /// velocity mode.
    pub(super) fn set_velocity(&mut self, v: VelocityCommand) -> Vec<Effect> {
        if !self.velocity.active {
            return Vec::new();
        }
        let f = range::VELOCITY_FORWARD_M_S;
        let y = range::VELOCITY_YAW_RATE_RAD_S;
        let keep = self.velocity.asked;
        let clamp = |x: f64, r: &std::ops::RangeInclusive<f64>, current: f64| {
            if x.is_finite() {
                x.clamp(*r.start(), *r.end())
            } else {
                current
            }
        };
        self.velocity.asked = VelocityCommand {
            forward_m_s: clamp(v.forward_m_s, &f, keep.forward_m_s),
            yaw_rate_rad_s: clamp(v.yaw_rate_rad_s, &y, keep.yaw_rate_rad_s),
        }
        .without_negative_zero();
        self.send_command(Command::Velocity(self.velocity.asked))
    }

    /// An explicit frequency, amplitude or turn is about to go out: on the robot it ends
    /// velocity drive, so the dashboard's mode follows.
    pub(super) fn leave_velocity_for(&mut self, command: &Command) {
        let explicit = matches!(
            command,
            Command::Frequency(_) | Command::Amplitude(_) | Command::Turn(_)
        );
        if self.velocity.active && explicit {
            self.velocity.active = false;
            self.log_local(format!(
                "{} returns the robot to setpoints drive: velocity mode off",
                command.kind().suffix()
            ));
        }
    }

    /// The robot refused our `cmd/velocity` (e.g. its gait has no velocity map): the dashboard
    /// leaves velocity mode, so the arrows drive frequency and turn again.
    pub(super) fn velocity_refused(&mut self) {
        if self.velocity.active {
            self.velocity.active = false;
            self.log_local(
                "the robot refused cmd/velocity: velocity mode off (the arrows set frequency and \
                 turn again)"
                    .to_string(),
            );
        }
    }

    /// Whether the setpoints panel shows the velocity rows: the dashboard or the robot is in
    /// velocity drive.
    pub fn shows_velocity(&self) -> bool {
        self.velocity.active
            || self
                .status
                .as_ref()
                .is_some_and(|s| s.drive_mode == DriveMode::Velocity)
    }
}
