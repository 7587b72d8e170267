//! The plant under the simulated chips: what the servos do to the joints and what the body does.
//!
//! [`SimWorld`](super::SimWorld) decodes each PCA9685 channel's pulse into a target joint angle
//! (the servo's electronics) and hands the eight targets to its [`Plant`] every substep; the
//! encoders, limit switches and IMU then read the plant's joint angles and body state. Two plants
//! exist: [`KinematicPlant`] (here: today's per-joint lag on a fixed body, fast, the default) and
//! the rigid-body plant of the `stoch-physics` crate, which implements this trait so that this
//! crate never depends on a physics engine.

use super::servo::ServoModel;
use crate::config::SimConfig;
use crate::readings::JOINT_COUNT;

/// The trunk's state as the IMU senses it, in the body frame (x forward, y left, z up).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyState {
    /// Attitude of the body in the world (z up), as a unit quaternion `[w, x, y, z]`.
    pub attitude_wxyz: [f64; 4],
    /// Angular rate in the body frame.
    pub rate_body_rad_s: [f64; 3],
    /// What an accelerometer at rest reads as +g on z: acceleration minus gravity, body frame.
    pub specific_force_body_m_s2: [f64; 3],
}

/// Ground truth of a simulated body (`telemetry/body`): nothing a real robot could measure.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GroundTruth {
    /// The point midway between the four hip axes, world frame (x forward at start, z up).
    pub position_m: [f64; 3],
    pub velocity_m_s: [f64; 3],
    pub roll_rad: f64,
    pub pitch_rad: f64,
    pub yaw_rad: f64,
    /// World-frame yaw rate (about z).
    pub yaw_rate_rad_s: f64,
    /// Foot on the ground, FL FR HL HR.
    pub contacts: [bool; 4],
    /// Torque each servo applies, joint order (knee: on the shank's absolute angle).
    pub torque_n_m: [f64; JOINT_COUNT],
    /// Whether the trunk itself touches the ground (a fall).
    pub trunk_contact: bool,
    /// Each servo's drive is at its torque-speed limit.
    pub saturated: [bool; JOINT_COUNT],
    /// Horizontal speed of each foot over the floor (slip, while it is on the ground).
    pub foot_speed_m_s: [f64; 4],
}

/// What moves the joints and the body.
///
/// Contract: `step` is called with steps of at most 1 ms; joint angles follow the controller's
/// convention (from the downward vertical, positive moving the foot forward; the knee is the
/// shank's absolute angle); nothing panics on any target.
pub trait Plant: Send {
    /// Advances by `dt_s`; `targets_rad[j]` is the angle servo `j` is commanded to, `None` when
    /// its PWM output is off (limp).
    fn step(&mut self, dt_s: f64, targets_rad: &[Option<f64>; JOINT_COUNT]);
    fn joint_angle_rad(&self, joint: usize) -> f64;
    fn joint_velocity_rad_s(&self, joint: usize) -> f64;
    /// Moves a joint at once (test set-up); a plant may ignore it where that is not physical.
    fn set_joint_angle_rad(&mut self, joint: usize, angle_rad: f64);
    /// Jams a joint at `angle_rad` (`None` frees it).
    fn set_stuck(&mut self, joint: usize, angle_rad: Option<f64>);
    /// The trunk's state, if the plant moves it; `None`: a fixed body whose attitude the world
    /// holds (tests set it).
    fn body(&self) -> Option<BodyState> {
        None
    }
    /// Ground truth of the body, if the plant simulates one.
    fn ground_truth(&self) -> Option<GroundTruth> {
        None
    }
}

/// Eight independent servo models on a body that does not move (the default plant).
pub struct KinematicPlant {
    servos: [ServoModel; JOINT_COUNT],
}

impl KinematicPlant {
    pub fn new(config: &SimConfig) -> Self {
        KinematicPlant {
            servos: core::array::from_fn(|joint| {
                ServoModel::new(
                    config.servos[joint].clone(),
                    config.initial_joint_rad[joint],
                )
            }),
        }
    }
}

impl Plant for KinematicPlant {
    fn step(&mut self, dt_s: f64, targets_rad: &[Option<f64>; JOINT_COUNT]) {
        for (servo, target) in self.servos.iter_mut().zip(targets_rad) {
            servo.step_toward(dt_s, *target);
        }
    }

    fn joint_angle_rad(&self, joint: usize) -> f64 {
        self.servos.get(joint).map_or(0.0, ServoModel::angle_rad)
    }

    fn joint_velocity_rad_s(&self, joint: usize) -> f64 {
        self.servos
            .get(joint)
            .map_or(0.0, ServoModel::velocity_rad_s)
    }

    fn set_joint_angle_rad(&mut self, joint: usize, angle_rad: f64) {
        if let Some(servo) = self.servos.get_mut(joint) {
            servo.set_angle_rad(angle_rad);
        }
    }

    fn set_stuck(&mut self, joint: usize, angle_rad: Option<f64>) {
        if let Some(servo) = self.servos.get_mut(joint) {
            servo.set_stuck(angle_rad);
        }
    }
}
