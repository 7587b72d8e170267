//! The hardware layer on the simulated bus: exact bytes, one full tick, the chip models, every
//! injected fault's reaction, determinism and allocation-free ticks.

use std::f64::consts::TAU;

use embedded_hal::i2c::{Error as _, ErrorKind, I2c, NoAcknowledgeSource};
use stoch_hardware::config::{HardwareConfig, SimServoConfig};
use stoch_hardware::drivers::encoders::status;
use stoch_hardware::sim::{I2cLogEntry, SimBusError};
use stoch_hardware::{
    open_hardware, Device, Direction, Fault, HardwareKind, HwError, RobotHardware, SensorReadings,
    SimHardware, SimWorld, JOINT_COUNT,
};

#[path = "hardware/imu_fifo.rs"]
mod imu_fifo;

// ---------------------------------------------------------------------------------------------
// Allocation counting (per thread, so parallel tests do not disturb each other).

#[global_allocator]
static GLOBAL: stoch_test_support::alloc::MeteringAllocator =
    stoch_test_support::alloc::MeteringAllocator;

fn allocations() -> u64 {
    stoch_test_support::alloc::allocations_on_this_thread()
}

// ---------------------------------------------------------------------------------------------
// Helpers.

const TICK_S: f64 = 0.02;
/// The PRESCALE the robot computes from its `[control.pwm]` table (25 MHz, 50 Hz).
const PRESCALE: u8 = 121;

/// The OFF count for a pulse of `us` on a board whose oscillator is calibrated at 25 MHz.
fn counts(us: f64, prescale: u8) -> u16 {
    counts_at(us, prescale, 25e6)
}

/// The OFF count for a pulse of `us` with an oscillator calibrated at `oscillator_hz`.
fn counts_at(us: f64, prescale: u8, oscillator_hz: f64) -> u16 {
    let pwm_hz = oscillator_hz / (4096.0 * (f64::from(prescale) + 1.0));
    (us * 4096.0 * pwm_hz / 1e6).round() as u16
}
const ENCODER_RESOLUTION_RAD: f64 = TAU / 1024.0;

fn sim() -> SimHardware {
    SimHardware::new(&HardwareConfig::default(), PRESCALE).expect("the default sim starts")
}

/// A sim whose I2C log runs from power-up, so the init sequence is recorded too.
fn logged_sim(config: &HardwareConfig) -> SimHardware {
    let mut world = SimWorld::new(config);
    world.set_i2c_log(true);
    SimHardware::with_world(world, config, PRESCALE).expect("sim starts")
}

fn log(hw: &SimHardware) -> Vec<I2cLogEntry> {
    hw.bus().lock().take_i2c_log()
}

fn writes_to(entries: &[I2cLogEntry], address: u8) -> Vec<Vec<u8>> {
    let to_address = entries.iter().filter(|e| e.address == address);
    to_address.map(I2cLogEntry::written).collect()
}

/// The OFF count that commands `angle_rad` on the sim servo of `joint`, as the robot would map it.
fn counts_for(config: &SimServoConfig, angle_rad: f64) -> u16 {
    let servo_deg = (angle_rad - config.offset_rad).to_degrees() * config.direction.sign();
    let pulse_us = config.neutral_us + servo_deg * config.us_per_deg;
    counts(pulse_us, PRESCALE)
}

fn pose_counts(config: &HardwareConfig, pose: &[f64; JOINT_COUNT]) -> [u16; 8] {
    core::array::from_fn(|j| counts_for(&config.sim.servos[j], pose[j]))
}

/// Runs `ticks` loop ticks (read, write, advance) and returns the last readings and report.
fn run_ticks(
    hw: &mut SimHardware,
    counts: &[u16; JOINT_COUNT],
    ticks: usize,
    out: &mut SensorReadings,
) -> stoch_hardware::ReadReport {
    let mut report = Default::default();
    for _ in 0..ticks {
        report = hw.read_sensors(TICK_S, out);
        hw.write_servo_counts(counts).expect("servo write");
        hw.advance_simulation(TICK_S);
    }
    report
}

fn standing(config: &HardwareConfig) -> [f64; JOINT_COUNT] {
    core::array::from_fn(|j| config.sim.servos[j].offset_rad)
}

// ---------------------------------------------------------------------------------------------
// Exact PCA9685 bytes.

