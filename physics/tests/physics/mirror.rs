//! The robot is its own mirror image: the trot started on its other diagonal walks the mirror
//! image of the trot, once every servo's neutral pulse is a whole PCA9685 count. With 1500 µs
//! (307.38 counts at 50.03 Hz) the pulses round 1.84 µs short and the right side's servos are
//! mounted mirrored, so the left joints stand 0.31° one way and the right 0.31° the other (0.6°
//! apart), and the walk drifts from its mirror image (SIMULATION.md, section Velocity commands:
//! the cause of the turns' left/right difference). The controller's commands mirror to rounding (1e-15 rad), but the plant is not
//! mirror-symmetric to the bit (most likely its iterative contact solver, which takes the feet in
//! a fixed order): the joints of the two runs differ by about 1e-4 rad from the first ticks, and
//! the walk amplifies that. So they are mirror images within a bar, not to the bit.

use super::*;
use stoch_robot::core::servo::PwmTiming;

/// The default robot with every neutral pulse (the controller's and the simulated servos') at
/// 1500 µs or moved to the nearest whole count from it, and the trot's diagonals in the given
/// order. 1500 µs is set, not taken from the defaults, so that the test keeps its meaning if
/// they are ever calibrated to a count.
fn robot(neutral_on_a_count: bool, offsets_cycles: [f64; 4]) -> RobotConfig {
    const NOMINAL_US: f64 = 1500.0;
    let mut config = RobotConfig::default();
    let pwm = PwmTiming::new(
        config.control.pwm.oscillator_hz,
        config.control.pwm.frequency_hz,
    );
    let neutral_us = if neutral_on_a_count {
        f64::from(pwm.counts(NOMINAL_US)) / pwm.counts_per_us
    } else {
        NOMINAL_US
    };
    for servo in config.control.servos.in_channel_order_mut() {
        servo.neutral_us = neutral_us;
    }
    for servo in &mut config.hardware.sim.servos {
        servo.neutral_us = neutral_us;
    }
    config.control.gaits.trot.offsets_cycles = offsets_cycles;
    config
}

/// The largest |y + y'| (m) and |yaw + yaw'| (rad) over 4 s of a trot at 2 Hz (after 2 s of
/// settling) and of its mirror: zero for a mirror-symmetric robot and solver.
fn mirror_error(neutral_on_a_count: bool) -> (f64, f64) {
    let setpoints = Setpoints {
        gait: Gait::Trot,
        frequency_hz: 2.0,
        amplitude: 1.0,
        turn: 0.0,
        ..Setpoints::default()
    };
    let trot = |offsets| walk_on(&robot(neutral_on_a_count, offsets), setpoints, 4.0);
    let (a, b) = (trot([0.0, 0.5, 0.5, 0.0]), trot([0.5, 0.0, 0.0, 0.5]));
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(&b)
        .fold((0.0_f64, 0.0_f64), |(lateral, yaw), (a, b)| {
            (
                lateral.max((a.truth.position_m[1] + b.truth.position_m[1]).abs()),
                yaw.max(stoch_protocol::angle::wrap_to_pi(a.truth.yaw_rad + b.truth.yaw_rad).abs()),
            )
        })
}

#[test]
fn the_trot_on_its_other_diagonal_is_its_mirror_image_once_the_pulses_round_alike() {
    // Measured: 12 mm and 0.018 rad on a count; 29 mm and 0.133 rad at 1500 µs.
    let (aligned_m, aligned_rad) = mirror_error(true);
    let (_, nominal_rad) = mirror_error(false);
    assert!(
        aligned_m < 0.025 && aligned_rad < 0.035,
        "on a count the trot should mirror within 25 mm and 0.035 rad: {aligned_m} m, {aligned_rad} rad"
    );
    assert!(
        nominal_rad > 3.0 * aligned_rad,
        "at 1500 µs the heading should drift from the mirror image several times as far: \
         {nominal_rad} rad against {aligned_rad} rad"
    );
}
