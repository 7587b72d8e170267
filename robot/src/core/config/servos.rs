//! Per-servo calibration: the linear map from joint angle to pulse width.

use serde::{Deserialize, Serialize};

/// One servo's map and range.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServoConfig {
    /// Pulse at which the joint sits at `joint_at_neutral_deg`, µs.
    pub neutral_us: f64,
    /// Pulse change per degree of joint rotation, µs.
    pub us_per_deg: f64,
    /// 1 if a longer pulse turns the joint positively (counter-clockwise seen from the left), else −1.
    pub direction: i8,
    /// Accepted pulse range of the servo, µs.
    pub min_us: f64,
    pub max_us: f64,
    /// Joint angle at the neutral pulse, degrees; absent means the calibrated standing pose.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_at_neutral_deg: Option<f64>,
}

impl ServoConfig {
    /// Kondo KRS-2350HV: 0.7 to 2.3 ms over 270°.
    pub fn kondo_hip(direction: i8) -> Self {
        ServoConfig {
            neutral_us: 1500.0,
            us_per_deg: 1600.0 / 270.0,
            direction,
            min_us: 700.0,
            max_us: 2300.0,
            joint_at_neutral_deg: None,
        }
    }

    /// Robokits RKI-1203, treated as a generic 1.0 to 2.0 ms servo over 180°.
    pub fn generic_knee(direction: i8) -> Self {
        ServoConfig {
            neutral_us: 1500.0,
            us_per_deg: 1000.0 / 180.0,
            direction,
            min_us: 1000.0,
            max_us: 2000.0,
            joint_at_neutral_deg: None,
        }
    }
}

/// One servo's table as written in a configuration file: every key is optional, and a missing
/// one keeps that channel's default (a hip and a knee, a left and a right servo differ).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServoPatch {
    neutral_us: Option<f64>,
    us_per_deg: Option<f64>,
    direction: Option<i8>,
    min_us: Option<f64>,
    max_us: Option<f64>,
    joint_at_neutral_deg: Option<f64>,
}

impl ServoPatch {
    fn over(self, default: ServoConfig) -> ServoConfig {
        ServoConfig {
            neutral_us: self.neutral_us.unwrap_or(default.neutral_us),
            us_per_deg: self.us_per_deg.unwrap_or(default.us_per_deg),
            direction: self.direction.unwrap_or(default.direction),
            min_us: self.min_us.unwrap_or(default.min_us),
            max_us: self.max_us.unwrap_or(default.max_us),
            joint_at_neutral_deg: self.joint_at_neutral_deg.or(default.joint_at_neutral_deg),
        }
    }
}

/// The `[control.servos]` table as written: any channel may be absent or partial.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ServosPatch {
    fl_hip: ServoPatch,
    fl_knee: ServoPatch,
    fr_hip: ServoPatch,
    fr_knee: ServoPatch,
    hl_hip: ServoPatch,
    hl_knee: ServoPatch,
    hr_hip: ServoPatch,
    hr_knee: ServoPatch,
}

impl From<ServosPatch> for ServosConfig {
    fn from(patch: ServosPatch) -> Self {
        let d = ServosConfig::default();
        ServosConfig {
            fl_hip: patch.fl_hip.over(d.fl_hip),
            fl_knee: patch.fl_knee.over(d.fl_knee),
            fr_hip: patch.fr_hip.over(d.fr_hip),
            fr_knee: patch.fr_knee.over(d.fr_knee),
            hl_hip: patch.hl_hip.over(d.hl_hip),
            hl_knee: patch.hl_knee.over(d.hl_knee),
            hr_hip: patch.hr_hip.over(d.hr_hip),
            hr_knee: patch.hr_knee.over(d.hr_knee),
        }
    }
}

/// The eight servos, in PCA9685 channel order 0 to 7.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(from = "ServosPatch")]
pub struct ServosConfig {
    pub fl_hip: ServoConfig,
    pub fl_knee: ServoConfig,
    pub fr_hip: ServoConfig,
    pub fr_knee: ServoConfig,
    pub hl_hip: ServoConfig,
    pub hl_knee: ServoConfig,
    pub hr_hip: ServoConfig,
    pub hr_knee: ServoConfig,
}

impl Default for ServosConfig {
    /// Right-side servos are mounted mirrored, so their direction is reversed.
    fn default() -> Self {
        ServosConfig {
            fl_hip: ServoConfig::kondo_hip(1),
            fl_knee: ServoConfig::generic_knee(1),
            fr_hip: ServoConfig::kondo_hip(-1),
            fr_knee: ServoConfig::generic_knee(-1),
            hl_hip: ServoConfig::kondo_hip(1),
            hl_knee: ServoConfig::generic_knee(1),
            hr_hip: ServoConfig::kondo_hip(-1),
            hr_knee: ServoConfig::generic_knee(-1),
        }
    }
}

impl ServosConfig {
    /// The servos in channel order.
    pub fn in_channel_order(&self) -> [&ServoConfig; 8] {
        [
            &self.fl_hip,
            &self.fl_knee,
            &self.fr_hip,
            &self.fr_knee,
            &self.hl_hip,
            &self.hl_knee,
            &self.hr_hip,
            &self.hr_knee,
        ]
    }

    /// The servos in channel order, to change.
    pub fn in_channel_order_mut(&mut self) -> [&mut ServoConfig; 8] {
        [
            &mut self.fl_hip,
            &mut self.fl_knee,
            &mut self.fr_hip,
            &mut self.fr_knee,
            &mut self.hl_hip,
            &mut self.hl_knee,
            &mut self.hr_hip,
            &mut self.hr_knee,
        ]
    }
}
