//! Terrain (`[hardware.sim.physics.terrain]`): the slope, the heightfield and the step are where
//! the config says, the robot starts resting on them, and it stands on them as expected.

use super::*;
use stoch_hardware::config::{TerrainConfig, TerrainKind};
use stoch_hardware::sim::{GroundTruth, Plant};
use stoch_physics::terrain::{rough_height_m, RoughGrid};
use stoch_physics::PhysicsPlant;

fn config_on(terrain: TerrainConfig) -> RobotConfig {
    let mut config = RobotConfig::default();
    config.hardware.sim.physics.terrain = terrain;
    config
}

fn plant_on(terrain: TerrainConfig) -> PhysicsPlant {
    let config = config_on(terrain);
    PhysicsPlant::new(
        &config.hardware.sim,
        stoch_robot::launch::leg_lengths(&config),
    )
}

/// Stands the robot of `config` up and lets it settle `settle_s`; returns the samples after
/// the first second.
fn stand_on(config: &RobotConfig, settle_s: f64) -> Vec<TickSample> {
    let mut sim = run_on(config);
    sim.mode(Mode::Stand);
    assert!(sim.run_for(1.0, |_| {}));
    assert_eq!(sim.robot_mode(), RobotMode::Stand);
    let mut samples = Vec::new();
    assert!(sim.run_for(settle_s, |s| samples.push(*s)));
    samples
}

fn slope(pitch_deg: f64, roll_deg: f64) -> TerrainConfig {
    TerrainConfig {
        kind: TerrainKind::Slope,
        slope_pitch_deg: pitch_deg,
        slope_roll_deg: roll_deg,
        ..TerrainConfig::default()
    }
}

fn step(height_m: f64, distance_m: f64) -> TerrainConfig {
    TerrainConfig {
        kind: TerrainKind::Step,
        step_height_m: height_m,
        step_distance_m: distance_m,
        ..TerrainConfig::default()
    }
}

fn rough() -> TerrainConfig {
    TerrainConfig {
        kind: TerrainKind::Rough,
        ..TerrainConfig::default()
    }
}

#[test]
fn the_slope_is_the_configured_plane() {
    // Ground rotated by R_y(pitch) R_x(roll): its normal is (sin p cos r, −sin r, cos p cos r),
    // so the plane through the origin has height −(n_x x + n_y y) / n_z.
    let (pitch, roll) = (5f64.to_radians(), 10f64.to_radians());
    let plant = plant_on(slope(5.0, 10.0));
    let normal = [
        pitch.sin() * roll.cos(),
        -roll.sin(),
        pitch.cos() * roll.cos(),
    ];
    for [x, y] in [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [-2.0, 3.0]] {
        let expected = -(normal[0] * x + normal[1] * y) / normal[2];
        let height = plant
            .ground_height_m(x, y)
            .expect("the slope is under the point");
        assert!(
            (height - expected).abs() < 1e-9,
            "at ({x}, {y}): {height} vs {expected}"
        );
    }
    assert!(
        plant.ground_height_m(0.0, 1.0).expect("ground") > 0.17,
        "left side up"
    );
}

/// Stands the robot on a slope of `pitch_deg`, `roll_deg` for 4 s; returns the final truth, how
/// far the hips moved horizontally from where the robot was built, and how far in the last 2 s.
fn stand_on_slope(pitch_deg: f64, roll_deg: f64) -> (GroundTruth, f64, f64) {
    let config = config_on(slope(pitch_deg, roll_deg));
    let start = plant_on(slope(pitch_deg, roll_deg))
        .ground_truth()
        .expect("ground truth");
    assert!(
        (start.roll_rad - roll_deg.to_radians()).abs() < 1e-9
            && (start.pitch_rad - pitch_deg.to_radians()).abs() < 1e-9,
        "starts parallel to the slope: roll {}, pitch {}",
        start.roll_rad,
        start.pitch_rad
    );
    let samples = stand_on(&config, 4.0);
    let horizontal = |a: [f64; 3], b: [f64; 3]| (b[0] - a[0]).hypot(b[1] - a[1]);
    let last = samples.last().expect("samples").truth;
    let two_s_before = samples[samples.len() - 101].truth.position_m;
    let slide_m = horizontal(start.position_m, last.position_m);
    let creep_m = horizontal(two_s_before, last.position_m);
    eprintln!(
        "slope pitch {pitch_deg}°, roll {roll_deg}°: trunk roll {:.3}°, pitch {:.3}°, slid \
         {slide_m:.4} m from the start, {creep_m:.5} m in the last 2 s, contacts {:?}",
        last.roll_rad.to_degrees(),
        last.pitch_rad.to_degrees(),
        last.contacts
    );
    (last, slide_m, creep_m)
}

