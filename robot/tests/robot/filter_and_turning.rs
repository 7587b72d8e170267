use crate::common::{controller, Rng, DT_S};
use std::f64::consts::{E, TAU};
use stoch_protocol::Setpoints;
use stoch_robot::core::foot_filter::FootFilter;
use stoch_robot::core::gait::DEFAULT_WEIGHTS;
use stoch_robot::core::trajectory::LegPath;
use stoch_robot::core::{ControlConfig, Controller, FootPosition};

const GAIN_PER_S: f64 = 10.0;

#[test]
fn the_filter_recovers_from_3_cm_with_time_constant_one_over_a() {
    let path = LegPath {
        weights: DEFAULT_WEIGHTS,
        stride_scale: 1.0,
        height_shift_m: 0.0,
    };
    let dt = 0.001;
    let decay = (-GAIN_PER_S * dt).exp();
    let omega = TAU * 2.0;
    let mut phase = 0.3;
    let start = path.position(phase);
    let mut filter = FootFilter::new(FootPosition::new(start.x_m + 0.03, start.y_m));
    let mut one_over_e_at_s = None;
    for tick in 1..=300 {
        let old = path.position(phase);
        phase = (phase + omega * dt) % TAU;
        let x = filter.update(
            old,
            path.position(phase),
            decay,
            GAIN_PER_S,
            FootPosition::default(),
        );
        let error = x.distance_m(path.position(phase));
        if one_over_e_at_s.is_none() && error <= 0.03 / E + 1e-12 {
            one_over_e_at_s = Some(tick as f64 * dt);
        }
    }
    let t = one_over_e_at_s.expect("the error decays");
    assert!(
        (t - 1.0 / GAIN_PER_S).abs() <= 2.0 * dt,
        "1/e time {t} s, expected {} s",
        1.0 / GAIN_PER_S
    );
}

#[test]
fn the_filter_has_no_steady_state_error_whatever_omega_does() {
    let path = LegPath {
        weights: DEFAULT_WEIGHTS,
        stride_scale: 1.0,
        height_shift_m: 0.0,
    };
    let decay = (-GAIN_PER_S * DT_S).exp();
    let mut rng = Rng::new(7);
    let mut phase = 0.0;
    let mut filter = FootFilter::new(FootPosition::new(0.05, -0.15));
    for _ in 0..200 {
        let old = path.position(phase);
        phase = (phase + rng.uniform(0.0, 20.0) * DT_S) % TAU;
        filter.update(
            old,
            path.position(phase),
            decay,
            GAIN_PER_S,
            FootPosition::default(),
        );
    }
    // 4 s at a_X = 10: e^-40 of 5 cm.
    assert!(filter.position().distance_m(path.position(phase)) < 1e-12);
}

#[test]
fn a_constant_delta_shifts_the_foot_by_delta_over_a() {
    let path = LegPath {
        weights: DEFAULT_WEIGHTS,
        stride_scale: 1.0,
        height_shift_m: 0.0,
    };
    let decay = (-GAIN_PER_S * DT_S).exp();
    let mut filter = FootFilter::new(path.position(0.0));
    let delta = FootPosition::new(0.0, 0.1);
    let mut phase = 0.0;
    for _ in 0..200 {
        let old = path.position(phase);
        phase = (phase + 0.2) % TAU;
        filter.update(old, path.position(phase), decay, GAIN_PER_S, delta);
    }
    let offset = filter.position().y_m - path.position(phase).y_m;
    assert!((offset - 0.1 / GAIN_PER_S).abs() < 1e-12);
}

#[test]
fn the_controller_foot_tracks_its_path_after_an_amplitude_step() {
    let mut c = controller();
    let mut sp = Setpoints::default();
    c.start_walking(&sp);
    sp.amplitude = 0.4;
    for _ in 0..150 {
        c.step(&sp, DT_S);
    }
    for leg in c.output().legs {
        assert!(
            leg.filtered_foot.distance_m(leg.desired_foot) < 1e-9,
            "{leg:?}"
        );
        assert!(
            leg.commanded_foot.distance_m(leg.desired_foot) < 1e-9,
            "{leg:?}"
        );
    }
}

fn stride_over_one_cycle(c: &mut Controller, sp: &Setpoints) -> [f64; 4] {
    let mut lo = [f64::MAX; 4];
    let mut hi = [f64::MIN; 4];
    for _ in 0..(1.0 / sp.frequency_hz / DT_S).ceil() as usize {
        for (leg, out) in c.step(sp, DT_S).legs.iter().enumerate() {
            lo[leg] = lo[leg].min(out.commanded_foot.x_m);
            hi[leg] = hi[leg].max(out.commanded_foot.x_m);
        }
    }
    std::array::from_fn(|leg| hi[leg] - lo[leg])
}

#[test]
fn full_left_stops_the_left_legs_and_keeps_the_right_stride() {
    let mut c = controller();
    let mut sp = Setpoints {
        frequency_hz: 1.5,
        ..Setpoints::default()
    };
    c.start_walking(&sp);
    let straight = stride_over_one_cycle(&mut c, &sp);
    sp.turn = 1.0;
    let mut previous_alpha = c.output().legs.map(|l| l.turn_alpha);
    let max_alpha_step = 1.0 - (-3.0 * DT_S).exp();
    for _ in 0..300 {
        let alpha = c.step(&sp, DT_S).legs.map(|l| l.turn_alpha);
        for leg in 0..4 {
            assert!(
                (alpha[leg] - previous_alpha[leg]).abs() <= max_alpha_step + 1e-12,
                "α_t jumped"
            );
        }
        previous_alpha = alpha;
    }
    let turning = stride_over_one_cycle(&mut c, &sp);
    assert!(
        turning[0] < 1e-3 && turning[2] < 1e-3,
        "left legs still stride: {turning:?}"
    );
    for leg in [1, 3] {
        assert!(
            (turning[leg] - straight[leg]).abs() < 1e-3,
            "right legs lost stride: {turning:?} vs {straight:?}"
        );
    }
    assert!(straight[1] > 0.13);
}

#[test]
fn the_inner_side_can_step_backwards_to_turn_on_the_spot() {
    let mut config = ControlConfig::default();
    config.turning.inner_side_backward = true;
    let mut c = Controller::new(&config).expect("valid");
    let sp = Setpoints {
        turn: 1.0,
        frequency_hz: 1.5,
        ..Setpoints::default()
    };
    c.start_walking(&sp);
    let alpha = c.step(&sp, DT_S).legs.map(|l| l.turn_alpha);
    assert!((alpha[0] + 1.0).abs() < 1e-12 && (alpha[1] - 1.0).abs() < 1e-12);
}
