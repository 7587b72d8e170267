//! `[control.attitude]`: the IMU attitude feedback on the foot filter's Δ
//! (docs/control-law.md, section Attitude feedback).

use super::ConfigError;
use serde::{Deserialize, Serialize};

/// Gains and bound of the attitude feedback. Each term is a leg-length correction (m, the leg
/// extends) per how far its hip sits below the trunk's centre because of roll or pitch.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AttitudeConfig {
    /// Off: Δ stays zero and the gait runs open loop, exactly as without this section.
    pub enabled: bool,
    /// k_p for roll: correction per metre of hip drop from the roll (dimensionless). It acts in
    /// one tick, so it must stay below 1 (the loop through the trunk oscillates above).
    pub roll_gain: f64,
    /// k_p for pitch (dimensionless).
    pub pitch_gain: f64,
    /// k_d for roll: correction per m/s of the hip's drop rate from the roll rate (gyro x), s.
    pub roll_rate_gain_s: f64,
    /// k_d for pitch (gyro y), s.
    pub pitch_rate_gain_s: f64,
    /// Time constant of the first-order low-pass on the rates before k_d, s (0: none). The
    /// correction acts within one tick and the trunk answers it within that tick, so an
    /// unfiltered rate term is a loop at the tick rate: above a k_d of about one tick it
    /// oscillates every other tick (SIMULATION.md, section Attitude feedback).
    pub rate_filter_s: f64,
    /// The correction grows from nothing to its full size over this long after each walk
    /// starts, s (0: at once). A walk starts from four planted feet with the stride ramping in,
    /// the stiffest the loop through the trunk ever is.
    pub ramp_s: f64,
    /// k_i for roll: correction per metre-second of integrated hip drop, 1/s. It takes the
    /// slope's steady tilt out; the time constant of that is about 1/k_i.
    pub roll_integral_gain_per_s: f64,
    /// k_i for pitch, 1/s.
    pub pitch_integral_gain_per_s: f64,
    /// The pitch integral only levels a nose-down trunk (walking downhill): it never grows
    /// below zero, so on a climb the trunk keeps the slope's pitch and the stride stays parallel
    /// to the rising ground (SIMULATION.md, section Attitude feedback).
    pub pitch_integral_nose_down_only: bool,
    /// The largest leg-length change the feedback may ask for, m.
    pub max_correction_m: f64,
    /// A leg in swing is asked for this many times the correction (all three terms, before the
    /// clamp to c_max; 1: the same law on every leg). A swing leg lands with its correction, so
    /// this is the part of the law that reaches the trunk at touchdown, without the servos' lag
    /// behind it (SIMULATION.md, section Attitude feedback).
    pub swing_scale: f64,
}

impl Default for AttitudeConfig {
    fn default() -> Self {
        AttitudeConfig {
            enabled: false,
            roll_gain: 0.5,
            pitch_gain: 0.5,
            roll_rate_gain_s: 0.06,
            pitch_rate_gain_s: 0.06,
            rate_filter_s: 0.0,
            ramp_s: 1.0,
            roll_integral_gain_per_s: 1.5,
            pitch_integral_gain_per_s: 0.5,
            pitch_integral_nose_down_only: true,
            max_correction_m: 0.03,
            swing_scale: 2.0,
        }
    }
}

/// Upper bounds: a one-tick proportional gain of 1 oscillates on a trunk that follows the legs;
/// a rate gain of 0.1 s asks for 1.2 mm per °/s of roll; an integral gain of 50/s settles in
/// one stride's fraction, faster than the trunk can follow.
const MAX_DROP_GAIN: f64 = 1.0;
const MAX_RATE_GAIN_S: f64 = 0.1;
const MAX_INTEGRAL_GAIN_PER_S: f64 = 50.0;
/// A rate filter slower than this lags the trot's 4 Hz pitching by more than 80°: the rate
/// term would no longer damp it.
const MAX_RATE_FILTER_S: f64 = 0.25;
/// A ramp longer than this would leave a short walk without the feedback at all.
const MAX_RAMP_S: f64 = 10.0;
/// Past this a swing leg reaches c_max at 7° of roll with the default gains (3.6° at the largest
/// k_p): on any slope the landing legs would be all clamp.
const MAX_SWING_SCALE: f64 = 4.0;

impl AttitudeConfig {
    /// Checks every value; `prefix` is the table this section sits in (e.g. `control.attitude.`).
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        let key = |name: &str| format!("{prefix}{name}");
        for (name, value, hi, unit) in [
            (
                "roll_gain",
                self.roll_gain,
                MAX_DROP_GAIN,
                "(dimensionless)",
            ),
            (
                "pitch_gain",
                self.pitch_gain,
                MAX_DROP_GAIN,
                "(dimensionless)",
            ),
            (
                "roll_rate_gain_s",
                self.roll_rate_gain_s,
                MAX_RATE_GAIN_S,
                "s",
            ),
            (
                "pitch_rate_gain_s",
                self.pitch_rate_gain_s,
                MAX_RATE_GAIN_S,
                "s",
            ),
            (
                "roll_integral_gain_per_s",
                self.roll_integral_gain_per_s,
                MAX_INTEGRAL_GAIN_PER_S,
                "1/s",
            ),
            (
                "pitch_integral_gain_per_s",
                self.pitch_integral_gain_per_s,
                MAX_INTEGRAL_GAIN_PER_S,
                "1/s",
            ),
        ] {
            range(&key(name), value, hi, unit)?;
        }
        range(
            &key("rate_filter_s"),
            self.rate_filter_s,
            MAX_RATE_FILTER_S,
            "s",
        )?;
        range(&key("ramp_s"), self.ramp_s, MAX_RAMP_S, "s")?;
        range(
            &key("swing_scale"),
            self.swing_scale,
            MAX_SWING_SCALE,
            "(dimensionless)",
        )?;
        range(&key("max_correction_m"), self.max_correction_m, 0.06, "m")
    }
}

/// `[0, hi]`, in the same words as every other range check.
fn range(key: &str, value: f64, hi: f64, unit: &str) -> Result<(), ConfigError> {
    super::validate::in_range(key, value, 0.0, hi, unit)
}
