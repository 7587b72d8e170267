//! Velocity drive as the node and the physics plant see it: `cmd/velocity` into the mailbox,
//! refused for a gait without a map, left by an explicit setpoint or a switch to such a gait;
//! and one short walk on the plant tracking a straight command against the ground truth.

use stoch_protocol::status::EventKind;
use stoch_protocol::{DriveMode, Gait, Setpoints};
use stoch_robot::config::RobotConfig;
use stoch_robot::core::velocity::VelocityTarget;
use stoch_robot::node::commands::NodeShared;
use stoch_robot::runtime::control_loop::channels;
use stoch_robot::runtime::record::LoopStatus;
use stoch_robot::runtime::DesiredState;
use stoch_robot::sim_report::{SimRun, TickSample};

fn node() -> NodeShared {
    let (_loop_side, ends) = channels(DesiredState::default());
    NodeShared::new(ends.mailbox)
}

fn send(node: &NodeShared, kind: &str, json: &str) {
    let key = format!("stoch/stoch/cmd/{kind}");
    node.on_command(&key, Some("application/json"), json.as_bytes());
}

#[test]
fn the_node_enters_and_leaves_velocity_drive_as_the_protocol_says() {
    let node = node();
    send(
        &node,
        "velocity",
        r#"{"forward_m_s": 0.3, "yaw_rate_rad_s": -0.2}"#,
    );
    let expected = VelocityTarget {
        forward_m_s: 0.3,
        yaw_rate_rad_s: -0.2,
    };
    assert_eq!(node.lock().desired.velocity, Some(expected));
    // Status reports what the loop drove by.
    let report = LoopStatus {
        velocity: Some(expected),
        ..LoopStatus::default()
    };
    let (status, _) = node.lock().status(&report, (1, 2));
    assert_eq!(status.drive_mode, DriveMode::Velocity);
    let v = status.velocity.expect("the command in force");
    assert_eq!((v.forward_m_s, v.yaw_rate_rad_s), (0.3, -0.2));
    let (status, _) = node.lock().status(&LoopStatus::default(), (1, 2));
    assert_eq!(
        (status.drive_mode, status.velocity),
        (DriveMode::Setpoints, None)
    );
    // Height keeps the drive mode; an explicit turn leaves it.
    send(&node, "height", "0.19");
    assert_eq!(node.lock().desired.velocity, Some(expected));
    send(&node, "turn", "0.25");
    assert_eq!(node.lock().desired.velocity, None);
    assert_eq!(node.lock().desired.setpoints.turn, 0.25);

    // A switch to a gait without a map leaves velocity drive with a notice ...
    send(
        &node,
        "velocity",
        r#"{"forward_m_s": 0.2, "yaw_rate_rad_s": 0.0}"#,
    );
    assert!(node.lock().desired.velocity.is_some());
    send(&node, "gait", r#""bound""#);
    let state = node.lock();
    assert_eq!(state.desired.velocity, None);
    assert!(state
        .pending_events
        .iter()
        .any(|e| e.kind == EventKind::Notice && e.message.contains("no velocity map")));
    drop(state);
    // ... and such a gait refuses cmd/velocity with a sentence.
    let rejected = node.lock().rejected;
    send(
        &node,
        "velocity",
        r#"{"forward_m_s": 0.2, "yaw_rate_rad_s": 0.0}"#,
    );
    let state = node.lock();
    assert_eq!(state.desired.velocity, None);
    assert_eq!(state.rejected, rejected + 1);
    assert!(state
        .pending_events
        .iter()
        .any(|e| e.kind == EventKind::Rejected
            && e.message
                .starts_with("cmd/velocity: the bound gait has no velocity map")));
}

/// Walks the trot on the physics plant in velocity drive for `target`: 3 s to settle, then a
/// 4 s window, `each` called on every tick of it. The ground truth's mean forward speed (in
/// the body's own heading frame) and yaw rate over the window.
fn walk_by_velocity(target: VelocityTarget, mut each: impl FnMut(&TickSample)) -> (f64, f64) {
    let config = RobotConfig::default();
    let mut sim = SimRun::new(&config).expect("the physics robot starts");
    sim.setpoints(Setpoints {
        gait: Gait::Trot,
        ..config.setpoints
    });
    sim.velocity(Some(target));
    assert!(sim.start_walking(), "walk mode reached");
    assert!(sim.run_for(3.0, |_| {}));
    let (mut forward_sum, mut yaw_sum, mut n) = (0.0, 0.0, 0.0);
    assert!(sim.run_for(4.0, |s| {
        let (sin, cos) = s.truth.yaw_rad.sin_cos();
        let [vx, vy, _] = s.truth.velocity_m_s;
        forward_sum += vx * cos + vy * sin;
        yaw_sum += s.truth.yaw_rate_rad_s;
        n += 1.0;
        each(s);
    }));
    (forward_sum / n, yaw_sum / n)
}

/// The default `cargo test` physics check: 0.3 m/s straight, 3 s settle, 4 s window, ground
/// truth. The report's 8 s window is judged at max(10 %, 0.03 m/s); a window half as long is
/// held to 0.04 m/s (the stride's sway averages out less).
#[test]
fn a_straight_velocity_command_is_tracked_on_the_physics_plant() {
    let target = VelocityTarget {
        forward_m_s: 0.3,
        yaw_rate_rad_s: 0.0,
    };
    let (forward_m_s, _) = walk_by_velocity(target, |s| {
        assert_eq!(s.record.status.velocity.map(|v| v.forward_m_s), Some(0.3));
    });
    eprintln!("velocity 0.3 m/s: ground truth {forward_m_s:.3} m/s");
    assert!((forward_m_s - 0.3).abs() < 0.04, "{forward_m_s:.3} m/s");
}

/// A yaw-only command turns on the spot: the map's backward law steps the inner legs back.
/// Before it, the same command walked forwards at 0.16 m/s (measured here: 0.462 rad/s and
/// −0.001 m/s over the 4 s after a 3 s settle).
#[test]
fn a_yaw_only_velocity_command_turns_on_the_spot_on_the_physics_plant() {
    let target = VelocityTarget {
        forward_m_s: 0.0,
        yaw_rate_rad_s: 0.5,
    };
    let (forward_m_s, yaw_rad_s) = walk_by_velocity(target, |_| {});
    eprintln!("yaw only 0.5 rad/s: ground truth {forward_m_s:.3} m/s, {yaw_rad_s:.3} rad/s");
    assert!(yaw_rad_s > 0.35 && yaw_rad_s < 0.65, "{yaw_rad_s:.3} rad/s");
    assert!(forward_m_s.abs() < 0.04, "{forward_m_s:.3} m/s");
}
