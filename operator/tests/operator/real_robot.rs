//! `send` against the real robot (loop, drivers on the simulated bus, Zenoh node) started
//! in-process the way `stoch-operator demo` starts it.

use std::time::Duration;

use stoch_hardware::HardwareKind;
use stoch_operator::demo::DemoOptions;
use stoch_operator::send::{send, SendError, SendOptions, Setting};
use stoch_robot::launch::{self, RunningRobot};

use super::common::{free_port, operator_session, unique_robot};

fn start(prefix: &str) -> (RunningRobot, String, String) {
    let id = unique_robot(prefix);
    let demo = DemoOptions::new(free_port(), id.clone());
    let config = demo.robot_config().expect("config");
    let hardware = launch::open_configured_hardware(&config, HardwareKind::Sim).expect("sim");
    let robot = launch::launch(&config, HardwareKind::Sim, hardware).expect("robot");
    (robot, id, demo.endpoint())
}

fn options(
    endpoint: &str,
    robot: &str,
    setting: Setting,
    value: &str,
    local_check: bool,
) -> SendOptions {
    SendOptions {
        session: operator_session(&[endpoint]),
        robot: Some(robot.to_string()),
        setting,
        value: value.to_string(),
        timeout: Duration::from_secs(5),
        local_check,
        operator: None,
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_setpoint_is_accepted_and_shown_in_force() {
    let (robot, id, ep) = start("real-ok");
    for (setting, value, shown) in [
        (Setting::Gait, "walk", "gait walk"),
        (Setting::Frequency, "1.2", "1.20 Hz"),
        (Setting::Amplitude, "-0.5", "amplitude -0.50"),
        (Setting::Turn, "0.25", "turn 0.25"),
        (Setting::Height, "0.18", "height 0.180 m"),
        (Setting::Mode, "stand", "mode stand"),
    ] {
        let line = send(&options(&ep, &id, setting, value, true))
            .await
            .unwrap_or_else(|e| panic!("{value}: {e}"));
        assert!(line.contains(shown), "{line} should show {shown}");
    }
    tokio::task::spawn_blocking(move || robot.stop())
        .await
        .expect("join")
        .expect("stops");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn out_of_range_is_rejected_by_the_real_robot() {
    let (robot, id, ep) = start("real-rej");
    let err = send(&options(&ep, &id, Setting::Frequency, "5", false))
        .await
        .expect_err("rejected");
    assert!(matches!(err, SendError::Rejected { .. }), "{err:?}");
    assert_eq!(err.exit_code(), 1);
    assert!(
        err.to_string()
            .ends_with("cmd/frequency: 5.0 Hz is out of range; allowed 0.0 to 3.0 Hz"),
        "{err}"
    );
    let err = send(&options(&ep, &id, Setting::Mode, "reset", true))
        .await
        .expect_err("nothing to reset");
    assert!(
        err.to_string().contains("reset only clears an e-stop"),
        "{err}"
    );
    // The setpoint in force is unchanged.
    let line = send(&options(&ep, &id, Setting::Gait, "trot", true))
        .await
        .expect("accepted");
    assert!(line.contains("2.00 Hz"), "{line}");
    tokio::task::spawn_blocking(move || robot.stop())
        .await
        .expect("join")
        .expect("stops");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_real_robot_takes_a_velocity_on_trot_and_refuses_it_on_a_gait_without_a_map() {
    let (robot, id, ep) = start("real-vel");
    let line = send(&options(&ep, &id, Setting::Velocity, "0.2 -0.1", true))
        .await
        .expect("trot has a velocity map");
    assert!(
        line.contains("velocity drive 0.20 m/s -0.10 rad/s"),
        "{line}"
    );
    // An explicit frequency returns to setpoints drive.
    let line = send(&options(&ep, &id, Setting::Frequency, "1.5", true))
        .await
        .expect("frequency");
    assert!(!line.contains("velocity drive"), "{line}");
    // A gait without a map (the walk has none in the shipped configuration) refuses it.
    send(&options(&ep, &id, Setting::Gait, "walk", true))
        .await
        .expect("walk");
    let err = send(&options(&ep, &id, Setting::Velocity, "0.2 0", true))
        .await
        .expect_err("no map");
    assert!(matches!(err, SendError::Rejected { .. }), "{err:?}");
    assert!(err.to_string().contains("cmd/velocity:"), "{err}");
    tokio::task::spawn_blocking(move || robot.stop())
        .await
        .expect("join")
        .expect("stops");
}
