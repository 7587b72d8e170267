//! One tick of the robot, in a fixed order: read sensors, take the latest setpoints, safety and
//! watchdog, controller step, limits, write servos, push telemetry.

use super::health::Histogram;
use super::mailbox::{mailbox, DesiredState, MailboxReader, MailboxWriter};
use super::mode_requests::{ModeRequestReader, TakenRequests};
use super::record::{LoopStatus, TickRecord};
use crate::core::attitude::AttitudeGains;
use crate::core::odometry::{Odometry, StanceWindows, STOCH_HIP_SPACING_M};
use crate::core::params::{ControlParams, ServoFrame};
use crate::core::{Controller, LegJoints, LEG_COUNT};
use crate::safety::modes::ModeInputs;
use crate::safety::ramp::Pose;
use crate::safety::{
    Actuation, FaultMonitor, LoopEvent, ModeMachine, OperatorWatchdog, SafetyConfig,
};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use stoch_hardware::{RobotHardware, SensorReadings, JOINT_COUNT};
use stoch_protocol::telemetry::{JointSample, LoopHealth};
use stoch_protocol::Mode;

// The flight recorder's capture: a child module so it can read the loop's private state.
#[path = "../recorder/capture.rs"]
mod capture;
// The odometry's inputs each tick: a child module for the same reason.
#[path = "odometry_tap.rs"]
mod odometry_tap;
// The attitude feedback's input each tick: a child module for the same reason.
#[path = "attitude_tap.rs"]
mod attitude_tap;
// Velocity drive's setpoints each tick: a child module for the same reason.
#[path = "velocity_tap.rs"]
mod velocity_tap;

/// An event with the tick and time it happened at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StampedEvent {
    pub tick: u64,
    pub stamp_ns: u64,
    pub event: LoopEvent,
}

/// The loop's ends of its channels.
pub struct LoopChannels {
    pub mailbox: MailboxReader,
    pub records: rtrb::Producer<TickRecord>,
    pub events: rtrb::Producer<StampedEvent>,
    pub shutdown: Arc<AtomicBool>,
    /// Telemetry records dropped because the ring was full.
    pub telemetry_drops: u64,
    /// Loop events dropped: more in one tick than its buffer holds, or the event ring full.
    pub dropped_events: u64,
    /// The network thread to wake after pushing (unpark is a futex wake, no lock).
    pub wake: Option<std::thread::Thread>,
}

/// The network side's ends.
pub struct LoopEnds {
    pub mailbox: MailboxWriter,
    pub records: rtrb::Consumer<TickRecord>,
    pub events: rtrb::Consumer<StampedEvent>,
    pub shutdown: Arc<AtomicBool>,
}

/// Telemetry ring length: 5 s at 50 Hz, half a second at 1 kHz.
pub const RECORD_RING: usize = 512;
const EVENT_RING: usize = 256;

/// Creates the channels between a loop and its network side.
pub fn channels(initial: DesiredState) -> (LoopChannels, LoopEnds) {
    let (mailbox_writer, mailbox_reader) = mailbox(initial);
    let (record_tx, record_rx) = rtrb::RingBuffer::new(RECORD_RING);
    let (event_tx, event_rx) = rtrb::RingBuffer::new(EVENT_RING);
    let shutdown = Arc::new(AtomicBool::new(false));
    let loop_side = LoopChannels {
        mailbox: mailbox_reader,
        records: record_tx,
        events: event_tx,
        shutdown: shutdown.clone(),
        telemetry_drops: 0,
        dropped_events: 0,
        wake: None,
    };
    let net_side = LoopEnds {
        mailbox: mailbox_writer,
        records: record_rx,
        events: event_rx,
        shutdown,
    };
    (loop_side, net_side)
}

/// When a tick runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TickTiming {
    /// Monotonic wake-up time, ns: the telemetry stamp.
    pub now_ns: u64,
    /// Time since the previous tick's deadline, s (a period, or more after skipped ticks).
    pub dt_s: f64,
}

