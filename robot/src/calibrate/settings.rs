//! `[calibration]`: where each joint's limit switch is, and how to approach it.

use crate::core::config::ConfigError;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CalibrationSettings {
    /// Joint angle at which each limit switch closes (from the leg's drawings), degrees, in
    /// channel order. The defaults match the simulated robot: hips 57° behind and knees 82°
    /// ahead of the standing pose.
    pub switch_joint_deg: [f64; 8],
    /// First, fast approach speed, degrees per second.
    pub approach_speed_deg_s: f64,
    /// How far to back off after the first contact, degrees.
    pub back_off_deg: f64,
    /// Second, slow approach speed (sets the accuracy), degrees per second.
    pub final_speed_deg_s: f64,
    /// Give up on a joint whose switch has not closed this far past where it should be, degrees.
    pub overshoot_deg: f64,
}

impl Default for CalibrationSettings {
    fn default() -> Self {
        let (hip, knee) = (-33.557 - 57.0, 33.557 + 82.0);
        CalibrationSettings {
            switch_joint_deg: [hip, knee, hip, knee, hip, knee, hip, knee],
            approach_speed_deg_s: 10.0,
            back_off_deg: 3.0,
            final_speed_deg_s: 1.0,
            overshoot_deg: 15.0,
        }
    }
}

impl CalibrationSettings {
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (j, angle) in self.switch_joint_deg.iter().enumerate() {
            if !(angle.is_finite() && angle.abs() <= 180.0) {
                return Err(ConfigError::invalid(
                    format!("calibration.switch_joint_deg[{j}]"),
                    angle,
                    "an angle from -180 to 180 degrees",
                ));
            }
        }
        let speeds = [
            ("approach_speed_deg_s", self.approach_speed_deg_s, 60.0),
            ("final_speed_deg_s", self.final_speed_deg_s, 10.0),
        ];
        for (key, value, max) in speeds {
            if !(value.is_finite() && value > 0.0 && value <= max) {
                return Err(ConfigError::invalid(
                    format!("calibration.{key}"),
                    value,
                    &format!("a speed above 0 and at most {max} degrees per second"),
                ));
            }
        }
        for (key, value) in [
            ("back_off_deg", self.back_off_deg),
            ("overshoot_deg", self.overshoot_deg),
        ] {
            if !(value.is_finite() && (0.5..=45.0).contains(&value)) {
                return Err(ConfigError::invalid(
                    format!("calibration.{key}"),
                    value,
                    "0.5 to 45 degrees",
                ));
            }
        }
        Ok(())
    }
}
