//! The PCA9685 servo board: the exact bytes of its init sequence, a pose and a relax, the chip
//! model's pulse timing and PRESCALE rule, and a NACK from the board.

use embedded_hal::i2c::I2c;
use stoch_hardware::config::HardwareConfig;
use stoch_hardware::{Device, Fault, HwError, RobotHardware, SimHardware};

use crate::support::{counts_at, log, logged_sim, sim, warmed_up, writes_to, PRESCALE, TICK_S};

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
