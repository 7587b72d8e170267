use stoch_hardware::{RobotHardware, SensorReadings, SimHardware};
use stoch_robot::calibrate::{
    calibrate, update_config_file, CalibrationError, CalibrationSettings, Progress,
};
use stoch_robot::config::RobotConfig;
use stoch_robot::core::Controller;
use stoch_robot::runtime::ManualClock;

const MOUNTING_RAD: [f64; 8] = [0.31, -0.52, 1.7, -2.9, 0.05, 0.77, -1.2, 2.4];

fn miscalibrated_robot() -> (RobotConfig, SimHardware) {
    let mut config = RobotConfig::default();
    config.hardware.sim.encoder_offset_rad = MOUNTING_RAD;
    let hardware = SimHardware::new(&config.hardware, 121).expect("sim");
    (config, hardware)
}

#[test]
fn homing_on_the_switches_recovers_the_encoder_mounting() {
    let (config, mut hardware) = miscalibrated_robot();
    let controller = Controller::new(&config.control).expect("valid");
    let mut clock = ManualClock::new(0);
    let mut stages = Vec::new();
    let directions = config.hardware.encoders.direction.map(i8::from);
    let result = calibrate(
        &mut hardware,
        &mut clock,
        controller.params(),
        &directions,
        &config.calibration,
        50.0,
        &mut |p| stages.push(p),
    )
    .expect("calibrates");
    for (joint, (found, mounted)) in result.offset_rad.iter().zip(MOUNTING_RAD).enumerate() {
        let error = (found - mounted + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        assert!(
            error.abs() < 0.01,
            "joint {joint}: found {found}, mounted {mounted}"
        );
    }
    assert_eq!(
        stages
            .iter()
            .filter(|p| matches!(p, Progress::Found { .. }))
            .count(),
        8,
        "progress for every joint"
    );

    // With the offsets configured, the encoders read the true joint angles.
    let mut fixed = config.clone();
    fixed.hardware.encoders.offset_rad = result.offset_rad;
    let mut reread = SimHardware::new(&fixed.hardware, 121).expect("sim");
    let mut readings = SensorReadings::default();
    reread.read_sensors(0.02, &mut readings);
    let truth = reread.bus().lock().joint_angles_rad();
    for (joint, (reading, true_rad)) in readings.joints.iter().zip(truth).enumerate() {
        assert!((reading.angle_rad - true_rad).abs() < 0.01, "joint {joint}");
    }
}

#[test]
fn a_switch_that_never_closes_is_a_clear_error() {
    let (mut config, mut hardware) = miscalibrated_robot();
    config.calibration = CalibrationSettings {
        switch_joint_deg: [0.0; 8],
        ..CalibrationSettings::default()
    };
    // The hip switch really sits 57° behind stand; looking just ahead of stand finds nothing.
    config.calibration.switch_joint_deg[0] = -20.0;
    config.calibration.overshoot_deg = 5.0;
    let controller = Controller::new(&config.control).expect("valid");
    let directions = [1; 8];
    let error = calibrate(
        &mut hardware,
        &mut ManualClock::new(0),
        controller.params(),
        &directions,
        &config.calibration,
        50.0,
        &mut |_| {},
    )
    .expect_err("no switch there");
    assert!(
        matches!(error, CalibrationError::SwitchNotFound { joint: 0, .. }),
        "{error:?}"
    );
    assert!(
        error.to_string().contains("FL hip") && error.to_string().contains("switch_joint_deg[0]")
    );
}

#[test]
fn the_result_is_written_into_the_config_file_keeping_its_comments() {
    let path = std::env::temp_dir().join(format!("stoch-calibration-{}.toml", std::process::id()));
    std::fs::write(
        &path,
        "# my robot\nrobot_id = \"rex\"\n\n[hardware.encoders]\n# hand-tuned\nclock_hz = 500000\n",
    )
    .expect("write");
    let result = stoch_robot::calibrate::CalibrationResult {
        offset_rad: MOUNTING_RAD,
        switch_raw_rad: [0.0; 8],
    };
    update_config_file(&path, &result).expect("updates");
    let text = std::fs::read_to_string(&path).expect("read");
    let _ = std::fs::remove_file(&path);
    assert!(
        text.contains("# my robot") && text.contains("# hand-tuned"),
        "{text}"
    );
    let config = RobotConfig::from_toml(&text).expect("still a valid config");
    assert_eq!(config.hardware.encoders.offset_rad, MOUNTING_RAD);
    assert_eq!(config.hardware.encoders.clock_hz, 500_000);
    assert_eq!(config.robot_id, "rex");
}
