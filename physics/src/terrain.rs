//! The ground (`[hardware.sim.physics.terrain]`): a flat floor, a slope, a seeded heightfield or a
//! step, as fixed colliders, and the queries the spawn and the tests need (where a foot ball
//! first touches it, how high it is under a point).
//!
//! World frame: x forward at start, y left, z up, origin on the ground under the start point.

use rapier3d_f64::parry::query::{self, ShapeCastOptions};
use rapier3d_f64::prelude::*;
use stoch_hardware::config::{TerrainConfig, TerrainKind};

/// Half the side of the floors and slopes: the robot cannot walk off them in any test or report.
const FLOOR_HALF_SIDE_M: f64 = 100.0;
/// Half the thickness of the floor boxes: thick enough that no foot tunnels through.
const FLOOR_HALF_THICKNESS_M: f64 = 0.5;
/// Queries start this far above the highest ground (10 m: far above any terrain allowed).
const QUERY_HEIGHT_M: f64 = 10.0;
/// Parry 0.31 misses a vertical ray that runs exactly along a heightfield's grid line (its cell
/// walk divides by the ray's zero horizontal direction), and reports the floor beneath; the height
/// query's ray is therefore cast this far off the point in x and twice as far in y, which moves
/// the height by under 1e-9 m on any terrain allowed.
const RAY_OFFSET_M: f64 = 1e-10;

/// The slope's rotation: ZYX Euler angles (yaw 0, pitch, roll), the convention of the trunk's
/// attitude in `telemetry/body`, so a trunk parallel to the slope reads its pitch and roll.
pub(crate) fn slope_rotation(terrain: &TerrainConfig) -> Rotation {
    match terrain.kind {
        TerrainKind::Slope => Rotation::from_euler(
            glamx::EulerRot::ZYX,
            0.0,
            terrain.slope_pitch_deg.to_radians(),
            terrain.slope_roll_deg.to_radians(),
        ),
        _ => Rotation::IDENTITY,
    }
}

/// SplitMix64's output function (Steele, Lea, Flood 2014): a fixed bijective mix of 64 bits,
/// enough for terrain noise and independent of any crate's version.
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The rough terrain's grid: `cells` cells of `cell_m` a side, centred on the start point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoughGrid {
    pub cells: usize,
    pub cell_m: f64,
}

impl RoughGrid {
    /// The grid of `terrain`: `rough_size_m` rounded to whole cells (at least one).
    pub fn of(terrain: &TerrainConfig) -> Self {
        let cells = (terrain.rough_size_m / terrain.rough_cell_m)
            .round()
            .max(1.0);
        RoughGrid {
            cells: cells as usize,
            cell_m: terrain.rough_cell_m,
        }
    }

    pub fn side_m(&self) -> f64 {
        self.cells as f64 * self.cell_m
    }

    /// World x, y of vertex `ix`, `iy` (0 to `cells`, from the −x, −y corner).
    pub fn vertex_m(&self, ix: usize, iy: usize) -> [f64; 2] {
        let corner = -0.5 * self.side_m();
        [
            corner + ix as f64 * self.cell_m,
            corner + iy as f64 * self.cell_m,
        ]
    }
}

/// The height of rough-terrain vertex `ix`, `iy`: uniform in [−amplitude, +amplitude), a pure
/// function of the seed and the indices (not of the order of the calls).
pub fn rough_height_m(terrain: &TerrainConfig, ix: usize, iy: usize) -> f64 {
    let cell = ((ix as u64) << 32) | (iy as u64 & 0xFFFF_FFFF);
    let bits = splitmix64(splitmix64(terrain.rough_seed) ^ cell);
    let unit = (bits >> 11) as f64 / (1u64 << 53) as f64;
    terrain.rough_amplitude_m * (2.0 * unit - 1.0)
}

/// Parry's heightfield has its heights along its local y and its rows along its local z; turned
/// +90° about x, local y is world z and local z is world −y. Row `i`, column `j` is therefore
/// vertex `ix = j`, `iy = cells − i`.
fn heightfield(terrain: &TerrainConfig) -> ColliderBuilder {
    let grid = RoughGrid::of(terrain);
    let n = grid.cells;
    let mut heights = Vec::with_capacity((n + 1) * (n + 1));
    for j in 0..=n {
        for i in 0..=n {
            heights.push(rough_height_m(terrain, j, n - i));
        }
    }
    let side = grid.side_m();
    ColliderBuilder::heightfield(
        Array2::new(n + 1, n + 1, heights),
        Vector::new(side, 1.0, side),
    )
    .rotation(Vector::new(core::f64::consts::FRAC_PI_2, 0.0, 0.0))
}

