//! One tick of the robot, in a fixed order: read sensors, take the latest setpoints, safety and
//! watchdog, controller step, limits, write servos, push telemetry.
//!
//! This file holds the loop's state and the tick's order; each stage that reads the loop's
//! private state lives in a child module under `control_loop/` (the flight recorder's capture
//! in `recorder/`, included with `#[path]`), so the state stays private without widening its
//! interface.

use super::mailbox::DesiredState;
use super::mode_requests::{ModeRequestReader, TakenRequests};
use super::record::LoopStatus;
use crate::core::attitude::AttitudeGains;
use crate::core::odometry::{Odometry, StanceWindows, STOCH_HIP_SPACING_M};
use crate::core::params::ControlParams;
use crate::core::{Controller, LegJoints, LEG_COUNT};
use crate::safety::modes::ModeInputs;
use crate::safety::ramp::Pose;
use crate::safety::{
    Actuation, FaultMonitor, LoopEvent, ModeMachine, OperatorWatchdog, SafetyConfig,
};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use stoch_hardware::{RobotHardware, SensorReadings, JOINT_COUNT};
use stoch_protocol::status::Watchdog;
use stoch_protocol::Mode;

// The flight recorder's capture: a child module so it can read the loop's private state.
#[path = "../recorder/capture.rs"]
mod capture;
// The odometry's inputs each tick: a child module for the same reason.
mod odometry_tap;
// The attitude feedback's input each tick: a child module for the same reason.
mod attitude_tap;
// Velocity drive's setpoints each tick: a child module for the same reason.
mod velocity_tap;
// The channels to the network side, made once at start-up.
mod loop_channels;
// The tick's event buffer and its push into the event ring: a child module for the same reason.
mod loop_events;
// Loop timing statistics and the health report: a child module for the same reason.
mod loop_stats;
// The limit gate and the servo write: a child module for the same reason.
mod servo_write;
// The tick's telemetry record: a child module for the same reason.
mod telemetry_push;

pub use loop_channels::{channels, LoopChannels, LoopEnds, StampedEvent, RECORD_RING};
use loop_events::EventBuffer;
pub use loop_stats::LoopStats;

/// When a tick runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TickTiming {
    /// Monotonic wake-up time, ns: the telemetry stamp.
    pub now_ns: u64,
    /// Time since the previous tick's deadline, s (a period, or more after skipped ticks).
    pub dt_s: f64,
}

/// The robot's control loop.
pub struct ControlLoop {
    hardware: Box<dyn RobotHardware>,
    controller: Controller,
    modes: ModeMachine,
    watchdog: OperatorWatchdog,
    faults: FaultMonitor,
    channels: LoopChannels,
    readings: SensorReadings,
    last_commanded: Option<Pose>,
    mode_requests: ModeRequestReader,
    tick: u64,
    start_ns: Option<u64>,
    rate_hz: f64,
    health_every_ticks: u64,
    pub stats: LoopStats,
    recorder: Option<crate::recorder::RecorderTap>,
    /// Dead reckoning from the encoders and the IMU, for `telemetry/odometry` and velocity
    /// drive, which steers by it (so the flight recorder's keyframes carry its state).
    odometry: Odometry,
    stance_windows: StanceWindows,
    /// The attitude feedback law; its memory is in the controller's state (keyframes carry it).
    attitude: AttitudeGains,
    /// The leg-length correction the law asked for this tick, m per leg (for telemetry).
    attitude_correction_m: [f64; LEG_COUNT],
    /// Velocity drive: `cmd/velocity` into frequency, amplitude and turn (control_loop/velocity_tap.rs).
    velocity: crate::core::velocity::VelocityController,
    /// Whether the last tick drove by velocity (entering resets the controller).
    velocity_active: bool,
}

fn measured_pose(readings: &SensorReadings) -> Option<Pose> {
    let joints = &readings.joints;
    joints.iter().all(|j| j.valid).then(|| {
        std::array::from_fn(|leg| {
            LegJoints::new(joints[2 * leg].angle_rad, joints[2 * leg + 1].angle_rad)
        })
    })
}

fn flatten(pose: &Pose) -> [f64; JOINT_COUNT] {
    std::array::from_fn(|j| pose[j / 2].as_array()[j % 2])
}

impl ControlLoop {
    pub fn new(
        controller: Controller,
        safety: &SafetyConfig,
        rate_hz: f64,
        hardware: Box<dyn RobotHardware>,
        channels: LoopChannels,
    ) -> Self {
        let mut modes = ModeMachine::new(safety);
        let params = controller.params();
        let odometry = Odometry::new(params.kinematics, STOCH_HIP_SPACING_M);
        let stance_windows = StanceWindows::new(&params.gaits);
        let attitude = AttitudeGains::new(params, STOCH_HIP_SPACING_M);
        let velocity = crate::core::velocity::VelocityController::new(&params.velocity);
        if safety.start_mode == stoch_protocol::status::RobotMode::Stand {
            modes.queue_start_request(Mode::Stand);
        }
        ControlLoop {
            hardware,
            controller,
            modes,
            watchdog: OperatorWatchdog::new(safety.stand_after_s, safety.sit_after_s),
            faults: FaultMonitor::new(safety),
            channels,
            readings: SensorReadings::default(),
            last_commanded: None,
            mode_requests: ModeRequestReader::default(),
            tick: 0,
            start_ns: None,
            rate_hz,
            health_every_ticks: (rate_hz / 2.0).round().max(1.0) as u64,
            stats: LoopStats::default(),
            recorder: None,
            odometry,
            stance_windows,
            attitude,
            attitude_correction_m: [0.0; LEG_COUNT],
            velocity,
            velocity_active: false,
        }
    }

    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    pub fn params(&self) -> &ControlParams {
        self.controller.params()
    }

