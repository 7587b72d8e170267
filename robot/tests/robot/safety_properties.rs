//! Property tests that try to break the safety envelope with random setpoint sequences,
//! including out-of-range, NaN and infinite values and irregular time steps.

use crate::common::controller;
use proptest::prelude::*;
use stoch_protocol::{Gait, Setpoints};
use stoch_robot::core::{Controller, TickOutput};

fn wild(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => lo..hi,
        1 => Just(f64::NAN),
        1 => prop_oneof![Just(f64::INFINITY), Just(f64::NEG_INFINITY), Just(1e300), Just(-1e300)],
    ]
}

#[derive(Clone, Debug)]
struct Change {
    hold_ticks: usize,
    setpoints: Setpoints,
    dt_s: f64,
}

fn change() -> impl Strategy<Value = Change> {
    (
        1usize..60,
        0usize..8,
        wild(-1.0, 4.0),
        wild(-1.5, 1.5),
        wild(-1.5, 1.5),
        wild(0.1, 0.3),
        prop_oneof![4 => Just(0.02), 1 => 0.0005f64..0.2],
    )
        .prop_map(
            |(hold_ticks, gait, frequency_hz, amplitude, turn, height_m, dt_s)| Change {
                hold_ticks,
                setpoints: Setpoints {
                    gait: Gait::ALL[gait],
                    frequency_hz,
                    amplitude,
                    turn,
                    height_m,
                },
                dt_s,
            },
        )
}