/// A floor box whose top face is at `top_m`, spanning x from `x0_m` to `x1_m` and the full width.
fn floor(x0_m: f64, x1_m: f64, top_m: f64) -> ColliderBuilder {
    ColliderBuilder::cuboid(
        0.5 * (x1_m - x0_m),
        FLOOR_HALF_SIDE_M,
        FLOOR_HALF_THICKNESS_M,
    )
    .translation(Vector::new(
        0.5 * (x0_m + x1_m),
        0.0,
        top_m - FLOOR_HALF_THICKNESS_M,
    ))
}

/// The ground's colliders, before friction and groups.
fn shapes(terrain: &TerrainConfig) -> Vec<ColliderBuilder> {
    let far = FLOOR_HALF_SIDE_M;
    match terrain.kind {
        TerrainKind::Flat => vec![floor(-far, far, 0.0)],
        TerrainKind::Slope => {
            let rotation = slope_rotation(terrain);
            let centre = rotation * Vector::new(0.0, 0.0, -FLOOR_HALF_THICKNESS_M);
            vec![ColliderBuilder::cuboid(far, far, FLOOR_HALF_THICKNESS_M)
                .position(Pose::from_parts(centre, rotation))]
        }
        TerrainKind::Rough => vec![
            floor(-far, far, -terrain.rough_amplitude_m),
            heightfield(terrain),
        ],
        TerrainKind::Step => {
            let edge = terrain.step_distance_m;
            vec![
                floor(-far, edge, 0.0),
                floor(edge, far, terrain.step_height_m),
            ]
        }
    }
}

/// Inserts the ground as colliders of one fixed body at the origin; returns their handles.
pub(crate) fn insert_ground(
    world: &mut PhysicsWorld,
    terrain: &TerrainConfig,
    friction: f64,
    groups: InteractionGroups,
) -> Vec<ColliderHandle> {
    let finish = |shape: ColliderBuilder| {
        shape
            .friction(friction)
            .friction_combine_rule(CoefficientCombineRule::Min)
            .restitution(0.0)
            .collision_groups(groups)
    };
    if terrain.kind == TerrainKind::Flat {
        // Built exactly as before terrains existed, so that flat runs repeat bit for bit.
        let (_, ground) = world.insert(
            RigidBodyBuilder::fixed().translation(Vector::new(0.0, 0.0, -FLOOR_HALF_THICKNESS_M)),
            finish(ColliderBuilder::cuboid(
                FLOOR_HALF_SIDE_M,
                FLOOR_HALF_SIDE_M,
                FLOOR_HALF_THICKNESS_M,
            )),
        );
        return vec![ground];
    }
    let body = world.insert_body(RigidBodyBuilder::fixed());
    shapes(terrain)
        .into_iter()
        .map(|shape| world.insert_collider(finish(shape), Some(body)))
        .collect()
}

/// The height of the ground's top surface under world `x_m`, `y_m` (a ray cast straight down).
pub(crate) fn height_m(
    world: &PhysicsWorld,
    ground: &[ColliderHandle],
    x_m: f64,
    y_m: f64,
) -> Option<f64> {
    let origin = Vector::new(x_m + RAY_OFFSET_M, y_m + 2.0 * RAY_OFFSET_M, QUERY_HEIGHT_M);
    let ray = Ray::new(origin, Vector::NEG_Z);
    ground
        .iter()
        .filter_map(|&handle| world.colliders.get(handle))
        .filter_map(|c| {
            c.shape()
                .cast_ray(c.position(), &ray, 2.0 * QUERY_HEIGHT_M, true)
        })
        .reduce(f64::min)
        .map(|toi| QUERY_HEIGHT_M - toi)
}

/// The height at which a ball of `radius_m` lowered straight down at world `x_m`, `y_m` first
/// touches the ground: the height its centre stops at.
pub(crate) fn ball_rest_m(
    world: &PhysicsWorld,
    ground: &[ColliderHandle],
    radius_m: f64,
    x_m: f64,
    y_m: f64,
) -> Option<f64> {
    let ball = Ball::new(radius_m);
    let start = Pose::from_translation(Vector::new(x_m, y_m, QUERY_HEIGHT_M));
    let options = ShapeCastOptions::with_max_time_of_impact(2.0 * QUERY_HEIGHT_M);
    ground
        .iter()
        .filter_map(|&handle| world.colliders.get(handle))
        .filter_map(|c| {
            query::cast_shapes(
                &start,
                Vector::NEG_Z,
                &ball,
                c.position(),
                Vector::ZERO,
                c.shape(),
                options,
            )
            .ok()
            .flatten()
        })
        .map(|hit| hit.time_of_impact)
        .reduce(f64::min)
        .map(|toi| QUERY_HEIGHT_M - toi)
}
