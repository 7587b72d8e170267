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

use crate::setpoint::Gait;

pub use crate::body::{Joint, Leg};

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
///
/// The CPG runs only in walk mode. Outside it `omega_rad_s` and `omega_desired_rad_s` are 0,
/// `phase_rad` and `offset_rad` hold where it will resume, and the foot fields (both the
/// filtered and the target ones) are where the feet are now: the commanded pose, or the
/// measured one when relaxed.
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
    /// The leg-length correction the attitude feedback asks for per leg, m (positive: the leg
    /// extends; docs/control-law.md, section Attitude feedback). 0 with the feedback off or
    /// outside walk mode. Appended in a later v1 revision (a first-revision postcard reader ignores it; a
    /// JSON frame without it reads as 0).
    #[serde(default)]
    pub attitude_correction_m: [f64; 4],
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

/// `telemetry/body`, every tick, **simulation only**: the physics plant's ground truth of the
/// trunk, which no real robot can measure (a robot on hardware never publishes it).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct BodyFrame {
    pub tick: u64,
    pub stamp_ns: u64,
    /// The point midway between the hip axes, world frame: x forward at start, y left, z up, m.
    pub position_m: [f64; 3],
    /// Its velocity, world frame, m/s.
    pub velocity_m_s: [f64; 3],
    pub roll_rad: f64,
    pub pitch_rad: f64,
    pub yaw_rad: f64,
    /// About the world's z axis, rad/s.
    pub yaw_rate_rad_s: f64,
    /// Foot on the ground, FL FR HL HR.
    pub contacts: [bool; 4],
    /// Torque each servo applies, joint order (a knee's acts on the shank's absolute angle), N·m.
    pub torque_n_m: [f64; 8],
}

/// `telemetry/odometry`, every tick: where the robot thinks it is, from its own sensors only (leg
/// kinematics of the stance feet, the gyro and the IMU's roll and pitch), never from the
/// simulation's ground truth. Start frame: the robot's position and heading when the loop
/// started, x forward, y left. The estimate keeps integrating across modes; it is reset only
/// when the robot (re)starts.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct OdometryFrame {
    pub tick: u64,
    pub stamp_ns: u64,
    /// The point midway between the hip axes, start frame: x, y, m.
    pub position_m: [f64; 2],
    /// Heading in the start frame, rad, in [-π, π] (positive: turned left).
    pub yaw_rad: f64,
    /// Velocity over the ground in the body's heading frame: forward, left, m/s.
    pub velocity_m_s: [f64; 2],
    /// Rate of the heading, rad/s (positive: turning left).
    pub yaw_rate_rad_s: f64,
    /// Path length travelled since start, m, in chords of 5 cm so that the sway within a
    /// stride does not add to it (the denominator of drift figures).
    pub distance_m: f64,
    /// The legs whose kinematics made this tick's velocity, FL FR HL HR; none: the velocity
    /// is the last estimate, decaying.
    pub stance: [bool; 4],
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
