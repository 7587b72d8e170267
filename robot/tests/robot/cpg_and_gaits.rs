use crate::common::{controller, Rng, DT_S};
use std::f64::consts::{PI, TAU};
use stoch_protocol::{Gait, Setpoints};
use stoch_robot::core::cpg::{Cpg, CpgDecays, CpgGains};
use stoch_robot::core::geometry::wrap_to_pi;
use stoch_robot::core::Controller;

const GAINS: CpgGains = CpgGains {
    coupling_k_per_s: 2.0,
    omega_gain_per_s: 1.25,
    offset_gain_per_s: 1.25,
};

fn offsets_of(c: &Controller, gait: Gait) -> [f64; 4] {
    c.params().gaits.get(gait).offsets_rad
}

#[test]
fn phases_lock_from_100_random_starts_for_every_gait() {
    let c = controller();
    let decays = CpgDecays::new(&GAINS, DT_S);
    let mut rng = Rng::new(42);
    for gait in Gait::ALL {
        let offsets = offsets_of(&c, gait);
        let mut worst: f64 = 0.0;
        for _ in 0..100 {
            let phases = [0; 4].map(|_| rng.uniform(0.0, TAU));
            let mut cpg = Cpg::with_phases(phases, offsets, TAU * 2.0);
            for _ in 0..(4.0 / DT_S) as usize {
                cpg.step(TAU * 2.0, DT_S, &GAINS, &decays);
            }
            worst = worst.max(cpg.lock_error_rad(offsets));
        }
        assert!(
            worst < 1e-3,
            "{gait}: worst phase error {worst} rad after 4 s"
        );
    }
}

/// Legs in the order they touch down (phase wraps through 0), over a few cycles.
fn footfall_order(gait: Gait, frequency_hz: f64) -> Vec<usize> {
    let mut c = controller();
    let sp = Setpoints {
        gait,
        frequency_hz,
        ..Setpoints::default()
    };
    let mut previous = c.start_walking(&sp).legs.map(|l| l.phase_rad);
    let mut order = Vec::new();
    for _ in 0..(3.0 / frequency_hz / DT_S) as usize {
        let phases = c.step(&sp, DT_S).legs.map(|l| l.phase_rad);
        for leg in 0..4 {
            if phases[leg] < previous[leg] {
                order.push(leg);
            }
        }
        previous = phases;
    }
    order
}

fn assert_cyclic_order(observed: &[usize], expected: [usize; 4], what: &str) {
    assert!(
        observed.len() >= 8,
        "{what}: too few touchdowns: {observed:?}"
    );
    let start = expected
        .iter()
        .position(|&l| l == observed[0])
        .expect("a leg");
    for (k, leg) in observed.iter().enumerate() {
        assert_eq!(
            *leg,
            expected[(start + k) % 4],
            "{what}: footfalls {observed:?}, expected the cycle {expected:?}"
        );
    }
}

#[test]
fn walk_steps_lh_lf_rh_rf() {
    // Indices: FL 0, FR 1, HL 2, HR 3.
    assert_cyclic_order(&footfall_order(Gait::Walk, 1.0), [2, 0, 3, 1], "walk");
}

#[test]
fn gallop_steps_lf_rf_rh_lh() {
    assert_cyclic_order(&footfall_order(Gait::Gallop, 1.0), [0, 1, 3, 2], "gallop");
}

fn residual_cycles(c: &Controller, gait: Gait) -> f64 {
    let phases = c.output().legs.map(|l| l.phase_rad);
    let wanted = offsets_of(c, gait);
    (0..4)
        .map(|i| wrap_to_pi(phases[i] - phases[0] - wanted[i]).abs() / TAU)
        .fold(0.0, f64::max)
}