/// Events of one tick, gathered without allocating.
struct EventBuffer {
    events: [Option<LoopEvent>; 32],
    len: usize,
    /// Events that did not fit (counted in `dropped_events`).
    overflow: u64,
}

impl EventBuffer {
    fn new() -> Self {
        EventBuffer {
            events: [None; 32],
            len: 0,
            overflow: 0,
        }
    }

    fn push(&mut self, event: LoopEvent) {
        match self.events.get_mut(self.len) {
            Some(slot) => {
                *slot = Some(event);
                self.len += 1;
            }
            None => self.overflow += 1,
        }
    }
}

/// Loop timing kept for `telemetry/loop` and the benchmark.
#[derive(Clone, Debug, Default)]
pub struct LoopStats {
    pub lateness: Histogram,
    pub compute: Histogram,
    pub lateness_total: Histogram,
    pub compute_total: Histogram,
    pub overruns: u64,
    pub missed_ticks: u64,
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
    /// Velocity drive: `cmd/velocity` into frequency, amplitude and turn (velocity_tap.rs).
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
        self.update_odometry(timing.dt_s);
        self.update_attitude(timing.dt_s);

        let desired = self.channels.mailbox.latest();
        let (setpoints, velocity) = self.drive_setpoints(&desired, timing.dt_s);
        let mut requests = self.mode_requests.take(&desired.mode_requests);
        if requests.is_empty() {
            if let Some(start) = self.modes.take_start_request() {
                requests = TakenRequests::one(start);
            }
        }

        let watchdog_before = self.watchdog.state();
        let watchdog = self
            .watchdog
            .update(now_s, desired.heartbeats, desired.operator_token);
        if watchdog != watchdog_before {
            events.push(LoopEvent::Watchdog {
                from: watchdog_before,
                to: watchdog,
            });
        }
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

        let (commanded, limited) = match actuation {
            Actuation::Off => (None, [false; JOINT_COUNT]),
            Actuation::Pose(target) => {
                let (pose, limited) = self.limit_gate(&target, measured, timing.dt_s);
                (Some(pose), limited)
            }
        };
        let servo_frame = commanded.as_ref().map(|pose| self.servo_frame(pose));
        let servo_write_failures = self.actuate(servo_frame.as_ref(), &mut events);
        let commanded_flat = commanded.as_ref().map(flatten);
        self.faults.on_tracking(
            commanded_flat.as_ref(),
            &self.readings.joints,
            timing.dt_s,
            &mut |e| events.push(e),
        );
        self.hardware.advance_simulation(timing.dt_s);
        self.last_commanded = commanded;

        let status = LoopStatus {
            mode: self.modes.mode(),
            estop_latched: self.modes.estop_latched(),
            setpoints: desired.setpoints,
            applied: self.modes.applied(),
            faults: self.faults.active(),
            watchdog,
            command_seq: desired.command_seq,
            command_received_ns: desired.command_received_ns,
            holder_epoch: desired.holder_epoch,
            dropped_events: self.channels.dropped_events + events.overflow,
            velocity,
        };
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

    /// The last line of defence: joint box, branch and servo speed, whatever the mode asked for.
    fn limit_gate(
        &self,
        target: &Pose,
        measured: Option<Pose>,
        dt_s: f64,
    ) -> (Pose, [bool; JOINT_COUNT]) {
        let limits = &self.controller.params().limits;
        let previous = self.last_commanded.or(measured).unwrap_or(*target);
        let mut flags = [false; JOINT_COUNT];
        let pose = std::array::from_fn(|leg| {
            let out = limits.apply(target[leg], previous[leg], dt_s);
            let limited = out.joint_limited || out.rate_limited;
            flags[2 * leg] = limited;
            flags[2 * leg + 1] = limited;
            out.joints
        });
        (pose, flags)
    }

