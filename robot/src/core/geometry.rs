//! Leg indexing, planar foot positions, joint pairs and angle helpers shared by the core.

use std::f64::consts::{PI, TAU};

/// Number of legs; leg order everywhere is FL, FR, HL, HR.
pub const LEG_COUNT: usize = 4;
/// Number of actuated joints (hip and knee per leg).
pub const JOINT_COUNT: usize = 8;

/// A leg, in the fixed order FL, FR, HL, HR (index 0 to 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Leg {
    FrontLeft,
    FrontRight,
    HindLeft,
    HindRight,
}

impl Leg {
    pub const ALL: [Leg; LEG_COUNT] = [
        Leg::FrontLeft,
        Leg::FrontRight,
        Leg::HindLeft,
        Leg::HindRight,
    ];

    /// The short lower-case name used in CSV headers and config keys: `fl`, `fr`, `hl`, `hr`.
    pub const fn short_name(self) -> &'static str {
        match self {
            Leg::FrontLeft => "fl",
            Leg::FrontRight => "fr",
            Leg::HindLeft => "hl",
            Leg::HindRight => "hr",
        }
    }

    pub const fn index(self) -> usize {
        self as usize
    }

    /// Left legs are the inner side of a left turn.
    pub const fn is_left(self) -> bool {
        matches!(self, Leg::FrontLeft | Leg::HindLeft)
    }
}

/// A foot position in the leg's sagittal frame: origin at the hip axis, x forward, y up, metres.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FootPosition {
    pub x_m: f64,
    pub y_m: f64,
}

impl FootPosition {
    pub const fn new(x_m: f64, y_m: f64) -> Self {
        FootPosition { x_m, y_m }
    }

    pub fn distance_m(self, other: FootPosition) -> f64 {
        (self.x_m - other.x_m).hypot(self.y_m - other.y_m)
    }
}

/// The two joint angles of one leg, radians from the downward vertical, positive counter-clockwise.
/// `knee_rad` is the shank's *absolute* angle (the knee servo drives it through the parallelogram).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LegJoints {
    pub hip_rad: f64,
    pub knee_rad: f64,
}

impl LegJoints {
    pub const fn new(hip_rad: f64, knee_rad: f64) -> Self {
        LegJoints { hip_rad, knee_rad }
    }

    /// The relative knee flexion Φ = q_s − q_h; the knee-back branch keeps it ≥ 0.
    pub fn flexion_rad(self) -> f64 {
        self.knee_rad - self.hip_rad
    }

    pub fn as_array(self) -> [f64; 2] {
        [self.hip_rad, self.knee_rad]
    }
}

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

/// Wraps an angle difference into (−π, π]: exactly ±π maps to +π, the one fixed tie rule.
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
