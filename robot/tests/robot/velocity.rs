//! The velocity controller on synthetic inputs with known answers: the sign of the
//! correction, anti-windup, saturation and the rate limits, and the loop driving by velocity.
//! The map it inverts is tested in `velocity_map.rs`, whose synthetic maps these tests use.

use crate::velocity_support::{close, spin_map, test_map};
use stoch_protocol::Gait;
use stoch_robot::core::config::VelocityConfig;
use stoch_robot::core::velocity::{
    Blocked, VelocityController, VelocityMeasurement, VelocityStep, VelocityTarget,
};
use stoch_robot::core::velocity_map::{GaitCommand, VelocityMap};

const DT_S: f64 = 0.02;

fn config() -> VelocityConfig {
    VelocityConfig {
        maps: [(Gait::Trot, test_map())].into(),
        ..VelocityConfig::default()
    }
}

fn target(forward_m_s: f64, yaw_rate_rad_s: f64) -> VelocityTarget {
    VelocityTarget {
        forward_m_s,
        yaw_rate_rad_s,
    }
}

fn measured(forward_m_s: f64, yaw_rate_rad_s: f64) -> VelocityMeasurement {
    VelocityMeasurement {
        forward_m_s,
        yaw_rate_rad_s,
    }
}

/// One trot tick of `c`: `wanted` against `reading`, walking or not.
fn trot_tick(
    c: &mut VelocityController,
    wanted: VelocityTarget,
    reading: VelocityMeasurement,
    walking: bool,
) -> VelocityStep {
    c.step(Gait::Trot, wanted, reading, walking, DT_S)
        .expect("trot has a map")
}

#[test]
fn a_correction_below_zero_does_not_turn_a_yaw_only_command_round() {
    let cfg = VelocityConfig {
        maps: [(Gait::Trot, spin_map(0.0))].into(),
        ..VelocityConfig::default()
    };
    let mut c = VelocityController::new(&cfg);
    trot_tick(&mut c, target(0.0, 0.3), measured(0.0, 0.0), false);
    for _ in 0..500 {
        // The robot creeps forwards; the correction asks for less than nothing.
        let step = trot_tick(&mut c, target(0.0, 0.3), measured(0.05, 0.3), true);
        assert!(step.command.amplitude > 0.0, "{step:?}");
        assert!(step.command.turn > 0.0, "{step:?}");
        assert_eq!(step.blocked[0], Blocked::Less, "less forward cannot be had");
    }
    assert!(c.state().integral[0] >= 0.0, "{:?}", c.state());
}

#[test]
fn the_integrals_wait_for_the_walk_to_settle() {
    let cfg = config();
    let mut c = VelocityController::new(&cfg);
    // A small error, so the correction stays inside the rate limits and only the delay holds
    // the integrals.
    let (wanted, reading) = (target(0.3, 0.2), measured(0.29, 0.19));
    let delay_ticks = (cfg.integral_delay_s / DT_S).round() as usize;
    for start in 0..2 {
        trot_tick(&mut c, wanted, reading, false);
        for _ in 0..delay_ticks - 1 {
            trot_tick(&mut c, wanted, reading, true);
            assert_eq!(c.state().integral, [0.0, 0.0], "start {start}");
        }
        for _ in 0..10 {
            trot_tick(&mut c, wanted, reading, true);
        }
        let [forward, yaw] = c.state().integral;
        assert!(forward > 0.0 && yaw > 0.0, "start {start}: {:?}", c.state());
    }
}

#[test]
fn a_yaw_only_the_top_stride_can_give_blocks_the_forward_integral_both_ways() {
    // The test map's largest yaw is 0.6 rad/s at its top stride; 2 rad/s needs more, so the
    // stride is at its top (more forward cannot be had) and the turn at its largest (less
    // cannot either).
    let mut c = VelocityController::new(&config());
    trot_tick(&mut c, target(0.1, 2.0), measured(0.0, 0.0), false);
    for _ in 0..500 {
        let step = trot_tick(&mut c, target(0.1, 2.0), measured(0.4, 0.6), true);
        assert_eq!(step.blocked, [Blocked::BothWays, Blocked::More]);
    }
    assert_eq!(c.state().integral, [0.0, 0.0], "{:?}", c.state());
}

