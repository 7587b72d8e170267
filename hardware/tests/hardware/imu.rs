//! The IMU through the driver: gravity, bias and attitude, and its faults (timeout, loss, a chip
//! that reset itself), each reported, the rest kept working, and recovered from.

use embedded_hal::i2c::I2c;
use stoch_hardware::config::HardwareConfig;
use stoch_hardware::{Device, Fault, HwError, RobotHardware, SensorReadings, SimHardware};

use crate::support::{warmed_up, PRESCALE, TICK_S};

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