#[test]
fn on_a_ten_degree_side_slope_the_trunk_rolls_with_the_ground_and_does_not_slide() {
    // The legs have no abduction: each leg is rigid across the trunk, so with all four feet on
    // the plane the hips stay parallel to it and the trunk rolls by the slope's 10°. What is
    // left is the downhill legs' larger share of the weight (the centre of mass is 0.17 m above
    // the ground, the feet 0.24 m apart): their servos give a little more within their 4°
    // proportional band, a few tenths of a degree more roll (measured 10.2°). Friction 0.8
    // holds up to 38.7°: the feet must not slide (measured 0.4 mm while standing up, then 0).
    let (truth, slide_m, creep_m) = stand_on_slope(0.0, 10.0);
    let roll_deg = truth.roll_rad.to_degrees();
    assert!((roll_deg - 10.0).abs() < 1.0, "roll {roll_deg}°");
    assert!(
        truth.pitch_rad.to_degrees().abs() < 0.5,
        "pitch {}",
        truth.pitch_rad
    );
    assert_eq!(truth.contacts, [true; 4]);
    assert!(!truth.trunk_contact);
    assert!(slide_m < 0.01, "slid {slide_m} m");
    assert!(creep_m < 0.001, "crept {creep_m} m in 2 s");
}

#[test]
fn on_a_ten_degree_downhill_slope_the_trunk_pitches_with_the_ground() {
    // The same argument along the trunk: the pitch follows the slope, the hind legs carry more.
    let (truth, slide_m, creep_m) = stand_on_slope(10.0, 0.0);
    let pitch_deg = truth.pitch_rad.to_degrees();
    assert!((pitch_deg - 10.0).abs() < 1.0, "pitch {pitch_deg}°");
    assert!(
        truth.roll_rad.to_degrees().abs() < 0.5,
        "roll {}",
        truth.roll_rad
    );
    assert_eq!(truth.contacts, [true; 4]);
    assert!(
        slide_m < 0.01 && creep_m < 0.001,
        "slid {slide_m} m, {creep_m} m late"
    );
}

#[test]
fn rough_heights_are_seeded_deterministic_and_within_the_amplitude() {
    let terrain = rough();
    let grid = RoughGrid::of(&terrain);
    assert_eq!(grid.cells, 400, "20 m in 5 cm cells");
    let heights = |terrain: &TerrainConfig| {
        let mut all = Vec::with_capacity((grid.cells + 1) * (grid.cells + 1));
        for ix in 0..=grid.cells {
            for iy in 0..=grid.cells {
                all.push(rough_height_m(terrain, ix, iy));
            }
        }
        all
    };
    let a = heights(&terrain);
    let b = heights(&terrain);
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    let other = heights(&TerrainConfig {
        rough_seed: 8,
        ..terrain.clone()
    });
    let same = a.iter().zip(&other).filter(|(x, y)| x == y).count();
    assert_eq!(same, 0, "another seed, another terrain");
    let amplitude = terrain.rough_amplitude_m;
    let (min, max) = a
        .iter()
        .fold((f64::MAX, f64::MIN), |(lo, hi), &h| (lo.min(h), hi.max(h)));
    let mean = a.iter().sum::<f64>() / a.len() as f64;
    eprintln!(
        "rough: {} heights in [{min:.5}, {max:.5}] m, mean {mean:.2e} m",
        a.len()
    );
    assert!(min >= -amplitude && max <= amplitude, "[{min}, {max}] m");
    // Uniform on [−A, A]: of n = 160 801 draws the extremes are within 0.1 % of ±A (the chance
    // of missing is 0.9995^n, nil) and the mean within 5 standard errors (A / √(3n)) of 0.
    assert!(min < -0.999 * amplitude && max > 0.999 * amplitude);
    let standard_error = amplitude / (3.0 * a.len() as f64).sqrt();
    assert!(mean.abs() < 5.0 * standard_error, "mean {mean}");
}

#[test]
fn the_heightfield_collider_has_the_generated_heights_where_they_belong() {
    let terrain = rough();
    let grid = RoughGrid::of(&terrain);
    let plant = plant_on(terrain.clone());
    for (ix, iy) in [
        (200, 200),
        (201, 200),
        (200, 203),
        (17, 389),
        (399, 1),
        (250, 90),
    ] {
        let [x, y] = grid.vertex_m(ix, iy);
        let height = plant
            .ground_height_m(x, y)
            .expect("the heightfield is under the point");
        let expected = rough_height_m(&terrain, ix, iy);
        assert!(
            (height - expected).abs() < 1e-9,
            "vertex ({ix}, {iy}): {height} vs {expected}"
        );
    }
    // Between two vertices the surface is linear.
    let [x, y] = grid.vertex_m(300, 100);
    let mid = plant
        .ground_height_m(x + 0.5 * grid.cell_m, y)
        .expect("ground");
    let expected = 0.5 * (rough_height_m(&terrain, 300, 100) + rough_height_m(&terrain, 301, 100));
    assert!((mid - expected).abs() < 1e-8, "{mid} vs {expected}");
    // Off the heightfield (10 m from the start), the floor below it catches the robot.
    let floor = plant.ground_height_m(10.5, 0.0).expect("the floor");
    assert!(
        (floor + terrain.rough_amplitude_m).abs() < 1e-12,
        "floor at {floor} m"
    );
}

