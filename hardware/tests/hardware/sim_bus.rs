//! The simulated bus and world: who answers which address, the servo model's speed limit, and
//! equal seeds giving equal runs.

use embedded_hal::i2c::{Error as _, ErrorKind, I2c, NoAcknowledgeSource};
use stoch_hardware::config::HardwareConfig;
use stoch_hardware::sim::SimBusError;
use stoch_hardware::{RobotHardware, SensorReadings, SimHardware, SimWorld, JOINT_COUNT};

use crate::support::{pose_counts, run_ticks, standing, PRESCALE};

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
