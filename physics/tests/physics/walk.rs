use super::*;

/// x, y and yaw change over the samples; yaw is unwrapped (a full turn makes more than π in 4 s).
fn displacement(samples: &[TickSample]) -> [f64; 3] {
    let first = samples.first().expect("samples").truth;
    let last = samples.last().expect("samples").truth;
    let yaw_rad: f64 = samples
        .windows(2)
        .map(|w| stoch_protocol::angle::wrap_to_pi(w[1].truth.yaw_rad - w[0].truth.yaw_rad))
        .sum();
    [
        last.position_m[0] - first.position_m[0],
        last.position_m[1] - first.position_m[1],
        yaw_rad,
    ]
}

#[test]
fn trot_walks_forward_and_amplitude_minus_one_walks_back() {
    // The gait report measures 0.31 m/s forward and 0.40 m/s back at 2 Hz (SIMULATION.md); the
    // bound, 0.2 m/s, is well above the 0.08 m/s the recorded trot's heaving stance made.
    let forward = walk(Gait::Trot, 2.0, 1.0, 0.0, 4.0);
    let [dx, dy, _] = displacement(&forward);
    eprintln!("trot forward: dx {dx:.3} m, dy {dy:.3} m in 4 s");
    assert!(dx > 0.8, "trot moved {dx} m in 4 s");
    assert!(dy.abs() < 0.25 * dx, "trot drifted {dy} m sideways");
    let back = walk(Gait::Trot, 2.0, -1.0, 0.0, 4.0);
    let [dx, _, _] = displacement(&back);
    eprintln!("trot back: dx {dx:.3} m");
    assert!(dx < -0.8, "amplitude -1 moved {dx} m in 4 s");
}

#[test]
fn full_left_turns_left_and_full_right_turns_right() {
    let left = walk(Gait::Trot, 2.0, 1.0, 1.0, 4.0);
    let [_, _, yaw_left] = displacement(&left);
    let right = walk(Gait::Trot, 2.0, 1.0, -1.0, 4.0);
    let [_, _, yaw_right] = displacement(&right);
    eprintln!("yaw change in 4 s: left {yaw_left:.3} rad, right {yaw_right:.3} rad");
    // About 0.65 rad/s either way in the gait report, on a 0.26 m radius.
    assert!(yaw_left > 1.5, "full left turned {yaw_left} rad");
    assert!(yaw_right < -1.5, "full right turned {yaw_right} rad");
    for (name, samples, yaw) in [("left", &left, yaw_left), ("right", &right, yaw_right)] {
        let path_m: f64 = samples
            .windows(2)
            .map(|w| {
                let (a, b) = (w[0].truth.position_m, w[1].truth.position_m);
                (b[0] - a[0]).hypot(b[1] - a[1])
            })
            .sum();
        // Path length over the angle turned bounds the radius from above (the sway adds path).
        assert!(
            path_m / yaw.abs() < 0.45,
            "full {name}: {path_m} m of path for {yaw} rad"
        );
    }
}

#[test]
fn bound_at_two_hertz_stays_on_its_feet() {
    // With the trot's path it tipped over its front feet within 2 s (SIMULATION.md).
    let samples = walk(Gait::Bound, 2.0, 1.0, 0.0, 4.0);
    for s in &samples {
        assert!(
            s.truth.position_m[2] > 0.15 && s.truth.pitch_rad.abs() < 0.35,
            "at {} s: hips at {} m, pitch {} rad",
            s.time_s,
            s.truth.position_m[2],
            s.truth.pitch_rad
        );
        assert!(!s.truth.trunk_contact, "the trunk touched the ground");
    }
}

#[test]
fn the_same_run_twice_is_bit_identical() {
    let fingerprint = |samples: &[TickSample]| {
        samples
            .iter()
            .map(|s| (s.truth.position_m, s.truth.yaw_rad.to_bits(), s.joint_rad))
            .collect::<Vec<_>>()
    };
    let a = walk(Gait::Walk, 1.0, 1.0, 0.5, 2.0);
    let b = walk(Gait::Walk, 1.0, 1.0, 0.5, 2.0);
    let (fa, fb) = (fingerprint(&a), fingerprint(&b));
    assert_eq!(fa.len(), fb.len());
    for (tick, (x, y)) in fa.iter().zip(&fb).enumerate() {
        let same = x.0.map(f64::to_bits) == y.0.map(f64::to_bits)
            && x.1 == y.1
            && x.2.map(f64::to_bits) == y.2.map(f64::to_bits);
        assert!(same, "tick {tick} differs: {x:?} vs {y:?}");
    }
}
