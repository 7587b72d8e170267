//! Attitude feedback (docs/control-law.md, section Attitude feedback): the trunk's roll and
//! pitch from the IMU drive the foot filter's sensory input Δ, lengthening the legs on the low
//! side and shortening those on the high side so the trunk stays level.
//!
//! Per leg, with `s` = +1 for a left leg and −1 for a right one, `f` = +1 for a front leg and −1
//! for a hind one, `W` and `L` the lateral and longitudinal hip spacing, roll positive left side
//! up and pitch positive nose down (`stoch_hardware::ImuReading`):
//!
//! ```text
//! drop_roll  = −s (W/2) sin(roll),   rate_roll  = −s (W/2) roll_rate     m and m/s
//! drop_pitch = +f (L/2) sin(pitch),  rate_pitch = +f (L/2) pitch_rate
//! Δy = −(k_p,roll drop_roll + k_r,roll rate_roll + k_p,pitch drop_pitch + k_r,pitch rate_pitch),
//!      clamped to ±a_X c_max
//! ```
//!
//! `drop` is how far this hip sits below the trunk's centre, so the low side's legs extend (Δy
//! negative moves the foot down). Roll and pitch have their own gains: the trot's pitching at
//! twice the stride frequency is made worse by pitch-rate damping that steadies the roll.
//!
//! Δ is a velocity: the foot filter integrates it with its leak a_X, so a steady Δy moves the
//! foot by Δy/a_X (foot_filter.rs: the Δ term's weight per tick is (1 − e^(−a_X dt))/a_X, and
//! summed over the ticks that is 1/a_X). The steady correction is therefore −(k_p/a_X)·drop, and
//! the clamp on Δy bounds it by c_max; the foot filter's response to a bounded input is a
//! weighted average of it, so the correction never exceeds c_max on the way either. On a slope
//! the residual tilt is the open-loop tilt divided by 1 + k_p/a_X.
//!
//! The law is stateless: the foot filter, whose state the flight recorder keeps, is its only
//! memory, so a replay from any keyframe reproduces it. An invalid or non-finite IMU reading
//! gives Δ = 0 and the correction decays with the filter's time constant 1/a_X. Reach, joint
//! box and servo speed are applied after the filter, so they keep the last word.

use super::config::AttitudeConfig;
use super::geometry::{FootPosition, LEG_COUNT};
use super::odometry::{END, SIDE};
use super::params::ControlParams;

/// The law's parameters, resolved from `[control.attitude]` and the hip spacing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeGains {
    pub enabled: bool,
    /// k_p: Δ per metre of hip drop, roll and pitch, 1/s.
    pub drop_gain_per_s: [f64; 2],
    /// k_r: Δ per m/s of hip drop rate, roll and pitch (dimensionless).
    pub rate_gain: [f64; 2],
    /// c_max: the largest leg-length change the law may ask for, m.
    pub max_correction_m: f64,
    /// a_X of the foot filter, 1/s: Δy is bounded by a_X c_max.
    pub foot_filter_gain_per_s: f64,
    /// Hip spacing front to hind and left to right, m.
    pub hip_spacing_m: [f64; 2],
}

/// The attitude the law reads: one IMU sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AttitudeSample {
    /// Positive: left side up, rad.
    pub roll_rad: f64,
    /// Positive: nose down, rad.
    pub pitch_rad: f64,
    /// Body rates about x (roll) and y (pitch), rad/s.
    pub roll_rate_rad_s: f64,
    pub pitch_rate_rad_s: f64,
    /// False when the IMU did not give a fresh reading this tick.
    pub valid: bool,
}

impl AttitudeGains {
    /// The law of `params` (its `[control.attitude]` and a_X) on a trunk with this hip spacing.
    pub fn new(params: &ControlParams, hip_spacing_m: [f64; 2]) -> Self {
        let c: AttitudeConfig = params.attitude;
        AttitudeGains {
            enabled: c.enabled,
            drop_gain_per_s: [c.roll_gain_per_s, c.pitch_gain_per_s],
            rate_gain: [c.roll_rate_gain, c.pitch_rate_gain],
            max_correction_m: c.max_correction_m,
            foot_filter_gain_per_s: params.foot_filter_gain_per_s,
            hip_spacing_m,
        }
    }

    /// How far each hip sits below the trunk's centre because of the roll and of the pitch
    /// (m), and the rates of those (m/s): `[drop_roll, drop_pitch, rate_roll, rate_pitch]`.
    pub fn hip_drop(&self, s: &AttitudeSample) -> [[f64; 4]; LEG_COUNT] {
        let half_w = 0.5 * self.hip_spacing_m[1];
        let half_l = 0.5 * self.hip_spacing_m[0];
        let (sin_roll, sin_pitch) = (libm::sin(s.roll_rad), libm::sin(s.pitch_rad));
        std::array::from_fn(|leg| {
            let lateral = -SIDE[leg] * half_w;
            let longitudinal = END[leg] * half_l;
            [
                lateral * sin_roll,
                longitudinal * sin_pitch,
                lateral * s.roll_rate_rad_s,
                longitudinal * s.pitch_rate_rad_s,
            ]
        })
    }

    /// Δ per leg, m/s: zero when disabled or the sample is invalid or not finite.
    pub fn feedback(&self, s: &AttitudeSample) -> [FootPosition; LEG_COUNT] {
        let finite = [
            s.roll_rad,
            s.pitch_rad,
            s.roll_rate_rad_s,
            s.pitch_rate_rad_s,
        ]
        .iter()
        .all(|v| v.is_finite());
        if !(self.enabled && s.valid && finite) {
            return [FootPosition::default(); LEG_COUNT];
        }
        let bound = self.foot_filter_gain_per_s * self.max_correction_m;
        let [kp_roll, kp_pitch] = self.drop_gain_per_s;
        let [kr_roll, kr_pitch] = self.rate_gain;
        self.hip_drop(s)
            .map(|[roll, pitch, roll_rate, pitch_rate]| {
                let dy = -(kp_roll * roll
                    + kp_pitch * pitch
                    + kr_roll * roll_rate
                    + kr_pitch * pitch_rate);
                FootPosition::new(0.0, dy.clamp(-bound, bound))
            })
    }

    /// The steady leg-length change Δ asks for, m per leg (positive: the leg extends).
    pub fn steady_extension_m(&self, delta: &[FootPosition; LEG_COUNT]) -> [f64; LEG_COUNT] {
        delta.map(|d| -d.y_m / self.foot_filter_gain_per_s)
    }
}
