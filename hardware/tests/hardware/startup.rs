//! Opening the hardware: backends chosen by name, the robot starting without its IMU, and not
//! starting without its servo board.

use stoch_hardware::config::HardwareConfig;
use stoch_hardware::{
    open_hardware, Fault, HardwareKind, RobotHardware, SensorReadings, SimHardware, SimWorld,
};

use crate::support::{PRESCALE, TICK_S};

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
