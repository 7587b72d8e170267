use crate::alloc_counter::allocations_on_this_thread;
use crate::loop_rig::LoopRig;
use stoch_hardware::sim::Fault;
use stoch_protocol::status::{RobotMode, Watchdog};
use stoch_protocol::Mode;
use stoch_robot::config::RobotConfig;
use stoch_robot::safety::{FaultCode, LoopEvent, ModeReason, OperatorToken};

#[test]
fn a_frozen_operator_makes_the_robot_stand_then_sit() {
    let mut rig = LoopRig::new().walking();
    rig.run(50);
    rig.heartbeats(None);
    let start = rig.records.len();
    rig.run_until(100, |r| r.status.watchdog == Watchdog::OperatorLostStand);
    let lost_after_s = (rig.records.len() - start) as f64 * crate::loop_rig::DT_S;
    assert!(
        (0.45..=0.56).contains(&lost_after_s),
        "stand stage after {lost_after_s} s"
    );
    assert!(rig.saw(|e| matches!(
        e,
        LoopEvent::Watchdog {
            to: Watchdog::OperatorLostStand,
            ..
        }
    )));
    rig.run_until(400, |r| r.status.mode == RobotMode::Stand);
    assert!(rig.saw(|e| matches!(
        e,
        LoopEvent::ModeChanged {
            to: RobotMode::Stand,
            reason: ModeReason::Sequence,
            ..
        }
    )));
    rig.run_until(600, |r| r.status.watchdog == Watchdog::OperatorLostSit);
    let sit_after_s = (rig.records.len() - start) as f64 * crate::loop_rig::DT_S;
    assert!(
        (9.9..=10.1).contains(&sit_after_s),
        "sit stage after {sit_after_s} s"
    );
    rig.run_until(400, |r| r.status.mode == RobotMode::Relax);
    // A new operator is accepted afterwards.
    rig.heartbeats(Some(5));
    rig.run(2);
    assert_eq!(rig.watchdog(), Watchdog::Ok);
    rig.mode(Mode::Walk);
    rig.run_until(600, |r| r.status.mode == RobotMode::Walk);
}

#[test]
fn a_vanished_operator_token_stops_stepping_at_once() {
    let mut rig = LoopRig::new().walking();
    rig.run(50);
    rig.token(OperatorToken::Gone);
    rig.run(1);
    assert_eq!(rig.watchdog(), Watchdog::OperatorLostStand);
    rig.run(5);
    assert!(rig.last().cpg.omega_desired_rad_s == 0.0 || rig.current_mode() != RobotMode::Walk);
}

#[test]
fn a_dead_servo_board_leads_to_estop_after_retries() {
    let mut rig = LoopRig::new().walking();
    rig.run(10);
    rig.inject(Fault::I2cNack { address: 0x40 });
    rig.run(4);
    assert_eq!(
        rig.current_mode(),
        RobotMode::Walk,
        "a few failures are retried, not fatal"
    );
    // The fifth failed write (each retried once) raises the fault; the next tick is an e-stop.
    rig.run(2);
    assert_eq!(rig.current_mode(), RobotMode::Estop);
    assert!(rig.last().status.faults.contains(FaultCode::ServoBoard));
    assert!(rig.saw(|e| matches!(e, LoopEvent::FaultRaised(FaultCode::ServoBoard))));
    rig.run(30);
    let health = rig
        .records
        .iter()
        .rev()
        .find_map(|r| r.health)
        .expect("loop health");
    assert!(
        health.i2c_errors >= 10,
        "every failed attempt is counted: {}",
        health.i2c_errors
    );
    rig.clear(Fault::I2cNack { address: 0x40 });
    rig.run(2);
    assert!(
        !rig.last().status.faults.contains(FaultCode::ServoBoard),
        "cleared once writes succeed"
    );
    assert_eq!(rig.current_mode(), RobotMode::Estop, "still latched");
    rig.mode(Mode::Reset);
    rig.run(1);
    assert_eq!(rig.current_mode(), RobotMode::Relax);
}

#[test]
fn an_encoder_parity_error_is_a_fault_of_that_joint_only() {
    let mut rig = LoopRig::new().walking();
    rig.inject(Fault::EncoderParity { joint: 3 });
    rig.run(5);
    let faults = rig.last().status.faults;
    assert!(faults.contains(FaultCode::Encoder(3)));
    assert_eq!(faults.iter().count(), 1, "{faults:?}");
    assert_eq!(rig.current_mode(), RobotMode::Walk, "walking goes on");
    rig.clear(Fault::EncoderParity { joint: 3 });
    rig.run(5);
    assert!(rig.saw(|e| matches!(e, LoopEvent::FaultCleared(FaultCode::Encoder(3)))));
    assert!(rig.last().status.faults.is_empty());
}

