//! The loop's side of the flight recorder: a keyframe of its whole state now and then, and one
//! [`TickFrame`] per tick, pushed into wait-free rings the recorder thread drains. A child
//! module of `runtime::control_loop` (included there with `#[path]`), so it reads the loop's
//! state without widening its fields; nothing here allocates or blocks.

use super::{flatten, ControlLoop, TickTiming};
use crate::core::params::ServoFrame;
use crate::recorder::frame::{read_error_mask, LoopSnapshot, TickFrame, TickInput, TickResult};
use crate::recorder::RecorderTap;
use crate::runtime::mailbox::DesiredState;
use crate::safety::ramp::Pose;
use crate::safety::Actuation;
use stoch_hardware::{ReadReport, JOINT_COUNT};
use stoch_protocol::status::Watchdog;

/// What [`ControlLoop::tick`] hands the recorder at the end of a tick.
pub(super) struct TickCapture<'a> {
    pub timing: TickTiming,
    pub report: &'a ReadReport,
    pub desired: &'a DesiredState,
    pub shutdown: bool,
    pub servo_write_failures: u8,
    pub watchdog: Watchdog,
    pub actuation: Actuation,
    pub commanded: Option<&'a Pose>,
    pub servo_frame: Option<&'a ServoFrame>,
    pub limited: &'a [bool; JOINT_COUNT],
    pub events: usize,
    pub running: bool,
}

impl ControlLoop {
    /// Starts feeding the flight recorder (see [`crate::recorder::tap`]).
    pub fn set_recorder(&mut self, tap: RecorderTap) {
        self.recorder = Some(tap);
    }

    /// Frames and keyframes the recorder thread was too slow to take.
    pub fn recorder_drops(&self) -> u64 {
        self.recorder.as_ref().map_or(0, |t| t.dropped)
    }

    /// The loop's whole state between two ticks (no allocation: every part is heap-free).
    pub fn snapshot(&self) -> LoopSnapshot {
        LoopSnapshot {
            tick: self.tick,
            start_ns: self.start_ns,
            last_commanded: self.last_commanded,
            mode_requests: self.mode_requests,
            controller: self.controller.state(),
            modes: self.modes.snapshot(),
            watchdog: self.watchdog,
            faults: self.faults.clone(),
            odometry: self.odometry.state(),
            velocity: self.velocity.state(),
            velocity_active: self.velocity_active,
        }
    }

    /// Puts back a state taken by [`ControlLoop::snapshot`] (replay starts from one).
    pub fn restore(&mut self, snapshot: &LoopSnapshot) {
        self.tick = snapshot.tick;
        self.start_ns = snapshot.start_ns;
        self.last_commanded = snapshot.last_commanded;
        self.mode_requests = snapshot.mode_requests;
        self.controller.restore(&snapshot.controller);
        self.modes.restore(&snapshot.modes);
        self.watchdog = snapshot.watchdog;
        self.faults.clone_from(&snapshot.faults);
        self.odometry.restore(&snapshot.odometry);
        self.velocity.restore(&snapshot.velocity);
        self.velocity_active = snapshot.velocity_active;
    }

    /// Before a tick: a keyframe every `keyframe_every_ticks`, and one before the first tick.
    pub(super) fn record_keyframe(&mut self) {
        let due = self
            .recorder
            .as_ref()
            .is_some_and(|t| self.tick.is_multiple_of(t.keyframe_every_ticks));
        if due {
            let snapshot = self.snapshot();
            if let Some(tap) = &mut self.recorder {
                if tap.keyframes.push(snapshot).is_err() {
                    tap.dropped += 1;
                }
            }
        }
    }

    /// After a tick: its inputs and outputs.
    pub(super) fn record_tick(&mut self, c: &TickCapture) {
        let Some(tap) = &mut self.recorder else {
            return;
        };
        let frame = TickFrame {
            tick: self.tick,
            input: TickInput {
                now_ns: c.timing.now_ns,
                dt_s: c.timing.dt_s,
                readings: self.readings,
                read_errors: read_error_mask(c.report),
                desired: *c.desired,
                shutdown: c.shutdown,
                servo_write_failures: c.servo_write_failures,
            },
            result: TickResult {
                mode: self.modes.mode(),
                estop_latched: self.modes.estop_latched(),
                watchdog: c.watchdog,
                faults: self.faults.active(),
                target_rad: match c.actuation {
                    Actuation::Pose(pose) => Some(flatten(&pose)),
                    Actuation::Off => None,
                },
                commanded_rad: c.commanded.map(flatten),
                counts: c.servo_frame.map(|f| f.counts),
                limited: *c.limited,
                events: u8::try_from(c.events).unwrap_or(u8::MAX),
                running: c.running,
            },
        };
        if tap.frames.push(frame).is_err() {
            tap.dropped += 1;
        }
    }
}