#[test]
fn init_sequence_bytes_are_exact() {
    let config = HardwareConfig::default();
    let hw = logged_sim(&config);
    let expected: Vec<Vec<u8>> = vec![
        vec![0x00, 0x11],       // MODE1: sleep (PRESCALE is only writable asleep), all-call
        vec![0xFE, 121],        // PRESCALE for 50 Hz at 25 MHz
        vec![0x01, 0x04],       // MODE2: totem-pole outputs
        vec![0x00, 0x31],       // MODE1: auto-increment, still asleep
        vec![0xFC, 0x00, 0x10], // ALL_LED_OFF: full-off on every channel
        vec![0x00, 0x21],       // MODE1: awake, auto-increment
    ];
    let entries = log(&hw);
    assert_eq!(writes_to(&entries, 0x40), expected);
    let world = hw.bus().lock();
    assert_eq!(world.pca().prescale(), 121);
    assert_eq!(world.pca().mode1(), 0x21);
}

#[test]
fn a_known_pose_is_one_33_byte_auto_increment_write() {
    let config = HardwareConfig::default();
    let mut hw = logged_sim(&config);
    log(&hw);
    hw.write_servo_counts(&[307; 8]).expect("write");
    let entries = log(&hw);
    assert_eq!(entries.len(), 1, "one transaction per tick: {entries:?}");
    assert!(entries[0].is_single_write());
    let mut expected = vec![0x06];
    for _ in 0..8 {
        expected.extend_from_slice(&[0x00, 0x00, 0x33, 0x01]); // ON = 0, OFF = 307, little-endian
    }
    assert_eq!(entries[0].address, 0x40);
    assert_eq!(entries[0].written(), expected);

    let mixed = [205, 307, 410, 0, 4095, 1, 256, 300];
    hw.write_servo_counts(&mixed).expect("write");
    let written = log(&hw)[0].written();
    for (channel, count) in mixed.iter().enumerate() {
        let [low, high] = count.to_le_bytes();
        assert_eq!(
            &written[1 + 4 * channel..5 + 4 * channel],
            &[0, 0, low, high]
        );
    }
}

#[test]
fn relax_is_one_full_off_write_and_counts_above_4095_send_nothing() {
    let config = HardwareConfig::default();
    let mut hw = logged_sim(&config);
    hw.write_servo_counts(&[307; 8]).expect("write");
    log(&hw);
    hw.relax().expect("relax");
    assert_eq!(writes_to(&log(&hw), 0x40), vec![vec![0xFC, 0x00, 0x10]]);
    let world = hw.bus().lock();
    assert!((0..16).all(|channel| world.pulse_us(channel).is_none()));
    drop(world);

    let mut counts = [307u16; 8];
    counts[2] = 5000;
    assert_eq!(
        hw.write_servo_counts(&counts),
        Err(HwError::InvalidCount {
            channel: 2,
            count: 5000
        })
    );
    assert!(log(&hw).is_empty(), "nothing sent for a bad count");
}

// ---------------------------------------------------------------------------------------------
// The chip models.

#[test]
fn pca9685_model_decodes_the_pulse_from_its_true_oscillator() {
    let mut config = HardwareConfig::default();
    let mut hw = SimHardware::new(&config, PRESCALE).expect("sim");
    hw.write_servo_counts(&[307; 8]).expect("write");
    let pulse = hw.bus().lock().pulse_us(0).expect("channel 0 pulses");
    let expected = 307.0 / 4096.0 * 1e6 / (25e6 / (4096.0 * 122.0));
    assert!((pulse - expected).abs() < 1e-9, "{pulse} vs {expected}");
    assert!((pulse - 1500.0).abs() < 5.0, "1500 µs within one count");

    // A board whose real oscillator runs 4 % fast produces shorter pulses for the same counts;
    // counts computed from the calibrated oscillator (the robot's `[control.pwm]`, with the
    // prescale it then passes in) bring the pulse back.
    config.sim.oscillator_hz = 26e6;
    let mut drifted = SimHardware::new(&config, PRESCALE).expect("sim");
    drifted.write_servo_counts(&[307; 8]).expect("write");
    let fast = drifted.bus().lock().pulse_us(0).expect("pulse");
    assert!((fast - pulse / 1.04).abs() < 1e-6, "{fast}");
    let calibrated_prescale = (26e6_f64 / (4096.0 * 50.0)).round() as u8 - 1;
    let mut calibrated = SimHardware::new(&config, calibrated_prescale).expect("sim");
    let counts = counts_at(1500.0, calibrated_prescale, 26e6);
    calibrated.write_servo_counts(&[counts; 8]).expect("write");
    let fixed = calibrated.bus().lock().pulse_us(0).expect("pulse");
    assert!((fixed - 1500.0).abs() < 5.0, "{fixed}");
}

