//! The tick's output stage: the final limit gate on whatever pose the mode asked for, the
//! servo frame for the gated pose, the servo write with its one retry, and the stuck-joint
//! check of what was asked and sent against the encoders. A child module of
//! `control_loop`, so it reads the loop's private state without widening its interface.
//! Nothing here allocates.

use super::{flatten, ControlLoop, EventBuffer};
use crate::core::params::ServoFrame;
use crate::safety::faults::Tracking;
use crate::safety::modes::Actuation;
use crate::safety::ramp::Pose;
use stoch_hardware::{RobotHardware, JOINT_COUNT};

impl ControlLoop {
    /// The last line of defence: joint box, branch and servo speed, whatever the mode asked for,
    /// and the lead over the measured angle when that limit is on (the pipeline then runs again,
    /// so the box, branch and speed hold on what is sent).
    pub(super) fn limit_gate(
        &self,
        target: &Pose,
        measured: Option<Pose>,
        dt_s: f64,
    ) -> (Pose, [bool; JOINT_COUNT]) {
        let limits = &self.controller.params().limits;
        let previous = self.last_commanded.or(measured).unwrap_or(*target);
        let mut flags = [false; JOINT_COUNT];
        let pose = std::array::from_fn(|leg| {
            let out =
                limits.apply_with_lead(target[leg], previous[leg], measured.map(|m| m[leg]), dt_s);
            let limited = out.joint_limited || out.rate_limited;
            flags[2 * leg] = limited;
            flags[2 * leg + 1] = limited;
            out.joints
        });
        (pose, flags)
    }

    /// The stuck-joint check on this tick's commands: what the mode asked for, before the gate
    /// (the lead limit keeps what is sent near the measured angle, so a jammed joint would never
    /// look far behind that), and what the gate sent, held to the lead only when the gate could
    /// hold (a full measured pose).
    pub(super) fn check_tracking(
        &mut self,
        actuation: Actuation,
        sent: Option<&Pose>,
        measured: Option<Pose>,
        dt_s: f64,
        events: &mut EventBuffer,
    ) {
        let asked = match actuation {
            Actuation::Pose(target) => Some(flatten(&target)),
            Actuation::Off => None,
        };
        let sent = sent.map(flatten);
        let lead_rad = match measured {
            Some(_) => self.controller.params().limits.max_lead_rad,
            None => 0.0,
        };
        let tracking = asked
            .as_ref()
            .zip(sent.as_ref())
            .map(|(asked, sent)| Tracking {
                asked,
                sent,
                lead_rad,
            });
        self.faults
            .on_tracking(tracking, &self.readings.joints, dt_s, &mut |e| {
                events.push(e)
            });
    }

    /// Pulses and counts for the commanded pose, computed once per tick: while walking and the
    /// final gate left the controller's joints as they were, the controller's own counts.
    pub(super) fn servo_frame(&self, pose: &Pose) -> ServoFrame {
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
    pub(super) fn actuate(&mut self, frame: Option<&ServoFrame>, events: &mut EventBuffer) -> u8 {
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
}
