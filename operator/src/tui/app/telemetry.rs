//! What the robots say, taken into the state: a sample from the driven robot updates the link,
//! the latest frame of its kind and the plots' history; its events go to the log (a rejection
//! of our command puts back what is in force); `info` round trips time the link. Samples from
//! robots not driven are dropped.

use std::time::Duration;

use stoch_protocol::{Event, EventKind, Message, Status};

use super::{App, Link};
use crate::tui::event::{LogLine, LogSource};

impl App {
    /// A decoded sample from `robot`, received at `at`.
    pub(super) fn on_message(&mut self, robot: &str, message: Message, at: Duration) {
        self.now = self.now.max(at);
        if let Message::Status(status) = &message {
            self.confirm_estop(robot, status, at);
        }
        if self.robot.as_deref() == Some(robot) {
            self.take_message(message, at);
        }
    }

    /// An `info?brief` round trip to `robot`: `None` when it timed out.
    pub(super) fn on_rtt(&mut self, robot: &str, rtt: Option<Duration>, at: Duration) {
        self.now = self.now.max(at);
        if self.robot.as_deref() == Some(robot) {
            self.link.rtt_timed_out = rtt.is_none();
            if rtt.is_some() {
                self.link.rtt = rtt;
            }
        }
    }

    /// A sample from the driven robot.
    fn take_message(&mut self, message: Message, at: Duration) {
        let telemetry = |link: &mut Link| link.last_telemetry = Some(at);
        match message {
            Message::Status(status) => self.on_status(status, at),
            Message::Event(event) => self.on_event(event, at),
            Message::Joints(j) => {
                telemetry(&mut self.link);
                let target = j.joints.map(|s| s.target_rad);
                let measured = j.joints.map(|s| s.measured_rad);
                self.joint_history.push(at, (target, measured));
                self.joints = Some(j);
            }
            Message::Cpg(c) => {
                telemetry(&mut self.link);
                let feet = std::array::from_fn(|i| (c.foot_x_m[i], c.foot_y_m[i]));
                let targets = std::array::from_fn(|i| (c.foot_target_x_m[i], c.foot_target_y_m[i]));
                self.foot_history.push(at, feet);
                self.target_history.push(at, targets);
                self.cpg = Some(c);
            }
            Message::Imu(i) => {
                telemetry(&mut self.link);
                self.imu_history
                    .push(at, [i.roll_rad, i.pitch_rad, i.yaw_rad]);
                self.imu = Some(i);
            }
            Message::Limits(l) => {
                telemetry(&mut self.link);
                self.limits = Some(l);
            }
            Message::Loop(h) => {
                telemetry(&mut self.link);
                self.lateness_history.push(at, h.lateness_p99_us);
                self.loop_health = Some(h);
            }
            Message::Body(b) => {
                telemetry(&mut self.link);
                self.body.push(at, b);
            }
            Message::Odometry(o) => {
                telemetry(&mut self.link);
                self.odometry = Some(o);
            }
            Message::Command(_) | Message::Info(_) => {}
        }
    }

    /// The first status seeds what is asked for; every status says who holds control.
    fn on_status(&mut self, status: Status, at: Duration) {
        self.link.last_status = Some(at);
        if self.asked.is_none() {
            self.asked = Some(status.setpoints());
        }
        self.control_from_status(&status);
        self.status = Some(status);
    }

    fn on_event(&mut self, event: Event, at: Duration) {
        self.control_from_event(&event);
        if event.kind == EventKind::Rejected && self.rejection_is_ours(&event) {
            self.on_our_rejection(&event);
        }
        let line = LogLine {
            at,
            source: LogSource::Robot(event.kind),
            text: event.message,
        };
        self.log.push(at, line);
    }

    /// The robot refused one of this dashboard's commands.
    fn on_our_rejection(&mut self, event: &Event) {
        if event.key.as_deref() == Some("cmd/velocity") {
            self.velocity_refused();
        }
        // What was asked for did not happen: show what is in force again.
        if let (Some(asked), Some(status)) = (self.asked.as_mut(), self.status.as_ref()) {
            let in_force = status.setpoints();
            match event.key.as_deref() {
                Some("cmd/gait") => asked.gait = in_force.gait,
                Some("cmd/frequency") => asked.frequency_hz = in_force.frequency_hz,
                Some("cmd/amplitude") => asked.amplitude = in_force.amplitude,
                Some("cmd/turn") => asked.turn = in_force.turn,
                Some("cmd/height") => asked.height_m = in_force.height_m,
                _ => {}
            }
        }
    }
}
