use crate::loop_rig::{LoopRig, DT_S};
use stoch_protocol::status::RobotMode;
use stoch_protocol::{Mode, Setpoints};
use stoch_robot::safety::events::RefusalReason;
use stoch_robot::safety::LoopEvent;

fn max_joint_step(
    a: &stoch_protocol::telemetry::JointsFrame,
    b: &stoch_protocol::telemetry::JointsFrame,
) -> f64 {
    a.joints
        .iter()
        .zip(&b.joints)
        .map(|(x, y)| (x.commanded_rad - y.commanded_rad).abs())
        .fold(0.0, f64::max)
}

#[test]
fn the_robot_starts_relaxed_with_outputs_off() {
    let mut rig = LoopRig::new();
    rig.run(5);
    assert_eq!(rig.current_mode(), RobotMode::Relax);
    assert!(rig.last().joints.joints.iter().all(|j| j.pulse_us == 0.0));
    let world = rig.bus.lock();
    assert!(
        (0..8).all(|c| world.pulse_us(c).is_none()),
        "PCA9685 outputs are full-off"
    );
}

#[test]
fn stand_ramps_from_the_measured_pose_without_a_jump() {
    let mut rig = LoopRig::new();
    // Let the relaxed legs sit somewhere other than the stand pose.
    {
        let mut world = rig.bus.lock();
        for joint in 0..8 {
            let offset = if joint % 2 == 0 { -0.3 } else { 0.4 };
            let stand = world.joint_angles_rad()[joint];
            world.set_joint_angle_rad(joint, stand + offset);
        }
    }
    rig.run(3);
    let measured: Vec<f64> = rig
        .last()
        .joints
        .joints
        .iter()
        .map(|j| j.measured_rad)
        .collect();
    rig.mode(Mode::Stand);
    rig.run(1);
    let first = rig.last().joints;
    let ramp_step = 120f64.to_radians() * DT_S + 1e-9;
    for (j, sample) in first.joints.iter().enumerate() {
        assert!(
            (sample.commanded_rad - measured[j]).abs() <= ramp_step + 0.01,
            "joint {j} jumped from {} to {}",
            measured[j],
            sample.commanded_rad
        );
    }
    let ticks = rig.run_until(200, |r| {
        r.joints.joints.iter().all(|j| !j.limited)
            && r.status.mode == RobotMode::Stand
            && r.tick > 1
            && (r.joints.joints[0].commanded_rad + 0.5857).abs() < 1e-3
    });
    assert!(ticks > 5, "the ramp took time");
    for pair in rig.records.windows(2) {
        assert!(
            max_joint_step(&pair[0].joints, &pair[1].joints) <= ramp_step,
            "a ramp step exceeded 120°/s"
        );
    }
    assert!(rig.saw(|e| matches!(
        e,
        LoopEvent::ModeChanged {
            to: RobotMode::Stand,
            ..
        }
    )));
}

#[test]
fn walk_needs_a_live_operator() {
    let mut rig = LoopRig::new();
    rig.mode(Mode::Walk);
    rig.run(5);
    assert_eq!(rig.current_mode(), RobotMode::Relax);
    assert!(rig.saw(|e| matches!(
        e,
        LoopEvent::RequestRefused {
            requested: Mode::Walk,
            why: RefusalReason::NoLiveOperator,
            ..
        }
    )));
}

#[test]
fn walk_from_relax_stands_first_then_walks() {
    let mut rig = LoopRig::new().walking();
    assert!(rig.saw(|e| matches!(
        e,
        LoopEvent::ModeChanged {
            to: RobotMode::Stand,
            ..
        }
    )));
    rig.run(150);
    let cpg = rig.last().cpg;
    assert!(
        cpg.omega_rad_s > 5.0,
        "the CPG ramps up: ω = {}",
        cpg.omega_rad_s
    );
    let swing = rig
        .records
        .iter()
        .rev()
        .take(50)
        .map(|r| r.joints.joints[0].commanded_rad)
        .fold((f64::MAX, f64::MIN), |(lo, hi), q| (lo.min(q), hi.max(q)));
    assert!(swing.1 - swing.0 > 0.3, "the hip swings: {swing:?}");
}

#[test]
fn a_setpoint_takes_effect_at_the_next_tick() {
    let mut rig = LoopRig::new().walking();
    rig.run(10);
    let tick = rig.last().tick;
    rig.setpoints(Setpoints {
        frequency_hz: 1.0,
        ..Setpoints::default()
    });
    rig.run(1);
    assert_eq!(rig.last().tick, tick + 1);
    assert_eq!(rig.last().status.setpoints.frequency_hz, 1.0);
    assert!((rig.last().cpg.omega_desired_rad_s - std::f64::consts::TAU).abs() < 1e-12);
}

