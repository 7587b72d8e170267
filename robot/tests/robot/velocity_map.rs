//! The velocity map on synthetic inputs with known answers: the monotone table and its
//! inverse, the inverse map, the steering solve, the map's configuration checks and the
//! shipped map, and property tests on steering it, on the synthetic maps of
//! `velocity_support.rs`.

use crate::velocity_support::{close, spin_map, test_map};
use stoch_robot::config::RobotConfig;
use stoch_robot::core::config::VelocityMapConfig;
use stoch_robot::core::velocity_map::{MonotoneTable, VelocityMap};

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