#[test]
fn outside_walk_the_output_is_the_feedforward_and_nothing_integrates() {
    let mut c = VelocityController::new(&config());
    let step = c
        .step(
            Gait::Trot,
            target(0.3, 0.0),
            measured(0.0, 0.0),
            false,
            DT_S,
        )
        .expect("trot has a map");
    assert_eq!(
        step.command,
        GaitCommand {
            frequency_hz: 1.5,
            amplitude: 1.0,
            turn: 0.0
        }
    );
    assert_eq!(c.state().integral, [0.0, 0.0]);
    assert!(c
        .step(
            Gait::Bound,
            target(0.3, 0.0),
            measured(0.0, 0.0),
            true,
            DT_S
        )
        .is_none());
    assert!(c.has_map(Gait::Trot) && !c.has_map(Gait::Bound));
}

#[test]
fn a_slow_robot_gets_more_frequency_and_a_fast_one_less() {
    for (reading, faster) in [(0.2, true), (0.4, false)] {
        let mut c = VelocityController::new(&config());
        c.step(
            Gait::Trot,
            target(0.3, 0.0),
            measured(0.3, 0.0),
            false,
            DT_S,
        );
        let mut last = None;
        for _ in 0..200 {
            last = c.step(
                Gait::Trot,
                target(0.3, 0.0),
                measured(reading, 0.0),
                true,
                DT_S,
            );
        }
        let step = last.expect("a map");
        assert_eq!(step.command.frequency_hz > 1.5, faster, "{step:?}");
        assert_eq!(c.state().integral[0] > 0.0, faster);
    }
    // Yaw: turning too slowly left asks for more turn.
    let mut c = VelocityController::new(&config());
    c.step(
        Gait::Trot,
        target(0.3, 0.2),
        measured(0.3, 0.2),
        false,
        DT_S,
    );
    let ff = c.state().output.turn;
    for _ in 0..200 {
        c.step(Gait::Trot, target(0.3, 0.2), measured(0.3, 0.1), true, DT_S);
    }
    assert!(c.state().output.turn > ff + 0.05, "{:?}", c.state());
}

#[test]
fn the_integral_is_clamped_and_does_not_wind_up_against_saturation() {
    // Reachable command, persistent error: the integral stops at its clamp.
    let cfg = VelocityConfig {
        forward_integral_max_m_s: 0.1,
        ..config()
    };
    let mut c = VelocityController::new(&cfg);
    for _ in 0..2000 {
        c.step(
            Gait::Trot,
            target(0.2, 0.0),
            measured(0.15, 0.0),
            true,
            DT_S,
        );
    }
    assert!(close(c.state().integral[0], 0.1), "{:?}", c.state());
    // The map would saturate before the clamp: the integral stops where it saturates.
    let cfg = config();
    let mut c = VelocityController::new(&cfg);
    for _ in 0..2000 {
        c.step(Gait::Trot, target(0.3, 0.0), measured(0.0, 0.0), true, DT_S);
    }
    let i = c.state().integral[0];
    assert!(
        i > 0.0 && 0.3 + cfg.forward_kp * 0.3 + i < 0.4 + 0.02,
        "{i}"
    );
    // At the map's top speed more cannot help: the integral never grows.
    let mut c = VelocityController::new(&cfg);
    for _ in 0..500 {
        let step = c
            .step(Gait::Trot, target(0.4, 0.0), measured(0.2, 0.0), true, DT_S)
            .expect("a map");
        assert_eq!(step.blocked[0], Blocked::More);
    }
    assert_eq!(c.state().integral[0], 0.0);
    // ... and it unwinds at once when the robot is too fast.
    c.step(Gait::Trot, target(0.4, 0.0), measured(0.6, 0.0), true, DT_S);
    for _ in 0..100 {
        c.step(Gait::Trot, target(0.4, 0.0), measured(0.6, 0.0), true, DT_S);
    }
    assert!(c.state().integral[0] < 0.0);
}

#[test]
fn outputs_stay_in_range_and_move_at_most_their_rate() {
    let cfg = config();
    let mut c = VelocityController::new(&cfg);
    c.reset(
        GaitCommand {
            frequency_hz: 1.0,
            amplitude: 0.0,
            turn: 0.0,
        },
        measured(0.0, 0.0),
    );
    let mut previous = c.state().output;
    for tick in 0..500 {
        // Wild commands and readings, including a reversal and non-finite values.
        let (v, r) = if tick < 250 { (0.6, 1.0) } else { (-0.6, -1.0) };
        let reading = if tick % 7 == 0 { f64::NAN } else { -v };
        let step = c
            .step(Gait::Trot, target(v, r), measured(reading, -r), true, DT_S)
            .expect("a map");
        let out = step.command;
        assert!((1.0..=2.0).contains(&out.frequency_hz), "{out:?}");
        assert!(
            out.amplitude.abs() <= 1.0 && out.turn.abs() <= 1.0,
            "{out:?}"
        );
        assert!(
            (out.frequency_hz - previous.frequency_hz).abs()
                <= cfg.frequency_rate_hz_s * DT_S + 1e-12
        );
        assert!(
            (out.amplitude - previous.amplitude).abs() <= cfg.amplitude_rate_per_s * DT_S + 1e-12
        );
        assert!((out.turn - previous.turn).abs() <= cfg.turn_rate_per_s * DT_S + 1e-12);
        assert!(c.state().integral[0].abs() <= cfg.forward_integral_max_m_s);
        assert!(c.state().integral[1].abs() <= cfg.yaw_integral_max_rad_s);
        previous = out;
    }
    assert!(previous.amplitude < 0.0, "the reversal walks backwards");
}

