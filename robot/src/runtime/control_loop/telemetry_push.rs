//! The tick's telemetry: one [`TickRecord`] per tick (joints, CPG, IMU and limit switches,
//! odometry, ground truth in simulation, and loop health every half second), pushed into the
//! wait-free record ring, dropping and counting when the network side is behind. A child
//! module of `control_loop`, so it reads the loop's private state without widening its
//! interface. Nothing here allocates.

use super::{flatten, measured_pose, ControlLoop};
use crate::core::params::ServoFrame;
use crate::core::LEG_COUNT;
use crate::runtime::record::{LoopStatus, TickRecord};
use crate::safety::ramp::Pose;
use crate::safety::Actuation;
use stoch_hardware::JOINT_COUNT;
use stoch_protocol::telemetry::JointSample;

impl ControlLoop {
    pub(super) fn push_record(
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
            crate::runtime::record::odometry_frame(self.tick, stamp_ns, self.odometry.estimate());
        record.body = self
            .hardware
            .ground_truth()
            .map(|truth| crate::runtime::record::body_frame(self.tick, stamp_ns, &truth));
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
}
