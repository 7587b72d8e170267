//! Periodic foot trajectories: the six-term kinematic motion primitive basis
//! (docs/control-law.md, section Foot trajectories).
//!
//! The basis is trigonometric, so every path is periodic and C¹ (indeed C^∞) across the wrap
//! at φ = 2π; a polynomial basis would make the foot jump once per cycle.

use super::geometry::FootPosition;

/// Number of basis functions.
pub const BASIS_LEN: usize = 6;

/// Weights of one coordinate over the basis `[1, cos φ, sin φ, cos 2φ, sin 2φ, sin 3φ]`.
pub type BasisWeights = [f64; BASIS_LEN];

/// The basis functions at phase φ (φ = 0 at touchdown).
pub fn basis(phase_rad: f64) -> [f64; BASIS_LEN] {
    let (s1, c1) = libm::sincos(phase_rad);
    let (s2, c2) = libm::sincos(2.0 * phase_rad);
    let s3 = libm::sin(3.0 * phase_rad);
    [1.0, c1, s1, c2, s2, s3]
}

/// The analytic derivative of [`basis`] with respect to φ.
pub fn basis_derivative(phase_rad: f64) -> [f64; BASIS_LEN] {
    let (s1, c1) = libm::sincos(phase_rad);
    let (s2, c2) = libm::sincos(2.0 * phase_rad);
    let c3 = libm::cos(3.0 * phase_rad);
    [0.0, -s1, c1, -2.0 * s2, 2.0 * c2, 3.0 * c3]
}

fn dot(a: &[f64; BASIS_LEN], b: &BasisWeights) -> f64 {
    a.iter().zip(b).map(|(x, w)| x * w).sum()
}

/// A foot path's weights in x and y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathWeights {
    pub x: BasisWeights,
    pub y: BasisWeights,
}

/// One leg's path as commanded this tick: the gait's weights shaped by the setpoints.
///
/// `stride_scale` multiplies the oscillating part of x about the neutral x₀ = `W_x[0]`
/// (amplitude × turning α × speed scaling; negative walks backwards); `height_shift_m` moves
/// the whole path vertically (positive raises the foot, i.e. lowers the body).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegPath {
    pub weights: PathWeights,
    pub stride_scale: f64,
    pub height_shift_m: f64,
}

impl LegPath {
    /// The desired foot position at phase φ.
    pub fn position(&self, phase_rad: f64) -> FootPosition {
        let f = basis(phase_rad);
        let neutral_x = self.weights.x[0];
        FootPosition {
            x_m: neutral_x + self.stride_scale * (dot(&f, &self.weights.x) - neutral_x),
            y_m: dot(&f, &self.weights.y) + self.height_shift_m,
        }
    }

    /// dX_d/dφ, the feed-forward direction of the foot filter.
    pub fn derivative(&self, phase_rad: f64) -> FootPosition {
        let df = basis_derivative(phase_rad);
        FootPosition {
            x_m: self.stride_scale * dot(&df, &self.weights.x),
            y_m: dot(&df, &self.weights.y),
        }
    }
}
