use proptest::prelude::*;
use std::f64::consts::{PI, TAU};
use stoch_robot::core::gait::{
    DEFAULT_WEIGHTS, HIGH_DUTY_WEIGHTS, HIGH_STEP_WEIGHTS, RECORDED_TROT_WEIGHTS,
};
use stoch_robot::core::kinematics::LegKinematics;
use stoch_robot::core::trajectory::{basis, basis_derivative, LegPath, PathWeights};
use stoch_robot::core::{FootPosition, LegJoints};

const LEG: LegKinematics = LegKinematics {
    thigh_m: 0.12,
    shank_m: 0.12,
    reach_margin_m: 0.002,
};
const UNEQUAL: LegKinematics = LegKinematics {
    thigh_m: 0.13,
    shank_m: 0.10,
    reach_margin_m: 0.0,
};

proptest! {
    #[test]
    fn ik_then_fk_returns_the_target(r in 0.01f64..0.2375, angle in -3.0f64..3.0) {
        let target = FootPosition::new(r * angle.sin(), -r * angle.cos());
        let ik = LEG.inverse(target);
        prop_assert!(!ik.reach_clamped);
        let back = LEG.forward(ik.joints);
        prop_assert!(back.distance_m(target) < 1e-9, "{target:?} -> {back:?}");
        prop_assert!(ik.joints.flexion_rad() >= 0.0);
    }

    #[test]
    fn fk_then_ik_returns_the_joints(hip in -2.0f64..1.0, flexion in 0.05f64..3.0) {
        for leg in [LEG, UNEQUAL] {
            let joints = LegJoints::new(hip, hip + flexion);
            let foot = leg.forward(joints);
            let r = foot.x_m.hypot(foot.y_m);
            prop_assume!(r > leg.min_reach_m() + 1e-6 && r < leg.max_reach_m() - 1e-6);
            let back = leg.inverse(foot).joints;
            // atan2 folds θ into (−π, π]: compare modulo a full turn.
            let dh = (back.hip_rad - joints.hip_rad).rem_euclid(TAU);
            let dk = (back.knee_rad - joints.knee_rad).rem_euclid(TAU);
            prop_assert!(dh.min(TAU - dh) < 1e-9 && dk.min(TAU - dk) < 1e-9, "{joints:?} -> {back:?}");
        }
    }

    #[test]
    fn any_target_gives_finite_joints_on_the_annulus(x in -10.0f64..10.0, y in -10.0f64..10.0) {
        let ik = LEG.inverse(FootPosition::new(x, y));
        prop_assert!(ik.joints.hip_rad.is_finite() && ik.joints.knee_rad.is_finite());
        let foot = LEG.forward(ik.joints);
        let r = foot.x_m.hypot(foot.y_m);
        prop_assert!(r >= LEG.min_reach_m() - 1e-9 && r <= LEG.max_reach_m() + 1e-9);
        prop_assert!(ik.joints.flexion_rad() >= 0.0);
    }
}

#[test]
fn unreachable_targets_are_projected_and_flagged() {
    let far = LEG.inverse(FootPosition::new(0.3, -0.4));
    assert!(far.reach_clamped);
    let foot = LEG.forward(far.joints);
    assert!((foot.x_m.hypot(foot.y_m) - LEG.max_reach_m()).abs() < 1e-9);
    assert!(
        (foot.x_m / foot.y_m - 0.3 / -0.4).abs() < 1e-9,
        "projection keeps the direction"
    );
    for target in [
        FootPosition::new(0.0, 0.0),
        FootPosition::new(f64::NAN, 0.1),
        FootPosition::new(f64::INFINITY, f64::NEG_INFINITY),
    ] {
        let ik = LEG.inverse(target);
        assert!(ik.reach_clamped, "{target:?}");
        assert!(
            ik.joints.hip_rad.is_finite() && ik.joints.knee_rad.is_finite(),
            "{target:?} gave NaN"
        );
    }
}

