//! Velocity drive in the gait report: the tracking matrix (trot, forward 0.1 to 0.5 m/s by yaw
//! rate −0.5, −0.25, 0, +0.25, +0.5 rad/s, and a yaw-only run), judged on the plant's ground truth, and
//! `sim-report --velocity-map`, which measures the map the velocity drive ships with.

use super::rig::TickSample;
use super::runs::{execute, RunKind, RunResult, RunSpec};
use crate::config::RobotConfig;
use crate::core::velocity::VelocityTarget;
use serde::Serialize;
use std::fmt::Write as _;
use stoch_protocol::Gait;

/// Walking before the window (the tracking is judged after this much settling), s.
pub const SETTLE_S: f64 = 3.0;
/// The measured window, s.
pub const MEASURE_S: f64 = 8.0;
/// The bar: the mean error under this fraction of the command ...
pub const BAR_FRACTION: f64 = 0.10;
/// ... or under this (m/s forward, rad/s yaw), whichever is larger.
pub const BAR_FLOOR: f64 = 0.03;

/// The turn law the map is measured under and written with: the backward one, where turn 0.5
/// stops the inner side and 1 steps it fully backwards (turning on the spot).
const MAP_INNER_SIDE_BACKWARD: bool = true;

/// The matrix's runs, from the report's base spec.
pub fn plan(base: RunSpec) -> Vec<RunSpec> {
    let mut targets = Vec::new();
    for forward_m_s in [0.1, 0.2, 0.3, 0.4, 0.5] {
        for yaw_rate_rad_s in [-0.5, -0.25, 0.0, 0.25, 0.5] {
            targets.push((forward_m_s, yaw_rate_rad_s));
        }
    }
    targets.push((0.0, 0.5));
    targets
        .into_iter()
        .map(|(forward_m_s, yaw_rate_rad_s)| RunSpec {
            kind: RunKind::Velocity,
            gait: Gait::Trot,
            settle_s: SETTLE_S,
            measure_s: MEASURE_S,
            velocity: Some(VelocityTarget {
                forward_m_s,
                yaw_rate_rad_s,
            }),
            ..base
        })
        .collect()
}

/// What a velocity run measured: the command, the ground truth and the odometry over the window.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct VelocityResult {
    pub commanded_forward_m_s: f64,
    pub commanded_yaw_rate_rad_s: f64,
    /// Ground truth (the plant's body, in its own heading frame), mean over the window.
    pub truth_forward_m_s: f64,
    pub truth_yaw_rate_rad_s: f64,
    /// The robot's odometry (what the PI tracks), mean over the window.
    pub odometry_forward_m_s: f64,
    pub odometry_yaw_rate_rad_s: f64,
    /// |truth − command|.
    pub forward_error_m_s: f64,
    pub yaw_error_rad_s: f64,
    /// max(10 % of |command|, 0.03).
    pub forward_bar_m_s: f64,
    pub yaw_bar_rad_s: f64,
    pub forward_pass: bool,
    pub yaw_pass: bool,
    /// Means of the setpoints velocity drive applied over the window.
    pub mean_frequency_hz: f64,
    pub mean_amplitude: f64,
    pub mean_turn: f64,
}

/// Per-tick sums over the window.
#[derive(Debug, Default)]
pub struct Tally {
    n: f64,
    odometry: [f64; 2],
    applied: [f64; 3],
}

impl Tally {
    pub fn add(&mut self, sample: &TickSample) {
        let odo = &sample.record.odometry;
        let applied = &sample.record.status.applied;
        self.n += 1.0;
        self.odometry[0] += odo.velocity_m_s[0];
        self.odometry[1] += odo.yaw_rate_rad_s;
        self.applied[0] += applied.frequency_hz;
        self.applied[1] += applied.amplitude;
        self.applied[2] += applied.turn;
    }