#[test]
fn on_rough_ground_the_robot_starts_on_its_feet_stands_and_repeats_bit_for_bit() {
    // Built with its lowest foot 1 mm above the heightfield, the others up to 2 A = 2 cm above
    // theirs; holding its pose it touches down within 20 ms and drops under 2 cm (measured 7 mm
    // with two diagonal feet down after 0.5 s); standing it rests on three or four feet.
    let config = config_on(rough());
    let mut plant = plant_on(rough());
    let hold = config.hardware.sim.initial_joint_rad.map(Some);
    let start = plant.ground_truth().expect("ground truth");
    let mut first_contact_s = None;
    for step in 1..=500 {
        plant.step(0.001, &hold);
        let truth = plant.ground_truth().expect("ground truth");
        if first_contact_s.is_none() && truth.contacts.contains(&true) {
            first_contact_s = Some(step as f64 * 0.001);
        }
    }
    let settled = plant.ground_truth().expect("ground truth");
    let drop_m = start.position_m[2] - settled.position_m[2];
    eprintln!(
        "rough start: hips at {:.4} m, first contact after {first_contact_s:?} s, dropped \
         {drop_m:.4} m in 0.5 s, contacts {:?}",
        start.position_m[2], settled.contacts
    );
    assert!(
        first_contact_s.is_some_and(|t| t <= 0.02),
        "touched at {first_contact_s:?} s"
    );
    assert!(drop_m.abs() < 0.02, "dropped {drop_m} m");

    let a = stand_on(&config, 2.0);
    let b = stand_on(&config, 2.0);
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(
            x.truth.position_m.map(f64::to_bits),
            y.truth.position_m.map(f64::to_bits)
        );
        assert_eq!(x.joint_rad.map(f64::to_bits), y.joint_rad.map(f64::to_bits));
    }
    let last = a.last().expect("samples").truth;
    eprintln!(
        "rough stand: hips at {:.4} m, roll {:.2}°, pitch {:.2}°, contacts {:?}",
        last.position_m[2],
        last.roll_rad.to_degrees(),
        last.pitch_rad.to_degrees(),
        last.contacts
    );
    assert!(
        (last.position_m[2] - 0.2).abs() < 0.015,
        "hips at {} m",
        last.position_m[2]
    );
    assert!(last.roll_rad.abs() < 5f64.to_radians() && last.pitch_rad.abs() < 5f64.to_radians());
    assert!(!last.trunk_contact);
    assert!(
        last.contacts.iter().filter(|&&c| c).count() >= 3,
        "{:?}",
        last.contacts
    );
}

#[test]
fn the_step_is_at_its_distance_and_a_robot_on_it_stands_at_its_height() {
    let plant = plant_on(step(0.03, 0.5));
    for (x, expected) in [(0.0, 0.0), (0.49, 0.0), (0.51, 0.03), (3.0, 0.03)] {
        for y in [-5.0, 0.0, 5.0] {
            let height = plant.ground_height_m(x, y).expect("ground");
            assert!(
                (height - expected).abs() < 1e-12,
                "at ({x}, {y}): {height} m"
            );
        }
    }
    // With its edge 1 m behind the start the robot is built on the step (up or down), exactly
    // its height above (below) where it is built on the floor.
    let flat_start = plant_on(TerrainConfig::default())
        .ground_truth()
        .expect("truth");
    for height_m in [0.03, -0.03] {
        let on_step = plant_on(step(height_m, -1.0))
            .ground_truth()
            .expect("truth");
        let spawn_m = on_step.position_m[2] - flat_start.position_m[2];
        assert!(
            (spawn_m - height_m).abs() < 1e-6,
            "built {spawn_m} m higher"
        );
    }
    // Standing, its hips are the step's height above where they stand on the floor.
    let flat = stand_on(&RobotConfig::default(), 2.0);
    let top = stand_on(&config_on(step(0.03, -1.0)), 2.0);
    let rise_m = top.last().expect("samples").truth.position_m[2]
        - flat.last().expect("samples").truth.position_m[2];
    eprintln!("on the step: stands {rise_m:.6} m higher than on the floor");
    assert!((rise_m - 0.03).abs() < 0.001, "stands {rise_m} m higher");
}