#[test]
fn prescale_writes_outside_sleep_are_ignored_like_the_real_chip() {
    let hw = sim();
    let mut i2c = hw.bus().i2c();
    i2c.write(0x40, &[0xFE, 100])
        .expect("the chip acknowledges");
    assert_eq!(hw.bus().lock().pca().prescale(), 121, "awake: ignored");
    i2c.write(0x40, &[0x00, 0x31]).expect("sleep");
    i2c.write(0x40, &[0xFE, 100]).expect("write");
    assert_eq!(hw.bus().lock().pca().prescale(), 100, "asleep: taken");
    let mut mode1 = [0u8];
    i2c.write_read(0x40, &[0x00], &mut mode1)
        .expect("read back");
    assert_eq!(mode1[0] & 0x10, 0x10);
}

#[test]
fn unknown_addresses_nack_and_the_magnetometer_needs_the_bypass() {
    let config = HardwareConfig::default();
    let world = SimWorld::new(&config);
    let bus = stoch_hardware::SimBus::new(world);
    let mut i2c = bus.i2c();
    let err = i2c.write(0x41, &[0x00, 0x00]).expect_err("nothing at 0x41");
    assert_eq!(err, SimBusError::Nack);
    assert_eq!(
        err.kind(),
        ErrorKind::NoAcknowledge(NoAcknowledgeSource::Address)
    );
    let mut id = [0u8];
    assert!(
        i2c.write_read(0x0C, &[0x00], &mut id).is_err(),
        "AK8975 hidden"
    );
    i2c.write_read(0x68, &[0x75], &mut id).expect("MPU answers");
    assert_eq!(id[0], 0x68);
    i2c.write(0x68, &[0x37, 0x02]).expect("bypass on");
    i2c.write_read(0x0C, &[0x00], &mut id)
        .expect("AK8975 visible");
    assert_eq!(id[0], 0x48);
    // The PCA9685 answers the LED all-call address while MODE1 ALLCALL is set (power-up).
    assert!(i2c.write(0x70, &[0x00, 0x11]).is_ok());
}

