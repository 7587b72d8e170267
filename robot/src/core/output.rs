//! What one tick of the controller produces: joint targets and everything telemetry reports.

use super::geometry::{FootPosition, LegJoints, JOINT_COUNT, LEG_COUNT};
use stoch_protocol::Setpoints;

/// Which limits acted on a leg this tick.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct LegFlags {
    /// The filtered foot target was outside the reachable annulus and was projected onto it.
    pub reach_clamped: bool,
    /// The stride was scaled down by f_max / f to keep the path within the servo speed.
    pub speed_scaled: bool,
    /// The IK target was outside the joint limits and was clamped.
    pub joint_limited: bool,
    /// The final rate clamp slowed a joint to the servo speed limit.
    pub rate_limited: bool,
}

/// One leg's tick.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LegOutput {
    /// φ_i in [0, 2π); 0 at touchdown.
    pub phase_rad: f64,
    /// Filtered phase offset Φ_i in [0, 2π).
    pub offset_rad: f64,
    /// Filtered turning factor α_t,i.
    pub turn_alpha: f64,
    /// The desired foot position from the basis (after amplitude, turning, height and speed scaling).
    pub desired_foot: FootPosition,
    /// The foot after the modified low-pass filter.
    pub filtered_foot: FootPosition,
    /// Where the commanded joints put the foot (after the filter and every limit).
    pub commanded_foot: FootPosition,
    /// IK of the filtered foot, before joint and speed limits.
    pub target: LegJoints,
    /// The joints sent to the servos.
    pub commanded: LegJoints,
    /// Servo pulses, hip then knee, µs.
    pub pulse_us: [f64; 2],
    /// PCA9685 OFF counts, hip then knee.
    pub counts: [u16; 2],
    pub flags: LegFlags,
}

/// One tick of the whole controller.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TickOutput {
    pub tick: u64,
    /// Controller time since start, s (the sum of the time steps).
    pub time_s: f64,
    /// The setpoints in force (after sanitising).
    pub setpoints: Setpoints,
    pub omega_rad_s: f64,
    pub omega_desired_rad_s: f64,
    /// Stride multiplier from the servo-speed envelope, in (0, 1].
    pub stride_factor: f64,
    /// The frequency at which the current path would reach the servo speed limit, Hz.
    pub max_frequency_hz: f64,
    pub legs: [LegOutput; LEG_COUNT],
}

impl Default for TickOutput {
    fn default() -> Self {
        TickOutput {
            tick: 0,
            time_s: 0.0,
            setpoints: Setpoints::default(),
            omega_rad_s: 0.0,
            omega_desired_rad_s: 0.0,
            stride_factor: 1.0,
            max_frequency_hz: 0.0,
            legs: [LegOutput::default(); LEG_COUNT],
        }
    }
}

impl TickOutput {
    /// Commanded joints in channel order FL hip, FL knee, FR hip, …, HR knee.
    pub fn commanded_joints_rad(&self) -> [f64; JOINT_COUNT] {
        std::array::from_fn(|j| self.legs[j / 2].commanded.as_array()[j % 2])
    }

    /// IK targets (before limits) in channel order.
    pub fn target_joints_rad(&self) -> [f64; JOINT_COUNT] {
        std::array::from_fn(|j| self.legs[j / 2].target.as_array()[j % 2])
    }

    /// Servo pulses in channel order, µs.
    pub fn pulses_us(&self) -> [f64; JOINT_COUNT] {
        std::array::from_fn(|j| self.legs[j / 2].pulse_us[j % 2])
    }

    /// PCA9685 counts in channel order, ready for one I2C transaction.
    pub fn servo_counts(&self) -> [u16; JOINT_COUNT] {
        std::array::from_fn(|j| self.legs[j / 2].counts[j % 2])
    }
}
