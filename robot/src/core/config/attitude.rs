//! `[control.attitude]`: the IMU attitude feedback on the foot filter's Δ
//! (docs/control-law.md, section Attitude feedback).

use super::ConfigError;
use serde::{Deserialize, Serialize};

/// Gains and bound of the attitude feedback.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AttitudeConfig {
    /// Off: Δ stays zero and the gait runs open loop, exactly as without this section.
    pub enabled: bool,
    /// k_p for roll: Δy per metre a hip sits below the trunk's centre because of the roll,
    /// 1/s. The steady leg-length correction is k_p/a_X times the drop.
    pub roll_gain_per_s: f64,
    /// k_p for pitch, 1/s.
    pub pitch_gain_per_s: f64,
    /// k_r for roll: Δy per m/s of the hip's drop rate from the roll rate (gyro x),
    /// dimensionless: damping.
    pub roll_rate_gain: f64,
    /// k_r for pitch (gyro y), dimensionless.
    pub pitch_rate_gain: f64,
    /// The largest leg-length change the feedback may ask for, m (Δy is bounded by a_X times it).
    pub max_correction_m: f64,
}

impl Default for AttitudeConfig {
    fn default() -> Self {
        AttitudeConfig {
            enabled: false,
            roll_gain_per_s: 20.0,
            pitch_gain_per_s: 0.0,
            roll_rate_gain: 2.0,
            pitch_rate_gain: 0.0,
            max_correction_m: 0.03,
        }
    }
}

/// The gain's upper bound: at 50 Hz with a_X = 10/s the discrete loop through the filter alone
/// turns unstable above k_p ≈ 100/s, and the trunk's own lag lowers that.
const MAX_DROP_GAIN_PER_S: f64 = 100.0;

impl AttitudeConfig {
    /// Checks every value; `prefix` is the table this section sits in (e.g. `control.attitude.`).
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        let key = |name: &str| format!("{prefix}{name}");
        for (name, value) in [
            ("roll_gain_per_s", self.roll_gain_per_s),
            ("pitch_gain_per_s", self.pitch_gain_per_s),
        ] {
            range(&key(name), value, MAX_DROP_GAIN_PER_S, "1/s")?;
        }
        for (name, value) in [
            ("roll_rate_gain", self.roll_rate_gain),
            ("pitch_rate_gain", self.pitch_rate_gain),
        ] {
            range(&key(name), value, 10.0, "(dimensionless)")?;
        }
        range(&key("max_correction_m"), self.max_correction_m, 0.06, "m")
    }
}

/// `[0, hi]`, in the same words as every other range check.
fn range(key: &str, value: f64, hi: f64, unit: &str) -> Result<(), ConfigError> {
    super::validate::in_range(key, value, 0.0, hi, unit)
}