#[test]
fn servos_reach_the_commanded_angle_without_exceeding_461_deg_per_s() {
    let config = HardwareConfig::default();
    let mut hw = SimHardware::new(&config, PRESCALE).expect("sim");
    let mut pose = standing(&config);
    pose[0] += 40f64.to_radians();
    pose[3] -= 50f64.to_radians();
    hw.write_servo_counts(&pose_counts(&config, &pose))
        .expect("write");
    let limit = 461f64.to_radians() + 1e-9;
    let mut previous = hw.bus().lock().joint_angles_rad();
    for _ in 0..400 {
        hw.advance_simulation(0.001);
        let now = hw.bus().lock().joint_angles_rad();
        for joint in 0..JOINT_COUNT {
            let speed = (now[joint] - previous[joint]).abs() / 0.001;
            assert!(speed <= limit, "joint {joint} moved at {speed} rad/s");
        }
        previous = now;
    }
    let world = hw.bus().lock();
    for joint in 0..JOINT_COUNT {
        let commanded = world.commanded_angle_rad(joint).expect("pulses");
        assert!((previous[joint] - commanded).abs() < 1e-3, "joint {joint}");
        // Pulse quantisation: one count is 4.9 µs, under 0.9° on these servos.
        assert!(
            (commanded - pose[joint]).abs() < 0.9f64.to_radians(),
            "joint {joint}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// One full tick.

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

// ---------------------------------------------------------------------------------------------
// Sensors.

#[test]
fn imu_reports_gravity_with_configured_bias_and_the_attitude_follows_the_body() {
    let mut config = HardwareConfig::default();
    config.sim.imu.accel_bias_mps2 = [0.3, 0.0, 0.0];
    config.sim.imu.gyro_bias_rad_s = [0.0, 0.0, 0.01];
    let mut hw = SimHardware::new(&config, PRESCALE).expect("sim");
    let mut out = SensorReadings::default();
    let (mut sum_ax, mut sum_gz) = (0.0, 0.0);
    for _ in 0..100 {
        hw.read_sensors(TICK_S, &mut out);
        sum_ax += out.imu.accel_mps2[0];
        sum_gz += out.imu.gyro_rad_s[2];
        hw.advance_simulation(TICK_S);
    }
    assert!((sum_ax / 100.0 - 0.3).abs() < 0.02, "accel x bias");
    assert!((sum_gz / 100.0 - 0.01).abs() < 0.002, "gyro z bias");
    assert!((out.imu.temperature_c - 25.0).abs() < 0.01);

    hw.bus().lock().set_attitude_rad(0.2, -0.1, 0.0);
    for _ in 0..250 {
        hw.read_sensors(TICK_S, &mut out);
        hw.advance_simulation(TICK_S);
    }
    // An accelerometer bias along x reads as extra pitch (nose up), as it would on the robot.
    let bias_tilt_rad = (0.3f64 / 9.80665).atan();
    assert!((out.imu.roll_rad - 0.2).abs() < 0.02, "{:?}", out.imu);
    assert!(
        (out.imu.pitch_rad - (-0.1 - bias_tilt_rad)).abs() < 0.02,
        "{:?}",
        out.imu
    );
}

#[test]
fn a_limit_switch_closes_near_its_stop() {
    let config = HardwareConfig::default();
    let mut hw = SimHardware::new(&config, PRESCALE).expect("sim");
    let knee = &config.sim.servos[1];
    let mut pose = standing(&config);
    pose[1] = knee.switch_rad + 0.02;
    let counts = pose_counts(&config, &pose);
    let mut out = SensorReadings::default();
    run_ticks(&mut hw, &counts, 30, &mut out);
    assert!(hw.bus().lock().limit_pressed(1));
    assert!(
        out.limits[1].valid && out.limits[1].pressed,
        "{:?}",
        out.limits[1]
    );
    assert!(out.limits[1].voltage_v < 0.1);
    assert!(!out.limits[0].pressed && out.limits[0].voltage_v > 3.0);
}

// ---------------------------------------------------------------------------------------------
// Injected faults: each gives its documented error, the rest keeps working, clearing recovers.

fn warmed_up() -> (SimHardware, [u16; 8], SensorReadings) {
    let config = HardwareConfig::default();
    let mut hw = SimHardware::new(&config, PRESCALE).expect("sim");
    let counts = pose_counts(&config, &standing(&config));
    let mut out = SensorReadings::default();
    let report = run_ticks(&mut hw, &counts, 10, &mut out);
    assert!(report.is_clean());
    (hw, counts, out)
}

#[test]
fn servo_board_nack_fails_the_write_and_sensors_keep_working() {
    let (mut hw, counts, mut out) = warmed_up();
    hw.inject(Fault::I2cNack { address: 0x40 });
    let expected = HwError::I2cNack {
        device: Device::ServoBoard,
        address: 0x40,
    };
    assert_eq!(hw.write_servo_counts(&counts), Err(expected));
    assert_eq!(hw.relax(), Err(expected));
    assert!(hw.read_sensors(TICK_S, &mut out).is_clean());
    assert!(expected.to_string().contains("0x40"), "{expected}");
    hw.clear(Fault::I2cNack { address: 0x40 });
    assert_eq!(hw.write_servo_counts(&counts), Ok(()));
}

#[test]
fn imu_timeout_is_reported_then_becomes_imu_lost_and_recovers() {
    let (mut hw, counts, mut out) = warmed_up();
    hw.inject(Fault::I2cTimeout { address: 0x68 });
    let timeout = HwError::I2cTimeout {
        device: Device::Imu,
        address: 0x68,
    };
    for tick in 1..=4u32 {
        let report = hw.read_sensors(TICK_S, &mut out);
        let expected = if tick < 3 {
            timeout
        } else {
            HwError::ImuLost {
                consecutive_failures: tick,
            }
        };
        assert_eq!(report.imu, Some(expected), "tick {tick}");
        assert!(!out.imu.valid);
        assert!(report.encoder_bus.is_none() && report.encoders.iter().all(Option::is_none));
        assert!(out.joints.iter().all(|j| j.valid));
        assert_eq!(hw.write_servo_counts(&counts), Ok(()));
        hw.advance_simulation(TICK_S);
    }
    hw.clear(Fault::I2cTimeout { address: 0x68 });
    let report = hw.read_sensors(TICK_S, &mut out);
    assert_eq!(report.imu, None);
    assert!(out.imu.valid);
}

#[test]
fn imu_loss_nacks_then_reports_imu_lost_and_reinitialises_when_back() {
    let (mut hw, _counts, mut out) = warmed_up();
    hw.inject(Fault::ImuLoss);
    let nack = HwError::I2cNack {
        device: Device::Imu,
        address: 0x68,
    };
    let reports: Vec<_> = (0..3)
        .map(|_| {
            hw.advance_simulation(TICK_S);
            hw.read_sensors(TICK_S, &mut out)
        })
        .collect();
    assert_eq!(reports[0].imu, Some(nack));
    assert_eq!(reports[1].imu, Some(nack));
    assert_eq!(
        reports[2].imu,
        Some(HwError::ImuLost {
            consecutive_failures: 3
        })
    );
    assert!(reports
        .iter()
        .all(|r| r.magnetometer.is_none() && r.error_count() == 1));
    // The chip browns out while away: it comes back asleep and is re-initialised.
    hw.clear(Fault::ImuLoss);
    hw.bus()
        .i2c()
        .write(0x68, &[0x6B, 0x80])
        .expect("reset the MPU");
    assert!(!hw.bus().lock().mpu().is_awake());
    let report = hw.read_sensors(TICK_S, &mut out);
    assert_eq!(report.imu, None);
    assert!(out.imu.valid && hw.bus().lock().mpu().is_awake());
}

#[test]
fn an_imu_that_reset_itself_is_noticed_and_reinitialised() {
    let (mut hw, _counts, mut out) = warmed_up();
    hw.bus()
        .i2c()
        .write(0x68, &[0x6B, 0x80])
        .expect("device reset");
    let report = hw.read_sensors(TICK_S, &mut out);
    assert_eq!(report.imu, Some(HwError::ImuReset));
    let report = hw.read_sensors(TICK_S, &mut out);
    assert_eq!(report.imu, None);
    assert!(out.imu.valid);
}

#[test]
fn limit_adc_nack_invalidates_only_its_four_switches() {
    let (mut hw, counts, mut out) = warmed_up();
    hw.inject(Fault::I2cNack { address: 0x48 });
    let report = run_ticks(&mut hw, &counts, 5, &mut out);
    assert_eq!(
        report.limit_adcs,
        [
            Some(HwError::I2cNack {
                device: Device::LimitAdc { index: 0 },
                address: 0x48
            }),
            None
        ]
    );
    assert!(out.limits[..4].iter().all(|l| !l.valid));
    assert!(out.limits[4..].iter().all(|l| l.valid));
    assert!(out.joints.iter().all(|j| j.valid) && out.imu.valid);
    hw.clear(Fault::I2cNack { address: 0x48 });
    let report = run_ticks(&mut hw, &counts, 6, &mut out);
    assert!(report.is_clean());
    assert!(out.limits.iter().all(|l| l.valid));
}

#[test]
fn encoder_parity_and_status_faults_hit_one_joint_only() {
    let (mut hw, _counts, mut out) = warmed_up();
    let before = out.joints[3].angle_rad;
    hw.inject(Fault::EncoderParity { joint: 3 });
    let lin = status::OCF | status::LIN;
    hw.inject(Fault::EncoderStatus {
        joint: 5,
        status_bits: lin,
    });
    let report = hw.read_sensors(TICK_S, &mut out);
    assert_eq!(
        report.encoders[3],
        Some(HwError::EncoderParity { joint: 3 })
    );
    assert_eq!(
        report.encoders[5],
        Some(HwError::EncoderStatus {
            joint: 5,
            bits: lin
        })
    );
    assert_eq!(report.error_count(), 2);
    assert!(!out.joints[3].valid && !out.joints[5].valid);
    assert_eq!(out.joints[3].angle_rad, before, "keeps the last good angle");
    let healthy = [0, 1, 2, 4, 6, 7];
    assert!(healthy.iter().all(|&j| out.joints[j].valid));
    let message = report.encoders[3].expect("error").to_string();
    assert!(
        message.contains("FR knee") && message.contains("parity"),
        "{message}"
    );
    hw.clear(Fault::EncoderParity { joint: 3 });
    hw.bus().lock().clear_all_faults();
    assert!(hw.read_sensors(TICK_S, &mut out).is_clean());
}

#[test]
fn spi_failure_invalidates_all_joints_and_nothing_else() {
    let (mut hw, _counts, mut out) = warmed_up();
    hw.inject(Fault::SpiFailure);
    let report = hw.read_sensors(TICK_S, &mut out);
    assert!(matches!(report.encoder_bus, Some(HwError::Spi { .. })));
    assert_eq!(report.error_count(), 1);
    assert!(out.joints.iter().all(|j| !j.valid));
    assert!(out.imu.valid);
    hw.clear(Fault::SpiFailure);
    assert!(hw.read_sensors(TICK_S, &mut out).is_clean());
}

#[test]
fn a_stuck_joint_reports_no_error_but_its_true_angle() {
    let config = HardwareConfig::default();
    let (mut hw, _counts, mut out) = warmed_up();
    let stuck_at = standing(&config)[6] + 0.25;
    hw.inject(Fault::StuckJoint {
        joint: 6,
        angle_rad: stuck_at,
    });
    let mut pose = standing(&config);
    pose[6] -= 0.2;
    let counts = pose_counts(&config, &pose);
    let report = run_ticks(&mut hw, &counts, 20, &mut out);
    assert!(report.is_clean());
    assert!((out.joints[6].angle_rad - stuck_at).abs() <= ENCODER_RESOLUTION_RAD);
    let commanded = hw.bus().lock().commanded_angle_rad(6).expect("pulses");
    assert!((commanded - out.joints[6].angle_rad).abs() > 0.4);
    hw.clear(Fault::StuckJoint {
        joint: 6,
        angle_rad: 0.0,
    });
    run_ticks(&mut hw, &counts, 20, &mut out);
    assert!((out.joints[6].angle_rad - commanded).abs() <= ENCODER_RESOLUTION_RAD);
}

// ---------------------------------------------------------------------------------------------
// Determinism, allocation, backends.

#[test]
fn equal_seeds_give_equal_runs() {
    let run = || {
        let config = HardwareConfig::default();
        let mut hw = SimHardware::new(&config, PRESCALE).expect("sim");
        let mut pose = standing(&config);
        pose[2] += 0.2;
        let counts = pose_counts(&config, &pose);
        let mut out = SensorReadings::default();
        (0..50)
            .map(|_| {
                run_ticks(&mut hw, &counts, 1, &mut out);
                out
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(run(), run());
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

#[test]
fn backends_are_chosen_by_name_and_pi_fails_clearly_without_devices() {
    assert_eq!("sim".parse::<HardwareKind>(), Ok(HardwareKind::Sim));
    assert_eq!("pi".parse::<HardwareKind>(), Ok(HardwareKind::Pi));
    assert!("arduino".parse::<HardwareKind>().is_err());
    let config = HardwareConfig::default();
    let sim = open_hardware(HardwareKind::Sim, &config, PRESCALE).expect("sim opens anywhere");
    assert_eq!(sim.kind(), HardwareKind::Sim);
    if !std::path::Path::new(&config.i2c.device).exists() {
        let error = open_hardware(HardwareKind::Pi, &config, PRESCALE)
            .err()
            .expect("no I2C bus here");
        let message = error.to_string();
        assert!(message.contains("/dev/i2c-1"), "{message}");
    }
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
fn the_robot_starts_without_an_imu_and_picks_it_up_later() {
    let config = HardwareConfig::default();
    let mut world = SimWorld::new(&config);
    world.inject(Fault::ImuLoss);
    let mut hw = SimHardware::with_world(world, &config, PRESCALE).expect("starts without the IMU");
    let mut out = SensorReadings::default();
    let report = hw.read_sensors(TICK_S, &mut out);
    assert!(report.imu.is_some() && !out.imu.valid);
    assert!(out.joints.iter().all(|j| j.valid));
    hw.clear(Fault::ImuLoss);
    let report = hw.read_sensors(TICK_S, &mut out);
    assert_eq!(report.imu, None);
    assert!(out.imu.valid);
}

#[test]
fn the_robot_does_not_start_without_its_servo_board() {
    let config = HardwareConfig::default();
    let mut world = SimWorld::new(&config);
    world.inject(Fault::I2cNack { address: 0x40 });
    let error = SimHardware::with_world(world, &config, PRESCALE)
        .err()
        .expect("no servo board, no robot");
    let message = error.to_string();
    assert!(
        message.contains("servo board") && message.contains("0x40"),
        "{message}"
    );
}
