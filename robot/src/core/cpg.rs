//! The central pattern generator: four coupled phase oscillators (docs/control-law.md, section
//! CPG).
//!
//! φ̇_i = ω + Σ_{j≠i} K sin(φ_j − φ_i − (Φ_j − Φ_i)) with K > 0 (the Kuramoto/Ijspeert
//! convention; the paper's form converges to the negated offsets). At steady state
//! φ_i − φ_FL = Φ_i. The frequency ω and the offsets Φ are first-order filtered, integrated
//! exactly; the offsets move along the shortest arc chosen once when the gait changes.

use super::geometry::{wrap_to_pi, wrap_to_tau, LEG_COUNT};
use std::f64::consts::{PI, TAU};

/// Differences this close to ±π count as a tie and go the positive way, so that trot↔bound
/// and trot↔pace are deterministic even when the offsets are a rounding error short of π.
const TIE_TOLERANCE_RAD: f64 = 1e-6;

/// Gains of the oscillator network.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CpgGains {
    pub coupling_k_per_s: f64,
    pub omega_gain_per_s: f64,
    pub offset_gain_per_s: f64,
}

/// Oscillator state: ω, the phases φ_i in [0, 2π), and the filtered offsets Φ_i.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Cpg {
    omega_rad_s: f64,
    phase_rad: [f64; LEG_COUNT],
    /// Φ_i, unwrapped so the filter can run along the arc chosen at the gait change.
    offset_rad: [f64; LEG_COUNT],
    offset_target_rad: [f64; LEG_COUNT],
}

/// The shortest signed arc from `from` to `to`, with the fixed tie rule at ±π.
pub fn shortest_arc_rad(from_rad: f64, to_rad: f64) -> f64 {
    let arc = wrap_to_pi(to_rad - from_rad);
    if (arc.abs() - PI).abs() < TIE_TOLERANCE_RAD {
        PI
    } else {
        arc
    }
}

impl Cpg {
    /// A network already locked to `offsets_rad` (φ_i = Φ_i) and running at `omega_rad_s`.
    pub fn locked(offsets_rad: [f64; LEG_COUNT], omega_rad_s: f64) -> Self {
        let offsets = offsets_rad.map(wrap_to_tau);
        Cpg {
            omega_rad_s,
            phase_rad: offsets,
            offset_rad: offsets,
            offset_target_rad: offsets,
        }
    }

    /// A network with arbitrary initial phases (for convergence tests and restarts).
    pub fn with_phases(
        phase_rad: [f64; LEG_COUNT],
        offsets_rad: [f64; LEG_COUNT],
        omega_rad_s: f64,
    ) -> Self {
        Cpg {
            phase_rad: phase_rad.map(wrap_to_tau),
            ..Cpg::locked(offsets_rad, omega_rad_s)
        }
    }

    pub fn omega_rad_s(&self) -> f64 {
        self.omega_rad_s
    }

    pub fn phases_rad(&self) -> [f64; LEG_COUNT] {
        self.phase_rad
    }

    /// The filtered offsets Φ_i wrapped to [0, 2π).
    pub fn offsets_rad(&self) -> [f64; LEG_COUNT] {
        self.offset_rad.map(wrap_to_tau)
    }

    /// Starts filtering the offsets towards a new gait along the shortest arc per leg.
    pub fn set_offset_targets(&mut self, targets_rad: [f64; LEG_COUNT]) {
        let legs = self
            .offset_rad
            .iter_mut()
            .zip(&mut self.offset_target_rad)
            .zip(targets_rad);
        for ((offset, target), wanted) in legs {
            // Keep Φ bounded over many transitions; the network only sees differences mod 2π.
            *offset -= (*offset / TAU).floor() * TAU;
            *target = *offset + shortest_arc_rad(*offset, wanted);
        }
    }

    /// Advances one tick of `dt_s` towards ω_d. The decays are exp(−a dt), precomputed by the
    /// caller so the tick does no transcendental work it can avoid.
    pub fn step(
        &mut self,
        omega_desired_rad_s: f64,
        dt_s: f64,
        gains: &CpgGains,
        decays: &CpgDecays,
    ) {
        // Exact integral of the filtered ω over the tick.
        let omega_start = self.omega_rad_s;
        let omega_error = omega_start - omega_desired_rad_s;
        let phase_advance = omega_desired_rad_s * dt_s
            + omega_error * (1.0 - decays.omega) / gains.omega_gain_per_s;
        self.omega_rad_s = omega_desired_rad_s + omega_error * decays.omega;

        let mut rate_rad_s = [0.0; LEG_COUNT];
        for (i, rate) in rate_rad_s.iter_mut().enumerate() {
            for j in 0..LEG_COUNT {
                if j != i {
                    let wanted = self.offset_rad[j] - self.offset_rad[i];
                    *rate += gains.coupling_k_per_s
                        * libm::sin(self.phase_rad[j] - self.phase_rad[i] - wanted);
                }
            }
        }
        for (phase, rate) in self.phase_rad.iter_mut().zip(rate_rad_s) {
            *phase = wrap_to_tau(*phase + phase_advance + rate * dt_s);
        }
        for (offset, target) in self.offset_rad.iter_mut().zip(self.offset_target_rad) {
            *offset = target + (*offset - target) * decays.offset;
        }
    }

    /// The largest phase-locking error |wrap(φ_i − φ_FL − Φ_d,i)| over the legs, radians.
    pub fn lock_error_rad(&self, offsets_rad: [f64; LEG_COUNT]) -> f64 {
        (0..LEG_COUNT)
            .map(|i| wrap_to_pi(self.phase_rad[i] - self.phase_rad[0] - offsets_rad[i]).abs())
            .fold(0.0, f64::max)
    }
}

/// exp(−a dt) for the CPG's two filters.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CpgDecays {
    pub omega: f64,
    pub offset: f64,
}

impl CpgDecays {
    pub fn new(gains: &CpgGains, dt_s: f64) -> Self {
        CpgDecays {
            omega: libm::exp(-gains.omega_gain_per_s * dt_s),
            offset: libm::exp(-gains.offset_gain_per_s * dt_s),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ties_at_pi_go_the_same_way_for_every_leg() {
        assert_eq!(shortest_arc_rad(PI, 0.0), PI);
        assert_eq!(shortest_arc_rad(0.0, PI), PI);
        assert_eq!(shortest_arc_rad(PI - 1e-12, 0.0), PI);
        assert!((shortest_arc_rad(0.1, TAU - 0.1) + 0.2).abs() < 1e-12);
    }

    #[test]
    fn frequency_filter_is_exact() {
        let gains = CpgGains {
            coupling_k_per_s: 2.0,
            omega_gain_per_s: 1.25,
            offset_gain_per_s: 1.25,
        };
        let dt = 0.02;
        let decays = CpgDecays::new(&gains, dt);
        let mut cpg = Cpg::locked([0.0; 4], 0.0);
        for _ in 0..50 {
            cpg.step(10.0, dt, &gains, &decays);
        }
        let expected = 10.0 * (1.0 - libm::exp(-1.25));
        assert!((cpg.omega_rad_s() - expected).abs() < 1e-12);
    }
}
