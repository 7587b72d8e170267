//! What the loop hands the network side each tick: fixed-size, `Copy`, preallocated in a ring.

use crate::safety::FaultSet;
use stoch_protocol::status::{RobotMode, Watchdog};
use stoch_protocol::telemetry::{CpgFrame, ImuFrame, JointsFrame, LimitsFrame, LoopHealth};
use stoch_protocol::Setpoints;

/// The loop's view of the robot's state, from which the network side builds `status`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoopStatus {
    pub mode: RobotMode,
    pub estop_latched: bool,
    /// The setpoints the loop used this tick.
    pub setpoints: Setpoints,
    pub faults: FaultSet,
    pub watchdog: Watchdog,
    /// The mailbox's command count at this tick, and when that command arrived (monotonic ns).
    pub command_seq: u64,
    pub command_received_ns: u64,
}

/// One tick's telemetry.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TickRecord {
    pub tick: u64,
    pub stamp_ns: u64,
    pub joints: JointsFrame,
    pub cpg: CpgFrame,
    pub imu: ImuFrame,
    pub limits: LimitsFrame,
    /// Present at 2 Hz: the timing of the last reporting window.
    pub health: Option<LoopHealth>,
    pub status: LoopStatus,
}
