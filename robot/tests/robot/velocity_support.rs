//! Synthetic velocity maps with known answers, shared by the map's tests (`velocity_map.rs`)
//! and the velocity controller's (`velocity.rs`).

use stoch_robot::core::config::VelocityMapConfig;

/// Speed 0.2 to 0.4 m/s over 1 to 2 Hz; yaw 0 to 0.6 rad/s over turn 0 to 1 at 2 Hz (0.4 m/s).
pub(crate) fn test_map() -> VelocityMapConfig {
    VelocityMapConfig {
        source: "synthetic".into(),
        frequency_hz: vec![1.0, 2.0],
        forward_m_s: vec![0.2, 0.4],
        turn_frequency_hz: 2.0,
        turn: vec![0.0, 1.0],
        yaw_rate_rad_s: vec![0.0, 0.6],
        yaw_deadband_rad_s: 0.0,
        turn_forward_scale: vec![],
        inner_side_backward: false,
    }
}

/// As [`test_map`] but under the backward law: yaw 0, 0.6, 1.2 rad/s at turn 0, 0.5, 1, the
/// forward speed falling to 1, 0.5 and `last_scale` of the straight one.
pub(crate) fn spin_map(last_scale: f64) -> VelocityMapConfig {
    VelocityMapConfig {
        turn: vec![0.0, 0.5, 1.0],
        yaw_rate_rad_s: vec![0.0, 0.6, 1.2],
        turn_forward_scale: vec![1.0, 0.5, last_scale],
        inner_side_backward: true,
        ..test_map()
    }
}

pub(crate) fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}
