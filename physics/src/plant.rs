//! [`PhysicsPlant`]: the rigid-body robot behind the simulated chips.

use rapier3d_f64::prelude::*;
use stoch_hardware::config::{PhysicsParams, PushConfig, PushFrame, SimConfig, SimServoConfig};
use stoch_hardware::sim::{BodyState, GroundTruth, Plant};
use stoch_hardware::JOINT_COUNT;

use crate::model::{Model, AXIS};
use crate::servo::ServoDrive;
use crate::terrain;
use crate::LegLengths;

/// A foot (or the trunk) is on the ground when the floor pushes on it with more than this: about
/// 0.5 % of a foot's share of the robot's weight, well above the solver's residue.
const CONTACT_FORCE_N: f64 = 0.05;

/// The robot as a multibody on its terrain, its eight servos as torque sources.
pub struct PhysicsPlant {
    model: Model,
    drives: [ServoDrive; JOINT_COUNT],
    /// Mechanical range of each joint (the servo configs' `min_rad`, `max_rad`).
    ranges_rad: [(f64, f64); JOINT_COUNT],
    stop_stiffness_n_m_per_rad: f64,
    stop_damping_n_m_s_per_rad: f64,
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
    /// Simulated time since the plant was built: the sum of the steps.
    time_s: f64,
    /// Trunk and links: rapier knows the bodies' masses only after its first step.
    mass_kg: f64,
    /// `[[hardware.sim.physics.pushes]]` in time order, and the first not yet applied.
    pushes: Vec<PushConfig>,
    next_push: usize,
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
            gravity_m_s2: sim.imu.gravity_mps2,
            stuck_rad: [None; JOINT_COUNT],
            angles_rad: [0.0; JOINT_COUNT],
            speeds_rad_s: [0.0; JOINT_COUNT],
            torques_n_m: [0.0; JOINT_COUNT],
            saturated: [false; JOINT_COUNT],
            com_velocity_m_s: Vector::ZERO,
            specific_force_body_m_s2: Vector::new(0.0, 0.0, sim.imu.gravity_mps2),
            foot_offset_m: Vector::new(0.0, 0.0, -(legs.shank_m - params.foot_radius_m)),
            time_s: 0.0,
            mass_kg: params.trunk_mass_kg + 4.0 * (params.thigh_mass_kg + params.shank_mass_kg),
            pushes: sorted_pushes(&params.pushes),
            next_push: 0,
        };
        plant.read_joints();
        plant
    }

    fn trunk(&self) -> &RigidBody {
        &self.model.world.bodies[self.model.trunk]
    }

    /// The robot's nine bodies: trunk, then thigh and shank of each leg.
    fn bodies(&self) -> impl Iterator<Item = &RigidBody> {
        let bodies = &self.model.world.bodies;
        let links = self.model.legs.iter().flat_map(|l| [l.thigh, l.shank]);
        core::iter::once(self.model.trunk)
            .chain(links)
            .map(move |handle| &bodies[handle])
    }

    /// The total mass of the robot (trunk and eight links).
    pub fn mass_kg(&self) -> f64 {
        self.mass_kg
    }

    /// The velocity of the whole robot's centre of mass, world frame: its momentum over its
    /// mass, which an impulse changes by impulse / mass. Rapier writes a multibody's velocities
    /// back to its bodies one step late, so this (like `telemetry/body`'s velocity) is the
    /// velocity at the end of the step before the last: a push shows one step after the
    /// positions move with it. (The positions are no better a measure: rapier moves a free
    /// multibody root's frame origin, not its centre of mass, with the centre of mass's velocity,
    /// so a rolling trunk's centre of mass drifts by its roll rate times 35 mm.)
    pub fn centre_of_mass_velocity_m_s(&self) -> [f64; 3] {
        let momentum: Vector = self.bodies().map(|b| b.linvel() * b.mass()).sum();
        (momentum / self.mass_kg).to_array()
    }

    /// Simulated time since the plant was built.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// The height of the ground under world `x_m`, `y_m` (a ray cast onto the ground's
    /// colliders), `None` off the ground.
    pub fn ground_height_m(&self, x_m: f64, y_m: f64) -> Option<f64> {
        terrain::height_m(&self.model.world, &self.model.ground, x_m, y_m)
    }

    /// The pushes due in the step from `time_s` to `time_s + dt_s`, summed as a world-frame
    /// impulse: those whose time is nearest this step's start (within half a step after it, or
    /// any time before it). Each is applied once.
    fn due_impulse_n_s(&mut self, dt_s: f64) -> Vector {
        let mut impulse = Vector::ZERO;
        let due_before_s = self.time_s + 0.5 * dt_s;
        while let Some(push) = self.pushes.get(self.next_push) {
            if push.time_s >= due_before_s {
                break;
            }
            let given = Vector::from_array(push.impulse_n_s);
            impulse += match push.frame {
                PushFrame::World => given,
                PushFrame::Heading => {
                    let (yaw, _, _) = self.trunk().rotation().to_euler(glamx::EulerRot::ZYX);
                    Rotation::from_rotation_z(yaw) * given
                }
            };
            self.next_push += 1;
        }
        impulse
    }

    /// A push as a constant force on the trunk's centre of mass over one step (`impulse / dt`):
    /// rapier overwrites a multibody link's velocity from the multibody's own, so an impulse must
    /// go through the forces, which reach the generalized coordinates through the Jacobians.
    fn apply_pushes(&mut self, dt_s: f64) {
        let impulse = self.due_impulse_n_s(dt_s);
        let trunk = &mut self.model.world.bodies[self.model.trunk];
        trunk.reset_forces(false);
        if impulse != Vector::ZERO {
            trunk.add_force(impulse / dt_s, true);
        }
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

    /// Specific force at the centre of mass over the last step (its mean acceleration minus
    /// gravity, in body axes), unfiltered: the simulated MPU applies its own low-pass.
    fn update_specific_force(&mut self, dt_s: f64) {
        let trunk = self.trunk();
        let velocity = trunk.linvel();
        let acceleration = (velocity - self.com_velocity_m_s) / dt_s;
        let world = acceleration + Vector::new(0.0, 0.0, self.gravity_m_s2);
        self.specific_force_body_m_s2 = trunk.rotation().inverse() * world;
        self.com_velocity_m_s = velocity;
    }

    /// Whether `collider` presses on the floor: the last step's normal impulse is above
    /// [`CONTACT_FORCE_N`]. Not `has_any_active_contact`, which is also true for rapier's
    /// speculative contacts, up to its 2 cm prediction distance above the floor: counted as
    /// contacts they made swinging feet look grounded (duty factors of 0.6 to 0.9 in a trot
    /// whose feet were in fact 2 to 4 cm up).
    fn touching(&self, collider: ColliderHandle) -> bool {
        let dt_s = self.model.world.integration_parameters.dt;
        let pressing = |ground: &ColliderHandle| {
            self.model
                .world
                .narrow_phase
                .contact_pair(*ground, collider)
                .map_or(0.0, |pair| pair.total_impulse_magnitude())
        };
        self.model.ground.iter().map(pressing).sum::<f64>() > CONTACT_FORCE_N * dt_s
    }
}

impl Plant for PhysicsPlant {
    /// One rapier step of `dt_s` (rapier allocates inside its step; nothing here does).
    fn step(&mut self, dt_s: f64, targets_rad: &[Option<f64>; JOINT_COUNT]) {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return;
        }
        self.apply_torques(targets_rad);
        self.apply_pushes(dt_s);
        self.model.world.integration_parameters.dt = dt_s;
        self.model.world.step();
        self.time_s += dt_s;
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

/// The pushes in time order (equal times keep their order in the file).
fn sorted_pushes(pushes: &[PushConfig]) -> Vec<PushConfig> {
    let mut sorted = pushes.to_vec();
    sorted.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    sorted
}