#[test]
fn the_paper_sign_error_is_corrected() {
    // The paper's q_hip = θ + ζ would put (0, −0.20) at (0.184, −0.078).
    let ik = LEG.inverse(FootPosition::new(0.0, -0.20));
    assert!(
        LEG.forward(ik.joints)
            .distance_m(FootPosition::new(0.0, -0.20))
            < 1e-12
    );
    assert!((ik.joints.hip_rad.to_degrees() + 33.56).abs() < 0.01);
    // Feet behind the hip stay below it (atan2, not arctan(y/x)).
    let behind = LEG.forward(LEG.inverse(FootPosition::new(-0.08, -0.18)).joints);
    assert!(behind.y_m < 0.0 && behind.x_m < 0.0);
}

#[test]
fn the_basis_is_periodic_and_c1_across_the_wrap() {
    for weights in [DEFAULT_WEIGHTS, HIGH_STEP_WEIGHTS, HIGH_DUTY_WEIGHTS] {
        let path = LegPath {
            weights,
            stride_scale: 0.8,
            height_shift_m: 0.01,
        };
        for (a, b) in [(0.0, TAU), (-1e-9, TAU - 1e-9), (PI, 3.0 * PI)] {
            assert!(path.position(a).distance_m(path.position(b)) < 1e-12);
            assert!(path.derivative(a).distance_m(path.derivative(b)) < 1e-12);
        }
        // The derivative just before and just after the wrap agree (no kink).
        let h = 1e-6;
        let before = path.derivative(TAU - h);
        let after = path.derivative(h);
        assert!(before.distance_m(after) < 1e-4);
    }
}

#[test]
fn the_analytic_derivative_matches_finite_differences() {
    let h = 1e-6;
    for k in 0..64 {
        let phase = k as f64 * TAU / 64.0;
        let f0 = basis(phase - h);
        let f1 = basis(phase + h);
        let df = basis_derivative(phase);
        for i in 0..6 {
            assert!(
                ((f1[i] - f0[i]) / (2.0 * h) - df[i]).abs() < 1e-8,
                "term {i} at {phase}"
            );
        }
    }
}

/// Sweep, lift and reach of a path at amplitude 1 and the nominal height.
fn sweep_lift_reach(weights: PathWeights) -> (f64, f64, f64) {
    let path = LegPath {
        weights,
        stride_scale: 1.0,
        height_shift_m: 0.0,
    };
    let samples: Vec<FootPosition> = (0..3600)
        .map(|k| path.position(k as f64 * TAU / 3600.0))
        .collect();
    let (x_lo, x_hi) = samples.iter().fold((1.0f64, -1.0f64), |(lo, hi), f| {
        (lo.min(f.x_m), hi.max(f.x_m))
    });
    let (y_lo, y_hi) = samples.iter().fold((1.0f64, -1.0f64), |(lo, hi), f| {
        (lo.min(f.y_m), hi.max(f.y_m))
    });
    let reach = samples
        .iter()
        .map(|f| f.x_m.hypot(f.y_m))
        .fold(0.0, f64::max);
    (x_hi - x_lo, y_hi - y_lo, reach)
}

#[test]
fn the_recorded_trot_matches_the_design_figures() {
    let (sweep, lift, reach) = sweep_lift_reach(RECORDED_TROT_WEIGHTS);
    assert!((sweep - 0.138).abs() < 0.001, "stance sweep {sweep}");
    assert!((lift - 0.035).abs() < 0.001, "foot lift {lift}");
    assert!((reach - 0.225).abs() < 0.001, "max reach {reach}");
}

#[test]
fn the_default_path_keeps_the_recorded_sweep_with_a_flat_stance() {
    let (sweep, lift, reach) = sweep_lift_reach(DEFAULT_WEIGHTS);
    assert!((sweep - 0.138).abs() < 0.001, "stance sweep {sweep}");
    assert!((lift - 0.027).abs() < 0.001, "foot lift {lift}");
    assert!((reach - 0.221).abs() < 0.001, "max reach {reach}");
    // Stance: the first 57 % of the cycle, where x sweeps back; flat within 5 mm.
    let path = LegPath {
        weights: DEFAULT_WEIGHTS,
        stride_scale: 1.0,
        height_shift_m: 0.0,
    };
    let stance_y: Vec<f64> = (0..570)
        .map(|k| path.position(k as f64 * TAU / 1000.0).y_m)
        .collect();
    let (lo, hi) = stance_y
        .iter()
        .fold((1.0f64, -1.0f64), |(lo, hi), y| (lo.min(*y), hi.max(*y)));
    assert!(hi - lo < 0.005, "stance height varies by {} m", hi - lo);
}
