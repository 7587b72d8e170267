//! The loop's velocity-drive tap: with a `cmd/velocity` in force, the pure controller in
//! `core::velocity` turns it and this tick's odometry into frequency, amplitude and turn, which
//! replace the mailbox's before the mode machine sees them, so every limit, filter, watchdog
//! and e-stop rule applies to them as to an operator's. A child module of `control_loop`, so
//! it reads the loop's private state without widening its interface. No allocation.

use super::ControlLoop;
use crate::core::velocity::{VelocityMeasurement, VelocityTarget};
use crate::core::velocity_map::GaitCommand;
use crate::runtime::mailbox::DesiredState;
use stoch_protocol::status::RobotMode;
use stoch_protocol::Setpoints;

impl ControlLoop {
    /// The setpoints this tick drives, and the velocity command behind them (`None`:
    /// setpoints drive, or the bound gait has no map and the mailbox's setpoints stand). Sets
    /// the controller's turn law to match: the map's while velocity drive drives.
    pub(super) fn drive_setpoints(
        &mut self,
        desired: &DesiredState,
        dt_s: f64,
    ) -> (Setpoints, Option<VelocityTarget>) {
        let (setpoints, velocity) = self.velocity_setpoints(desired, dt_s);
        // `velocity` is only `Some` when the gait has a map.
        let law = match velocity.and(self.velocity.map(setpoints.gait)) {
            Some(map) => map.inner_side_backward(),
            None => self.controller.params().inner_side_backward,
        };
        self.controller.set_inner_side_backward(law);
        (setpoints, velocity)
    }

    /// The setpoints with velocity drive's frequency, amplitude and turn when it drives.
    fn velocity_setpoints(
        &mut self,
        desired: &DesiredState,
        dt_s: f64,
    ) -> (Setpoints, Option<VelocityTarget>) {
        let mut setpoints = desired.setpoints;
        let Some(target) = desired.velocity else {
            self.velocity_active = false;
            return (setpoints, None);
        };
        let estimate = self.odometry.estimate();
        let measured = VelocityMeasurement {
            forward_m_s: estimate.velocity_m_s[0],
            yaw_rate_rad_s: estimate.yaw_rate_rad_s,
        };
        if !self.velocity_active {
            // Enter from what the last tick applied, so the rate limits start from the gait
            // the robot is walking.
            let applied = self.modes.applied();
            let from = GaitCommand {
                frequency_hz: applied.frequency_hz,
                amplitude: applied.amplitude,
                turn: applied.turn,
            };
            self.velocity.reset(from, measured);
        }
        let walking = self.modes.mode() == RobotMode::Walk;
        match self
            .velocity
            .step(setpoints.gait, target, measured, walking, dt_s)
        {
            Some(step) => {
                self.velocity_active = true;
                setpoints.frequency_hz = step.command.frequency_hz;
                setpoints.amplitude = step.command.amplitude;
                setpoints.turn = step.command.turn;
                (setpoints, Some(target))
            }
            None => {
                self.velocity_active = false;
                (setpoints, None)
            }
        }
    }
}
