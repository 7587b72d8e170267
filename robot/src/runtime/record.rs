//! What the loop hands the network side each tick: fixed-size, `Copy`, preallocated in a ring.

use crate::core::odometry::OdometryEstimate;
use crate::safety::FaultSet;
use stoch_hardware::sim::GroundTruth;
use stoch_protocol::status::{RobotMode, Watchdog};
use stoch_protocol::telemetry::{
    BodyFrame, CpgFrame, ImuFrame, JointsFrame, LimitsFrame, LoopHealth, OdometryFrame,
};
use stoch_protocol::Setpoints;

/// The loop's view of the robot's state, from which the network side builds `status`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LoopStatus {
    pub mode: RobotMode,
    pub estop_latched: bool,
    /// The setpoints asked for (the mailbox's) at this tick.
    pub setpoints: Setpoints,
    /// The setpoints the loop applied (zero stride during a stop; see `ModeMachine::applied`).
    pub applied: Setpoints,
    pub faults: FaultSet,
    pub watchdog: Watchdog,
    /// The mailbox's command count at this tick, and when that command arrived (monotonic ns).
    pub command_seq: u64,
    pub command_received_ns: u64,
    /// The mailbox's control epoch at this tick: whose lease `watchdog` is about.
    pub holder_epoch: u64,
    /// Loop events dropped since start (a tick's buffer or the event ring was full).
    pub dropped_events: u64,
    /// The velocity command the loop drove by this tick (`None`: setpoints drive, or the bound
    /// gait has no velocity map).
    pub velocity: Option<crate::core::velocity::VelocityTarget>,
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
    /// The robot's own motion estimate (never the ground truth below).
    pub odometry: OdometryFrame,
    /// Present at 2 Hz: the timing of the last reporting window.
    pub health: Option<LoopHealth>,
    pub status: LoopStatus,
    /// Simulation only (the physics plant): the body's ground truth, for `telemetry/body`.
    pub body: Option<BodyFrame>,
}

/// The wire form of a simulated body's ground truth at a tick (`Copy`: no allocation).
pub fn body_frame(tick: u64, stamp_ns: u64, truth: &GroundTruth) -> BodyFrame {
    BodyFrame {
        tick,
        stamp_ns,
        position_m: truth.position_m,
        velocity_m_s: truth.velocity_m_s,
        roll_rad: truth.roll_rad,
        pitch_rad: truth.pitch_rad,
        yaw_rad: truth.yaw_rad,
        yaw_rate_rad_s: truth.yaw_rate_rad_s,
        contacts: truth.contacts,
        torque_n_m: truth.torque_n_m,
    }
}

/// The wire form of the odometry's estimate at a tick.
pub fn odometry_frame(tick: u64, stamp_ns: u64, estimate: &OdometryEstimate) -> OdometryFrame {
    OdometryFrame {
        tick,
        stamp_ns,
        position_m: estimate.position_m,
        yaw_rad: estimate.yaw_rad,
        velocity_m_s: estimate.velocity_m_s,
        yaw_rate_rad_s: estimate.yaw_rate_rad_s,
        distance_m: estimate.distance_m,
        stance: estimate.stance,
    }
}
