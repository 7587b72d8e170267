//! What one sensor read returns: fixed-size, `Copy` values the loop can reuse every tick.

use crate::error::HwError;
use serde::{Deserialize, Serialize};

// Joint names and order, and the angle wrap, are defined once in the protocol crate.
pub use stoch_protocol::angle::wrap_to_pi as wrap_pi;
pub use stoch_protocol::JOINT_COUNT;

/// The joint's name for messages, or `"unknown joint"` for an index out of range.
pub fn joint_name(joint: usize) -> &'static str {
    stoch_protocol::Joint::label_of(joint)
}

/// One joint's encoder reading.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JointReading {
    /// Calibrated joint angle in (-π, π]; the last good value when `valid` is false.
    pub angle_rad: f64,
    /// The raw 10-bit encoder count of the last frame received (valid or not).
    pub raw_counts: u16,
    /// The five EMS22A status bits of the last frame (OCF COF LIN MagINC MagDEC, MSB first).
    pub status_bits: u8,
    /// True when this read produced a fresh, checked angle.
    pub valid: bool,
}

/// One IMU sample with the fused attitude. Body frame: x forward, y left, z up.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ImuReading {
    /// Specific force; reads about (0, 0, +9.81) when level and still.
    pub accel_mps2: [f64; 3],
    pub gyro_rad_s: [f64; 3],
    /// Last magnetometer sample in the body frame (it updates slower than the loop).
    pub mag_ut: [f64; 3],
    pub temperature_c: f64,
    /// Rotation about x (positive: left side up).
    pub roll_rad: f64,
    /// Rotation about y (positive: nose down).
    pub pitch_rad: f64,
    /// Rotation about z from magnetic north (positive: counter-clockwise seen from above).
    pub yaw_rad: f64,
    /// True when accel, gyro and attitude were updated by this read.
    pub valid: bool,
    /// True when `mag_ut` holds a magnetometer sample that is not older than the last few ticks.
    pub mag_valid: bool,
}

/// One limit switch.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LimitReading {
    /// True when the switch is closed (the input is pulled below the configured threshold).
    pub pressed: bool,
    /// The last voltage measured on the switch input.
    pub voltage_v: f64,
    /// True once this switch has been measured at least once since start-up (or since its ADC
    /// came back after errors). The ADCs are sampled round-robin, one channel per chip per read.
    pub valid: bool,
}

/// Everything [`crate::RobotHardware::read_sensors`] fills in, in joint order.
///
/// The flight recorder (stoch-robot) stores these types as they are: reordering or retyping a
/// field here changes its file format.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SensorReadings {
    pub joints: [JointReading; JOINT_COUNT],
    pub imu: ImuReading,
    pub limits: [LimitReading; JOINT_COUNT],
}

/// The errors of one sensor read, per device, so one failure never hides the others' data.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReadReport {
    /// The SPI transfer itself failed: all eight joints are invalid this tick.
    pub encoder_bus: Option<HwError>,
    /// Per-joint frame errors (parity, status) when the transfer succeeded.
    pub encoders: [Option<HwError>; JOINT_COUNT],
    pub imu: Option<HwError>,
    pub magnetometer: Option<HwError>,
    /// Per ADS1115 (index 0: joints 0 to 3, index 1: joints 4 to 7).
    pub limit_adcs: [Option<HwError>; 2],
}

impl ReadReport {
    /// Every error of this read, in a fixed order (encoder bus, encoders, IMU, magnetometer, ADCs).
    pub fn errors(&self) -> impl Iterator<Item = HwError> + '_ {
        self.encoder_bus
            .iter()
            .chain(self.encoders.iter().flatten())
            .chain(self.imu.iter())
            .chain(self.magnetometer.iter())
            .chain(self.limit_adcs.iter().flatten())
            .copied()
    }

    pub fn error_count(&self) -> usize {
        self.errors().count()
    }

    /// True when every device answered with good data.
    pub fn is_clean(&self) -> bool {
        self.error_count() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn wrap_pi_keeps_pi_and_maps_minus_pi_to_pi() {
        assert!((wrap_pi(PI) - PI).abs() < 1e-12);
        assert!((wrap_pi(-PI) - PI).abs() < 1e-12);
        assert!((wrap_pi(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
        assert!((wrap_pi(-0.25) + 0.25).abs() < 1e-12);
    }

    #[test]
    fn report_lists_errors_in_order() {
        let mut report = ReadReport::default();
        assert!(report.is_clean());
        report.encoders[3] = Some(HwError::EncoderParity { joint: 3 });
        report.imu = Some(HwError::ImuLost {
            consecutive_failures: 3,
        });
        let errors: Vec<HwError> = report.errors().collect();
        assert_eq!(errors.len(), 2);
        assert_eq!(errors[0], HwError::EncoderParity { joint: 3 });
    }
}