fn check_tick(
    c: &Controller,
    previous: &TickOutput,
    out: &TickOutput,
    dt_s: f64,
) -> Result<(), TestCaseError> {
    let p = c.params();
    let dt = dt_s.min(stoch_robot::core::controller::MAX_DT_S);
    let max_step = p.limits.max_speed_rad_s * dt + 1e-12;
    for (leg, (now, before)) in out.legs.iter().zip(&previous.legs).enumerate() {
        let q = now.commanded;
        prop_assert!(
            p.limits.hip.contains(q.hip_rad),
            "leg {leg} hip {} outside its limits",
            q.hip_rad
        );
        prop_assert!(
            p.limits.knee.contains(q.knee_rad),
            "leg {leg} knee {} outside its limits",
            q.knee_rad
        );
        prop_assert!(
            (q.hip_rad - before.commanded.hip_rad).abs() <= max_step,
            "leg {leg} hip too fast"
        );
        prop_assert!(
            (q.knee_rad - before.commanded.knee_rad).abs() <= max_step,
            "leg {leg} knee too fast"
        );
        prop_assert!(
            q.flexion_rad() >= 0.0,
            "leg {leg} commanded onto the other IK branch"
        );
        prop_assert!(
            now.target.flexion_rad() >= 0.0,
            "leg {leg} IK target on the other branch"
        );
        let reach = p.kinematics.thigh_m + p.kinematics.shank_m;
        prop_assert!(
            now.commanded_foot.distance_m(before.commanded_foot) <= reach * max_step + 1e-12,
            "leg {leg} foot jumped"
        );
        for (j, pulse) in now.pulse_us.iter().enumerate() {
            let servo = &p.servos[2 * leg + j];
            prop_assert!(pulse.is_finite() && *pulse >= servo.min_us && *pulse <= servo.max_us);
            let before_us = before.pulse_us[j];
            prop_assert!(
                (pulse - before_us).abs() <= servo.us_per_rad * max_step + 1e-9,
                "leg {leg} pulse jumped"
            );
        }
        prop_assert!(
            now.phase_rad.is_finite()
                && now.filtered_foot.x_m.is_finite()
                && now.filtered_foot.y_m.is_finite()
        );
    }
    let sp = out.setpoints;
    prop_assert!(sp.frequency_hz.is_finite() && (0.0..=3.0).contains(&sp.frequency_hz));
    prop_assert!(
        (0.16..=0.22).contains(&sp.height_m) && sp.amplitude.abs() <= 1.0 && sp.turn.abs() <= 1.0
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn random_commands_never_break_the_joint_limits_or_the_speed_limit(changes in prop::collection::vec(change(), 1..30)) {
        let mut c = controller();
        let mut previous = *c.start_walking(&Setpoints::default());
        for change in &changes {
            for _ in 0..change.hold_ticks {
                let out = *c.step(&change.setpoints, change.dt_s);
                check_tick(&c, &previous, &out, change.dt_s)?;
                previous = out;
            }
        }
    }

    #[test]
    fn starting_from_any_pose_in_the_box_is_smooth(hip in -1.3f64..0.19, flex in 0.0f64..1.5, changes in prop::collection::vec(change(), 1..10)) {
        let mut c = controller();
        let pose = [stoch_robot::core::LegJoints::new(hip, hip + flex); 4];
        let mut previous = *c.start_from_pose(&changes[0].setpoints, &pose);
        for change in &changes {
            for _ in 0..change.hold_ticks {
                let out = *c.step(&change.setpoints, change.dt_s);
                check_tick(&c, &previous, &out, change.dt_s)?;
                previous = out;
            }
        }
    }
}

#[test]
fn above_f_max_the_stride_is_scaled_and_flagged() {
    let mut c = controller();
    let sp = Setpoints {
        frequency_hz: 3.0,
        ..Setpoints::default()
    };
    c.start_walking(&sp);
    let mut rate_limited_ticks = 0;
    for _ in 0..250 {
        let out = c.step(&sp, 0.02);
        rate_limited_ticks += out.legs.iter().filter(|l| l.flags.rate_limited).count();
    }
    let out = c.output();
    assert!(out.legs.iter().all(|l| l.flags.speed_scaled));
    let expected = out.max_frequency_hz / 3.0;
    assert!(
        (out.stride_factor - expected).abs() < 1e-12 && out.stride_factor < 0.85,
        "factor {}",
        out.stride_factor
    );
    // Near the default 2.31 Hz limit (2.26 Hz with the headroom), for the default trot at
    // nominal height.
    assert!(
        (out.max_frequency_hz - 2.31 * 0.98).abs() < 0.05,
        "f_max {}",
        out.max_frequency_hz
    );
    // The scaling, not the last-ditch rate clamp, keeps the joints within the servo speed.
    assert!(
        rate_limited_ticks < 25,
        "rate clamp acted on {rate_limited_ticks} leg-ticks"
    );

    let slow = Setpoints {
        frequency_hz: 2.0,
        ..Setpoints::default()
    };
    c.start_walking(&slow);
    assert!(c
        .step(&slow, 0.02)
        .legs
        .iter()
        .all(|l| !l.flags.speed_scaled));
}

#[test]
fn the_same_commands_give_bit_identical_outputs() {
    let run = || {
        let mut c = controller();
        let mut outputs = Vec::new();
        for k in 0..600u32 {
            let sp = Setpoints {
                gait: Gait::ALL[(k / 75) as usize],
                frequency_hz: 1.0 + (k % 7) as f64 * 0.3,
                turn: ((k % 50) as f64 - 25.0) / 25.0,
                ..Setpoints::default()
            };
            outputs.push(*c.step(&sp, 0.02));
        }
        outputs
    };
    let (a, b) = (run(), run());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(format!("{x:?}"), format!("{y:?}"));
        assert_eq!(
            x.commanded_joints_rad().map(f64::to_bits),
            y.commanded_joints_rad().map(f64::to_bits)
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// The loop's gate with the lead limit on: whatever the target and the encoders say, the box,
    /// the branch and the servo speed hold, and the lead holds whenever the joint is where the
    /// previous command could reach it within the lead.
    #[test]
    fn the_lead_limit_never_breaks_the_box_the_branch_or_the_speed(
        target in (-3.0f64..3.0, -3.0f64..3.0),
        hip in -1.3f64..0.19,
        flex in 0.0f64..1.5,
        off in (-0.6f64..0.6, -0.6f64..0.6),
        lead_deg in 1.0f64..30.0,
        dt_s in prop_oneof![4 => Just(0.02), 1 => 0.0005f64..0.2],
    ) {
        use stoch_robot::core::LegJoints;
        let mut limits = controller().params().limits;
        limits.max_lead_rad = lead_deg.to_radians();
        let previous = LegJoints::new(hip, hip + flex);
        prop_assume!(limits.hip.contains(previous.hip_rad) && limits.knee.contains(previous.knee_rad));
        let measured = LegJoints::new(hip + off.0, hip + flex + off.1);
        let out = limits.apply_with_lead(LegJoints::new(target.0, target.1), previous, Some(measured), dt_s);
        let q = out.joints;
        let step = limits.max_speed_rad_s * dt_s + 1e-12;
        prop_assert!(limits.hip.contains(q.hip_rad) && limits.knee.contains(q.knee_rad));
        prop_assert!(q.flexion_rad() >= 0.0);
        prop_assert!((q.hip_rad - previous.hip_rad).abs() <= step);
        prop_assert!((q.knee_rad - previous.knee_rad).abs() <= step);
        // The hold only slows: each joint ends between its previous command and where the
        // plain pipeline would have sent it.
        let plain = limits.apply(LegJoints::new(target.0, target.1), previous, dt_s).joints;
        // Not when the branch fold acted (Φ = 0): it puts both joints at one angle between the
        // held hip and knee, which can lie past one joint's previous command.
        if q.flexion_rad() > 0.0 {
            let between = |x: f64, a: f64, b: f64| x >= a.min(b) - 1e-12 && x <= a.max(b) + 1e-12;
            prop_assert!(between(q.hip_rad, previous.hip_rad, plain.hip_rad));
            prop_assert!(between(q.knee_rad, previous.knee_rad, plain.knee_rad));
        }
        let reachable = off.0.abs() <= limits.max_lead_rad && off.1.abs() <= limits.max_lead_rad;
        let in_box = limits.hip.contains(measured.hip_rad) && limits.knee.contains(measured.knee_rad);
        if reachable && in_box && measured.flexion_rad() >= 0.0 {
            prop_assert!((q.hip_rad - measured.hip_rad).abs() <= limits.max_lead_rad + 1e-12);
            prop_assert!((q.knee_rad - measured.knee_rad).abs() <= limits.max_lead_rad + 1e-12);
        }
    }
}