#[test]
fn a_yaw_only_command_keeps_the_stride_the_turn_needs() {
    let mut c = VelocityController::new(&config());
    let step = c
        .step(
            Gait::Trot,
            target(0.0, 0.3),
            measured(0.0, 0.0),
            false,
            DT_S,
        )
        .expect("a map");
    // 0.3 rad/s needs the full turn at a 0.2 m/s stride: half the 0.4 m/s stride of 2 Hz,
    // the frequency the turn column was measured at (straight, 0.2 m/s is 1 Hz at amplitude 1).
    assert_eq!(step.command.frequency_hz, 2.0);
    assert!(close(step.command.amplitude, 0.5));
    assert!(close(step.command.turn, 1.0));
    // Less forward cannot be had; more yaw can, with a longer stride.
    assert_eq!(step.blocked, [Blocked::Less, Blocked::Free]);
}

#[test]
fn the_loop_drives_by_velocity_without_allocating_and_reports_it() {
    use crate::alloc_counter::allocations_on_this_thread;
    use crate::loop_rig::LoopRig;
    let mut rig = LoopRig::new().walking();
    rig.desired.velocity = Some(target(0.3, 0.2));
    let setpoints = rig.desired.setpoints;
    rig.setpoints(setpoints);
    rig.run(100);
    rig.records.reserve(1000);
    rig.events.reserve(1000);
    let before = allocations_on_this_thread();
    rig.run(500);
    assert_eq!(
        allocations_on_this_thread() - before,
        0,
        "the tick allocated"
    );
    let last = rig.last().status;
    assert_eq!(last.velocity, Some(target(0.3, 0.2)));
    assert_eq!(
        last.setpoints, setpoints,
        "status keeps the explicit setpoints"
    );
    let map = VelocityMap::new(&stoch_robot::core::config::default_trot_map()).expect("valid");
    let applied = last.applied;
    assert!(
        applied.frequency_hz >= 0.5 && applied.frequency_hz <= 2.5,
        "{applied:?}"
    );
    assert!(
        applied.amplitude > 0.0 && applied.turn >= 0.0,
        "{applied:?}"
    );
    assert!(map.max_forward_m_s() > 0.5);
    // Back to setpoints drive: the explicit setpoints apply again.
    rig.desired.velocity = None;
    rig.setpoints(setpoints);
    rig.run(2);
    assert_eq!(rig.last().status.velocity, None);
    assert_eq!(rig.last().status.applied.turn, setpoints.turn);
}

#[test]
fn velocity_drive_turns_under_its_maps_law_and_setpoints_under_the_configured_one() {
    let mut rig = crate::loop_rig::LoopRig::new().walking();
    assert!(
        !rig.control.params().inner_side_backward,
        "configured: stop"
    );
    // Yaw only, left: the shipped map's backward law steps the left (inner) legs backwards.
    rig.desired.velocity = Some(target(0.0, 0.5));
    let setpoints = rig.desired.setpoints;
    rig.setpoints(setpoints);
    rig.run(250);
    let alpha = rig.last().cpg.turn_alpha;
    assert!(
        alpha[0] < -0.5 && alpha[2] < -0.5,
        "FL and HL step back: {alpha:?}"
    );
    assert!(alpha[1] > 0.99 && alpha[3] > 0.99, "{alpha:?}");
    // The operator's own full-left turn stops the inner legs, as configured.
    rig.desired.velocity = None;
    rig.setpoints(stoch_protocol::Setpoints {
        turn: 1.0,
        ..setpoints
    });
    rig.run(250);
    let alpha = rig.last().cpg.turn_alpha;
    assert!(alpha[0].abs() < 0.01 && alpha[2].abs() < 0.01, "{alpha:?}");
}
