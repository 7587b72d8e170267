//! The attitude feedback law on synthetic IMU samples with known answers, and its effect on
//! the controller's feet through the foot filter.

use crate::common::DT_S;
use stoch_protocol::Setpoints;
use stoch_robot::core::attitude::{AttitudeGains, AttitudeMemory, AttitudeSample, AttitudeStep};
use stoch_robot::core::{ControlConfig, Controller, FootPosition, LEG_COUNT};

const FL: usize = 0;
const FR: usize = 1;
const HL: usize = 2;
const HR: usize = 3;
const HIP_SPACING_M: [f64; 2] = [0.25, 0.24];
/// Every leg carries the trunk: the swing scale does not act.
const STANCE: [bool; LEG_COUNT] = [true; LEG_COUNT];
const NONE: [FootPosition; LEG_COUNT] = [FootPosition { x_m: 0.0, y_m: 0.0 }; LEG_COUNT];

fn gains() -> AttitudeGains {
    AttitudeGains {
        enabled: true,
        drop_gain: [0.5, 0.4],
        rate_gain_s: [0.05, 0.02],
        rate_filter_s: 0.0,
        ramp_s: 0.0,
        integral_gain_per_s: [0.0, 0.0],
        pitch_integral_nose_down_only: false,
        max_correction_m: 0.03,
        swing_scale: 2.0,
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

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

/// One tick of `g` from rest: no filter offset and no memory yet.
fn from_rest(g: &AttitudeGains, s: &AttitudeSample, stance: &[bool; LEG_COUNT]) -> AttitudeStep {
    g.step(s, stance, &NONE, &AttitudeMemory::default(), DT_S)
}

/// The filter's weight of Δ over one 20 ms tick and its decay (a_X = 10/s).
fn decay_and_weight() -> (f64, f64) {
    let decay = (-10.0f64 * DT_S).exp();
    (decay, (1.0 - decay) / 10.0)
}

#[test]
fn level_and_still_asks_for_nothing() {
    let step = from_rest(&gains(), &sample(0.0, 0.0), &STANCE);
    assert_eq!(step.delta, NONE);
    assert_eq!(step.correction_m, [0.0; LEG_COUNT]);
}

#[test]
fn left_side_up_shortens_the_left_legs_and_extends_the_right_ones_by_the_derived_amount() {
    let roll_rad = 2f64.to_radians();
    let step = from_rest(&gains(), &sample(roll_rad, 0.0), &STANCE);
    // drop = ∓(W/2) sin(roll); correction = k_p drop: the right hips are low, so they extend.
    let expected = 0.5 * 0.12 * roll_rad.sin();
    let [fl, fr, hl, hr] = step.correction_m;
    assert!(close(fr, expected) && close(hr, expected), "{step:?}");
    assert!(close(fl, -expected) && close(hl, -expected), "{step:?}");
    // From no offset, Δ reaches it in one tick: Δy·w = −c (extending moves the foot down).
    let (_, weight) = decay_and_weight();
    for leg in 0..LEG_COUNT {
        assert!(close(step.delta[leg].y_m * weight, -step.correction_m[leg]));
        assert_eq!(step.delta[leg].x_m, 0.0);
    }
}

#[test]
fn nose_down_extends_the_front_legs_and_shortens_the_hind_ones() {
    let step = from_rest(&gains(), &sample(0.0, 0.03), &STANCE);
    let expected = 0.4 * 0.125 * 0.03f64.sin();
    let [fl, fr, hl, hr] = step.correction_m;
    assert!(close(fl, expected) && close(fr, expected), "{step:?}");
    assert!(close(hl, -expected) && close(hr, -expected), "{step:?}");
}

#[test]
fn delta_accounts_for_the_offset_the_filter_already_has() {
    // The feet already sit 5 mm low (extended) and the law asks for 2 mm on FR: Δ must bring
    // the decayed offset to exactly the new correction.
    let offset = [FootPosition::new(0.0, -0.005); LEG_COUNT];
    let s = sample(-0.04, 0.0);
    let step = gains().step(&s, &STANCE, &offset, &AttitudeMemory::default(), DT_S);
    let (decay, weight) = decay_and_weight();
    for (leg, (o, d)) in offset.iter().zip(step.delta).enumerate() {
        let after = o.y_m * decay + d.y_m * weight;
        assert!((after + step.correction_m[leg]).abs() < 1e-15, "leg {leg}");
    }
}

#[test]
fn a_large_tilt_is_bounded_by_the_maximum_correction() {
    let step = from_rest(&gains(), &sample(-0.5, 0.4), &STANCE);
    for c in step.correction_m {
        assert!(c.abs() <= 0.03, "{step:?}");
    }
    // Roll right side up and nose down: FL is low on both counts and HR high on both.
    assert!(close(step.correction_m[FL], 0.03) && close(step.correction_m[HR], -0.03));
}

/// A trot's stance: FL and HR carry the trunk, FR and HL swing.
const TROT_STANCE: [bool; LEG_COUNT] = [true, false, false, true];

#[test]
fn a_swing_leg_is_asked_for_swing_scale_times_the_correction_and_the_bound_still_holds() {
    let tilted = sample(2f64.to_radians(), -1f64.to_radians());
    let all = from_rest(&gains(), &tilted, &STANCE);
    let trot = from_rest(&gains(), &tilted, &TROT_STANCE);
    for leg in [FL, HR] {
        assert!(
            close(trot.correction_m[leg], all.correction_m[leg]),
            "{trot:?}"
        );
    }
    for leg in [FR, HL] {
        assert!(
            close(trot.correction_m[leg], 2.0 * all.correction_m[leg]),
            "{trot:?}"
        );
        assert!(
            all.correction_m[leg].abs() > 1e-4,
            "the case tests something"
        );
    }
    // Δ puts each foot exactly its own correction from its path, the scaled ones included.
    let (_, weight) = decay_and_weight();
    for leg in 0..LEG_COUNT {
        assert!((trot.delta[leg].y_m * weight + trot.correction_m[leg]).abs() < 1e-15);
    }
    // 0.8° of roll asks 0.5 · 0.12 · sin(0.8°) = 0.84 mm of every leg: under a 1 mm bound for
    // the stance legs, over it, at 1.68 mm, for the swing legs, which get the bound.
    let tight = AttitudeGains {
        max_correction_m: 0.001,
        drop_gain: [0.5, 0.0],
        rate_gain_s: [0.0, 0.0],
        ..gains()
    };
    let roll = from_rest(&tight, &sample(0.8f64.to_radians(), 0.0), &TROT_STANCE);
    let c = 0.5 * 0.12 * 0.8f64.to_radians().sin();
    // Left side up: the left legs shorten, the right ones extend.
    let expected = [-c, 0.001, -0.001, c];
    for (got, want) in roll.correction_m.iter().zip(expected) {
        assert!(close(*got, want), "{roll:?}");
    }
}

/// The levers make a diagonal pair's corrections equal and opposite, whatever the tilt and its
/// rates: a stance pair tilts the trunk about the axis across its diagonal and never about the
/// diagonal itself, which only the landing pair can level (the reason for the swing scale).
#[test]
fn a_diagonal_pairs_corrections_are_equal_and_opposite() {
    for (roll_deg, pitch_deg, roll_rate, pitch_rate) in [
        (2.0, 0.0, 0.0, 0.0),
        (0.0, -3.0, 0.4, 0.0),
        (1.5, 2.5, -0.3, 0.7),
    ] {
        let s = AttitudeSample {
            roll_rate_rad_s: roll_rate,
            pitch_rate_rad_s: pitch_rate,
            ..sample(f64::to_radians(roll_deg), f64::to_radians(pitch_deg))
        };
        let [fl, fr, hl, hr] = from_rest(&gains(), &s, &STANCE).correction_m;
        assert!(close(fl, -hr) && close(fr, -hl), "{:?}", [fl, fr, hl, hr]);
    }
}

#[test]
fn the_rate_term_damps_the_motion_it_sees() {
    let rolling_left_up = AttitudeSample {
        roll_rate_rad_s: 0.5,
        valid: true,
        ..AttitudeSample::default()
    };
    let step = from_rest(&gains(), &rolling_left_up, &STANCE);
    // The left hips rise at (W/2)·0.5 m/s: they shorten by k_d times that.
    let expected = 0.05 * 0.12 * 0.5;
    let [fl, fr, hl, hr] = step.correction_m;
    assert!(close(fl, -expected) && close(hl, -expected), "{step:?}");
    assert!(close(fr, expected) && close(hr, expected), "{step:?}");
    let pitching = AttitudeSample {
        pitch_rate_rad_s: 0.2,
        valid: true,
        ..AttitudeSample::default()
    };
    let roll_only = AttitudeGains {
        drop_gain: [0.5, 0.0],
        rate_gain_s: [0.05, 0.0],
        ..gains()
    };
    let step = from_rest(&roll_only, &pitching, &STANCE);
    assert_eq!(step.correction_m, [0.0; LEG_COUNT]);
}

#[test]
fn the_rate_term_acts_on_the_low_passed_rate() {
    let g = AttitudeGains {
        drop_gain: [0.0, 0.0],
        rate_filter_s: 0.04,
        ..gains()
    };
    let rolling_left_up = AttitudeSample {
        roll_rate_rad_s: 0.5,
        valid: true,
        ..AttitudeSample::default()
    };
    let mut memory = AttitudeMemory::default();
    let follow = 1.0 - (-DT_S / 0.04f64).exp();
    for tick in 1..=5 {
        let step = g.step(&rolling_left_up, &STANCE, &NONE, &memory, DT_S);
        memory = step.memory;
        // A first-order low-pass from rest: 0.5 (1 − (1 − follow)^n) after n ticks.
        let filtered = 0.5 * (1.0 - (1.0 - follow).powi(tick));
        assert!(
            close(memory.filtered_rate_rad_s[0], filtered),
            "tick {tick}"
        );
        assert!(
            close(step.correction_m[FR], 0.05 * 0.12 * filtered),
            "tick {tick}"
        );
    }
}

/// Why the rate term needs care, on the simplest plant: four feet planted and a trunk whose roll
/// follows the legs within the tick (a leg-length difference between the sides of 2c tilts it
/// by 2c/W). There tilt_{n+1} = −k_p tilt_n − (k_d/dt)(tilt_n − tilt_{n−1}), stable only for
/// k_p + 2 k_d/dt < 1: with k_p 0.5, k_d under dt/4 = 5 ms. Three ticks' worth oscillates
/// every other tick up to the correction's bound; 3 ms settles.
#[test]
fn on_a_trunk_that_follows_the_legs_a_raw_rate_gain_past_a_quarter_tick_oscillates() {
    let late_peak_rad = |rate_gain_s: f64| {
        let g = AttitudeGains {
            drop_gain: [0.5, 0.0],
            rate_gain_s: [rate_gain_s, 0.0],
            ..gains()
        };
        let (mut roll_rad, mut rate_rad_s) = (0.02, 0.0);
        let mut memory = AttitudeMemory::default();
        let mut peak: f64 = 0.0;
        for tick in 0..400 {
            let s = AttitudeSample {
                roll_rad,
                roll_rate_rad_s: rate_rad_s,
                valid: true,
                ..AttitudeSample::default()
            };
            let step = g.step(&s, &STANCE, &NONE, &memory, DT_S);
            memory = step.memory;
            // The right legs extend by c and the left shorten by c: the right side rises.
            let next = -(step.correction_m[FR] - step.correction_m[FL]) / 0.24;
            rate_rad_s = (next - roll_rad) / DT_S;
            roll_rad = next;
            if tick >= 350 {
                peak = peak.max(roll_rad.abs());
            }
        }
        peak
    };
    // The bound: 2 · 3 cm over 0.24 m.
    assert!(late_peak_rad(0.06) > 0.2, "{}", late_peak_rad(0.06));
    assert!(late_peak_rad(0.003) < 1e-9, "{}", late_peak_rad(0.003));
}

#[test]
fn after_a_walk_starts_the_correction_ramps_in() {
    let g = AttitudeGains {
        ramp_s: 0.1,
        ..gains()
    };
    let tilted = sample(0.1, 0.0);
    let full = gains().correction_m(&tilted, &STANCE, &AttitudeMemory::default());
    let mut memory = AttitudeMemory::default();
    for tick in 1..=8 {
        let step = g.step(&tilted, &STANCE, &NONE, &memory, DT_S);
        memory = step.memory;
        // The ramp counts this tick: min(n dt / ramp, 1) of the full correction.
        let share = (tick as f64 * DT_S / 0.1).min(1.0);
        for (asked, full) in step.correction_m.iter().zip(full) {
            assert!(close(*asked, share * full), "tick {tick}");
        }
    }
    assert!(close(memory.engaged_s, 0.1), "{memory:?}");
}

#[test]
fn the_integral_grows_with_a_steady_tilt_and_stops_at_the_bound() {
    let g = AttitudeGains {
        drop_gain: [0.0, 0.0],
        rate_gain_s: [0.0, 0.0],
        integral_gain_per_s: [2.0, 0.0],
        ..gains()
    };
    let s = sample(0.1, 0.0);
    let mut memory = AttitudeMemory::default();
    let mut offset = NONE;
    let (decay, weight) = decay_and_weight();
    for tick in 1..=10 {
        let step = g.step(&s, &STANCE, &offset, &memory, DT_S);
        memory = step.memory;
        // After n ticks: ∫ = n dt sin(roll), correction on FR = k_i (W/2) ∫.
        let expected = 2.0 * 0.12 * tick as f64 * DT_S * 0.1f64.sin();
        assert!(
            (step.correction_m[FR] - expected).abs() < 1e-15,
            "tick {tick}"
        );
        offset = std::array::from_fn(|leg| {
            FootPosition::new(0.0, offset[leg].y_m * decay + step.delta[leg].y_m * weight)
        });
    }
    // The integral holds at the bound: k_i (W/2) ∫ ≤ c_max.
    for _ in 0..10_000 {
        memory = g.step(&s, &STANCE, &offset, &memory, DT_S).memory;
    }
    assert!(
        close(2.0 * 0.12 * memory.tilt_integral_s[0], 0.03),
        "{memory:?}"
    );
    assert_eq!(memory.tilt_integral_s[1], 0.0);
}

#[test]
fn disabled_invalid_or_not_finite_gives_no_delta() {
    let tilted = sample(0.2, 0.1);
    let memory = AttitudeMemory {
        tilt_integral_s: [0.01, 0.02],
        filtered_rate_rad_s: [0.3, -0.1],
        engaged_s: 0.5,
    };
    let offset = [FootPosition::new(0.0, -0.004); LEG_COUNT];
    let off = AttitudeGains {
        enabled: false,
        ..gains()
    };
    let step = off.step(&tilted, &STANCE, &offset, &memory, DT_S);
    assert_eq!((step.delta, step.memory), (NONE, AttitudeMemory::default()));
    let invalid = AttitudeSample {
        valid: false,
        ..tilted
    };
    let nan = AttitudeSample {
        roll_rate_rad_s: f64::NAN,
        ..tilted
    };
    for s in [invalid, nan] {
        let step = gains().step(&s, &STANCE, &offset, &memory, DT_S);
        // Δ = 0: the correction decays with the filter, and the integral is held.
        assert_eq!((step.delta, step.memory), (NONE, memory));
        let (decay, _) = decay_and_weight();
        assert!(close(step.correction_m[FL], 0.004 * decay));
    }
    // A zero-length tick cannot move the filter: no Δ rather than an unbounded one.
    let step = gains().step(&tilted, &STANCE, &offset, &memory, 0.0);
    assert_eq!(step.delta, NONE);
}

/// Through the controller: the Δ of each tick puts the filtered foot exactly the asked
/// correction from where the open-loop foot is, and zero brings it back in one tick.
#[test]
fn through_the_controller_the_feet_sit_exactly_the_correction_from_the_open_loop_feet() {
    let config = ControlConfig::default();
    let mut open = Controller::new(&config).expect("default config");
    let mut closed = open.clone();
    let walking = Setpoints::default();
    open.start_walking(&walking);
    closed.start_walking(&walking);
    let g = gains();
    for tick in 0..50 {
        let roll_rad = 0.05 * (tick as f64 * 0.3).sin();
        let s = sample(roll_rad, 0.02);
        let step = g.step(
            &s,
            &STANCE,
            &closed.foot_feedback_offsets(),
            &closed.attitude_memory(),
            DT_S,
        );
        closed.set_foot_feedback(step.delta);
        closed.set_attitude_memory(step.memory);
        open.step(&walking, DT_S);
        closed.step(&walking, DT_S);
        for leg in 0..LEG_COUNT {
            let dy = closed.output().legs[leg].filtered_foot.y_m
                - open.output().legs[leg].filtered_foot.y_m;
            assert!(
                (dy + step.correction_m[leg]).abs() < 1e-9,
                "tick {tick} leg {leg}"
            );
        }
    }
    let step = g.step(
        &sample(0.0, 0.0),
        &STANCE,
        &closed.foot_feedback_offsets(),
        &closed.attitude_memory(),
        DT_S,
    );
    closed.set_foot_feedback(step.delta);
    open.step(&walking, DT_S);
    closed.step(&walking, DT_S);
    for leg in [FL, FR, HL, HR] {
        let dy =
            closed.output().legs[leg].filtered_foot.y_m - open.output().legs[leg].filtered_foot.y_m;
        assert!(dy.abs() < 1e-9, "leg {leg}: {dy}");
    }
}

/// On the physics plant through the real loop, on a 10° side slope (left side up): the right
/// legs, on the low side, extend and the left ones shorten; `telemetry/cpg` carries the
/// correction the law asked for, the filtered feet sit exactly that far from their path, the
/// bound holds, and the trunk is nearer level than open loop.
#[test]
fn on_a_side_slope_the_loop_extends_the_low_side_and_telemetry_carries_the_correction() {
    use stoch_hardware::config::TerrainKind;
    use stoch_robot::config::RobotConfig;
    use stoch_robot::sim_report::SimRun;
    let mut config = RobotConfig::default();
    config.hardware.sim.physics.terrain.kind = TerrainKind::Slope;
    config.hardware.sim.physics.terrain.slope_roll_deg = 10.0;
    let mean_abs_roll = |feedback: bool| {
        let mut config = config.clone();
        config.control.attitude.enabled = feedback;
        let mut sim = SimRun::new(&config).expect("the physics robot starts");
        assert!(sim.start_walking(), "walk mode reached");
        let (mut roll_sum, mut n, mut last) = (0.0, 0, None);
        // The correction's mean over the last second: each tick's also carries the pitch and
        // rate terms of the trot's rocking, which swing it by a centimetre either way.
        let mut late_correction_m = [0.0; LEG_COUNT];
        assert!(sim.run_for(3.0, |s| {
            roll_sum += s.truth.roll_rad.abs();
            n += 1;
            if n > 100 {
                for (sum, c) in late_correction_m
                    .iter_mut()
                    .zip(s.record.cpg.attitude_correction_m)
                {
                    *sum += c / 50.0;
                }
            }
            last = Some(s.record.cpg);
        }));
        (
            roll_sum / n as f64,
            last.expect("ticks ran"),
            late_correction_m,
        )
    };
    let (open_roll, open_cpg, _) = mean_abs_roll(false);
    let (closed_roll, cpg, mean_c) = mean_abs_roll(true);
    assert_eq!(open_cpg.attitude_correction_m, [0.0; LEG_COUNT]);
    assert!(mean_c[FR] > 0.005 && mean_c[HR] > 0.005, "{mean_c:?}");
    assert!(mean_c[FL] < -0.005 && mean_c[HL] < -0.005, "{mean_c:?}");
    let c = cpg.attitude_correction_m;
    let max_m = config.control.attitude.max_correction_m;
    for leg in 0..LEG_COUNT {
        assert!(c[leg].abs() <= max_m, "{c:?}");
        let offset = cpg.foot_y_m[leg] - cpg.foot_target_y_m[leg];
        assert!(
            (offset + c[leg]).abs() < 1e-9,
            "leg {leg}: {offset} vs {}",
            c[leg]
        );
    }
    // Over the first 3 s, with the integral (1/s) still building up: 0.69 measured.
    assert!(
        closed_roll < 0.8 * open_roll,
        "mean |roll| {closed_roll} with feedback vs {open_roll} open loop"
    );
}

/// In the loop on the kinematic rig with the world tilted 0.1 rad left side up: the feedback
/// allocates nothing, and the correction in `telemetry/cpg` grows with the integral (the trunk
/// there does not follow the legs, so the tilt stays) until it stops at the bound.
#[test]
fn in_the_loop_the_feedback_allocates_nothing_and_its_integral_stops_at_the_bound() {
    use crate::alloc_counter::allocations_on_this_thread;
    use crate::loop_rig::LoopRig;
    use stoch_robot::config::RobotConfig;
    let mut config = RobotConfig::default();
    config.control.attitude.enabled = true;
    let max_m = config.control.attitude.max_correction_m;
    let mut rig = LoopRig::with_config(config).walking();
    rig.bus.lock().set_attitude_rad(0.1, 0.0, 0.0);
    rig.run(5);
    let early = rig.last().cpg.attitude_correction_m;
    rig.records.reserve(1000);
    rig.events.reserve(1000);
    let before = allocations_on_this_thread();
    rig.run(400);
    assert_eq!(
        allocations_on_this_thread() - before,
        0,
        "the loop allocated"
    );
    let late = rig.last().cpg.attitude_correction_m;
    assert!(
        early[FR] > 0.0 && late[FR] > early[FR],
        "{early:?} then {late:?}"
    );
    assert!(
        early[FL] < 0.0 && late[FL] < early[FL],
        "{early:?} then {late:?}"
    );
    for c in late {
        assert!((c.abs() - max_m).abs() < 1e-12, "{late:?}");
    }
}

#[test]
fn the_nose_down_only_pitch_integral_levels_a_descent_and_never_a_climb() {
    let g = AttitudeGains {
        drop_gain: [0.0, 0.0],
        rate_gain_s: [0.0, 0.0],
        integral_gain_per_s: [0.0, 2.0],
        pitch_integral_nose_down_only: true,
        ..gains()
    };
    let half_l = 0.5 * HIP_SPACING_M[0];
    let run = |pitch_rad: f64, ticks: usize, memory: AttitudeMemory| {
        (0..ticks).fold((memory, [0.0; LEG_COUNT]), |(memory, _), _| {
            let step = g.step(&sample(0.0, pitch_rad), &STANCE, &NONE, &memory, DT_S);
            (step.memory, step.correction_m)
        })
    };
    // Nose up (a climb): the integral stays at zero and asks for nothing.
    let (climbing, correction) = run(-0.1, 50, AttitudeMemory::default());
    assert_eq!(climbing.tilt_integral_s[1], 0.0);
    assert_eq!(correction, [0.0; LEG_COUNT]);
    // Nose down (a descent): it grows, the front legs extend and the hind ones shorten.
    let (descending, correction) = run(0.1, 10, climbing);
    let expected = 2.0 * half_l * 10.0 * DT_S * 0.1f64.sin();
    assert!(close(correction[FL], expected), "{correction:?}");
    assert!(close(correction[FR], expected), "{correction:?}");
    assert!(close(correction[HL], -expected), "{correction:?}");
    // Nose up again: it unwinds to zero and stops there.
    let (unwound, _) = run(-0.1, 5, descending);
    assert!(close(unwound.tilt_integral_s[1], 5.0 * DT_S * 0.1f64.sin()));
    let (unwound, correction) = run(-0.1, 50, unwound);
    assert_eq!(unwound.tilt_integral_s[1], 0.0);
    assert_eq!(correction, [0.0; LEG_COUNT]);
    // Both ways, the same climb winds it below zero.
    let both_ways = AttitudeGains {
        pitch_integral_nose_down_only: false,
        ..g
    };
    let step = from_rest(&both_ways, &sample(0.0, -0.1), &STANCE);
    assert!(step.memory.tilt_integral_s[1] < 0.0);
    assert!(step.correction_m[HL] > 0.0, "{:?}", step.correction_m);
}

/// In the loop, walking the trot on the kinematic rig with the world rolled a little (roll terms
/// only, no integral, no ramp, so every leg's correction has the same size but for the swing
/// scale): each tick, a leg is asked for twice the stance legs' correction exactly when the
/// gait's stance windows, at the phases the tick before commanded, have it in swing; the two
/// legs of a diagonal swing together; and every leg does both.
#[test]
fn in_the_loop_a_swinging_leg_is_asked_for_the_swing_scale_times_the_correction() {
    use crate::loop_rig::LoopRig;
    use stoch_robot::config::RobotConfig;
    use stoch_robot::core::odometry::StanceWindows;
    let mut config = RobotConfig::default();
    let a = &mut config.control.attitude;
    (a.enabled, a.ramp_s) = (true, 0.0);
    (a.pitch_gain, a.pitch_rate_gain_s) = (0.0, 0.0);
    (a.roll_integral_gain_per_s, a.pitch_integral_gain_per_s) = (0.0, 0.0);
    assert_eq!(a.swing_scale, 2.0, "the default");
    let mut rig = LoopRig::with_config(config).walking();
    let windows = StanceWindows::new(&rig.control.params().gaits);
    rig.bus.lock().set_attitude_rad(0.02, 0.0, 0.0);
    rig.run(40);
    let mut seen = [[false; 2]; LEG_COUNT];
    for _ in 0..100 {
        let before = rig.last().cpg;
        rig.run(1);
        let got = rig.last().cpg.attitude_correction_m;
        let stance = windows.stance(before.gait, before.phase_rad);
        let stance_m = got.iter().map(|c| c.abs()).fold(f64::INFINITY, f64::min);
        assert!(stance_m > 1e-4, "the case tests something: {got:?}");
        for (leg, c) in got.iter().enumerate() {
            let swinging = (c.abs() / stance_m - 2.0).abs() < 1e-9;
            assert!(
                swinging || (c.abs() / stance_m - 1.0).abs() < 1e-9,
                "leg {leg}: {got:?}"
            );
            assert_eq!(swinging, !stance[leg], "leg {leg}: {got:?} at {before:?}");
            seen[leg][usize::from(swinging)] = true;
        }
        assert!(
            close(got[FL], -got[HR]) && close(got[FR], -got[HL]),
            "{got:?}"
        );
    }
    assert_eq!(seen, [[true; 2]; LEG_COUNT]);
}

/// On the physics plant through the real loop, trotting over the rough heightfield as the gait
/// report's terrain matrix does (trot at 2 Hz, 3 s of settling, 20 s measured): with the swing
/// scale the feedback at least halves open loop's roll and pitch RMS, and without it (scale 1,
/// the law before) it does not.
#[test]
fn on_rough_ground_the_swing_scale_is_what_halves_roll_and_pitch() {
    use stoch_robot::config::RobotConfig;
    use stoch_robot::sim_report::runs::{execute, RunKind, RunSpec};
    use stoch_robot::sim_report::terrain_runs::TerrainCase;
    // The terrain matrix's own run of the rough case.
    let rms_deg = |feedback: bool, swing_scale: f64| {
        let mut config = RobotConfig::default();
        config.control.attitude.swing_scale = swing_scale;
        let spec = RunSpec {
            kind: RunKind::Terrain,
            terrain: Some((TerrainCase::Rough, feedback)),
            ..RunSpec::BASE
        };
        let run = execute(&config, &spec).expect("the run completes");
        [run.metrics.roll_rms_deg, run.metrics.pitch_rms_deg]
    };
    let open = rms_deg(false, 2.0);
    let ratios = |r: [f64; 2]| [r[0] / open[0], r[1] / open[1]];
    let without = ratios(rms_deg(true, 1.0));
    let with = ratios(rms_deg(true, 2.0));
    eprintln!("roll, pitch RMS over open loop's: swing scale 1 {without:.2?}, 2 {with:.2?}");
    assert!(with[0] <= 0.5 && with[1] <= 0.5, "{with:?}");
    assert!(without[0] > 0.5 && without[1] > 0.5, "{without:?}");
}
