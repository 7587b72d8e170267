//! The joint encoders: parity, status and SPI faults each hit only what they must, and a stuck
//! joint reads its true angle.

use stoch_hardware::config::HardwareConfig;
use stoch_hardware::drivers::encoders::status;
use stoch_hardware::{Fault, HwError, RobotHardware};

use crate::support::{pose_counts, run_ticks, standing, warmed_up, ENCODER_RESOLUTION_RAD, TICK_S};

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