    /// Pulses and counts for the commanded pose, computed once per tick: while walking and the
    /// final gate left the controller's joints as they were, the controller's own counts.
    fn servo_frame(&self, pose: &Pose) -> ServoFrame {
        let out = self.controller.output();
        let walking = self.modes.mode() == stoch_protocol::status::RobotMode::Walk;
        if walking && out.legs.iter().zip(pose).all(|(l, p)| l.commanded == *p) {
            ServoFrame {
                pulses_us: out.pulses_us(),
                counts: out.servo_counts(),
            }
        } else {
            self.controller.params().servo_frame(pose)
        }
    }

    /// Writes the servos (or relaxes them), retrying a failed transaction once; returns the
    /// transactions that failed (0 to 2).
    fn actuate(&mut self, frame: Option<&ServoFrame>, events: &mut EventBuffer) -> u8 {
        let attempt = |hw: &mut Box<dyn RobotHardware>| match frame {
            Some(f) => hw.write_servo_counts(&f.counts).is_ok(),
            None => hw.relax().is_ok(),
        };
        let first_ok = attempt(&mut self.hardware);
        let ok = first_ok || attempt(&mut self.hardware);
        let attempts = if ok { 1 } else { 2 };
        self.faults
            .on_servo_write(attempts, ok, &mut |e| events.push(e));
        u8::from(!first_ok) + u8::from(!ok)
    }

    fn push_record(
        &mut self,
        stamp_ns: u64,
        actuation: Actuation,
        commanded: Option<&Pose>,
        servo_frame: Option<&ServoFrame>,
        limited: &[bool; JOINT_COUNT],
        status: LoopStatus,
    ) {
        let mut record = TickRecord {
            tick: self.tick,
            stamp_ns,
            status,
            ..TickRecord::default()
        };
        self.fill_joints(&mut record, actuation, commanded, servo_frame, limited);
        self.fill_cpg(&mut record);
        record.cpg.command_seq = status.command_seq;
        record.cpg.command_received_ns = status.command_received_ns;
        self.fill_sensors(&mut record);
        record.odometry =
            super::record::odometry_frame(self.tick, stamp_ns, self.odometry.estimate());
        record.body = self
            .hardware
            .ground_truth()
            .map(|truth| super::record::body_frame(self.tick, stamp_ns, &truth));
        if self.tick.is_multiple_of(self.health_every_ticks) {
            record.health = Some(self.health(stamp_ns));
        }
        if self.channels.records.push(record).is_err() {
            self.channels.telemetry_drops += 1;
        }
    }

    fn fill_joints(
        &self,
        record: &mut TickRecord,
        actuation: Actuation,
        commanded: Option<&Pose>,
        servo_frame: Option<&ServoFrame>,
        limited: &[bool; JOINT_COUNT],
    ) {
        let target = match actuation {
            Actuation::Pose(pose) => Some(flatten(&pose)),
            Actuation::Off => None,
        };
        let commanded = commanded.map(flatten);
        record.joints.tick = self.tick;
        record.joints.stamp_ns = record.stamp_ns;
        for (j, sample) in record.joints.joints.iter_mut().enumerate() {
            let measured_rad = self.readings.joints[j].angle_rad;
            let commanded_rad = commanded.map_or(measured_rad, |c| c[j]);
            *sample = JointSample {
                target_rad: target.map_or(measured_rad, |t| t[j]),
                commanded_rad,
                measured_rad,
                pulse_us: servo_frame.map_or(0.0, |f| f.pulses_us[j]),
                limited: limited[j],
            };
        }
    }

