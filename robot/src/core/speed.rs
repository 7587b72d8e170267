//! The servo-speed envelope: how fast each gait's path drives the joints
//! (docs/control-law.md, section Servo speed scaling).
//!
//! Servo speed is the binding limit (461°/s): the default trot needs about 500°/s at 2.5 Hz.
//! Joint speed along a path is ω · |dq/dφ|, so at start-up we tabulate the peak |dq/dφ| of every
//! gait over a grid of heights and stride scales. In the tick a table look-up gives the
//! frequency f_max at which the current path would reach the limit, and above it the stride is
//! scaled by f_max / f. The rate clamp in `limits` stays as the last line.

use super::gait::GaitTable;
use super::geometry::{LegJoints, LEG_COUNT};
use super::kinematics::LegKinematics;
use super::trajectory::LegPath;
use std::f64::consts::TAU;
use stoch_protocol::setpoint::range::HEIGHT_M;
use stoch_protocol::Gait;

const HEIGHT_SAMPLES: usize = 13;
const STRIDE_SAMPLES: usize = 11;
const PHASE_SAMPLES: usize = 360;

/// Peak |dq/dφ| (rad per rad of phase) per gait, height and stride scale.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedEnvelope {
    peaks: [[[f64; STRIDE_SAMPLES]; HEIGHT_SAMPLES]; Gait::ALL.len()],
}

/// The stride scaling the envelope asks for this tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrideLimit {
    /// Multiplier on the stride, in (0, 1].
    pub factor: f64,
    /// The frequency at which the current path reaches the speed limit, Hz.
    pub max_frequency_hz: f64,
    pub scaled: bool,
}

fn height_at(index: usize) -> f64 {
    let (lo, hi) = (*HEIGHT_M.start(), *HEIGHT_M.end());
    lo + (hi - lo) * index as f64 / (HEIGHT_SAMPLES - 1) as f64
}

/// Grid indices bracketing `value` in [0, 1] over `samples` points.
fn bracket(unit_value: f64, samples: usize) -> (usize, usize) {
    let position = unit_value.clamp(0.0, 1.0) * (samples - 1) as f64;
    let lower = position.floor() as usize;
    (lower.min(samples - 1), (lower + 1).min(samples - 1))
}

impl SpeedEnvelope {
    /// Tabulates every gait; done once at start-up (about a million IK solutions).
    pub fn build(gaits: &GaitTable, kinematics: &LegKinematics, nominal_height_m: f64) -> Self {
        let mut peaks = [[[0.0; STRIDE_SAMPLES]; HEIGHT_SAMPLES]; Gait::ALL.len()];
        for gait in Gait::ALL {
            let params = gaits.get(gait);
            for (h, row) in peaks[gait.index()].iter_mut().enumerate() {
                for (s, peak) in row.iter_mut().enumerate() {
                    let stride = s as f64 / (STRIDE_SAMPLES - 1) as f64;
                    let shift = nominal_height_m - height_at(h);
                    *peak = (0..LEG_COUNT)
                        .map(|leg| {
                            let path = LegPath {
                                weights: params.weights[leg],
                                stride_scale: stride,
                                height_shift_m: shift,
                            };
                            path_peak_rad_per_rad(&path, kinematics)
                        })
                        .fold(0.0, f64::max);
                }
            }
        }
        SpeedEnvelope { peaks }
    }

    /// A conservative peak |dq/dφ|: the largest of the four grid points around the query.
    pub fn peak_rad_per_rad(&self, gait: Gait, height_m: f64, stride: f64) -> f64 {
        let (lo, hi) = (*HEIGHT_M.start(), *HEIGHT_M.end());
        let (h0, h1) = bracket((height_m - lo) / (hi - lo), HEIGHT_SAMPLES);
        let (s0, s1) = bracket(stride.abs(), STRIDE_SAMPLES);
        let table = &self.peaks[gait.index()];
        table[h0][s0]
            .max(table[h0][s1])
            .max(table[h1][s0])
            .max(table[h1][s1])
    }

    /// The stride factor for a path of `stride` at `omega_rad_s` under `max_speed_rad_s`.
    pub fn stride_limit(
        &self,
        gait: Gait,
        height_m: f64,
        stride: f64,
        omega_rad_s: f64,
        max_speed_rad_s: f64,
    ) -> StrideLimit {
        let peak = self.peak_rad_per_rad(gait, height_m, stride).max(1e-9);
        let max_frequency_hz = max_speed_rad_s / (TAU * peak);
        let frequency_hz = omega_rad_s.abs() / TAU;
        if frequency_hz > max_frequency_hz {
            StrideLimit {
                factor: max_frequency_hz / frequency_hz,
                max_frequency_hz,
                scaled: true,
            }
        } else {
            StrideLimit {
                factor: 1.0,
                max_frequency_hz,
                scaled: false,
            }
        }
    }
}

/// Peak |dq/dφ| of one path, by finite differences of IK over one cycle.
pub fn path_peak_rad_per_rad(path: &LegPath, kinematics: &LegKinematics) -> f64 {
    let step_rad = TAU / PHASE_SAMPLES as f64;
    let joints_at = |k: usize| -> LegJoints {
        kinematics
            .inverse(path.position(step_rad * k as f64))
            .joints
    };
    let mut previous = joints_at(0);
    let mut peak: f64 = 0.0;
    for k in 1..=PHASE_SAMPLES {
        let joints = joints_at(k);
        let hip = (joints.hip_rad - previous.hip_rad).abs();
        let knee = (joints.knee_rad - previous.knee_rad).abs();
        peak = peak.max(hip.max(knee) / step_rad);
        previous = joints;
    }
    peak
}