#[test]
fn a_gait_transition_completes_in_about_three_seconds() {
    let mut c = controller();
    let mut sp = Setpoints {
        gait: Gait::Trot,
        frequency_hz: 1.5,
        ..Setpoints::default()
    };
    c.start_walking(&sp);
    sp.gait = Gait::Walk;
    let mut done_at_s = None;
    for tick in 1..=(6.0 / DT_S) as usize {
        c.step(&sp, DT_S);
        if done_at_s.is_none() && residual_cycles(&c, Gait::Walk) < 0.02 {
            done_at_s = Some(tick as f64 * DT_S);
        }
    }
    let t = done_at_s.expect("the transition completes");
    assert!(
        (1.5..=4.0).contains(&t),
        "trot to walk reached 0.02 cycle after {t} s"
    );
    assert!(residual_cycles(&c, Gait::Walk) < 1e-3);
}

/// Offsets of the tied legs during a transition whose arcs are exactly π.
fn tied_offsets_midway(to: Gait) -> [f64; 4] {
    let mut c = controller();
    let mut sp = Setpoints {
        gait: Gait::Trot,
        ..Setpoints::default()
    };
    c.start_walking(&sp);
    sp.gait = to;
    for _ in 0..25 {
        c.step(&sp, DT_S);
    }
    c.output().legs.map(|l| l.offset_rad)
}

#[test]
fn ties_at_pi_are_broken_the_same_way_for_every_leg() {
    // trot → bound: FR goes π → 2π and HR 0 → π, both the positive way round.
    let bound = tied_offsets_midway(Gait::Bound);
    assert!(bound[1] > PI && bound[1] < TAU, "FR {}", bound[1]);
    assert!(bound[3] > 0.0 && bound[3] < PI, "HR {}", bound[3]);
    // trot → pace: HL π → 2π, HR 0 → π.
    let pace = tied_offsets_midway(Gait::Pace);
    assert!(pace[2] > PI && pace[2] < TAU, "HL {}", pace[2]);
    assert!(pace[3] > 0.0 && pace[3] < PI, "HR {}", pace[3]);
    assert_eq!(bound, tied_offsets_midway(Gait::Bound), "deterministic");
}

#[test]
fn trot_diagonals_move_together_at_steady_state() {
    let mut c = controller();
    let sp = Setpoints::default();
    c.start_walking(&sp);
    for _ in 0..200 {
        let out = c.step(&sp, DT_S);
        let [fl, fr, hl, hr] = out.legs;
        for (a, b) in [(fl, hr), (fr, hl)] {
            assert!((a.commanded.hip_rad - b.commanded.hip_rad).abs() < 1e-9);
            assert!((a.commanded.knee_rad - b.commanded.knee_rad).abs() < 1e-9);
        }
        assert!(
            (fl.phase_rad - fr.phase_rad).abs() > 3.0,
            "the diagonals are half a cycle apart"
        );
    }
}

#[test]
fn stance_moves_the_foot_backwards_and_negative_amplitude_forwards() {
    for amplitude in [1.0, 0.5, -0.5, -1.0] {
        let mut c = controller();
        let sp = Setpoints {
            amplitude,
            frequency_hz: 1.5,
            ..Setpoints::default()
        };
        c.start_walking(&sp);
        let mut samples = Vec::new();
        for _ in 0..100 {
            let foot = c.step(&sp, DT_S).legs[0].commanded_foot;
            samples.push(foot);
        }
        let (lo, hi) = samples.iter().fold((f64::MAX, f64::MIN), |(lo, hi), f| {
            (lo.min(f.y_m), hi.max(f.y_m))
        });
        let mut stance_ticks = 0;
        for pair in samples.windows(2) {
            // Stance: the lowest fifth of the foot's lift (the flat stance lies within it; the
            // first few degrees of swing, where x already returns, lie above it).
            if pair[1].y_m <= lo + 0.2 * (hi - lo) && pair[0].y_m <= lo + 0.2 * (hi - lo) {
                let dx = pair[1].x_m - pair[0].x_m;
                assert!(
                    dx * amplitude < 0.0,
                    "amplitude {amplitude}: the stance foot moved by {dx} m"
                );
                stance_ticks += 1;
            }
        }
        assert!(
            stance_ticks > 10,
            "amplitude {amplitude}: only {stance_ticks} stance ticks"
        );
    }
}