    /// The CPG's state while walking: the filtered feet (what IK got) and the basis targets.
    /// Outside walk the CPG does not run: ω and ω_d are 0, phases and offsets are where it will
    /// resume, and both foot fields are where the feet are now (the commanded pose, or the
    /// measured one when relaxed), so no client plots a stale gait as if it were live.
    fn fill_cpg(&self, record: &mut TickRecord) {
        let out = self.controller.output();
        let cpg = &mut record.cpg;
        cpg.tick = self.tick;
        cpg.stamp_ns = record.stamp_ns;
        cpg.gait = out.setpoints.gait;
        let walking = self.modes.mode() == stoch_protocol::status::RobotMode::Walk;
        cpg.omega_rad_s = if walking { out.omega_rad_s } else { 0.0 };
        cpg.omega_desired_rad_s = if walking {
            out.omega_desired_rad_s
        } else {
            0.0
        };
        cpg.amplitude = out.setpoints.amplitude;
        cpg.attitude_correction_m = if walking {
            self.attitude_correction_m
        } else {
            [0.0; LEG_COUNT]
        };
        let kin = &self.controller.params().kinematics;
        let pose_now = self
            .last_commanded
            .or_else(|| measured_pose(&self.readings));
        for (leg, l) in out.legs.iter().enumerate().take(LEG_COUNT) {
            cpg.phase_rad[leg] = l.phase_rad;
            cpg.offset_rad[leg] = l.offset_rad;
            cpg.turn_alpha[leg] = l.turn_alpha;
            let (foot, target) = match (walking, pose_now) {
                (true, _) | (false, None) => (l.filtered_foot, l.desired_foot),
                (false, Some(pose)) => {
                    let now = kin.forward(pose[leg]);
                    (now, now)
                }
            };
            cpg.foot_x_m[leg] = foot.x_m;
            cpg.foot_y_m[leg] = foot.y_m;
            cpg.foot_target_x_m[leg] = target.x_m;
            cpg.foot_target_y_m[leg] = target.y_m;
            cpg.reach_clamped[leg] = walking && l.flags.reach_clamped;
            cpg.speed_scaled[leg] = walking && l.flags.speed_scaled;
        }
    }

    fn fill_sensors(&self, record: &mut TickRecord) {
        let imu = &self.readings.imu;
        let frame = &mut record.imu;
        frame.tick = self.tick;
        frame.stamp_ns = record.stamp_ns;
        frame.accel_m_s2 = imu.accel_mps2;
        frame.gyro_rad_s = imu.gyro_rad_s;
        frame.mag_ut = imu.mag_ut;
        frame.roll_rad = imu.roll_rad;
        frame.pitch_rad = imu.pitch_rad;
        frame.yaw_rad = imu.yaw_rad;
        frame.valid = imu.valid;
        record.limits.tick = self.tick;
        record.limits.stamp_ns = record.stamp_ns;
        for (j, limit) in self.readings.limits.iter().enumerate() {
            record.limits.pressed[j] = limit.pressed;
            record.limits.voltage_v[j] = limit.voltage_v;
        }
    }

    /// Loop health over the window since the last report; clears the window.
    fn health(&mut self, stamp_ns: u64) -> LoopHealth {
        let s = &mut self.stats;
        let health = LoopHealth {
            tick: self.tick,
            stamp_ns,
            rate_hz: self.rate_hz,
            lateness_p50_us: s.lateness.quantile_us(0.5),
            lateness_p99_us: s.lateness.quantile_us(0.99),
            lateness_max_us: s.lateness.max_us(),
            compute_p50_us: s.compute.quantile_us(0.5),
            compute_p99_us: s.compute.quantile_us(0.99),
            compute_max_us: s.compute.max_us(),
            ticks: self.tick,
            overruns: s.overruns,
            missed_ticks: s.missed_ticks,
            i2c_errors: self.faults.i2c_errors,
            spi_errors: self.faults.spi_errors,
            telemetry_drops: self.channels.telemetry_drops,
        };
        s.lateness.clear();
        s.compute.clear();
        health
    }

    fn push_events(&mut self, stamp_ns: u64, events: &EventBuffer) {
        self.channels.dropped_events += events.overflow;
        for event in events.events[..events.len].iter().flatten() {
            let stamped = StampedEvent {
                tick: self.tick,
                stamp_ns,
                event: *event,
            };
            if self.channels.events.push(stamped).is_err() {
                self.channels.dropped_events += 1;
            }
        }
    }
}
