//! Attitude feedback (docs/control-law.md, section Attitude feedback): the trunk's roll and
//! pitch from the IMU drive the foot filter's sensory input Δ, lengthening the legs on the low
//! side and shortening those on the high side so the trunk stays level.
//!
//! Per leg, with `s` = +1 for a left leg and −1 for a right one, `f` = +1 for a front leg and −1
//! for a hind one, `W` and `L` the lateral and longitudinal hip spacing, roll positive left side
//! up and pitch positive nose down (`stoch_hardware::ImuReading`), the hip's drop below the
//! trunk's centre from each axis and its rate are
//!
//! ```text
//! drop_roll  = −s (W/2) sin(roll),   rate_roll  = −s (W/2) roll_rate     m and m/s
//! drop_pitch = +f (L/2) sin(pitch),  rate_pitch = +f (L/2) pitch_rate
//! ```
//!
//! and the leg-length correction the law asks for (positive: the leg extends) is, per axis,
//! `k_p drop + k_d rate + k_i ∫drop dt`, summed over the two axes and clamped to ±c_max.
//! With `pitch_integral_nose_down_only` (the default) the pitch integral never goes below zero:
//! it levels a nose-down trunk (downhill, or across a slope the trot has turned down) and never
//! a climb, where a level trunk tilts the stride against the rising ground and the trot stalls.
//!
//! Δ reaches the correction in one tick. The foot filter integrates Δ with its leak a_X
//! (foot_filter.rs): the part of the foot's offset from its path that Δ made, o, evolves as
//! o ← o·e^(−a_X dt) + Δ (1 − e^(−a_X dt))/a_X. Driving Δ with the correction directly (the
//! first version of this law) made the correction lag the tilt by about 1/a_X = 0.1 s: at the
//! trot's 4 Hz pitching that is 68° of phase, and rate damping turned into excitation. So the
//! law solves that update for Δ: Δy = (−c − o·e^(−a_X dt)) a_X/(1 − e^(−a_X dt)), with o the
//! filter's own record of its offset (`FootFilter::feedback_offset`), and the filtered foot sits
//! exactly c from its path after the tick. Bounded c gives bounded Δ.
//!
//! A proportional term acting in one tick loops back through the trunk at once: with the trunk
//! following the legs, tilt_{n+1} = slope − k_p tilt_n, which oscillates for k_p ≥ 1. The
//! slope's steady tilt is left to the integral (its state, `AttitudeMemory`, lives in the
//! controller's state so the flight recorder's keyframes carry it and replay stays exact; the
//! integral is held where its term alone asks c_max of a leg in stance, so it cannot wind up
//! past that; a leg in swing, asked for `swing_scale` times as much, can sit at c_max on the
//! integral alone once it is past 1/`swing_scale` of its bound). An invalid or
//! non-finite IMU reading asks for no correction and holds the integral. Reach, joint box and
//! servo speed are applied after the filter, so they keep the last word.
//!
//! The rate term loops back the same way: tilt_{n+1} = −k_p tilt_n − (k_d/dt)(tilt_n − tilt_{n−1})
//! on a trunk that follows the legs, stable only for k_p + 2 k_d/dt < 1. A trotting trunk
//! follows its two stance legs only in part, and k_d = 3 ticks damps it; but a walk starts from
//! four planted feet, where that k_d oscillated and spun the robot in place. So the correction
//! ramps in over `ramp_s` after each start (the time is in the memory), and the rates can be
//! low-passed (`rate_filter_s`, a first-order filter whose state is in the memory too).
//!
//! A leg in swing is asked for `swing_scale` times the correction (2 by default), clamped to
//! c_max like every other. In a trot the trunk stands on one diagonal pair, and the levers above
//! make that pair's corrections equal and opposite: they tilt the trunk about the axis across
//! their diagonal and cannot touch the tilt about the diagonal itself, the hinge the trunk
//! rocks on. Only the other pair, landing, can take that out, and it does so at touchdown, the
//! moment it takes the load, without waiting a tick and the servos' lag for the trunk to answer.
//! So its correction is worth more than the stance pair's. Which legs are in stance comes from
//! the caller (the loop's attitude tap: the gait's stance windows at the phases last commanded
//! while walking, so a landing leg keeps its swing correction through the tick that sets it
//! down; every leg in every other mode).

use super::config::AttitudeConfig;
use super::geometry::{FootPosition, LEG_COUNT};
use super::odometry::{END, SIDE};
use super::params::ControlParams;

