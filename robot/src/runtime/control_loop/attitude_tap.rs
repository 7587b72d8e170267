//! The loop's attitude tap: each tick's IMU attitude, through the pure law in `core::attitude`,
//! into the controller's foot-filter feedback Δ. A child module of `control_loop`, so it reads
//! the loop's private state without widening its interface.

use super::ControlLoop;
use crate::core::attitude::AttitudeSample;
use crate::core::LEG_COUNT;
use stoch_protocol::status::RobotMode;

impl ControlLoop {
    /// Sets Δ from this tick's IMU reading, before the controller steps. Disabled, or with an
    /// invalid reading, Δ is zero and the feet return to their path with the filter's lag.
    /// `stance` is the tick's [`Self::stance`], which the odometry reads too.
    pub(super) fn update_attitude(&mut self, dt_s: f64, stance: [bool; LEG_COUNT]) {
        let imu = &self.readings.imu;
        let sample = AttitudeSample {
            roll_rad: imu.roll_rad,
            pitch_rad: imu.pitch_rad,
            roll_rate_rad_s: imu.gyro_rad_s[0],
            pitch_rate_rad_s: imu.gyro_rad_s[1],
            valid: imu.valid,
        };
        let offsets = self.controller.foot_feedback_offsets();
        let memory = self.controller.attitude_memory();
        let stance = self.attitude_stance(stance);
        let step = self
            .attitude
            .step(&sample, &stance, &offsets, &memory, dt_s);
        self.controller.set_foot_feedback(step.delta);
        self.controller.set_attitude_memory(step.memory);
        self.attitude_correction_m = step.correction_m;
    }

    /// The legs the law treats as in stance (the swing scale acts on the others): walking, the
    /// loop's `stance`, the stance windows at the phases the controller last commanded, so the
    /// pair that this tick's step sets down still lands with its swing correction and takes the
    /// stance one a tick later; in every other mode, limp included (where `stance` has none),
    /// all four, so the law is the same on every leg.
    fn attitude_stance(&self, stance: [bool; LEG_COUNT]) -> [bool; LEG_COUNT] {
        if self.modes.mode() == RobotMode::Walk {
            stance
        } else {
            [true; LEG_COUNT]
        }
    }
}
