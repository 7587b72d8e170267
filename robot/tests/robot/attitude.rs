//! The attitude feedback law on synthetic IMU samples with known answers, and its effect on
//! the controller's feet through the foot filter.

use crate::common::DT_S;
use stoch_protocol::Setpoints;
use stoch_robot::core::attitude::{AttitudeGains, AttitudeSample};
use stoch_robot::core::{ControlConfig, Controller, FootPosition, LEG_COUNT};

const FL: usize = 0;
const FR: usize = 1;
const HL: usize = 2;
const HR: usize = 3;
const HIP_SPACING_M: [f64; 2] = [0.25, 0.24];

fn gains() -> AttitudeGains {
    AttitudeGains {
        enabled: true,
        drop_gain_per_s: [30.0, 30.0],
        rate_gain: [0.5, 0.5],
        max_correction_m: 0.03,
        foot_filter_gain_per_s: 10.0,
        hip_spacing_m: HIP_SPACING_M,
    }
}

fn sample(roll_rad: f64, pitch_rad: f64) -> AttitudeSample {
    AttitudeSample {
        roll_rad,
        pitch_rad,
        valid: true,
        ..AttitudeSample::default()
    }
}

fn dy(delta: &[FootPosition; LEG_COUNT]) -> [f64; LEG_COUNT] {
    delta.map(|d| d.y_m)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

#[test]
fn level_and_still_gives_no_feedback() {
    assert_eq!(
        gains().feedback(&sample(0.0, 0.0)),
        [FootPosition::default(); 4]
    );
}

#[test]
fn left_side_up_shortens_the_left_legs_and_extends_the_right_ones_by_the_derived_amount() {
    let roll_rad = 2f64.to_radians();
    let g = gains();
    let delta = g.feedback(&sample(roll_rad, 0.0));
    // drop = ∓(W/2) sin(roll); Δy = −k_p drop; the steady extension is −Δy / a_X.
    let drop_m = 0.12 * roll_rad.sin();
    let expected = 30.0 * drop_m;
    let [fl, fr, hl, hr] = dy(&delta);
    assert!(close(fl, expected) && close(hl, expected), "{delta:?}");
    assert!(close(fr, -expected) && close(hr, -expected), "{delta:?}");
    assert!(delta.iter().all(|d| d.x_m == 0.0));
    let ext = g.steady_extension_m(&delta);
    assert!(ext[FL] < 0.0 && ext[HL] < 0.0 && ext[FR] > 0.0 && ext[HR] > 0.0);
    assert!(close(ext[FR], 3.0 * drop_m), "{ext:?}");
}

#[test]
fn nose_down_extends_the_front_legs_and_shortens_the_hind_ones() {
    let delta = gains().feedback(&sample(0.0, 0.03));
    let [fl, fr, hl, hr] = dy(&delta);
    let expected = 30.0 * 0.125 * 0.03f64.sin();
    assert!(close(fl, -expected) && close(fr, -expected), "{delta:?}");
    assert!(close(hl, expected) && close(hr, expected), "{delta:?}");
    // Nose down puts the front hips low: the front legs extend.
    let ext = gains().steady_extension_m(&delta);
    assert!(ext[FL] > 0.0 && ext[FR] > 0.0 && ext[HL] < 0.0 && ext[HR] < 0.0);
}

#[test]
fn a_large_tilt_is_bounded_by_the_maximum_correction() {
    let g = gains();
    let delta = g.feedback(&sample(-0.5, 0.4));
    let ext = g.steady_extension_m(&delta);
    for e in ext {
        assert!(e.abs() <= 0.03 + 1e-15, "{ext:?}");
    }
    // Roll right side up and nose down: FR is high at one end and low at the other; FL is
    // low on both counts and HR high on both, so those two sit at the bound.
    assert!(close(ext[FL], 0.03) && close(ext[HR], -0.03), "{ext:?}");
}

#[test]
fn the_rate_term_damps_the_motion_it_sees() {
    let g = gains();
    let rolling_left_up = AttitudeSample {
        roll_rate_rad_s: 0.5,
        valid: true,
        ..AttitudeSample::default()
    };
    let [fl, fr, hl, hr] = dy(&g.feedback(&rolling_left_up));
    // The left hips rise: the left feet move up (shorter legs), the right ones down.
    let expected = 0.5 * 0.12 * 0.5;
    assert!(close(fl, expected) && close(hl, expected));
    assert!(close(fr, -expected) && close(hr, -expected));
    let pitching_nose_down = AttitudeSample {
        pitch_rate_rad_s: 0.2,
        valid: true,
        ..AttitudeSample::default()
    };
    let [fl, _, hl, _] = dy(&g.feedback(&pitching_nose_down));
    assert!(fl < 0.0 && hl > 0.0);
    // Each axis has its own rate gain.
    let roll_only = AttitudeGains {
        rate_gain: [0.5, 0.0],
        ..g
    };
    assert_eq!(
        roll_only.feedback(&pitching_nose_down),
        [FootPosition::default(); 4]
    );
}

#[test]
fn disabled_invalid_or_not_finite_gives_no_feedback() {
    let tilted = sample(0.2, 0.1);
    let off = AttitudeGains {
        enabled: false,
        ..gains()
    };
    assert_eq!(off.feedback(&tilted), [FootPosition::default(); 4]);
    let invalid = AttitudeSample {
        valid: false,
        ..tilted
    };
    assert_eq!(gains().feedback(&invalid), [FootPosition::default(); 4]);
    let nan = AttitudeSample {
        roll_rate_rad_s: f64::NAN,
        ..tilted
    };
    assert_eq!(gains().feedback(&nan), [FootPosition::default(); 4]);
}

/// Through the controller: a held Δ moves the filtered foot by Δ/a_X, and the foot returns to
/// its path once Δ is zero again.
#[test]
fn the_foot_filter_turns_a_steady_feedback_into_the_derived_offset_and_lets_it_decay() {
    let config = ControlConfig::default();
    let standing = Setpoints {
        amplitude: 0.0,
        ..Setpoints::default()
    };
    let mut open = Controller::new(&config).expect("default config");
    let mut closed = open.clone();
    open.start_walking(&standing);
    closed.start_walking(&standing);
    let g = gains();
    let delta = g.feedback(&sample(2f64.to_radians(), 0.0));
    closed.set_foot_feedback(delta);
    for _ in 0..100 {
        open.step(&standing, DT_S);
        closed.step(&standing, DT_S);
    }
    let expected = g.steady_extension_m(&delta);
    for (leg, extension_m) in expected.iter().enumerate() {
        let offset =
            closed.output().legs[leg].filtered_foot.y_m - open.output().legs[leg].filtered_foot.y_m;
        assert!((offset + extension_m).abs() < 1e-6, "leg {leg}: {offset}");
    }
    closed.set_foot_feedback([FootPosition::default(); LEG_COUNT]);
    for _ in 0..100 {
        open.step(&standing, DT_S);
        closed.step(&standing, DT_S);
    }
    for leg in 0..LEG_COUNT {
        let offset =
            closed.output().legs[leg].filtered_foot.y_m - open.output().legs[leg].filtered_foot.y_m;
        assert!(offset.abs() < 1e-6, "leg {leg}: {offset}");
    }
}
