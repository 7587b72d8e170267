//! Angle wrapping: the one implementation every crate uses.

use std::f64::consts::{PI, TAU};

/// Wraps an angle into [0, 2π).
pub fn wrap_to_tau(angle_rad: f64) -> f64 {
    let wrapped = angle_rad.rem_euclid(TAU);
    // rem_euclid can return exactly TAU for tiny negative inputs.
    if wrapped >= TAU {
        0.0
    } else {
        wrapped
    }
}

/// Wraps an angle (or a difference of angles) into (−π, π]: exactly ±π maps to +π, one fixed
/// tie rule (gait transitions rely on it to take the same arc on every leg).
pub fn wrap_to_pi(angle_rad: f64) -> f64 {
    let wrapped = PI - (PI - angle_rad).rem_euclid(TAU);
    if wrapped <= -PI {
        wrapped + TAU
    } else {
        wrapped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_to_pi_ties_go_positive() {
        assert_eq!(wrap_to_pi(PI), PI);
        assert_eq!(wrap_to_pi(-PI), PI);
        assert_eq!(wrap_to_pi(3.0 * PI), PI);
        assert!((wrap_to_pi(1.5 * PI) + 0.5 * PI).abs() < 1e-12);
        assert_eq!(wrap_to_pi(0.0), 0.0);
    }

    #[test]
    fn wrap_to_tau_stays_in_range() {
        for x in [-1e-18, -TAU, TAU, 7.0 * TAU + 0.1, -0.1] {
            let w = wrap_to_tau(x);
            assert!((0.0..TAU).contains(&w), "{x} -> {w}");
        }
    }
}
