//! The loop's odometry tap: each tick's encoder angles, IMU and stance, handed to the pure
//! estimator in `core::odometry`. A child module of `control_loop`, so it reads the loop's
//! private state without widening its interface.

use super::ControlLoop;
use crate::core::odometry::{ImuSample, Odometry, OdometryInput};
use crate::core::turning::inner_stride_drop;
use crate::core::{LegJoints, LEG_COUNT};
use stoch_protocol::status::RobotMode;

impl ControlLoop {
    /// The hip spacing the odometry and the attitude feedback use (front to hind, left to
    /// right, m), from the robot's configuration; the default is Stoch's. Set before the first
    /// tick: it restarts the estimate.
    pub fn with_hip_spacing_m(mut self, hip_spacing_m: [f64; 2]) -> Self {
        self.odometry = Odometry::new(self.controller.params().kinematics, hip_spacing_m);
        self.attitude =
            crate::core::attitude::AttitudeGains::new(self.controller.params(), hip_spacing_m);
        self
    }

    /// One odometry step on this tick's readings. The stance ([`Self::stance`]) comes from the
    /// last tick's command, the one the joints were following when the sensors were read.
    pub(super) fn update_odometry(&mut self, dt_s: f64, stance: [bool; LEG_COUNT]) {
        let readings = &self.readings;
        let joints = std::array::from_fn(|leg| {
            let (hip, knee) = (readings.joints[2 * leg], readings.joints[2 * leg + 1]);
            (hip.valid && knee.valid).then(|| LegJoints::new(hip.angle_rad, knee.angle_rad))
        });
        let imu = &readings.imu;
        let imu = imu.valid.then_some(ImuSample {
            gyro_rad_s: imu.gyro_rad_s,
            roll_rad: imu.roll_rad,
            pitch_rad: imu.pitch_rad,
        });
        let slip_scale = self.slip_scale();
        self.odometry.step(&OdometryInput {
            joints,
            stance,
            imu,
            dt_s,
            slip_scale,
        });
    }

    /// The slip correction for the gait's applied setpoints while walking (the last tick's, as
    /// for the stance); 1 for a held pose, whose feet do not slide.
    fn slip_scale(&self) -> f64 {
        if self.last_commanded.is_none() || self.modes.mode() != RobotMode::Walk {
            return 1.0;
        }
        let s = &self.controller.output().setpoints;
        let drop = inner_stride_drop(s.turn, self.controller.inner_side_backward());
        self.controller
            .params()
            .slip
            .scale(s.gait, s.frequency_hz, s.amplitude, drop)
    }

    /// Which legs carry the trunk: none while limp, every one while a pose is held (stand, sit,
    /// the ramps between), and while walking those whose phase is in their path's back sweep.
    pub(super) fn stance(&self) -> [bool; LEG_COUNT] {
        if self.last_commanded.is_none() {
            return [false; LEG_COUNT];
        }
        if self.modes.mode() != RobotMode::Walk {
            return [true; LEG_COUNT];
        }
        let out = self.controller.output();
        let phases = std::array::from_fn(|leg| out.legs[leg].phase_rad);
        self.stance_windows.stance(out.setpoints.gait, phases)
    }
}