    /// Sets the thread to wake after each tick's telemetry push.
    pub fn set_wake(&mut self, thread: std::thread::Thread) {
        self.channels.wake = Some(thread);
    }

    pub fn shutdown_flag(&self) -> Arc<AtomicBool> {
        self.channels.shutdown.clone()
    }

    /// Runs one tick; returns false once a requested shutdown has brought the robot to relax.
    pub fn tick(&mut self, timing: TickTiming) -> bool {
        self.record_keyframe();
        self.tick += 1;
        let start_ns = *self.start_ns.get_or_insert(timing.now_ns);
        let now_s = timing.now_ns.saturating_sub(start_ns) as f64 * 1e-9;
        let mut events = EventBuffer::new();

        let report = self.hardware.read_sensors(timing.dt_s, &mut self.readings);
        self.faults.on_read(&report, &mut |e| events.push(e));
        let stance = self.stance();
        self.update_odometry(timing.dt_s, stance);
        self.update_attitude(timing.dt_s, stance);

        let desired = self.channels.mailbox.latest();
        let (setpoints, velocity) = self.drive_setpoints(&desired, timing.dt_s);
        let requests = self.take_requests(&desired);
        let watchdog = self.update_watchdog(now_s, &desired, &mut events);
        let measured = measured_pose(&self.readings);
        let inputs = ModeInputs {
            now_s,
            dt_s: timing.dt_s,
            requests,
            setpoints,
            measured,
            watchdog,
            faults: self.faults.active(),
            new_faults: self.faults.take_raised(),
            shutdown: self.channels.shutdown.load(Ordering::Relaxed),
        };
        let actuation = self
            .modes
            .tick(&inputs, &mut self.controller, &mut |e| events.push(e));

        let (commanded, limited) = self.gate(actuation, measured, timing.dt_s);
        let servo_frame = commanded.as_ref().map(|pose| self.servo_frame(pose));
        let servo_write_failures = self.actuate(servo_frame.as_ref(), &mut events);
        self.check_tracking(
            actuation,
            commanded.as_ref(),
            measured,
            timing.dt_s,
            &mut events,
        );
        self.hardware.advance_simulation(timing.dt_s);
        self.last_commanded = commanded;

        let status = self.loop_status(&desired, watchdog, velocity, events.overflow);
        self.push_record(
            timing.now_ns,
            actuation,
            commanded.as_ref(),
            servo_frame.as_ref(),
            &limited,
            status,
        );
        self.push_events(timing.now_ns, &events);
        if let Some(thread) = &self.channels.wake {
            thread.unpark();
        }
        let running = !(inputs.shutdown && self.modes.is_relaxed());
        self.record_tick(&capture::TickCapture {
            timing,
            report: &report,
            desired: &desired,
            shutdown: inputs.shutdown,
            servo_write_failures,
            watchdog,
            actuation,
            commanded: commanded.as_ref(),
            servo_frame: servo_frame.as_ref(),
            limited: &limited,
            events: events.len,
            running,
        });
        running
    }
}

/// The tick's stages that only read or update the loop's own state, in the order `tick` calls
/// them.
impl ControlLoop {
    /// This tick's mode requests: the operators' new ones, else a pending start request of the
    /// mode machine's own (a walk asked for while standing up).
    fn take_requests(&mut self, desired: &DesiredState) -> TakenRequests {
        let requests = self.mode_requests.take(&desired.mode_requests);
        if requests.is_empty() {
            if let Some(start) = self.modes.take_start_request() {
                return TakenRequests::one(start);
            }
        }
        requests
    }

    /// The operator watchdog on this tick's heartbeats; a change of its state is an event.
    fn update_watchdog(
        &mut self,
        now_s: f64,
        desired: &DesiredState,
        events: &mut EventBuffer,
    ) -> Watchdog {
        let before = self.watchdog.state();
        let watchdog = self
            .watchdog
            .update(now_s, desired.heartbeats, desired.operator_token);
        if watchdog != before {
            events.push(LoopEvent::Watchdog {
                from: before,
                to: watchdog,
            });
        }
        watchdog
    }

    /// The pose the servos get (none: limp) and which joints the final limit gate changed.
    fn gate(
        &self,
        actuation: Actuation,
        measured: Option<Pose>,
        dt_s: f64,
    ) -> (Option<Pose>, [bool; JOINT_COUNT]) {
        match actuation {
            Actuation::Off => (None, [false; JOINT_COUNT]),
            Actuation::Pose(target) => {
                let (pose, limited) = self.limit_gate(&target, measured, dt_s);
                (Some(pose), limited)
            }
        }
    }

    /// The status this tick publishes.
    fn loop_status(
        &self,
        desired: &DesiredState,
        watchdog: Watchdog,
        velocity: Option<crate::core::velocity::VelocityTarget>,
        overflowed_events: u64,
    ) -> LoopStatus {
        LoopStatus {
            mode: self.modes.mode(),
            estop_latched: self.modes.estop_latched(),
            setpoints: desired.setpoints,
            applied: self.modes.applied(),
            faults: self.faults.active(),
            watchdog,
            command_seq: desired.command_seq,
            command_received_ns: desired.command_received_ns,
            holder_epoch: desired.holder_epoch,
            dropped_events: self.channels.dropped_events + overflowed_events,
            velocity,
        }
    }
}
