//! `stoch-robot sim-report --out DIR`: runs the gait report and writes `report.json`,
//! `report.md` and the PNG plots into DIR.

use super::plots;
use super::runs::{execute, plan, RunKind, RunResult};
use crate::config::RobotConfig;
use anyhow::Context;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

#[derive(Serialize)]
struct ReportFile<'a> {
    /// Wall-clock seconds the report took, and the simulated seconds it ran.
    wall_s: f64,
    simulated_s: f64,
    /// Compute time of one loop tick with the physics plant (20 physics steps of 1 ms), µs,
    /// over every measured tick of every run.
    tick_compute_us: Percentiles,
    /// The terrain matrix's pairs, feedback over open loop (null without terrain runs).
    terrain: Option<super::terrain_runs::TerrainSummary>,
    /// The odometry walk against the ground truth (null when `--quick` or `--only` left it out).
    odometry_walk: Option<super::odometry_run::OdometryWalk>,
    /// The same walk with the attitude feedback on (null likewise).
    odometry_walk_feedback: Option<super::odometry_run::OdometryWalk>,
    runs: &'a [RunResult],
}

#[derive(Clone, Copy, Debug, Serialize)]
struct Percentiles {
    p50: f64,
    p99: f64,
    max: f64,
}

/// Runs the report; `quick` runs the short set, `only` the runs whose label contains it.
/// Progress goes to standard error.
pub fn run(
    config: &RobotConfig,
    out: &Path,
    quick: bool,
    only: Option<&str>,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let mut specs = plan(quick);
    if let Some(text) = only {
        specs.retain(|spec| spec.label().contains(text));
    }
    let started = std::time::Instant::now();
    let mut results = Vec::with_capacity(specs.len());
    let mut simulated_s = 0.0;
    for (index, spec) in specs.iter().enumerate() {
        let result = execute(config, spec)?;
        simulated_s += spec.settle_s + spec.measure_s;
        let setpoints = if spec.velocity.is_some() {
            String::new()
        } else {
            format!(" amp {:>4.1} turn {:>4.1}", spec.amplitude, spec.turn)
        };
        eprintln!(
            "[{:>3}/{}] {:<40}{setpoints}: {:>6.3} m/s, yaw {:>6.3} rad/s{}",
            index + 1,
            specs.len(),
            spec.label(),
            result.metrics.forward_speed_m_s,
            result.metrics.yaw_rate_rad_s,
            if result.metrics.fell { "  FELL" } else { "" }
        );
        results.push(result);
    }
    use super::odometry_run::{self as walks, FEEDBACK_LABEL, LABEL};
    let odometry_walk = walks::wanted(quick, only, LABEL)
        .then(|| walks::execute(config))
        .transpose()?;
    let odometry_walk_feedback = walks::wanted(quick, only, FEEDBACK_LABEL)
        .then(|| walks::execute_with_feedback(config))
        .transpose()?;
    for walk in odometry_walk.iter().chain(&odometry_walk_feedback) {
        simulated_s += walk.duration_s;
        eprintln!("{}", walks::markdown(walk).trim());
    }
    let wall_s = started.elapsed().as_secs_f64();
    let mut all: Vec<f32> = results
        .iter()
        .flat_map(|r| r.compute_us.iter().copied())
        .collect();
    all.sort_by(f32::total_cmp);
    let at = |q: f64| {
        all.get(((all.len() as f64 - 1.0) * q).round() as usize)
            .map_or(0.0, |v| f64::from(*v))
    };
    let tick_compute_us = Percentiles {
        p50: at(0.5),
        p99: at(0.99),
        max: at(1.0),
    };
    eprintln!(
        "loop tick compute with physics: p50 {:.0} us, p99 {:.0} us, max {:.0} us",
        tick_compute_us.p50, tick_compute_us.p99, tick_compute_us.max
    );
    let file = ReportFile {
        wall_s,
        simulated_s,
        tick_compute_us,
        terrain: super::terrain_runs::summary(&results),
        odometry_walk: odometry_walk.clone(),
        odometry_walk_feedback: odometry_walk_feedback.clone(),
        runs: &results,
    };
    let json = serde_json::to_string_pretty(&file)?;
    std::fs::write(out.join("report.json"), json).context("cannot write report.json")?;
    std::fs::write(
        out.join("report.md"),
        markdown(&results, wall_s, simulated_s)
            + &odometry_walk
                .iter()
                .chain(&odometry_walk_feedback)
                .map(walks::markdown)
                .collect::<String>(),
    )
    .context("cannot write report.md")?;
    let plot = |name: &str, draw: plots::Plot| {
        draw(&results, &out.join(name)).map_err(|e| anyhow::anyhow!("cannot draw {name}: {e}"))
    };
    plot("speed-vs-frequency.png", plots::speed_vs_frequency)?;
    plot("trajectories.png", plots::trajectories)?;
    plot("attitude.png", plots::attitude)?;
    eprintln!(
        "{} runs, {simulated_s:.0} s simulated in {wall_s:.1} s ({:.1}x real time); report in {}",
        results.len(),
        simulated_s / wall_s.max(1e-9),
        out.display()
    );
    Ok(())
}