#[test]
fn estop_cuts_outputs_at_once_and_latches_until_reset() {
    let mut rig = LoopRig::new().walking();
    rig.run(20);
    rig.mode(Mode::Estop);
    rig.run(1);
    assert_eq!(rig.current_mode(), RobotMode::Estop);
    assert!(rig.last().status.estop_latched);
    assert!(
        (0..8).all(|c| rig.bus.lock().pulse_us(c).is_none()),
        "outputs off in the same tick"
    );
    rig.mode(Mode::Stand);
    rig.run(3);
    assert_eq!(rig.current_mode(), RobotMode::Estop);
    assert!(rig.saw(|e| matches!(
        e,
        LoopEvent::RequestRefused {
            why: RefusalReason::EstopLatched,
            ..
        }
    )));
    rig.mode(Mode::Reset);
    rig.run(1);
    assert_eq!(rig.current_mode(), RobotMode::Relax);
    rig.mode(Mode::Reset);
    rig.run(1);
    assert!(rig.saw(|e| matches!(
        e,
        LoopEvent::RequestRefused {
            why: RefusalReason::NothingToReset,
            ..
        }
    )));
}

#[test]
fn stand_from_walk_stops_stepping_first() {
    let mut rig = LoopRig::new().walking();
    rig.run(100);
    rig.mode(Mode::Stand);
    rig.run(1);
    assert_eq!(
        rig.current_mode(),
        RobotMode::Walk,
        "still walking while the stride winds down"
    );
    rig.run_until(400, |r| r.status.mode == RobotMode::Stand);
    rig.run(100);
    let last = rig.last().joints;
    assert!(
        (last.joints[0].commanded_rad + 0.5857).abs() < 1e-3,
        "standing pose reached"
    );
    for pair in rig.records.windows(2) {
        assert!(
            max_joint_step(&pair[0].joints, &pair[1].joints) <= 461f64.to_radians() * DT_S + 1e-9
        );
    }
}

#[test]
fn sit_lowers_the_body_then_relaxes() {
    let mut rig = LoopRig::new().walking();
    rig.run(20);
    rig.mode(Mode::Sit);
    rig.run_until(600, |r| r.status.mode == RobotMode::Sit);
    rig.run_until(600, |r| r.status.mode == RobotMode::Relax);
    assert!(
        rig.records
            .iter()
            .any(|r| r.status.mode == RobotMode::Sit && r.cpg.foot_y_m[0] > -0.14),
        "the feet came up to the rest height"
    );
    rig.run(2);
    assert!((0..8).all(|c| rig.bus.lock().pulse_us(c).is_none()));
}

#[test]
fn every_transition_of_the_mode_table() {
    use RobotMode::*;
    let mut rig = LoopRig::new();
    rig.heartbeats(Some(5));
    let wait_for = |rig: &mut LoopRig, mode: Mode, expect: RobotMode| {
        rig.mode(mode);
        rig.run_until(800, |r| r.status.mode == expect);
    };
    wait_for(&mut rig, Mode::Stand, Stand); // relax → stand
    wait_for(&mut rig, Mode::Relax, Relax); // stand → relax
    wait_for(&mut rig, Mode::Sit, Sit); // relax → sit
    wait_for(&mut rig, Mode::Stand, Stand); // sit → stand
    wait_for(&mut rig, Mode::Walk, Walk); // stand → walk
    wait_for(&mut rig, Mode::Relax, Relax); // walk → relax (drops at once)
    wait_for(&mut rig, Mode::Walk, Walk); // relax → (stand) → walk
    wait_for(&mut rig, Mode::Sit, Relax); // walk → (stop) → sit → relax
    wait_for(&mut rig, Mode::Estop, Estop); // relax → estop
    wait_for(&mut rig, Mode::Reset, Relax); // estop → relax
    wait_for(&mut rig, Mode::Stand, Stand);
    wait_for(&mut rig, Mode::Estop, Estop); // stand → estop
    wait_for(&mut rig, Mode::Reset, Relax);
}

#[test]
fn shutdown_sits_relaxes_and_ends_the_loop() {
    let mut rig = LoopRig::new().walking();
    rig.run(20);
    rig.ends
        .shutdown
        .store(true, std::sync::atomic::Ordering::SeqCst);
    let mut ended = false;
    for _ in 0..1000 {
        if !rig.run(1) {
            ended = true;
            break;
        }
    }
    assert!(ended, "the loop ends after a shutdown request");
    assert_eq!(rig.current_mode(), RobotMode::Relax);
    assert!(rig.saw(|e| matches!(
        e,
        LoopEvent::ModeChanged {
            to: RobotMode::Sit,
            ..
        }
    )));
}

#[test]
fn telemetry_ticks_are_consecutive_and_stamped() {
    let mut rig = LoopRig::new().walking();
    rig.run(100);
    for pair in rig.records.windows(2) {
        assert_eq!(pair[1].tick, pair[0].tick + 1);
        assert!(pair[1].stamp_ns > pair[0].stamp_ns);
        assert_eq!(pair[1].joints.tick, pair[1].tick);
        assert_eq!(pair[1].cpg.tick, pair[1].tick);
        assert_eq!(pair[1].imu.tick, pair[1].tick);
    }
    let health: Vec<_> = rig.records.iter().filter_map(|r| r.health).collect();
    assert!(
        health.len() >= rig.records.len() / 25 - 1,
        "loop health at 2 Hz"
    );
}