/// The law's parameters, resolved from `[control.attitude]` and the hip spacing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeGains {
    pub enabled: bool,
    /// k_p: correction per metre of hip drop, roll and pitch (dimensionless).
    pub drop_gain: [f64; 2],
    /// k_d: correction per m/s of hip drop rate, roll and pitch, s.
    pub rate_gain_s: [f64; 2],
    /// τ of the first-order low-pass the rates pass through before k_d acts on them, s
    /// (0: the raw rates).
    pub rate_filter_s: f64,
    /// How long the correction takes to ramp from nothing to its full size after a walk
    /// starts, s (0: at once).
    pub ramp_s: f64,
    /// k_i: correction per metre-second of integrated hip drop, roll and pitch, 1/s.
    pub integral_gain_per_s: [f64; 2],
    /// The pitch integral is held at or above zero (it only levels a nose-down trunk).
    pub pitch_integral_nose_down_only: bool,
    /// c_max: the largest leg-length change the law may ask for, m.
    pub max_correction_m: f64,
    /// A leg in swing is asked for this many times the correction of a leg in stance (before
    /// the clamp to c_max).
    pub swing_scale: f64,
    /// a_X of the foot filter, 1/s.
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

/// The law's memory, kept in the controller's state: ∫ sin(roll) dt and ∫ sin(pitch) dt (s),
/// the low-passed roll and pitch rates the rate term acts on (rad/s), and how long the law has
/// run since the walk started (s, for the ramp).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AttitudeMemory {
    pub tilt_integral_s: [f64; 2],
    pub filtered_rate_rad_s: [f64; 2],
    pub engaged_s: f64,
}

/// One tick of the law.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AttitudeStep {
    /// Δ per leg for the foot filter, m/s.
    pub delta: [FootPosition; LEG_COUNT],
    /// The leg-length correction asked for per leg, m (positive: the leg extends).
    pub correction_m: [f64; LEG_COUNT],
    /// The memory after this tick.
    pub memory: AttitudeMemory,
}

impl AttitudeGains {
    /// The law of `params` (its `[control.attitude]` and a_X) on a trunk with this hip spacing.
    pub fn new(params: &ControlParams, hip_spacing_m: [f64; 2]) -> Self {
        let c: AttitudeConfig = params.attitude;
        AttitudeGains {
            enabled: c.enabled,
            drop_gain: [c.roll_gain, c.pitch_gain],
            rate_gain_s: [c.roll_rate_gain_s, c.pitch_rate_gain_s],
            rate_filter_s: c.rate_filter_s,
            ramp_s: c.ramp_s,
            integral_gain_per_s: [c.roll_integral_gain_per_s, c.pitch_integral_gain_per_s],
            pitch_integral_nose_down_only: c.pitch_integral_nose_down_only,
            max_correction_m: c.max_correction_m,
            swing_scale: c.swing_scale,
            foot_filter_gain_per_s: params.foot_filter_gain_per_s,
            hip_spacing_m,
        }
    }

    /// Each leg's lever arms, m: how far its hip drops per unit sin(roll) and sin(pitch).
    fn levers_m(&self) -> [[f64; 2]; LEG_COUNT] {
        let (half_l, half_w) = (0.5 * self.hip_spacing_m[0], 0.5 * self.hip_spacing_m[1]);
        std::array::from_fn(|leg| [-SIDE[leg] * half_w, END[leg] * half_l])
    }

    /// How far each hip sits below the trunk's centre because of the roll and of the pitch
    /// (m), and the rates of those (m/s): `[drop_roll, drop_pitch, rate_roll, rate_pitch]`.
    pub fn hip_drop(&self, s: &AttitudeSample) -> [[f64; 4]; LEG_COUNT] {
        let (sin_roll, sin_pitch) = (libm::sin(s.roll_rad), libm::sin(s.pitch_rad));
        self.levers_m().map(|[lateral, longitudinal]| {
            [
                lateral * sin_roll,
                longitudinal * sin_pitch,
                lateral * s.roll_rate_rad_s,
                longitudinal * s.pitch_rate_rad_s,
            ]
        })
    }

