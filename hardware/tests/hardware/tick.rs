//! One loop tick (read, write, advance): a full tick end to end, its bounded number of I2C
//! transactions, and no allocation in steady state.

use stoch_hardware::config::HardwareConfig;
use stoch_hardware::{Direction, RobotHardware, SensorReadings, SimHardware, JOINT_COUNT};

use crate::support::{
    allocations, log, logged_sim, pose_counts, run_ticks, standing, warmed_up, writes_to,
    ENCODER_RESOLUTION_RAD, PRESCALE, TICK_S,
};

#[test]
fn one_full_tick_reads_sensors_writes_servos_and_advances_the_world() {
    let mut config = HardwareConfig::default();
    // Encoders mounted with offsets and mixed directions, and calibrated to match.
    for joint in 0..JOINT_COUNT {
        let offset = 0.7 * joint as f64 - 2.0;
        let direction = if joint % 3 == 0 {
            Direction::Reversed
        } else {
            Direction::Forward
        };
        config.sim.encoder_offset_rad[joint] = offset;
        config.sim.encoder_direction[joint] = direction;
        config.encoders.offset_rad[joint] = offset;
        config.encoders.direction[joint] = direction;
    }
    let mut hw = SimHardware::new(&config, PRESCALE).expect("sim");
    let mut pose = standing(&config);
    pose[0] += 0.3;
    pose[5] -= 0.4;
    let counts = pose_counts(&config, &pose);
    let mut out = SensorReadings::default();

    // A single tick: read, write, advance.
    let report = hw.read_sensors(TICK_S, &mut out);
    assert!(
        report.is_clean(),
        "{:?}",
        report.errors().collect::<Vec<_>>()
    );
    hw.write_servo_counts(&counts).expect("write");
    hw.advance_simulation(TICK_S);
    assert!((hw.bus().lock().time_s() - TICK_S).abs() < 1e-12);
    assert!(
        hw.bus().lock().joint_angles_rad()[0] > pose[0] - 0.3,
        "joint 0 started moving"
    );

    // Half a second later every joint sits where the pulses command it.
    let report = run_ticks(&mut hw, &counts, 25, &mut out);
    assert!(
        report.is_clean(),
        "{:?}",
        report.errors().collect::<Vec<_>>()
    );
    let report = hw.read_sensors(TICK_S, &mut out);
    assert!(report.is_clean());
    let world = hw.bus().lock();
    for joint in 0..JOINT_COUNT {
        let commanded = world.commanded_angle_rad(joint).expect("pulses");
        let measured = out.joints[joint];
        assert!(measured.valid, "joint {joint}");
        let error = (measured.angle_rad - commanded).abs();
        assert!(
            error <= ENCODER_RESOLUTION_RAD,
            "joint {joint}: {error} rad"
        );
    }
    assert!(out.imu.valid);
    assert!(
        out.imu.roll_rad.abs() < 0.02 && out.imu.pitch_rad.abs() < 0.02,
        "{:?}",
        out.imu
    );
    assert!((out.imu.accel_mps2[2] - 9.81).abs() < 0.1);
    assert!(out.imu.mag_valid);
    assert!(
        out.limits.iter().all(|l| l.valid && !l.pressed),
        "{:?}",
        out.limits
    );
}

#[test]
fn a_tick_is_a_bounded_number_of_i2c_transactions() {
    let config = HardwareConfig::default();
    let mut hw = logged_sim(&config);
    let counts = pose_counts(&config, &standing(&config));
    let mut out = SensorReadings::default();
    run_ticks(&mut hw, &counts, 5, &mut out);
    log(&hw);
    let mut most = 0;
    for _ in 0..20 {
        run_ticks(&mut hw, &counts, 1, &mut out);
        let entries = log(&hw);
        assert_eq!(
            writes_to(&entries, 0x40).len(),
            1,
            "one servo write per tick"
        );
        most = most.max(entries.len());
    }
    // Servo write 1, MPU FIFO count and frames 2, magnetometer at most 3, each ADS1115 at most 4.
    assert!(most <= 14, "{most} transactions in one tick");
}

#[test]
fn steady_state_ticks_do_not_allocate() {
    let (mut hw, counts, mut out) = warmed_up();
    run_ticks(&mut hw, &counts, 10, &mut out);
    let probe = allocations();
    drop(std::hint::black_box(vec![0u8; 8]));
    assert!(allocations() > probe, "the counter sees allocations");
    let before = allocations();
    let report = run_ticks(&mut hw, &counts, 100, &mut out);
    let after = allocations();
    assert!(report.is_clean());
    assert_eq!(after - before, 0, "allocations in 100 ticks");
}
