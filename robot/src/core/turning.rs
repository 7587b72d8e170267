//! Abduction-free turning (docs/control-law.md, section Turning): each leg's stride is scaled by a
//! filtered α_t.

use super::geometry::{Leg, LEG_COUNT};

/// The desired α_t per leg for a turn command in [−1, 1] (1 = full left).
///
/// Full left is [0, 1, 0, 1] in FL, FR, HL, HR order: the left (inner) legs stop stepping.
/// With `inner_side_backward` the inner side goes on to step backwards, down to α = −1,
/// for turning on the spot.
pub fn desired_alpha(turn: f64, inner_side_backward: bool) -> [f64; LEG_COUNT] {
    let turn = sanitised(turn);
    let inner = 1.0 - inner_stride_drop(turn, inner_side_backward);
    Leg::ALL.map(|leg| {
        let is_inner = if turn > 0.0 {
            leg.is_left()
        } else {
            turn < 0.0 && !leg.is_left()
        };
        if is_inner {
            inner
        } else {
            1.0
        }
    })
}

/// How much of its stride the inner side loses, 1 − α of the inner legs: |turn| (0 straight,
/// 1 stopped) or, with `inner_side_backward`, 2|turn| (up to 2, stepping fully backwards). What
/// the odometry's slip table is keyed on, so one table serves both laws.
pub fn inner_stride_drop(turn: f64, inner_side_backward: bool) -> f64 {
    let turn = sanitised(turn);
    let inner_gain = if inner_side_backward { 2.0 } else { 1.0 };
    inner_gain * turn.abs()
}

/// A turn command in [−1, 1]; a non-finite one counts as straight.
fn sanitised(turn: f64) -> f64 {
    if turn.is_finite() {
        turn.clamp(-1.0, 1.0)
    } else {
        0.0
    }
}

/// The first-order filter α̇_t = a_t (α_t,d − α_t), integrated exactly.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TurnFilter {
    alpha: [f64; LEG_COUNT],
}

impl TurnFilter {
    pub fn new(alpha: [f64; LEG_COUNT]) -> Self {
        TurnFilter { alpha }
    }

    pub fn alpha(&self) -> [f64; LEG_COUNT] {
        self.alpha
    }

    /// Advances by one tick; `decay` is exp(−a_t dt).
    pub fn step(&mut self, desired: [f64; LEG_COUNT], decay: f64) {
        for (alpha, target) in self.alpha.iter_mut().zip(desired) {
            *alpha = target + (*alpha - target) * decay;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extremes_match_design() {
        assert_eq!(desired_alpha(1.0, false), [0.0, 1.0, 0.0, 1.0]);
        assert_eq!(desired_alpha(-1.0, false), [1.0, 0.0, 1.0, 0.0]);
        assert_eq!(desired_alpha(0.0, false), [1.0; 4]);
        assert_eq!(desired_alpha(0.5, false), [0.5, 1.0, 0.5, 1.0]);
        assert_eq!(desired_alpha(1.0, true), [-1.0, 1.0, -1.0, 1.0]);
        assert_eq!(desired_alpha(f64::NAN, false), [1.0; 4]);
        assert_eq!(desired_alpha(-0.25, true), [1.0, 0.5, 1.0, 0.5]);
    }

    #[test]
    fn stride_drop_is_what_the_inner_side_loses() {
        assert_eq!(inner_stride_drop(-0.4, false), 0.4);
        assert_eq!(inner_stride_drop(0.4, true), 0.8);
        assert_eq!(inner_stride_drop(3.0, true), 2.0);
        assert_eq!(inner_stride_drop(f64::NAN, true), 0.0);
    }
}
