//! The worked examples of docs/control-law.md, recomputed through the code. Each example is
//! a marker comment on that page (`<!-- worked-example NAME: key=value ... -->`) next to the
//! prose that quotes the same figures; every figure must match to the precision it is printed
//! with, so the page and the code cannot drift apart.

use std::collections::BTreeMap;
use std::f64::consts::TAU;
use stoch_protocol::Gait;
use stoch_robot::core::trajectory::LegPath;
use stoch_robot::core::{ControlConfig, Controller, FootPosition};

const PAGE: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../docs/control-law.md"
));

/// The figures of one marker, with the half-unit of their last printed digit as tolerance.
fn example(name: &str) -> BTreeMap<String, (f64, f64)> {
    let marker = format!("<!-- worked-example {name}:");
    let line = PAGE
        .lines()
        .find_map(|l| l.trim().strip_prefix(&marker))
        .unwrap_or_else(|| panic!("docs/control-law.md has no worked example {name}"));
    let body = line.trim().trim_end_matches("-->").trim();
    body.split_whitespace()
        .map(|pair| {
            let (key, value) = pair.split_once('=').expect("key=value");
            let decimals = value.split_once('.').map_or(0, |(_, d)| d.len());
            let tolerance = 0.5 * 10f64.powi(-(decimals as i32)) + 1e-12;
            let number = value.parse().unwrap_or_else(|_| panic!("{key}: {value}"));
            (key.to_string(), (number, tolerance))
        })
        .collect()
}

fn assert_figure(figures: &BTreeMap<String, (f64, f64)>, key: &str, computed: f64) {
    let (quoted, tolerance) = figures[key];
    assert!(
        (computed - quoted).abs() <= tolerance,
        "docs/control-law.md says {key} = {quoted}; the code computes {computed}"
    );
}

#[test]
fn the_standing_pose_on_the_page_is_what_ik_computes() {
    let figures = example("standing-pose");
    let controller = Controller::new(&ControlConfig::default()).expect("valid");
    let kin = &controller.params().kinematics;
    let target = FootPosition::new(figures["x_m"].0, figures["y_m"].0);
    let joints = kin.inverse(target).joints;
    assert_figure(&figures, "q_hip_deg", joints.hip_rad.to_degrees());
    assert_figure(&figures, "q_knee_deg", joints.knee_rad.to_degrees());
    assert_figure(
        &figures,
        "phi_deg",
        (joints.knee_rad - joints.hip_rad).to_degrees(),
    );
}

#[test]
fn the_trot_path_on_the_page_is_what_the_basis_computes() {
    let figures = example("trot-path");
    let controller = Controller::new(&ControlConfig::default()).expect("valid");
    let params = controller.params();
    let path = LegPath {
        weights: params.gaits.get(Gait::Trot).weights[0],
        stride_scale: 1.0,
        height_shift_m: params.nominal_height_m - figures["height_m"].0,
    };
    const SAMPLES: usize = 36_000;
    let feet: Vec<FootPosition> = (0..SAMPLES)
        .map(|i| path.position(TAU * i as f64 / SAMPLES as f64))
        .collect();
    let fold = |f: fn(f64, f64) -> f64, get: fn(&FootPosition) -> f64, start: f64| {
        feet.iter().map(get).fold(start, f)
    };
    let x_min = fold(f64::min, |p| p.x_m, f64::INFINITY);
    let x_max = fold(f64::max, |p| p.x_m, f64::NEG_INFINITY);
    let y_min = fold(f64::min, |p| p.y_m, f64::INFINITY);
    let y_max = fold(f64::max, |p| p.y_m, f64::NEG_INFINITY);
    let reach = fold(f64::max, |p| p.x_m.hypot(p.y_m), 0.0);
    // Stance: the foot moves backwards relative to the hip.
    let backwards = (0..SAMPLES)
        .filter(|&i| feet[(i + 1) % SAMPLES].x_m < feet[i].x_m)
        .count();
    assert_figure(&figures, "x_min_m", x_min);
    assert_figure(&figures, "x_max_m", x_max);
    assert_figure(&figures, "sweep_m", x_max - x_min);
    assert_figure(&figures, "y_min_m", y_min);
    assert_figure(&figures, "y_max_m", y_max);
    assert_figure(&figures, "touchdown_x_m", feet[0].x_m);
    assert_figure(&figures, "touchdown_y_m", feet[0].y_m);
    assert_figure(&figures, "duty", backwards as f64 / SAMPLES as f64);
    assert_figure(&figures, "reach_m", reach);
}
