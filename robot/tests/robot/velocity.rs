//! The velocity controller on synthetic inputs with known answers: the inverse map, the sign
//! of the correction, anti-windup, saturation and the rate limits.

use stoch_protocol::Gait;
use stoch_robot::config::RobotConfig;
use stoch_robot::core::config::{VelocityConfig, VelocityMapConfig};
use stoch_robot::core::velocity::{
    VelocityController, VelocityMeasurement, VelocityStep, VelocityTarget,
};
use stoch_robot::core::velocity_map::{GaitCommand, MonotoneTable, VelocityMap};

const DT_S: f64 = 0.02;

/// Speed 0.2 to 0.4 m/s over 1 to 2 Hz; yaw 0 to 0.6 rad/s over turn 0 to 1 at 2 Hz (0.4 m/s).
fn test_map() -> VelocityMapConfig {
    VelocityMapConfig {
        source: "synthetic".into(),
        frequency_hz: vec![1.0, 2.0],
        forward_m_s: vec![0.2, 0.4],
        turn_frequency_hz: 2.0,
        turn: vec![0.0, 1.0],
        yaw_rate_rad_s: vec![0.0, 0.6],
        yaw_deadband_rad_s: 0.0,
        turn_forward_scale: vec![],
        inner_side_backward: false,
    }
}

/// As [`test_map`] but under the backward law: yaw 0, 0.6, 1.2 rad/s at turn 0, 0.5, 1, the
/// forward speed falling to 1, 0.5 and `last_scale` of the straight one.
fn spin_map(last_scale: f64) -> VelocityMapConfig {
    VelocityMapConfig {
        turn: vec![0.0, 0.5, 1.0],
        yaw_rate_rad_s: vec![0.0, 0.6, 1.2],
        turn_forward_scale: vec![1.0, 0.5, last_scale],
        inner_side_backward: true,
        ..test_map()
    }
}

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

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

#[test]
fn the_monotone_table_inverts_by_interpolation_and_clamps_at_its_ends() {
    let t = MonotoneTable::new(&[1.0, 2.0, 3.0], &[0.1, 0.3, 0.4]).expect("valid");
    assert!(close(t.inverse(0.2), 1.5));
    assert!(close(t.inverse(0.35), 2.5));
    assert!(close(t.inverse(0.0), 1.0));
    assert!(close(t.inverse(9.0), 3.0));
    assert!(close(t.forward(2.5), 0.35));
    let mut last = 0.0;
    for k in 0..=100 {
        let x = t.inverse(0.05 + 0.004 * k as f64);
        assert!(x >= last, "the inverse is monotone");
        last = x;
    }
    assert!(MonotoneTable::new(&[1.0, 2.0], &[0.3, 0.3]).is_none());
    assert!(MonotoneTable::new(&[1.0, 2.0], &[0.3]).is_none());
}

#[test]
fn the_inverse_map_gives_frequency_above_the_slowest_speed_and_amplitude_below_it() {
    let map = VelocityMap::new(&test_map()).expect("valid");
    assert_eq!(map.stride_for(0.3), (1.5, 1.0));
    assert_eq!(map.stride_for(0.1), (1.0, 0.5));
    assert_eq!(map.stride_for(-0.3), (1.5, -1.0));
    assert_eq!(map.stride_for(0.9), (2.0, 1.0), "clamped to the top speed");
    assert_eq!(map.stride_for(0.0), (1.0, 0.0));
    // Yaw: the map's 0.3 rad/s at the 0.4 m/s reference stride is turn 0.5; at half the stride
    // the same yaw needs twice the rate at the reference, turn 1.
    assert!(close(map.turn_for(0.3, 0.4), 0.5));
    assert!(close(map.turn_for(-0.3, 0.4), -0.5));
    assert!(close(map.turn_for(0.3, 0.2), 1.0));
    assert!(
        close(map.turn_for(0.3, -0.4), -0.5),
        "backwards turns the other way"
    );
    assert_eq!(map.turn_for(0.3, 0.0), 0.0);
    // Without a forward-scale column, a yaw the forward stride cannot give holds the stride up
    // to what the yaw needs at the full turn.
    let held = map.steer(0.1, 0.3);
    assert!(
        close(held.turn, 1.0) && close(held.stride_m_s, 0.2),
        "{held:?}"
    );
    assert!(held.turn_at_most && !held.stride_at_top);
}

