//! The modified low-pass filter (docs/control-law.md, section Modified low-pass filter):
//! Ẋ = φ̇ X_d′(φ) + a_X (X_d − X) + Δ.
//!
//! Explicit Euler on this equation leaves a steady lag whenever the phase moves, so we update
//! the tracking error exactly instead: with e = X − X_d(φ_old), the solution over one tick with
//! the path held fixed is X = X_d(φ_new) + e·exp(−a_X dt) + Δ(1 − exp(−a_X dt))/a_X. Once
//! converged X follows X_d exactly whatever ω does; a weight change, a turn or Δ decays with
//! time constant 1/a_X.

use super::geometry::FootPosition;

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FootFilter {
    position: FootPosition,
    /// The part of the foot's offset from its path that Δ made: it follows the same update,
    /// o ← o·exp(−a_X dt) + Δ(1 − exp(−a_X dt))/a_X, so feedback can aim the offset itself.
    feedback_offset: FootPosition,
}

impl FootFilter {
    pub fn new(position: FootPosition) -> Self {
        FootFilter {
            position,
            feedback_offset: FootPosition::default(),
        }
    }

    /// How far Δ has moved the foot from where it would be without it, m.
    pub fn feedback_offset(&self) -> FootPosition {
        self.feedback_offset
    }

    pub fn position(&self) -> FootPosition {
        self.position
    }

    /// Advances one tick. `target_old` and `target_new` are the current path evaluated at the
    /// previous and the new phase; `decay` is exp(−a_X dt); `delta` is the sensory-feedback
    /// input Δ in m/s (zero by default).
    pub fn update(
        &mut self,
        target_old: FootPosition,
        target_new: FootPosition,
        decay: f64,
        gain_per_s: f64,
        delta: FootPosition,
    ) -> FootPosition {
        let delta_weight = (1.0 - decay) / gain_per_s;
        let error_x = self.position.x_m - target_old.x_m;
        let error_y = self.position.y_m - target_old.y_m;
        self.position = FootPosition {
            x_m: target_new.x_m + error_x * decay + delta.x_m * delta_weight,
            y_m: target_new.y_m + error_y * decay + delta.y_m * delta_weight,
        };
        self.feedback_offset = FootPosition {
            x_m: self.feedback_offset.x_m * decay + delta.x_m * delta_weight,
            y_m: self.feedback_offset.y_m * decay + delta.y_m * delta_weight,
        };
        self.position
    }
}
