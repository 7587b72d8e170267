//! [`PhysicsPlant`]: the rigid-body robot behind the simulated chips.

use rapier3d_f64::prelude::*;
use stoch_hardware::config::{PhysicsParams, SimConfig, SimServoConfig};
use stoch_hardware::sim::{BodyState, GroundTruth, Plant};
use stoch_hardware::JOINT_COUNT;

use crate::model::{Model, AXIS};
use crate::servo::ServoDrive;
use crate::LegLengths;

/// A foot (or the trunk) is on the ground when the floor pushes on it with more than this: about
/// 0.5 % of a foot's share of the robot's weight, well above the solver's residue.
const CONTACT_FORCE_N: f64 = 0.05;

/// The robot as a multibody on a flat floor, its eight servos as torque sources.
pub struct PhysicsPlant {
    model: Model,
    drives: [ServoDrive; JOINT_COUNT],
    /// Mechanical range of each joint (the servo configs' `min_rad`, `max_rad`).
    ranges_rad: [(f64, f64); JOINT_COUNT],
    stop_stiffness_n_m_per_rad: f64,
    stop_damping_n_m_s_per_rad: f64,
    accel_filter_hz: f64,
    gravity_m_s2: f64,
    stuck_rad: [Option<f64>; JOINT_COUNT],
    angles_rad: [f64; JOINT_COUNT],
    speeds_rad_s: [f64; JOINT_COUNT],
    torques_n_m: [f64; JOINT_COUNT],
    saturated: [bool; JOINT_COUNT],
    com_velocity_m_s: Vector,
    specific_force_body_m_s2: Vector,
    /// The foot ball's centre in its shank's frame.
    foot_offset_m: Vector,
}

impl PhysicsPlant {
    /// The robot of `sim.physics`, with the leg lengths the controller's IK uses, standing limp
    /// at `sim.initial_joint_rad` with its feet on the floor.
    pub fn new(sim: &SimConfig, legs: LegLengths) -> Self {
        let params: &PhysicsParams = &sim.physics;
        let model = Model::build(sim, &legs);
        let drives = core::array::from_fn(|joint| {
            let stall = if joint % 2 == 0 {
                params.hip_stall_torque_n_m
            } else {
                params.knee_stall_torque_n_m
            };
            ServoDrive::new(
                stall,
                params.no_load_speed_deg_s,
                params.proportional_band_deg,
                params.limp_damping_n_m_s_per_rad,
            )
        });
        let range = |servo: &SimServoConfig| (servo.min_rad, servo.max_rad);
        let mut plant = PhysicsPlant {
            model,
            drives,
            ranges_rad: core::array::from_fn(|joint| range(&sim.servos[joint])),
            stop_stiffness_n_m_per_rad: params.stop_stiffness_n_m_per_rad,
            stop_damping_n_m_s_per_rad: params.stop_damping_n_m_s_per_rad,
            accel_filter_hz: params.accel_filter_hz,
            gravity_m_s2: sim.imu.gravity_mps2,
            stuck_rad: [None; JOINT_COUNT],
            angles_rad: [0.0; JOINT_COUNT],
            speeds_rad_s: [0.0; JOINT_COUNT],
            torques_n_m: [0.0; JOINT_COUNT],
            saturated: [false; JOINT_COUNT],
            com_velocity_m_s: Vector::ZERO,
            specific_force_body_m_s2: Vector::new(0.0, 0.0, sim.imu.gravity_mps2),
            foot_offset_m: Vector::new(0.0, 0.0, -(legs.shank_m - params.foot_radius_m)),
        };
        plant.read_joints();
        plant
    }

    fn trunk(&self) -> &RigidBody {
        &self.model.world.bodies[self.model.trunk]
    }

    /// Joint angles and speeds from the link poses, in the controller's convention: the angle
    /// of each link's −z axis from the trunk's downward vertical, positive towards +x.
    fn read_joints(&mut self) {
        let bodies = &self.model.world.bodies;
        let trunk = &bodies[self.model.trunk];
        let trunk_rotation = *trunk.rotation();
        let trunk_rate = trunk.angvel();
        for (leg, handles) in self.model.legs.iter().enumerate() {
            for (slot, handle) in [(2 * leg, handles.thigh), (2 * leg + 1, handles.shank)] {
                let link = &bodies[handle];
                let down = trunk_rotation.inverse() * (*link.rotation() * Vector::NEG_Z);
                let rate = trunk_rotation.inverse() * (link.angvel() - trunk_rate);
                self.angles_rad[slot] = down.x.atan2(-down.z);
                self.speeds_rad_s[slot] = rate.dot(AXIS);
            }
        }
    }

    /// The stops' torque on joint `joint`: a stiff spring and damper beyond its range.
    fn stop_torque_n_m(&self, joint: usize) -> f64 {
        let (min, max) = self.ranges_rad[joint];
        let (q, w) = (self.angles_rad[joint], self.speeds_rad_s[joint]);
        let (k, c) = (
            self.stop_stiffness_n_m_per_rad,
            self.stop_damping_n_m_s_per_rad,
        );
        if q < min {
            (k * (min - q) - c * w).max(0.0)
        } else if q > max {
            (k * (max - q) - c * w).min(0.0)
        } else {
            0.0
        }
    }

