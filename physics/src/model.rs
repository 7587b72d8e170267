//! Building the robot: a rapier multibody (trunk, then per leg a thigh on the hip joint and a
//! shank on the knee joint) standing on the configured terrain.
//!
//! Frames: world x forward at start, y left, z up. The trunk's body frame has its origin midway
//! between the four hip axes; its centre of mass sits `com_below_hip_m` below. Each link's frame
//! has its origin on its proximal joint and the link along −z at angle 0. Both joints turn about
//! −y, so a positive coordinate swings the foot towards +x: the controller's convention (angles
//! from the downward vertical, positive forward). The multibody's knee coordinate is the shank's
//! angle relative to the thigh; the knee servo's angle is the shank's absolute angle (the
//! parallelogram), `q_s = q_h + q_rel`, which the plant converts.

use rapier3d_f64::prelude::*;
use stoch_hardware::config::{PhysicsParams, SimConfig, TerrainConfig, TerrainKind};
use stoch_hardware::JOINT_COUNT;

use crate::terrain;
use crate::LegLengths;

/// Hip positions in the trunk frame, FL FR HL HR.
pub(crate) fn hip_offsets_m(params: &PhysicsParams) -> [Vector; 4] {
    let [dx, dy] = params.hip_spacing_m;
    let (x, y) = (0.5 * dx, 0.5 * dy);
    [
        Vector::new(x, y, 0.0),
        Vector::new(x, -y, 0.0),
        Vector::new(-x, y, 0.0),
        Vector::new(-x, -y, 0.0),
    ]
}

/// The joint axis in every link frame: −y, so positive angles move the foot forward.
pub(crate) const AXIS: Vector = Vector::new(0.0, -1.0, 0.0);

/// Handles of one leg.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LegHandles {
    pub thigh: RigidBodyHandle,
    pub shank: RigidBodyHandle,
    pub foot: ColliderHandle,
}

/// The built world.
pub(crate) struct Model {
    pub world: PhysicsWorld,
    pub trunk: RigidBodyHandle,
    pub trunk_collider: ColliderHandle,
    /// The ground's colliders (one or two).
    pub ground: Vec<ColliderHandle>,
    pub legs: [LegHandles; 4],
}

/// A thin rod of `mass_kg` and `length_m` along −z from its frame's origin (principal inertia
/// about its centre: m·l²/12 across, a 5 mm tube's m·r²/2 along), plus `extra_pitch_kg_m2` about
/// the joint axis.
fn rod(mass_kg: f64, length_m: f64, extra_pitch_kg_m2: f64) -> MassProperties {
    let across = mass_kg * length_m * length_m / 12.0;
    let along = 0.5 * mass_kg * 0.005 * 0.005;
    MassProperties::new(
        Vector::new(0.0, 0.0, -0.5 * length_m),
        mass_kg,
        Vector::new(across, across + extra_pitch_kg_m2, along),
    )
}

/// Where a foot's ball centre is in its hip's frame for joint angles `hip_rad`, `shank_rad`
/// (absolute): the IK's foot point moved up the shank by one radius.
pub(crate) fn foot_centre_m(
    legs: &LegLengths,
    radius_m: f64,
    hip_rad: f64,
    shank_rad: f64,
) -> Vector {
    let ball = legs.shank_m - radius_m;
    Vector::new(
        legs.thigh_m * hip_rad.sin() + ball * shank_rad.sin(),
        0.0,
        -legs.thigh_m * hip_rad.cos() - ball * shank_rad.cos(),
    )
}

/// Where the trunk's origin starts: its lowest foot 1 mm clear of the ground under it, the other
/// feet above theirs. `feet_m` are the foot ball centres in the trunk frame; `rotation` is the
/// trunk's (the slope's, or level). On a flat floor or a slope the trunk is lifted along the
/// ground's normal, so that all four feet of a symmetric pose touch at once; on rough ground or a
/// step it is lifted straight up until the first foot ball, lowered onto the ground, touches.
fn spawn_m(
    world: &PhysicsWorld,
    ground: &[ColliderHandle],
    terrain: &TerrainConfig,
    feet_m: &[Vector; 4],
    radius_m: f64,
    rotation: Rotation,
) -> Vector {
    const CLEARANCE_M: f64 = 0.001;
    let planar = matches!(terrain.kind, TerrainKind::Flat | TerrainKind::Slope);
    if planar {
        let lowest_m = feet_m
            .iter()
            .map(|f| f.z - radius_m)
            .fold(0.0_f64, f64::min);
        return rotation * Vector::new(0.0, 0.0, -lowest_m + CLEARANCE_M);
    }
    let lift_m = feet_m
        .iter()
        .map(|f| {
            let rest = terrain::ball_rest_m(world, ground, radius_m, f.x, f.y).unwrap_or(radius_m);
            rest - f.z
        })
        .fold(f64::MIN, f64::max);
    Vector::new(0.0, 0.0, lift_m + CLEARANCE_M)
}

impl Model {
    /// Builds the robot at the initial joint angles of `sim`, its feet just touching the ground.
    pub fn build(sim: &SimConfig, legs: &LegLengths) -> Model {
        let params = &sim.physics;
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -sim.imu.gravity_mps2);
        world.integration_parameters.dt = 0.001;
        world.integration_parameters.num_solver_iterations = params.solver_iterations.max(1);