fn opt(value: Option<f64>, digits: usize) -> String {
    value.map_or("–".to_owned(), |v| format!("{v:.digits$}"))
}

fn lags(result: &RunResult) -> String {
    result
        .metrics
        .touchdown_lag_cycles
        .iter()
        .map(|lag| opt(*lag, 2))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The report as Markdown tables, one per kind of run.
pub fn markdown(results: &[RunResult], wall_s: f64, simulated_s: f64) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Gait report\n\n{} runs, {simulated_s:.0} s simulated in {wall_s:.1} s. Speeds over the \
         steady window; touchdown lags of FL FR HL HR after FL in cycles (expected in brackets).\n",
        results.len()
    );
    for (kind, title) in [
        (RunKind::Gait, "Gaits over frequency"),
        (RunKind::Turn, "Turning (trot 2 Hz)"),
        (RunKind::Amplitude, "Amplitude (trot 2 Hz)"),
        (
            RunKind::Transition,
            "Transitions (trot 2 Hz settings; switched after 4 s)",
        ),
    ] {
        let _ = writeln!(
            md,
            "## {title}\n\n| gait | f Hz | amp | turn | v m/s | lat m/s | yaw rad/s | radius m | roll rms/max ° | pitch rms/max ° | height m | fell | duty FL FR HL HR | touchdown lags | slip m/s | sat % | peak °/s (cmd) | track rms ° | CoT | faults |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for r in results.iter().filter(|r| r.kind == kind) {
            let m = &r.metrics;
            let gait = match r.to_gait {
                Some(to) => format!("{} → {}", r.gait, to),
                None => r.gait.to_owned(),
            };
            let duty = m.duty_factor.map(|d| format!("{d:.2}")).join(" ");
            let expected = r.expected_lag_cycles.map(|l| format!("{l:.2}")).join(" ");
            let fell = match (m.fell, m.fall_reason) {
                (true, Some(reason)) => format!("yes ({reason})"),
                (true, None) => "yes".to_owned(),
                _ => "no".to_owned(),
            };
            let _ = writeln!(
                md,
                "| {gait} | {:.1} | {:.1} | {:.1} | {:.3} | {:.3} | {:.3} | {} | {:.1}/{:.1} | {:.1}/{:.1} | {:.3} | {fell} | {duty} | {} ({expected}) | {:.3} | {:.1} | {:.0} ({:.0}) | {:.1} | {} | {} |",
                r.frequency_hz,
                r.amplitude,
                r.turn,
                m.forward_speed_m_s,
                m.lateral_speed_m_s,
                m.yaw_rate_rad_s,
                opt(m.turning_radius_m, 2),
                m.roll_rms_deg,
                m.roll_max_deg,
                m.pitch_rms_deg,
                m.pitch_max_deg,
                m.height_mean_m,
                lags(r),
                m.foot_slip_m_s,
                100.0 * m.torque_saturation,
                m.peak_joint_speed_deg_s,
                m.peak_commanded_speed_deg_s,
                m.tracking_rms_deg,
                opt(m.cost_of_transport, 2),
                if m.faults.is_empty() {
                    "none".to_owned()
                } else {
                    m.faults.join(", ")
                },
            );
        }
        md.push('\n');
    }
    if let Some(summary) = super::terrain_runs::summary(results) {
        md.push_str(&super::terrain_runs::markdown(&summary));
    }
    md.push_str(&super::velocity::markdown(results));
    let _ = writeln!(
        md,
        "Plots (no text in the images): `speed-vs-frequency.png` (x 0 to 3.2 Hz, grid 0.5 Hz; y \
         −0.3 to 0.9 m/s, grid 0.1 m/s; crosses are falls), `trajectories.png` (top-down, x \
         forward and y left, ±2 m, grid 0.25 m), `attitude.png` (roll above, pitch below, 0 to \
         30 s, ±30°, grid 5 s and 10°; gaits at 2 Hz). Gait colours in table order: {}.",
        plots::GAIT_COLOUR_NAMES.join(", ")
    );
    md
}