#[test]
fn a_stuck_joint_stops_stepping_and_forbids_walking() {
    let mut rig = LoopRig::new().walking();
    rig.run(50);
    rig.inject(Fault::StuckJoint {
        joint: 2,
        angle_rad: 0.3,
    });
    rig.run_until(100, |r| r.status.faults.contains(FaultCode::StuckJoint(2)));
    rig.run_until(400, |r| r.status.mode == RobotMode::Stand);
    rig.mode(Mode::Walk);
    rig.run(3);
    assert_eq!(rig.current_mode(), RobotMode::Stand);
}

#[test]
fn imu_loss_is_reported_and_walking_goes_on() {
    let mut rig = LoopRig::new().walking();
    rig.inject(Fault::ImuLoss);
    rig.run(10);
    assert!(rig.last().status.faults.contains(FaultCode::ImuLost));
    assert!(!rig.last().imu.valid);
    assert_eq!(rig.current_mode(), RobotMode::Walk);
    rig.clear(Fault::ImuLoss);
    rig.run(20);
    assert!(!rig.last().status.faults.contains(FaultCode::ImuLost));
}

#[test]
fn i2c_errors_are_counted_in_loop_health() {
    let mut rig = LoopRig::new().walking();
    rig.inject(Fault::I2cTimeout { address: 0x68 });
    rig.run(60);
    let health = rig
        .records
        .iter()
        .rev()
        .find_map(|r| r.health)
        .expect("health");
    assert!(health.i2c_errors > 0);
}

#[test]
fn a_loop_tick_allocates_nothing_in_steady_state() {
    let mut rig = LoopRig::new().walking();
    rig.run(100);
    rig.records.reserve(1000);
    rig.events.reserve(1000);
    let before = allocations_on_this_thread();
    rig.run(500);
    assert_eq!(allocations_on_this_thread() - before, 0);
}

#[test]
fn with_the_lead_limit_on_commands_stay_near_the_encoders_and_a_stuck_joint_is_still_found() {
    let mut config = RobotConfig::default();
    config.control.limits.servo_max_lead_deg = 10.0;
    let mut rig = LoopRig::with_config(config).walking();
    rig.run(100);
    // What was sent against the angles the gate read; the mode's own target runs ahead.
    let bound_rad = 10f64.to_radians() + 1e-9;
    let mut held = 0;
    for record in &rig.records {
        for sample in &record.joints.joints {
            let lead = (sample.commanded_rad - sample.measured_rad).abs();
            assert!(lead <= bound_rad, "tick {}: lead {lead} rad", record.tick);
            held += usize::from(lead > bound_rad - 0.01);
        }
    }
    assert!(
        held > 0,
        "the walk reaches the lead, so the limit is exercised"
    );
    // Jammed inside the joint's box, more than 25° below its swing. (A jam within 25° of the
    // swing is found by neither rule, with or without the lead limit.)
    rig.inject(Fault::StuckJoint {
        joint: 2,
        angle_rad: -1.3,
    });
    let ticks = rig.run_until(100, |r| r.status.faults.contains(FaultCode::StuckJoint(2)));
    assert!(
        ticks < 100,
        "the jammed joint is found although its command stays near it"
    );
}

#[test]
fn an_encoder_offset_beyond_the_lead_limit_stops_its_joint_and_is_reported() {
    // The robot believes FR hip's encoder offset is 20° more than the simulated mounting's:
    // every reading of that joint is 20° low, twice the lead limit.
    let mut config = RobotConfig::default();
    config.hardware.encoders.offset_rad[2] = 20f64.to_radians();
    let mut rig = LoopRig::with_config(config).walking();
    rig.run(150);
    let asked: Vec<f64> = rig
        .records
        .iter()
        .map(|r| r.joints.joints[2].target_rad)
        .collect();
    let (lo, hi) = asked
        .iter()
        .fold((f64::MAX, f64::MIN), |(lo, hi), a| (lo.min(*a), hi.max(*a)));
    for record in &rig.records {
        let sent = record.joints.joints[2].commanded_rad;
        assert!(
            sent >= lo - 1e-9 && sent <= hi + 1e-9,
            "tick {}: sent {sent} rad, outside what was ever asked ({lo} to {hi})",
            record.tick
        );
    }
    assert!(
        rig.saw(|e| matches!(e, LoopEvent::FaultRaised(FaultCode::StuckJoint(2)))),
        "the joint that cannot follow is reported"
    );
}

#[test]
fn an_encoder_offset_between_the_lead_and_the_stuck_bound_is_reported_while_standing() {
    // 12°: past the lead (10°), so the command freezes, but under the stuck bound (25°), so the
    // mode's command alone would never look far enough from the reading.
    let mut config = RobotConfig::default();
    config.hardware.encoders.offset_rad[4] = -12f64.to_radians();
    let mut rig = LoopRig::with_config(config);
    rig.heartbeats(Some(5));
    rig.mode(Mode::Stand);
    rig.run_until(200, |r| r.status.faults.contains(FaultCode::StuckJoint(4)));
}
