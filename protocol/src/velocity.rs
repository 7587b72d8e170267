//! `cmd/velocity`: a body velocity to track, and the drive mode it puts the robot in.
//!
//! The other setpoints say how to step (frequency, stride scale, turn); this one says how fast
//! to go, and the robot picks the stepping that gets there (protocol/PROTOCOL.md, section 3).

use serde::{Deserialize, Serialize};
use std::fmt;

/// `cmd/velocity`: forward speed and yaw rate for the robot to track.
///
/// JSON: `{"forward_m_s": 0.3, "yaw_rate_rad_s": 0.0}`, both keys required, unknown keys
/// refused. Postcard: two 8-byte little-endian `f64`, forward first. Ranges:
/// [`crate::range::VELOCITY_FORWARD_M_S`] and [`crate::range::VELOCITY_YAW_RATE_RAD_S`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VelocityCommand {
    /// Forward speed over the ground in the body's heading frame, m/s; negative walks backwards.
    pub forward_m_s: f64,
    /// Heading rate, rad/s; positive turns left.
    pub yaw_rate_rad_s: f64,
}

/// One field of [`VelocityCommand`], for range checks and error sentences.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VelocityField {
    Forward,
    YawRate,
}

impl VelocityField {
    pub const ALL: [VelocityField; 2] = [VelocityField::Forward, VelocityField::YawRate];

    /// The JSON key, e.g. `"forward_m_s"`, which also starts the error sentences.
    pub const fn name(self) -> &'static str {
        match self {
            VelocityField::Forward => "forward_m_s",
            VelocityField::YawRate => "yaw_rate_rad_s",
        }
    }

    /// The unit as printed after a value, with its leading space.
    pub const fn unit(self) -> &'static str {
        match self {
            VelocityField::Forward => " m/s",
            VelocityField::YawRate => " rad/s",
        }
    }

    /// The allowed range, inclusive.
    pub const fn range(self) -> std::ops::RangeInclusive<f64> {
        match self {
            VelocityField::Forward => crate::range::VELOCITY_FORWARD_M_S,
            VelocityField::YawRate => crate::range::VELOCITY_YAW_RATE_RAD_S,
        }
    }

    /// This field's value in `v`.
    pub const fn of(self, v: &VelocityCommand) -> f64 {
        match self {
            VelocityField::Forward => v.forward_m_s,
            VelocityField::YawRate => v.yaw_rate_rad_s,
        }
    }
}

impl fmt::Display for VelocityField {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl VelocityCommand {
    /// Standing still: zero forward speed, zero yaw rate.
    pub const ZERO: VelocityCommand = VelocityCommand {
        forward_m_s: 0.0,
        yaw_rate_rad_s: 0.0,
    };

    /// The same command with `-0.0` made `0.0`, so that it is never echoed as `-0.0`.
    pub fn without_negative_zero(self) -> VelocityCommand {
        let z = |v: f64| if v == 0.0 { 0.0 } else { v };
        VelocityCommand {
            forward_m_s: z(self.forward_m_s),
            yaw_rate_rad_s: z(self.yaw_rate_rad_s),
        }
    }
}

/// How the robot chooses its stepping while walking (`status.drive_mode`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DriveMode {
    /// Frequency, amplitude and turn are the explicit `cmd/frequency`, `cmd/amplitude` and
    /// `cmd/turn` (or the configured defaults).
    #[default]
    Setpoints,
    /// The robot chooses frequency, amplitude and turn each tick to track the `cmd/velocity` in
    /// force (`status.velocity`).
    Velocity,
}

impl DriveMode {
    pub const ALL: [DriveMode; 2] = [DriveMode::Setpoints, DriveMode::Velocity];

    /// The wire name, `"setpoints"` or `"velocity"`.
    pub const fn name(self) -> &'static str {
        match self {
            DriveMode::Setpoints => "setpoints",
            DriveMode::Velocity => "velocity",
        }
    }
}

impl fmt::Display for DriveMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
