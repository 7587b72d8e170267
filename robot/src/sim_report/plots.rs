//! The report's PNG plots, drawn with `plotters`' bitmap backend and no font backend (no system
//! font libraries): the plots carry no text, so grid spacing and colours are stated in the
//! Markdown report next to each one.

use super::runs::{RunKind, RunResult};
use plotters::prelude::*;
use std::path::Path;
use stoch_protocol::Gait;

/// One colour per gait, in table order.
const GAIT_COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// The colour names of [`GAIT_COLOURS`], for the captions.
pub const GAIT_COLOUR_NAMES: [&str; 8] = [
    "blue", "orange", "green", "red", "purple", "brown", "pink", "grey",
];

const GRID: RGBColor = RGBColor(225, 225, 225);

/// What drawing a plot returns.
pub type PlotResult = Result<(), Box<dyn std::error::Error>>;

/// A plot drawn from the runs into a file.
pub type Plot = fn(&[RunResult], &Path) -> PlotResult;

/// Light grid lines every `step` on both axes, and black axes through 0.
fn grid<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    x: (f64, f64, f64),
    y: (f64, f64, f64),
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    let lines = |from: f64, to: f64, step: f64| {
        let n = ((to - from) / step).round() as i64;
        (0..=n).map(move |i| from + i as f64 * step)
    };
    for gx in lines(x.0, x.1, x.2) {
        chart.draw_series(LineSeries::new([(gx, y.0), (gx, y.1)], GRID))?;
    }
    for gy in lines(y.0, y.1, y.2) {
        chart.draw_series(LineSeries::new([(x.0, gy), (x.1, gy)], GRID))?;
    }
    chart.draw_series(LineSeries::new([(x.0, 0.0), (x.1, 0.0)], BLACK))?;
    chart.draw_series(LineSeries::new([(0.0, y.0), (0.0, y.1)], BLACK))?;
    Ok(())
}

/// Forward speed against frequency, one line per gait (falls drawn as a cross).
pub fn speed_vs_frequency(runs: &[RunResult], path: &Path) -> PlotResult {
    let root = BitMapBackend::new(path, (800, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .margin(20)
        .build_cartesian_2d(0.0..3.2, -0.3..0.9)?;
    grid(&mut chart, (0.0, 3.2, 0.5), (-0.3, 0.9, 0.1))?;
    for (index, gait) in Gait::ALL.into_iter().enumerate() {
        let colour = GAIT_COLOURS[index];
        let points: Vec<(f64, f64)> = runs
            .iter()
            .filter(|r| r.kind == RunKind::Gait && r.gait == gait.name())
            .map(|r| (r.frequency_hz, r.metrics.forward_speed_m_s))
            .collect();
        chart.draw_series(LineSeries::new(
            points.iter().copied(),
            colour.stroke_width(2),
        ))?;
        chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, colour.filled())))?;
        let falls = runs
            .iter()
            .filter(|r| r.kind == RunKind::Gait && r.gait == gait.name() && r.metrics.fell);
        chart.draw_series(
            falls.map(|r| Cross::new((r.frequency_hz, r.metrics.forward_speed_m_s), 8, colour)),
        )?;
    }
    root.present()?;
    Ok(())
}

/// Top-down tracks (x forward, y left) of the turn and amplitude runs and straight trot.
pub fn trajectories(runs: &[RunResult], path: &Path) -> PlotResult {
    let root = BitMapBackend::new(path, (700, 700)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .margin(20)
        .build_cartesian_2d(-2.0..2.0, -2.0..2.0)?;
    grid(&mut chart, (-2.0, 2.0, 0.25), (-2.0, 2.0, 0.25))?;
    let chosen = runs.iter().filter(|r| {
        matches!(r.kind, RunKind::Turn | RunKind::Amplitude)
            || (r.kind == RunKind::Gait && r.gait == "trot" && r.frequency_hz == 2.0)
    });
    for (index, run) in chosen.enumerate() {
        let colour = GAIT_COLOURS[index % GAIT_COLOURS.len()];
        let points = run.trace.iter().map(|p| (p.x_m, p.y_m));
        chart.draw_series(LineSeries::new(points, colour.stroke_width(2)))?;
    }
    root.present()?;
    Ok(())
}

/// Roll (top) and pitch (bottom) over time of every gait at 2 Hz.
pub fn attitude(runs: &[RunResult], path: &Path) -> PlotResult {
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((2, 1));
    for (panel, pick) in panels.iter().zip([0usize, 1]) {
        let mut chart = ChartBuilder::on(panel)
            .margin(15)
            .build_cartesian_2d(0.0..30.0, -30.0..30.0)?;
        grid(&mut chart, (0.0, 30.0, 5.0), (-30.0, 30.0, 10.0))?;
        for (index, gait) in Gait::ALL.into_iter().enumerate() {
            let Some(run) = runs.iter().find(|r| {
                r.kind == RunKind::Gait && r.gait == gait.name() && r.frequency_hz == 2.0
            }) else {
                continue;
            };
            let points = run.trace.iter().map(|p| {
                let angle = if pick == 0 { p.roll_deg } else { p.pitch_deg };
                (p.t_s, angle.clamp(-30.0, 30.0))
            });
            chart.draw_series(LineSeries::new(points, GAIT_COLOURS[index]))?;
        }
    }
    root.present()?;
    Ok(())
}