    /// The run's verdict against the ground truth `truth` (forward m/s, yaw rad/s).
    pub fn finish(&self, target: VelocityTarget, truth: [f64; 2]) -> VelocityResult {
        let n = self.n.max(1.0);
        let bar = |command: f64| (BAR_FRACTION * command.abs()).max(BAR_FLOOR);
        let forward_error_m_s = (truth[0] - target.forward_m_s).abs();
        let yaw_error_rad_s = (truth[1] - target.yaw_rate_rad_s).abs();
        VelocityResult {
            commanded_forward_m_s: target.forward_m_s,
            commanded_yaw_rate_rad_s: target.yaw_rate_rad_s,
            truth_forward_m_s: truth[0],
            truth_yaw_rate_rad_s: truth[1],
            odometry_forward_m_s: self.odometry[0] / n,
            odometry_yaw_rate_rad_s: self.odometry[1] / n,
            forward_error_m_s,
            yaw_error_rad_s,
            forward_bar_m_s: bar(target.forward_m_s),
            yaw_bar_rad_s: bar(target.yaw_rate_rad_s),
            forward_pass: forward_error_m_s < bar(target.forward_m_s),
            yaw_pass: yaw_error_rad_s < bar(target.yaw_rate_rad_s),
            mean_frequency_hz: self.applied[0] / n,
            mean_amplitude: self.applied[1] / n,
            mean_turn: self.applied[2] / n,
        }
    }
}

/// The matrix as a Markdown table (empty without velocity runs).
pub fn markdown(results: &[RunResult]) -> String {
    let runs: Vec<(&RunResult, &VelocityResult)> = results
        .iter()
        .filter_map(|r| r.velocity.as_ref().map(|v| (r, v)))
        .collect();
    let mut md = String::new();
    if runs.is_empty() {
        return md;
    }
    let passed = runs
        .iter()
        .filter(|(_, v)| v.forward_pass && v.yaw_pass)
        .count();
    let _ = writeln!(
        md,
        "## Velocity tracking (trot, settle {SETTLE_S} s, window {MEASURE_S} s)\n\n{passed} of {} \
         runs within the bar on both axes (|mean error| under {:.0} % of the command or \
         {BAR_FLOOR}, ground truth).\n\n| command v m/s | command yaw rad/s | truth v | truth yaw | \
         odometry v | odometry yaw | error v | error yaw | pass v | pass yaw | f Hz | amp | turn | \
         fell |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        runs.len(),
        100.0 * BAR_FRACTION
    );
    let yes = |b: bool| if b { "yes" } else { "**no**" };
    for (r, v) in runs {
        let _ = writeln!(
            md,
            "| {:.2} | {:+.2} | {:.3} | {:+.3} | {:.3} | {:+.3} | {:.3} | {:.3} | {} | {} | {:.2} | {:.2} | {:+.2} | {} |",
            v.commanded_forward_m_s,
            v.commanded_yaw_rate_rad_s,
            v.truth_forward_m_s,
            v.truth_yaw_rate_rad_s,
            v.odometry_forward_m_s,
            v.odometry_yaw_rate_rad_s,
            v.forward_error_m_s,
            v.yaw_error_rad_s,
            yes(v.forward_pass),
            yes(v.yaw_pass),
            v.mean_frequency_hz,
            v.mean_amplitude,
            v.mean_turn,
            if r.metrics.fell { "yes" } else { "no" },
        );
    }
    md.push('\n');
    md
}