    /// The correction per leg (m, positive extends) for this sample's attitude and the memory's
    /// integral and filtered rates, `swing_scale` times that for a leg not in `stance`, clamped.
    pub fn correction_m(
        &self,
        s: &AttitudeSample,
        stance: &[bool; LEG_COUNT],
        memory: &AttitudeMemory,
    ) -> [f64; LEG_COUNT] {
        let [kp_roll, kp_pitch] = self.drop_gain;
        let [kd_roll, kd_pitch] = self.rate_gain_s;
        let [ki_roll, ki_pitch] = self.integral_gain_per_s;
        let [int_roll, int_pitch] = memory.tilt_integral_s;
        let c_max = self.max_correction_m;
        let ramp = if self.ramp_s > 0.0 {
            (memory.engaged_s / self.ramp_s).min(1.0)
        } else {
            1.0
        };
        let levers = self.levers_m();
        let [roll_rate_rad_s, pitch_rate_rad_s] = memory.filtered_rate_rad_s;
        let drops = self.hip_drop(&AttitudeSample {
            roll_rate_rad_s,
            pitch_rate_rad_s,
            ..*s
        });
        std::array::from_fn(|leg| {
            let [roll, pitch, roll_rate, pitch_rate] = drops[leg];
            let [lateral, longitudinal] = levers[leg];
            let c = kp_roll * roll
                + kp_pitch * pitch
                + kd_roll * roll_rate
                + kd_pitch * pitch_rate
                + ki_roll * lateral * int_roll
                + ki_pitch * longitudinal * int_pitch;
            let scale = if stance[leg] { 1.0 } else { self.swing_scale };
            (scale * ramp * c).clamp(-c_max, c_max)
        })
    }

    /// The memory after `dt_s` more of this sample: the rates one filter step on, and the
    /// integral, each axis held where its term alone would ask for more than c_max of a leg in
    /// stance at the farthest hip (no wind-up; a leg in swing asks `swing_scale` times that and
    /// is clamped), and the pitch integral at or above zero when it levels a nose-down trunk
    /// only.
    fn integrate(&self, s: &AttitudeSample, memory: &AttitudeMemory, dt_s: f64) -> AttitudeMemory {
        let sines = [libm::sin(s.roll_rad), libm::sin(s.pitch_rad)];
        let arms = [0.5 * self.hip_spacing_m[1], 0.5 * self.hip_spacing_m[0]];
        let rates = [s.roll_rate_rad_s, s.pitch_rate_rad_s];
        let follow = if self.rate_filter_s > 0.0 {
            1.0 - libm::exp(-dt_s / self.rate_filter_s)
        } else {
            1.0
        };
        AttitudeMemory {
            engaged_s: (memory.engaged_s + dt_s).min(self.ramp_s.max(0.0)),
            filtered_rate_rad_s: std::array::from_fn(|axis| {
                let last = memory.filtered_rate_rad_s[axis];
                last + follow * (rates[axis] - last)
            }),
            tilt_integral_s: std::array::from_fn(|axis| {
                let k = self.integral_gain_per_s[axis] * arms[axis];
                if k <= 0.0 {
                    return 0.0;
                }
                let limit = self.max_correction_m / k;
                let floor = if axis == 1 && self.pitch_integral_nose_down_only {
                    0.0
                } else {
                    -limit
                };
                (memory.tilt_integral_s[axis] + sines[axis] * dt_s).clamp(floor, limit)
            }),
        }
    }

    /// One tick: the correction for this sample, and the Δ that puts each filtered foot exactly
    /// that far from its path after a controller step of `dt_s` (clamped as the controller
    /// clamps it). `stance` says which legs carry the trunk now; `offset` is each foot filter's Δ-made offset now
    /// (`Controller::foot_feedback_offsets`). Disabled, Δ is zero and the memory is reset: the
    /// gait runs open loop exactly. With an invalid or non-finite sample Δ is zero too, so the
    /// correction decays with the filter's time constant 1/a_X, and the integral is held.
    pub fn step(
        &self,
        s: &AttitudeSample,
        stance: &[bool; LEG_COUNT],
        offset: &[FootPosition; LEG_COUNT],
        memory: &AttitudeMemory,
        dt_s: f64,
    ) -> AttitudeStep {
        if !self.enabled {
            return AttitudeStep::default();
        }
        let dt_s = if dt_s.is_finite() {
            dt_s.clamp(0.0, super::controller::MAX_DT_S)
        } else {
            0.0
        };
        let a = self.foot_filter_gain_per_s;
        let decay = libm::exp(-a * dt_s);
        let weight = (1.0 - decay) / a;
        let finite = [
            s.roll_rad,
            s.pitch_rad,
            s.roll_rate_rad_s,
            s.pitch_rate_rad_s,
        ]
        .iter()
        .all(|v| v.is_finite());
        // A zero-length tick cannot move the filter (Δ would be unbounded): Δ = 0 then too.
        if !(s.valid && finite) || weight <= 1e-12 {
            return AttitudeStep {
                delta: [FootPosition::default(); LEG_COUNT],
                correction_m: offset.map(|o| -o.y_m * decay),
                memory: *memory,
            };
        }
        let memory = self.integrate(s, memory, dt_s);
        let correction_m = self.correction_m(s, stance, &memory);
        let delta = std::array::from_fn(|leg| {
            FootPosition::new(0.0, (-correction_m[leg] - offset[leg].y_m * decay) / weight)
        });
        AttitudeStep {
            delta,
            correction_m,
            memory,
        }
    }
}