        let robot_groups =
            InteractionGroups::new(Group::GROUP_1, Group::GROUP_2, InteractionTestMode::And);
        let ground_groups =
            InteractionGroups::new(Group::GROUP_2, Group::GROUP_1, InteractionTestMode::And);
        let ground =
            terrain::insert_ground(&mut world, &params.terrain, params.friction, ground_groups);

        let q = &sim.initial_joint_rad;
        let radius = params.foot_radius_m;
        let hips = hip_offsets_m(params);
        let feet_m: [Vector; 4] = core::array::from_fn(|leg| {
            hips[leg] + foot_centre_m(legs, radius, q[2 * leg], q[2 * leg + 1])
        });
        let rotation = terrain::slope_rotation(&params.terrain);
        let trunk_m = spawn_m(&world, &ground, &params.terrain, &feet_m, radius, rotation);

        let [length, width, height] = params.trunk_size_m;
        let m = params.trunk_mass_kg;
        let trunk_inertia = Vector::new(
            m * (width * width + height * height) / 12.0,
            m * (length * length + height * height) / 12.0,
            m * (length * length + width * width) / 12.0,
        );
        let com = Vector::new(0.0, 0.0, -params.com_below_hip_m);
        let (trunk, trunk_collider) = world.insert(
            RigidBodyBuilder::dynamic()
                .pose(Pose::from_parts(trunk_m, rotation))
                .additional_mass_properties(MassProperties::new(com, m, trunk_inertia))
                .can_sleep(false),
            ColliderBuilder::cuboid(0.5 * length, 0.5 * width, 0.5 * height)
                .translation(com)
                .density(0.0)
                .collision_groups(robot_groups),
        );

        let leg_handles = core::array::from_fn(|leg| {
            let hip = hips[leg];
            let base = trunk_m + rotation * hip;
            let thigh = world.insert_body(
                RigidBodyBuilder::dynamic()
                    .pose(Pose::from_parts(base, rotation))
                    .additional_mass_properties(rod(params.thigh_mass_kg, legs.thigh_m, 0.0))
                    .can_sleep(false),
            );
            // The knee servo's rotor turns with the shank's absolute angle: its reflected
            // inertia belongs to the shank about the joint axis (SIMULATION.md, section Joints).
            let shank = world.insert_body(
                RigidBodyBuilder::dynamic()
                    .pose(Pose::from_parts(
                        base + rotation * Vector::new(0.0, 0.0, -legs.thigh_m),
                        rotation,
                    ))
                    .additional_mass_properties(rod(
                        params.shank_mass_kg,
                        legs.shank_m,
                        params.knee_armature_kg_m2,
                    ))
                    .can_sleep(false),
            );
            let foot = world.insert_collider(
                ColliderBuilder::ball(radius)
                    .translation(Vector::new(0.0, 0.0, -(legs.shank_m - radius)))
                    .density(0.0)
                    .friction(params.friction)
                    .friction_combine_rule(CoefficientCombineRule::Min)
                    .restitution(0.0)
                    .collision_groups(robot_groups),
                Some(shank),
            );
            let hip_joint = RevoluteJointBuilder::new(AXIS)
                .local_anchor1(hip)
                .local_anchor2(Vector::ZERO)
                .contacts_enabled(false);
            let knee_joint = RevoluteJointBuilder::new(AXIS)
                .local_anchor1(Vector::new(0.0, 0.0, -legs.thigh_m))
                .local_anchor2(Vector::ZERO)
                .contacts_enabled(false);
            world.insert_multibody_joint(trunk, thigh, hip_joint);
            world.insert_multibody_joint(thigh, shank, knee_joint);
            LegHandles { thigh, shank, foot }
        });

        let mut model = Model {
            world,
            trunk,
            trunk_collider,
            ground,
            legs: leg_handles,
        };
        model.set_initial_pose(q, params);
        model
    }

    /// Sets the joint coordinates to the initial angles (insertion leaves them at 0), the hip
    /// armature, and no damping but ours (rapier adds 0.1 N·m·s/rad to every angular DoF by
    /// default, the trunk's too, which would be a drag no real robot has).
    fn set_initial_pose(&mut self, q: &[f64; JOINT_COUNT], params: &PhysicsParams) {
        let world = &mut self.world;
        let Some(link) = world.multibody_joints.rigid_body_link(self.trunk).copied() else {
            return;
        };
        let Some(multibody) = world.multibody_joints.get_multibody_mut(link.multibody) else {
            return;
        };
        let mut displacement = vec![0.0; multibody.ndofs()];
        for (leg, handles) in self.legs.iter().enumerate() {
            let (hip_rad, shank_rad) = (q[2 * leg], q[2 * leg + 1]);
            let dofs = [
                (handles.thigh, hip_rad),
                (handles.shank, shank_rad - hip_rad),
            ];
            for (body, angle) in dofs {
                let Some(id) = world.multibody_joints.rigid_body_link(body).map(|l| l.id) else {
                    continue;
                };
                let Some(multibody) = world.multibody_joints.get_multibody_mut(link.multibody)
                else {
                    continue;
                };
                if let Some(dof) = multibody.link(id).map(|l| l.assembly_id()) {
                    displacement[dof] = angle;
                    if body == handles.thigh {
                        multibody.armature_mut()[dof] = params.hip_armature_kg_m2;
                    }
                }
            }
        }
        if let Some(multibody) = world.multibody_joints.get_multibody_mut(link.multibody) {
            multibody.damping_mut().fill(0.0);
            multibody.apply_displacements(&displacement);
            multibody.forward_kinematics(&world.bodies, true);
            multibody.update_rigid_bodies(&mut world.bodies, false);
        }
    }
}
