//! Leg indexing, planar foot positions, joint pairs and angle helpers shared by the core.

// Leg and joint names and order, and the angle wraps, are defined once in the protocol crate.
pub use stoch_protocol::angle::{wrap_to_pi, wrap_to_tau};
pub use stoch_protocol::{Leg, JOINT_COUNT, LEG_COUNT};

/// A foot position in the leg's sagittal frame: origin at the hip axis, x forward, y up, metres.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FootPosition {
    pub x_m: f64,
    pub y_m: f64,
}

impl FootPosition {
    pub const fn new(x_m: f64, y_m: f64) -> Self {
        FootPosition { x_m, y_m }
    }

    pub fn distance_m(self, other: FootPosition) -> f64 {
        libm::hypot(self.x_m - other.x_m, self.y_m - other.y_m)
    }
}

/// The two joint angles of one leg, radians from the downward vertical, positive counter-clockwise.
/// `knee_rad` is the shank's *absolute* angle (the knee servo drives it through the parallelogram).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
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