/// `sim-report --velocity-map`: measures the trot's map (speed over frequency at amplitude 1;
/// yaw rate and forward speed over turn at 2 Hz, under the backward turn law) on the plant's
/// ground truth and returns it as the TOML table `[control.velocity.maps.trot]`. Points that
/// do not increase are left out (the inverse must be monotone), and the table stops at the
/// fastest frequency.
pub fn map_toml(config: &RobotConfig, source: &str) -> anyhow::Result<String> {
    let base = RunSpec {
        settle_s: SETTLE_S,
        measure_s: MEASURE_S,
        ..RunSpec::BASE
    };
    let frequencies = [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5, 2.75];
    let mut speed = Vec::new();
    for frequency_hz in frequencies {
        let r = execute(
            config,
            &RunSpec {
                frequency_hz,
                ..base
            },
        )?;
        eprintln!(
            "map: trot {frequency_hz:.2} Hz: {:.3} m/s",
            r.metrics.forward_speed_m_s
        );
        speed.push((frequency_hz, r.metrics.forward_speed_m_s));
    }
    let turn_frequency_hz = 2.0;
    let straight_m_s = speed
        .iter()
        .find(|p| p.0 == turn_frequency_hz)
        .map_or(f64::NAN, |p| p.1);
    let mut turning = config.clone();
    turning.control.turning.inner_side_backward = MAP_INNER_SIDE_BACKWARD;
    let mut yaw = vec![(0.0, 0.0)];
    let mut forward = vec![(0.0, straight_m_s)];
    for turn in [
        0.125, 0.25, 0.3125, 0.375, 0.4375, 0.5, 0.625, 0.75, 0.875, 1.0,
    ] {
        let r = execute(
            &turning,
            &RunSpec {
                turn,
                kind: RunKind::Turn,
                ..base
            },
        )?;
        let m = &r.metrics;
        eprintln!(
            "map: trot 2 Hz turn {turn:.3}: {:+.3} rad/s, {:+.3} m/s",
            m.yaw_rate_rad_s, m.forward_speed_m_s
        );
        yaw.push((turn, m.yaw_rate_rad_s));
        forward.push((turn, m.forward_speed_m_s));
    }
    let speed = increasing(&speed, true);
    let yaw = yaw_from_crossing(&yaw);
    let scale: Vec<(f64, f64)> = yaw
        .iter()
        .map(|p| (p.0, interpolate(&forward, p.0) / straight_m_s))
        .collect();
    let column = |points: &[(f64, f64)], pick: fn(&(f64, f64)) -> f64, digits: usize| {
        points
            .iter()
            .map(|p| format!("{:.digits$}", pick(p)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    Ok(format!(
        "[control.velocity.maps.trot]\nsource = \"{source}\"\nfrequency_hz = [{}]\nforward_m_s = [{}]\n\
         turn_frequency_hz = {turn_frequency_hz:.1}\ninner_side_backward = {MAP_INNER_SIDE_BACKWARD}\nturn = [{}]\n\
         yaw_rate_rad_s = [{}]\nturn_forward_scale = [{}]\n",
        column(&speed, |p| p.0, 2),
        column(&speed, |p| p.1, 3),
        column(&yaw, |p| p.0, 4),
        column(&yaw, |p| p.1, 3),
        column(&scale, |p| p.1, 3),
    ))
}

/// y at `x` on the measured points (increasing x), linear between them.
fn interpolate(points: &[(f64, f64)], x: f64) -> f64 {
    let (xs, ys): (Vec<f64>, Vec<f64>) = points.iter().copied().unzip();
    crate::core::velocity_map::interpolate_clamped(&xs, &ys, x)
}

/// `sim-report --velocity-map --out DIR`: measures the map, prints it and writes
/// DIR/velocity-map.toml.
pub fn write_map(config: &RobotConfig, out: &std::path::Path) -> anyhow::Result<()> {
    use anyhow::Context;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let source = format!(
        "stoch-robot sim-report --velocity-map, stoch-robot {}",
        env!("CARGO_PKG_VERSION")
    );
    let toml = map_toml(config, &source)?;
    print!("{toml}");
    let path = out.join("velocity-map.toml");
    std::fs::write(&path, &toml).with_context(|| format!("cannot write {}", path.display()))
}

/// The yaw table from where the yaw rate last crosses zero (interpolated), increasing: the
/// smaller turns turn the wrong way or not at all and are left out.
fn yaw_from_crossing(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let last_nonpositive = points.iter().rposition(|p| p.1 <= 0.0).unwrap_or(0);
    let start = match points.get(last_nonpositive + 1) {
        Some(&(x1, y1)) => {
            let (x0, y0) = points[last_nonpositive];
            (x0 + (x1 - x0) * (-y0) / (y1 - y0), 0.0)
        }
        None => points[last_nonpositive],
    };
    let mut table = vec![start];
    table.extend(increasing(&points[last_nonpositive + 1..], false));
    table
}

/// The points whose y exceeds every earlier one's (by 1 mm/s or 1 mrad/s), up to the largest
/// y when `stop_at_peak`; the largest y is kept.
fn increasing(points: &[(f64, f64)], stop_at_peak: bool) -> Vec<(f64, f64)> {
    let peak = points
        .iter()
        .enumerate()
        .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
        .map_or(0, |(i, _)| i);
    let end = if stop_at_peak { peak + 1 } else { points.len() };
    let mut kept: Vec<(f64, f64)> = Vec::new();
    for &(x, y) in &points[..end] {
        match kept.last() {
            Some(&(_, last)) if y < last + 0.001 => {}
            _ => kept.push((x, y)),
        }
    }
    kept
}
