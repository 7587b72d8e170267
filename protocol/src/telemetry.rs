//! Per-tick telemetry frames.
//!
//! The control thread fills these into a preallocated ring without allocating, so they are plain
//! fixed-size `Copy` data: arrays, `f64`, `bool`, enums. Every frame has `tick` (the loop tick it
//! was produced at) and `stamp_ns` (monotonic clock, ns), so loss and latency can be measured.
//! Units are in the field names. Arrays indexed by leg are in the order FL, FR, HL, HR; arrays
//! indexed by joint follow [`Joint::ALL`].
//!
//! JSON writes non-finite floats as `null`, which does not decode back into `f64`: keep the
//! values finite (report a bad reading with its flag, e.g. `ImuFrame::valid`, not with NaN).

use serde::{Deserialize, Serialize};
use std::fmt;

use crate::setpoint::Gait;

/// The four legs, index 0 to 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Leg {
    Fl,
    Fr,
    Hl,
    Hr,
}

impl Leg {
    pub const ALL: [Leg; 4] = [Leg::Fl, Leg::Fr, Leg::Hl, Leg::Hr];

    /// `"fl"`, `"fr"`, `"hl"` or `"hr"`.
    pub const fn name(self) -> &'static str {
        match self {
            Leg::Fl => "fl",
            Leg::Fr => "fr",
            Leg::Hl => "hl",
            Leg::Hr => "hr",
        }
    }

    pub const fn index(self) -> usize {
        self as usize
    }
}

/// The eight joints in PCA9685 channel order (DESIGN.md section 6): index 0 to 7.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Joint {
    FlHip,
    FlKnee,
    FrHip,
    FrKnee,
    HlHip,
    HlKnee,
    HrHip,
    HrKnee,
}

impl Joint {
    pub const ALL: [Joint; 8] = [
        Joint::FlHip,
        Joint::FlKnee,
        Joint::FrHip,
        Joint::FrKnee,
        Joint::HlHip,
        Joint::HlKnee,
        Joint::HrHip,
        Joint::HrKnee,
    ];

    /// e.g. `"fl-hip"`.
    pub const fn name(self) -> &'static str {
        match self {
            Joint::FlHip => "fl-hip",
            Joint::FlKnee => "fl-knee",
            Joint::FrHip => "fr-hip",
            Joint::FrKnee => "fr-knee",
            Joint::HlHip => "hl-hip",
            Joint::HlKnee => "hl-knee",
            Joint::HrHip => "hr-hip",
            Joint::HrKnee => "hr-knee",
        }
    }

    /// Index in [`Joint::ALL`] and in [`JointsFrame::joints`]; also the servo channel by default.
    pub const fn index(self) -> usize {
        self as usize
    }

    pub const fn leg(self) -> Leg {
        Leg::ALL[self.index() / 2]
    }

    pub const fn is_knee(self) -> bool {
        self.index() % 2 == 1
    }

    pub fn from_name(name: &str) -> Option<Joint> {
        Joint::ALL.into_iter().find(|j| j.name() == name)
    }
}

impl fmt::Display for Joint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One joint in one tick.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct JointSample {
    /// What the control law asked for (IK output).
    pub target_rad: f64,
    /// What was sent after joint and speed limits.
    pub commanded_rad: f64,
    /// What the encoder reads.
    pub measured_rad: f64,
    /// Servo pulse width sent, µs.
    pub pulse_us: f64,
    /// A limit clipped `target_rad` to `commanded_rad` this tick.
    pub limited: bool,
}

/// `telemetry/joints`, every tick.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct JointsFrame {
    pub tick: u64,
    pub stamp_ns: u64,
    /// In [`Joint::ALL`] order: FL hip, FL knee, FR hip, FR knee, HL hip, HL knee, HR hip, HR knee.
    pub joints: [JointSample; 8],
}

/// `telemetry/cpg`, every tick: the oscillator state and the foot positions it produced.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct CpgFrame {
    pub tick: u64,
    pub stamp_ns: u64,
    /// The gait whose offsets `offset_rad` is converging to.
    pub gait: Gait,
    /// ω, rad/s.
    pub omega_rad_s: f64,
    /// ω_d, rad/s: 2π × commanded frequency.
    pub omega_desired_rad_s: f64,
    /// Stride amplitude in force, -1.0 to 1.0.
    pub amplitude: f64,
    /// φ_i per leg, rad, in [0, 2π).
    pub phase_rad: [f64; 4],
    /// Φ_i per leg (filtered phase offsets), rad.
    pub offset_rad: [f64; 4],
    /// α_t per leg: the turning stride scale.
    pub turn_alpha: [f64; 4],
    /// Foot x after the low-pass filter and reach clamp (what IK got), m.
    pub foot_x_m: [f64; 4],
    /// Foot y after the low-pass filter and reach clamp (what IK got), m.
    pub foot_y_m: [f64; 4],
    /// Desired foot x from the basis functions, m.
    pub foot_target_x_m: [f64; 4],
    /// Desired foot y from the basis functions, m.
    pub foot_target_y_m: [f64; 4],
    /// The foot was pulled back inside the leg's reach this tick.
    pub reach_clamped: [bool; 4],
    /// The foot's motion was slowed to respect the servo speed limit this tick.
    pub speed_scaled: [bool; 4],
    /// Commands (other than heartbeats) the robot had accepted when this tick read its
    /// mailbox, and when the last of them arrived (monotonic ns, same clock as `stamp_ns`):
    /// the first frame whose `command_seq` counts a command is the tick that applied it.
    pub command_seq: u64,
    pub command_received_ns: u64,
}

/// `telemetry/imu`, every tick.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct ImuFrame {
    pub tick: u64,
    pub stamp_ns: u64,
    /// x, y, z, m/s².
    pub accel_m_s2: [f64; 3],
    /// x, y, z, rad/s.
    pub gyro_rad_s: [f64; 3],
    /// x, y, z, µT.
    pub mag_ut: [f64; 3],
    pub roll_rad: f64,
    pub pitch_rad: f64,
    pub yaw_rad: f64,
    /// False when the IMU could not be read this tick; the other fields then hold the last
    /// good reading (or zeros).
    pub valid: bool,
}

/// `telemetry/limits`, on change and 1 Hz.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct LimitsFrame {
    pub tick: u64,
    pub stamp_ns: u64,
    /// One switch per joint, [`Joint::ALL`] order.
    pub pressed: [bool; 8],
    /// Raw ADC voltage per switch, V.
    pub voltage_v: [f64; 8],
}

/// `telemetry/loop`, 2 Hz: real-time loop health over the last reporting window.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct LoopHealth {
    pub tick: u64,
    pub stamp_ns: u64,
    /// Configured loop rate, Hz.
    pub rate_hz: f64,
    /// Wake-up lateness after the absolute deadline, µs.
    pub lateness_p50_us: f64,
    pub lateness_p99_us: f64,
    pub lateness_max_us: f64,
    /// Time spent computing one tick, µs.
    pub compute_p50_us: f64,
    pub compute_p99_us: f64,
    pub compute_max_us: f64,
    /// Ticks run since start.
    pub ticks: u64,
    /// Ticks that ended after the next deadline, since start.
    pub overruns: u64,
    /// Deadlines skipped because of overruns, since start.
    pub missed_ticks: u64,
    /// I2C errors (retried), since start.
    pub i2c_errors: u64,
    /// SPI errors (retried), since start.
    pub spi_errors: u64,
    /// Telemetry frames dropped because the ring was full, since start.
    pub telemetry_drops: u64,
}
