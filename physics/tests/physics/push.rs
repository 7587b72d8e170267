//! Pushes (`[[hardware.sim.physics.pushes]]`): the impulse reaches the trunk in the step that
//! starts at its time, and changes the robot's velocity by impulse over mass.

use stoch_hardware::config::{PushConfig, PushFrame};
use stoch_hardware::sim::Plant;
use stoch_physics::PhysicsPlant;
use stoch_robot::config::RobotConfig;

const DT_S: f64 = 0.001;

/// The standing robot, holding its initial pose, with `pushes`, on a floor of `friction`.
fn plant_with(pushes: Vec<PushConfig>, friction: f64) -> (PhysicsPlant, [Option<f64>; 8]) {
    let mut config = RobotConfig::default();
    config.hardware.sim.physics.pushes = pushes;
    config.hardware.sim.physics.friction = friction;
    let hold = config.hardware.sim.initial_joint_rad.map(Some);
    let plant = PhysicsPlant::new(
        &config.hardware.sim,
        stoch_robot::launch::leg_lengths(&config),
    );
    (plant, hold)
}

/// What each of `steps` steps leaves: the hips' position and velocity (`telemetry/body`'s point)
/// and the whole robot's centre-of-mass velocity.
#[derive(Clone, Copy, Debug)]
struct After {
    hips_m: [f64; 3],
    hips_m_s: [f64; 3],
    com_m_s: [f64; 3],
}

fn run(plant: &mut PhysicsPlant, hold: &[Option<f64>; 8], steps: usize) -> Vec<After> {
    (0..steps)
        .map(|_| {
            plant.step(DT_S, hold);
            let truth = plant.ground_truth().expect("ground truth");
            After {
                hips_m: truth.position_m,
                hips_m_s: truth.velocity_m_s,
                com_m_s: plant.centre_of_mass_velocity_m_s(),
            }
        })
        .collect()
}

fn change(after: [f64; 3], before: [f64; 3]) -> [f64; 3] {
    core::array::from_fn(|axis| after[axis] - before[axis])
}

fn lateral_push_at_one_second() -> PushConfig {
    PushConfig {
        time_s: 1.0,
        impulse_n_s: [0.0, 3.0, 0.0],
        frame: PushFrame::Heading,
    }
}

/// Step `k` (0-based) runs from `k` ms to `k + 1` ms: the push at 1 s is in step 1000. Its
/// position moves in that step; rapier writes the velocities back a step late, so they show it
/// after step 1001, the step right after.
const PUSH_STEP: usize = 1000;

#[test]
fn a_lateral_push_changes_the_velocity_by_impulse_over_mass_in_the_step_at_its_time() {
    // On a nearly frictionless floor (the robot still stands: the floor holds its weight) the
    // ground cannot take any of the sideways impulse back: the centre of mass gains J / M.
    let (mut plant, hold) = plant_with(vec![lateral_push_at_one_second()], 1e-6);
    let after = run(&mut plant, &hold, PUSH_STEP + 3);
    let mass_kg = plant.mass_kg();
    assert!(
        (mass_kg - (3.1 + 8.0 * 0.047)).abs() < 1e-12,
        "mass {mass_kg} kg"
    );
    let expected_m_s = 3.0 / mass_kg;
    let moved_m = |k: usize| after[k].hips_m[1] - after[k - 1].hips_m[1];
    assert!(moved_m(PUSH_STEP - 1).abs() < 1e-7, "moved before its time");
    assert!(
        moved_m(PUSH_STEP) > 0.8 * expected_m_s * DT_S,
        "not moved in its step"
    );
    let com = change(after[PUSH_STEP + 1].com_m_s, after[PUSH_STEP].com_m_s);
    let hips = change(after[PUSH_STEP + 1].hips_m_s, after[PUSH_STEP].hips_m_s);
    eprintln!(
        "push 3 N·s on {mass_kg:.3} kg, friction 1e-6: expected {expected_m_s:.5} m/s, centre \
         of mass {com:.5?}, hips {hips:.5?} m/s"
    );
    assert!(
        (com[1] - expected_m_s).abs() < 1e-3 * expected_m_s,
        "{com:?}"
    );
    assert!(com[0].abs() < 1e-3 * expected_m_s, "{com:?}");
    // The hips: the push acts at the trunk's centre of mass, 7 mm above the robot's, so the
    // robot also starts to roll (about 1 rad/s for a roll inertia near 0.02 kg·m²) and the
    // hips, 42 mm above the robot's centre of mass, move a few per cent faster (measured 3.4 %).
    assert!(
        hips[1] > expected_m_s && hips[1] < 1.06 * expected_m_s,
        "{hips:?}"
    );
    // Once only: the step after adds nothing like it.
    let later = change(after[PUSH_STEP + 2].com_m_s, after[PUSH_STEP + 1].com_m_s);
    assert!(
        later[1].abs() < 1e-3 * expected_m_s,
        "pushed twice: {later:?}"
    );
}

#[test]
fn on_the_rubber_floor_the_planted_feet_take_a_little_of_a_push_back() {
    // Friction 0.8: in the step the feet's friction takes some of the impulse back, up to 0.8
    // times the normal impulse, which the push's tipping raises on the far feet (measured 2.0 %
    // of it; the hips 3.5 % faster than J / M, as on the frictionless floor).
    let (mut plant, hold) = plant_with(vec![lateral_push_at_one_second()], 0.8);
    let after = run(&mut plant, &hold, PUSH_STEP + 2);
    let expected_m_s = 3.0 / plant.mass_kg();
    let com = change(after[PUSH_STEP + 1].com_m_s, after[PUSH_STEP].com_m_s);
    let hips = change(after[PUSH_STEP + 1].hips_m_s, after[PUSH_STEP].hips_m_s);
    eprintln!(
        "push 3 N·s, friction 0.8: expected {expected_m_s:.5} m/s, centre of mass {com:.5?}, \
         hips {hips:.5?} m/s"
    );
    assert!(
        com[1] > 0.97 * expected_m_s && com[1] < 0.99 * expected_m_s,
        "{com:?}"
    );
    assert!(
        hips[1] > 0.97 * expected_m_s && hips[1] < 1.06 * expected_m_s,
        "{hips:?}"
    );
}

#[test]
fn pushes_at_the_same_time_add_up_in_their_frames() {
    // At yaw 0 the heading frame is the world's; the two pushes, one in each, add up.
    let pushes = vec![
        PushConfig {
            time_s: 0.5,
            impulse_n_s: [0.0, -2.0, 0.0],
            frame: PushFrame::Heading,
        },
        PushConfig {
            time_s: 0.5,
            impulse_n_s: [1.5, 0.0, 0.0],
            frame: PushFrame::World,
        },
    ];
    let (mut plant, hold) = plant_with(pushes, 1e-6);
    let after = run(&mut plant, &hold, 502);
    let mass_kg = plant.mass_kg();
    let com = change(after[501].com_m_s, after[500].com_m_s);
    let expected = [1.5 / mass_kg, -2.0 / mass_kg];
    eprintln!("two pushes: centre of mass {com:.5?} m/s, expected {expected:.5?}");
    for axis in 0..2 {
        assert!(
            (com[axis] - expected[axis]).abs() < 1e-3 * expected[axis].abs(),
            "{com:?} vs {expected:?}"
        );
    }
}
