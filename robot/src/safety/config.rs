//! Safety times and thresholds, in the robot's configuration file under `[safety]`.

use crate::core::config::ConfigError;
use serde::{Deserialize, Serialize};
use stoch_protocol::status::RobotMode;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SafetyConfig {
    /// The mode at start-up: `relax` (default) or `stand`.
    pub start_mode: RobotMode,
    /// No operator heartbeat for this long (or the operator's token gone): stop stepping and stand.
    pub stand_after_s: f64,
    /// No operator heartbeat for this long: sit, then relax.
    pub sit_after_s: f64,
    /// Joint speed of the stand and sit ramps, degrees per second (at most the servo limit).
    pub ramp_speed_deg_s: f64,
    /// Longest time spent bringing the stride and frequency to zero before standing, s.
    pub stop_timeout_s: f64,
    /// Hip height of the rest pose that `sit` lowers to, m.
    pub sit_height_m: f64,
    /// Consecutive failed servo-board writes (each retried once) that trigger an e-stop.
    pub servo_failures_to_estop: u32,
    /// Commanded minus measured beyond this, for `stuck_joint_time_s`, is a stuck joint, degrees.
    pub stuck_joint_error_deg: f64,
    pub stuck_joint_time_s: f64,
    /// Consecutive bad reads before a sensor fault is raised (and good reads before it clears).
    pub sensor_fault_ticks: u32,
}

impl Default for SafetyConfig {
    fn default() -> Self {
        SafetyConfig {
            start_mode: RobotMode::Relax,
            stand_after_s: 0.5,
            sit_after_s: 10.0,
            ramp_speed_deg_s: 120.0,
            stop_timeout_s: 3.0,
            sit_height_m: 0.13,
            servo_failures_to_estop: 5,
            stuck_joint_error_deg: 25.0,
            stuck_joint_time_s: 0.5,
            sensor_fault_ticks: 3,
        }
    }
}

fn check(key: &str, value: f64, lo: f64, hi: f64, unit: &str) -> Result<(), ConfigError> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(ConfigError::invalid(
            format!("safety.{key}"),
            value,
            &format!("a number from {lo} to {hi} {unit}"),
        ))
    }
}

impl SafetyConfig {
    /// Checks every value; `servo_max_speed_deg_s` bounds the ramp speed.
    pub fn validate(&self, servo_max_speed_deg_s: f64) -> Result<(), ConfigError> {
        if !matches!(self.start_mode, RobotMode::Relax | RobotMode::Stand) {
            return Err(ConfigError::invalid(
                "safety.start_mode",
                self.start_mode,
                "\"relax\" or \"stand\"",
            ));
        }
        check("stand_after_s", self.stand_after_s, 0.05, 60.0, "s")?;
        check(
            "sit_after_s",
            self.sit_after_s,
            self.stand_after_s,
            3600.0,
            "s (at least stand_after_s)",
        )?;
        check(
            "ramp_speed_deg_s",
            self.ramp_speed_deg_s,
            1.0,
            servo_max_speed_deg_s,
            "degrees per second (at most the servo limit)",
        )?;
        check("stop_timeout_s", self.stop_timeout_s, 0.0, 30.0, "s")?;
        check("sit_height_m", self.sit_height_m, 0.06, 0.22, "m")?;
        check(
            "servo_failures_to_estop",
            f64::from(self.servo_failures_to_estop),
            1.0,
            1000.0,
            "failures",
        )?;
        check(
            "stuck_joint_error_deg",
            self.stuck_joint_error_deg,
            1.0,
            180.0,
            "degrees",
        )?;
        check(
            "stuck_joint_time_s",
            self.stuck_joint_time_s,
            0.01,
            60.0,
            "s",
        )?;
        check(
            "sensor_fault_ticks",
            f64::from(self.sensor_fault_ticks),
            1.0,
            10_000.0,
            "ticks",
        )
    }
}