    /// Each servo's torque as a torque pair on the bodies it acts between: the hip servo between
    /// trunk and thigh, the knee servo between trunk and shank (through the parallelogram).
    /// Through the multibody's Jacobians this is the generalized force `Q_h = τ_h + τ_k` on the
    /// hip coordinate and `Q_rel = τ_k` on the relative knee coordinate (SIMULATION.md).
    fn apply_torques(&mut self, targets_rad: &[Option<f64>; JOINT_COUNT]) {
        for (joint, commanded) in targets_rad.iter().enumerate() {
            let target = self.stuck_rad[joint].or(*commanded);
            let output =
                self.drives[joint].output(target, self.angles_rad[joint], self.speeds_rad_s[joint]);
            self.torques_n_m[joint] = output.torque_n_m;
            self.saturated[joint] = output.saturated;
        }
        let axis_world = *self.trunk().rotation() * AXIS;
        let mut trunk_torque = Vector::ZERO;
        for (leg, handles) in self.model.legs.iter().enumerate() {
            let hip = self.torques_n_m[2 * leg] + self.stop_torque_n_m(2 * leg);
            let knee = self.torques_n_m[2 * leg + 1] + self.stop_torque_n_m(2 * leg + 1);
            let bodies = &mut self.model.world.bodies;
            for (handle, torque) in [(handles.thigh, hip), (handles.shank, knee)] {
                let body = &mut bodies[handle];
                body.reset_torques(false);
                body.add_torque(axis_world * torque, true);
            }
            trunk_torque -= axis_world * (hip + knee);
        }
        let trunk = &mut self.model.world.bodies[self.model.trunk];
        trunk.reset_torques(false);
        trunk.add_torque(trunk_torque, true);
    }

    /// Specific force at the centre of mass, low-passed like the MPU-9150's digital filter.
    fn update_specific_force(&mut self, dt_s: f64) {
        let trunk = self.trunk();
        let velocity = trunk.linvel();
        let acceleration = (velocity - self.com_velocity_m_s) / dt_s;
        let world = acceleration + Vector::new(0.0, 0.0, self.gravity_m_s2);
        let body = trunk.rotation().inverse() * world;
        let tau_s = 1.0 / (core::f64::consts::TAU * self.accel_filter_hz);
        let alpha = dt_s / (dt_s + tau_s);
        self.specific_force_body_m_s2 += (body - self.specific_force_body_m_s2) * alpha;
        self.com_velocity_m_s = velocity;
    }

    /// Whether `collider` presses on the floor: the last step's normal impulse is above
    /// [`CONTACT_FORCE_N`]. Not `has_any_active_contact`, which is also true for rapier's
    /// speculative contacts, up to its 2 cm prediction distance above the floor: counted as
    /// contacts they made swinging feet look grounded (duty factors of 0.6 to 0.9 in a trot
    /// whose feet were in fact 2 to 4 cm up).
    fn touching(&self, collider: ColliderHandle) -> bool {
        let dt_s = self.model.world.integration_parameters.dt;
        self.model
            .world
            .narrow_phase
            .contact_pair(self.model.ground, collider)
            .is_some_and(|pair| pair.total_impulse_magnitude() > CONTACT_FORCE_N * dt_s)
    }
}

impl Plant for PhysicsPlant {
    /// One rapier step of `dt_s` (rapier allocates inside its step; nothing here does).
    fn step(&mut self, dt_s: f64, targets_rad: &[Option<f64>; JOINT_COUNT]) {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return;
        }
        self.apply_torques(targets_rad);
        self.model.world.integration_parameters.dt = dt_s;
        self.model.world.step();
        self.read_joints();
        self.update_specific_force(dt_s);
    }

    fn joint_angle_rad(&self, joint: usize) -> f64 {
        self.angles_rad.get(joint).copied().unwrap_or(0.0)
    }

    fn joint_velocity_rad_s(&self, joint: usize) -> f64 {
        self.speeds_rad_s.get(joint).copied().unwrap_or(0.0)
    }

    /// Ignored: a joint of a physical robot cannot be teleported (build the plant at the
    /// wanted `initial_joint_rad` instead).
    fn set_joint_angle_rad(&mut self, _joint: usize, _angle_rad: f64) {}

    /// A jammed servo: it holds `angle_rad` with its own torque, whatever the pulses say.
    fn set_stuck(&mut self, joint: usize, angle_rad: Option<f64>) {
        if let Some(slot) = self.stuck_rad.get_mut(joint) {
            *slot = angle_rad;
        }
    }

    fn body(&self) -> Option<BodyState> {
        let trunk = self.trunk();
        let rotation = *trunk.rotation();
        let rate = rotation.inverse() * trunk.angvel();
        let force = self.specific_force_body_m_s2;
        Some(BodyState {
            attitude_wxyz: [rotation.w, rotation.x, rotation.y, rotation.z],
            rate_body_rad_s: [rate.x, rate.y, rate.z],
            specific_force_body_m_s2: [force.x, force.y, force.z],
        })
    }

    fn ground_truth(&self) -> Option<GroundTruth> {
        let trunk = self.trunk();
        let origin = trunk.translation();
        let rate = trunk.angvel();
        let velocity = trunk.linvel() + rate.cross(origin - trunk.center_of_mass());
        let (yaw, pitch, roll) = trunk.rotation().to_euler(glamx::EulerRot::ZYX);
        let contacts = core::array::from_fn(|leg| self.touching(self.model.legs[leg].foot));
        let foot_speed_m_s = core::array::from_fn(|leg| {
            let shank = &self.model.world.bodies[self.model.legs[leg].shank];
            let velocity =
                shank.velocity_at_point(shank.position().transform_point(self.foot_offset_m));
            velocity.x.hypot(velocity.y)
        });
        Some(GroundTruth {
            position_m: origin.to_array(),
            velocity_m_s: velocity.to_array(),
            roll_rad: roll,
            pitch_rad: pitch,
            yaw_rad: yaw,
            yaw_rate_rad_s: rate.z,
            contacts,
            torque_n_m: self.torques_n_m,
            trunk_contact: self.touching(self.model.trunk_collider),
            saturated: self.saturated,
            foot_speed_m_s,
        })
    }
}
