//! The limit switches: a switch closes near its stop, and a NACK from one ADS1115 invalidates only
//! its four switches.

use stoch_hardware::config::HardwareConfig;
use stoch_hardware::{Device, Fault, HwError, SensorReadings, SimHardware};

use crate::support::{pose_counts, run_ticks, standing, warmed_up, PRESCALE};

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