#[test]
fn steering_solves_for_the_turn_whose_yaw_per_metre_is_the_one_asked() {
    let map = VelocityMap::new(&spin_map(0.0)).expect("valid");
    assert!(map.inner_side_backward());
    // 0.1 m/s at 0.3 rad/s: Y(c)·0.1 = φ(c)·0.3·0.4 holds at c = 0.5 (Y 0.6, φ 0.5), and the
    // stride 0.3·0.4/0.6 = 0.2 m/s walks 0.2·0.5 = 0.1 m/s.
    let s = map.steer(0.1, 0.3);
    assert!(close(s.turn, 0.5) && close(s.stride_m_s, 0.2), "{s:?}");
    assert!(close(s.stride_m_s * map.forward_scale_at(s.turn), 0.1));
    // Yaw only: the turn where the forward speed is 0 (on the spot), a stride of 0.1 m/s.
    let s = map.steer(0.0, -0.3);
    assert!(close(s.turn, -1.0) && close(s.stride_m_s, 0.1), "{s:?}");
    assert!(!s.turn_at_most);
    // Backwards, the same turn turns the other way.
    let s = map.steer(-0.1, 0.3);
    assert!(close(s.turn, -0.5) && close(s.stride_m_s, -0.2), "{s:?}");
    // Past the top speed the stride stays at the top and the yaw is kept: 0.3 rad/s at the
    // 0.4 m/s reference is turn 0.25.
    let s = map.steer(0.45, 0.3);
    assert!(
        s.stride_at_top && close(s.stride_m_s, 0.4) && close(s.turn, 0.25),
        "{s:?}"
    );
    // When even the full turn walks forwards, yaw only takes it and says so.
    let s = VelocityMap::new(&spin_map(0.25))
        .expect("valid")
        .steer(0.0, 0.3);
    assert!(close(s.turn, 1.0) && s.turn_at_most, "{s:?}");
    // A turning stride slower than the turn columns' 0.4 m/s reference takes their 2 Hz with
    // the amplitude scaled; a faster one the straight table's frequency at amplitude 1.
    assert_eq!(map.turning_stride_for(0.1), (2.0, 0.25));
    assert_eq!(map.turning_stride_for(-0.2), (2.0, -0.5));
    assert_eq!(map.turning_stride_for(0.4), map.stride_for(0.4));
    // The dead band applies at the stride used: on the shipped map 0.3 rad/s at 0.5 m/s needs
    // a stride past the top, where the yaw per reference stride is above the band.
    let shipped = VelocityMap::new(&stoch_robot::core::config::default_trot_map()).expect("valid");
    let s = shipped.steer(0.5, 0.3);
    assert!(s.stride_at_top && s.turn > 0.3, "{s:?}");
    // Straight and non-finite.
    assert_eq!(map.steer(0.3, 0.0).turn, 0.0);
    assert_eq!(map.steer(f64::NAN, f64::NAN).stride_m_s, 0.0);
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
        assert_eq!(step.blocked[0], -1.0, "less forward cannot be had");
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
        assert_eq!(
            step.blocked,
            [stoch_robot::core::velocity::BLOCKED_BOTH_WAYS, 1.0]
        );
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
        assert_eq!(step.blocked[0], 1.0);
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
    assert_eq!(step.blocked, [-1.0, 0.0]);
}

