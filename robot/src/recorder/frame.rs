//! What the flight recorder keeps of one tick: every input the loop took (so replay can feed
//! them back) and the outputs that say what it did (so replay can check them), plus the
//! keyframe a recording starts from. All `Copy` or heap-free, so the loop fills them without
//! allocating.

use crate::core::controller::ControllerState;
use crate::core::odometry::OdometryState;
use crate::core::velocity::VelocityState;
use crate::runtime::mailbox::DesiredState;
use crate::runtime::mode_requests::ModeRequestReader;
use crate::safety::modes::ModeState;
use crate::safety::ramp::Pose;
use crate::safety::{FaultMonitor, FaultSet, OperatorWatchdog};
use serde::{Deserialize, Serialize};
use stoch_hardware::{HwError, ReadReport, SensorReadings, JOINT_COUNT};
use stoch_protocol::status::{RobotMode, Watchdog};

/// Bits of [`read_error_mask`]: the encoder bus, then encoders 0 to 7, the IMU, the
/// magnetometer and the two limit-switch ADCs. The fault monitor looks only at which devices
/// failed, never at the error's details, so which ones failed is all replay needs.
const ENCODER_BUS_BIT: u32 = 0;
const ENCODER_BITS: u32 = 1;
const IMU_BIT: u32 = 9;
const MAG_BIT: u32 = 10;
const ADC_BITS: u32 = 11;

/// Which devices failed in one sensor read.
pub fn read_error_mask(report: &ReadReport) -> u16 {
    let bit = |failed: bool, n: u32| u16::from(failed) << n;
    let mut mask = bit(report.encoder_bus.is_some(), ENCODER_BUS_BIT)
        | bit(report.imu.is_some(), IMU_BIT)
        | bit(report.magnetometer.is_some(), MAG_BIT);
    for (j, e) in report.encoders.iter().enumerate() {
        mask |= bit(e.is_some(), ENCODER_BITS + j as u32);
    }
    for (a, e) in report.limit_adcs.iter().enumerate() {
        mask |= bit(e.is_some(), ADC_BITS + a as u32);
    }
    mask
}

/// A read report with an error wherever `mask` says a device failed.
pub fn report_from_mask(mask: u16) -> ReadReport {
    let replayed = HwError::InvalidSetting {
        what: "an error replayed from a flight recording",
    };
    let at = |n: u32| (mask >> n & 1 == 1).then_some(replayed);
    ReadReport {
        encoder_bus: at(ENCODER_BUS_BIT),
        encoders: std::array::from_fn(|j| at(ENCODER_BITS + j as u32)),
        imu: at(IMU_BIT),
        magnetometer: at(MAG_BIT),
        limit_adcs: std::array::from_fn(|a| at(ADC_BITS + a as u32)),
    }
}

/// Everything one tick took in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TickInput {
    /// Monotonic wake-up time, ns.
    pub now_ns: u64,
    pub dt_s: f64,
    /// Stored as the hardware's own type (serde-derived in `stoch_hardware`).
    pub readings: SensorReadings,
    /// Which devices failed in this tick's read (see [`read_error_mask`]).
    pub read_errors: u16,
    /// The mailbox as the loop read it: setpoints, mode requests, heartbeats, token.
    pub desired: DesiredState,
    pub shutdown: bool,
    /// Servo-board transactions that failed this tick (0, 1 with the retry succeeding, or 2).
    pub servo_write_failures: u8,
}

/// What one tick did: enough to tell whether a replay did the same.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TickResult {
    pub mode: RobotMode,
    pub estop_latched: bool,
    pub watchdog: Watchdog,
    pub faults: FaultSet,
    /// The pose the mode asked for, before the loop's final limit gate (None: outputs off).
    pub target_rad: Option<[f64; JOINT_COUNT]>,
    /// The pose sent to the servos.
    pub commanded_rad: Option<[f64; JOINT_COUNT]>,
    /// The PCA9685 counts written (None: relaxed).
    pub counts: Option<[u16; JOINT_COUNT]>,
    /// Joints the final gate limited.
    pub limited: [bool; JOINT_COUNT],
    /// Events the tick raised.
    pub events: u8,
    /// False once a shutdown has brought the robot to relax (the loop then ends).
    pub running: bool,
}

/// One tick: its number, inputs and outputs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TickFrame {
    pub tick: u64,
    pub input: TickInput,
    pub result: TickResult,
}

/// The whole state of the loop between two ticks: a recording starts from one, so replay does
/// not need the run from its start. `tick` is the number of ticks run before it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoopSnapshot {
    pub tick: u64,
    pub start_ns: Option<u64>,
    pub last_commanded: Option<Pose>,
    pub mode_requests: ModeRequestReader,
    pub controller: ControllerState,
    pub modes: ModeState,
    pub watchdog: OperatorWatchdog,
    pub faults: FaultMonitor,
    /// Velocity drive reads the odometry and keeps a PI state: both steer the gait.
    pub odometry: OdometryState,
    pub velocity: VelocityState,
    pub velocity_active: bool,
}
