//! The servo-speed envelope: how fast each gait's path drives the joints
//! (docs/control-law.md, section Servo speed scaling).
//!
//! Servo speed is the binding limit (461°/s): the default trot needs about 500°/s at 2.5 Hz.
//! Joint speed along a path is ω · |dq/dφ|, so at start-up we tabulate the peak |dq/dφ| of every
//! gait over a grid of heights and stride scales. In the tick a table look-up gives the
//! frequency f_max at which the current path would reach the limit, and above it the stride is
//! scaled by f_max / f. The rate clamp in `limits` stays as the last line.

use super::gait::GaitTable;
use super::geometry::LegJoints;
use super::kinematics::LegKinematics;
use super::trajectory::{LegPath, PathWeights};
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
    /// Tabulates every gait; done once at start-up. Gaits and legs that share a path (the
    /// trot's four legs, the trot, walk and modified trot 2, the front pair of bound, gallop and
    /// pronk) share one tabulation: the default gaits have 5 distinct paths, 260 000 IK
    /// solutions instead of 1.65 million. Measured side by side (medians of 9): resolving the
    /// default config takes 36 ms in release where the per-leg tabulation alone took 270 ms, and
    /// 0.2 s in a debug build against 1.3 s, which every test that builds a controller paid.
    pub fn build(gaits: &GaitTable, kinematics: &LegKinematics, nominal_height_m: f64) -> Self {
        let mut tabulated: Vec<(PathWeights, PathGrid)> = Vec::new();
        let mut peaks = [[[0.0; STRIDE_SAMPLES]; HEIGHT_SAMPLES]; Gait::ALL.len()];
        for gait in Gait::ALL {
            for weights in gaits.get(gait).weights {
                let grid = match tabulated.iter().find(|(w, _)| *w == weights) {
                    Some((_, grid)) => *grid,
                    None => {
                        let grid = path_grid(weights, kinematics, nominal_height_m);
                        tabulated.push((weights, grid));
                        grid
                    }
                };
                for (row, leg_row) in peaks[gait.index()].iter_mut().zip(&grid) {
                    for (peak, leg_peak) in row.iter_mut().zip(leg_row) {
                        *peak = f64::max(*peak, *leg_peak);
                    }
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

/// One leg path's peak |dq/dφ| over the grid of heights and stride scales.
type PathGrid = [[f64; STRIDE_SAMPLES]; HEIGHT_SAMPLES];

fn path_grid(weights: PathWeights, kinematics: &LegKinematics, nominal_height_m: f64) -> PathGrid {
    std::array::from_fn(|h| {
        std::array::from_fn(|s| {
            let path = LegPath {
                weights,
                stride_scale: s as f64 / (STRIDE_SAMPLES - 1) as f64,
                height_shift_m: nominal_height_m - height_at(h),
            };
            path_peak_rad_per_rad(&path, kinematics)
        })
    })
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::config::ControlConfig;
    use crate::core::params::ControlParams;

    /// The shared tabulation gives exactly what tabulating every gait's every leg gives.
    #[test]
    fn sharing_a_path_s_tabulation_changes_no_peak() {
        let params = ControlParams::resolve(&ControlConfig::default()).expect("default config");
        for gait in Gait::ALL {
            let legs = params
                .gaits
                .get(gait)
                .weights
                .map(|w| path_grid(w, &params.kinematics, params.nominal_height_m));
            for h in 0..HEIGHT_SAMPLES {
                for s in 0..STRIDE_SAMPLES {
                    let each_leg = legs.iter().map(|grid| grid[h][s]).fold(0.0, f64::max);
                    assert_eq!(
                        params.envelope.peaks[gait.index()][h][s].to_bits(),
                        each_leg.to_bits(),
                        "{gait:?} height {h} stride {s}"
                    );
                }
            }
        }
    }
}