#[test]
fn a_map_that_is_not_monotone_is_refused_with_its_key() {
    let text = "[control.velocity.maps.trot]\nfrequency_hz = [1.0, 2.0, 3.0]\n\
                forward_m_s = [0.2, 0.5, 0.4]\nturn_frequency_hz = 2.0\nturn = [0.0, 1.0]\n\
                yaw_rate_rad_s = [0.0, 0.6]\n";
    let error = RobotConfig::from_toml(text)
        .expect_err("not monotone")
        .to_string();
    assert!(
        error.contains("control.velocity.maps.trot.forward_m_s") && error.contains("increasing"),
        "{error}"
    );
    let text = "[control.velocity.maps.pace]\nfrequency_hz = [1.0, 2.0]\nforward_m_s = [0.2]\n\
                turn_frequency_hz = 2.0\nturn = [0.0, 1.0]\nyaw_rate_rad_s = [0.0, 0.6]\n";
    let error = RobotConfig::from_toml(text)
        .expect_err("lengths differ")
        .to_string();
    assert!(
        error.contains("control.velocity.maps.pace.forward_m_s"),
        "{error}"
    );
    let text =
        "[control.velocity.maps.trot]\nfrequency_hz = [1.0, 2.0]\nforward_m_s = [0.2, 0.4]\n\
                turn_frequency_hz = 2.0\nturn = [0.0, 1.0]\nyaw_rate_rad_s = [0.0, 0.6]\n\
                turn_forward_scale = [1.0]\n";
    let error = RobotConfig::from_toml(text)
        .expect_err("lengths differ")
        .to_string();
    assert!(
        error.contains("control.velocity.maps.trot.turn_forward_scale")
            && error.contains("turn (2)"),
        "{error}"
    );
    let text =
        "[control.velocity.maps.trot]\nfrequency_hz = [1.0, 2.0]\nforward_m_s = [0.2, 0.4]\n\
                turn_frequency_hz = 2.5\nturn = [0.0, 1.0]\nyaw_rate_rad_s = [0.0, 0.6]\n";
    let error = RobotConfig::from_toml(text)
        .expect_err("outside the table")
        .to_string();
    assert!(
        error.contains("control.velocity.maps.trot.turn_frequency_hz")
            && error.contains("1 to 2 Hz"),
        "{error}"
    );
    let text = "[control.velocity]\nforward_kp = -1.0\n";
    let error = RobotConfig::from_toml(text)
        .expect_err("negative gain")
        .to_string();
    assert!(error.contains("control.velocity.forward_kp"), "{error}");
}

#[test]
fn the_shipped_config_carries_the_trot_map_it_defaults_to() {
    let text = stoch_robot::config::DEFAULT_CONFIG_TOML;
    let value: toml::Value = toml::from_str(text).expect("parses");
    let trot = value
        .get("control")
        .and_then(|c| c.get("velocity"))
        .and_then(|v| v.get("maps"))
        .and_then(|m| m.get("trot"))
        .expect("robot/default-config.toml has [control.velocity.maps.trot]");
    let shipped: VelocityMapConfig = trot.clone().try_into().expect("a map");
    assert_eq!(shipped, stoch_robot::core::config::default_trot_map());
    assert!(
        shipped.source.contains("--velocity-map"),
        "it names its source"
    );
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

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 512, ..Default::default() })]

    /// Over any asked speed and yaw rate, the shipped map's steering stays in range, walks the
    /// way it was told, and inside the envelope gives back what the model was asked.
    #[test]
    fn steering_the_shipped_map_stays_in_range_and_inverts_its_model(
        forward in -0.8f64..0.8,
        yaw in -1.5f64..1.5,
    ) {
        let map = VelocityMap::new(&stoch_robot::core::config::default_trot_map()).expect("valid");
        let s = map.steer(forward, yaw);
        proptest::prop_assert!(s.turn.is_finite() && s.turn.abs() <= 1.0, "{s:?}");
        proptest::prop_assert!(s.stride_m_s.abs() <= map.max_forward_m_s() + 1e-12, "{s:?}");
        proptest::prop_assert!(s.stride_m_s == 0.0 || (s.stride_m_s < 0.0) == (forward < 0.0), "{s:?}");
        let (f, a) = if s.turn == 0.0 {
            map.stride_for(s.stride_m_s)
        } else {
            map.turning_stride_for(s.stride_m_s)
        };
        proptest::prop_assert!((0.5..=2.5).contains(&f) && a.abs() <= 1.0 + 1e-12, "{f} {a}");
        let c = s.turn.abs();
        if c > 0.0 && s.stride_at_top && c < map.max_turn() {
            // Saturated: the yaw is kept at the top stride.
            let r = map.max_forward_m_s() * map.yaw_at_reference(c) / map.turn_reference_m_s();
            proptest::prop_assert!((r - yaw.abs()).abs() < 1e-9, "{r} for {yaw}: {s:?}");
        }
        if c > 0.0 && !s.stride_at_top && !s.turn_at_most {
            // forward = s·φ(c) and yaw = s·T(c)/v_ref, as asked.
            let v = s.stride_m_s.abs() * map.forward_scale_at(c);
            let r = s.stride_m_s.abs() * map.yaw_at_reference(c) / map.turn_reference_m_s();
            proptest::prop_assert!((v - forward.abs()).abs() < 1e-9, "{v} for {forward}: {s:?}");
            proptest::prop_assert!((r - yaw.abs()).abs() < 1e-9, "{r} for {yaw}: {s:?}");
        }
    }
}
