//! The live pictures: footfall timeline, sagittal foot paths with stick legs, joint and IMU
//! charts, loop health.

use std::time::Duration;

use ratatui::layout::Rect;
use ratatui::style::{Color, Style, Stylize};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::canvas::{Canvas, Line as Segment, Points};
use ratatui::widgets::{Axis, Block, Chart, Dataset, GraphType, Paragraph};
use ratatui::Frame;
use stoch_protocol::Leg;

use super::app::{App, HISTORY};

/// The footfall timeline covers this much time.
pub const GAIT_WINDOW: Duration = Duration::from_secs(3);
/// Thigh and shank lengths for the stick figure, m.
pub const THIGH_M: f64 = 0.12;
pub const SHANK_M: f64 = 0.12;
/// Hip x of the fore and hind legs in the side view, m.
const HIP_X: [f64; 4] = [0.15, 0.15, -0.15, -0.15];
/// A foot moving less than this between two samples counts as standing, m.
const STILL_M: f64 = 1e-5;

/// Knee and foot positions relative to the hip, m.
type Stick = ((f64, f64), (f64, f64));
/// A chart series: name, colour, (t, value) points.
type Series = (String, Color, Vec<(f64, f64)>);

fn leg_color(leg: usize) -> Color {
    if leg.is_multiple_of(2) {
        Color::Cyan
    } else {
        Color::Magenta
    }
}

fn block(title: String) -> Block<'static> {
    Block::bordered().title(Span::raw(format!(" {title} ")).bold())
}

/// Knee and foot positions of a leg with hip at the origin, from the hip angle and the shank's
/// absolute angle (both from the downward vertical, positive towards +x).
pub fn stick(hip_rad: f64, shank_rad: f64) -> Stick {
    let knee = (THIGH_M * hip_rad.sin(), -THIGH_M * hip_rad.cos());
    let foot = (
        knee.0 + SHANK_M * shank_rad.sin(),
        knee.1 - SHANK_M * shank_rad.cos(),
    );
    (knee, foot)
}

/// Per leg and per column of the timeline: `None` no data, `Some(true)` stance, `Some(false)`
/// swing. Columns run from `now - GAIT_WINDOW` to `now`. A foot is in stance while it moves
/// backwards relative to the hip (forwards when the amplitude is negative), or does not move:
/// this follows whatever trajectory the robot runs (with the default one it gives the duty
/// factor of 0.57).
pub fn footfalls(app: &App, columns: usize) -> [Vec<Option<bool>>; 4] {
    let mut out: [Vec<Option<bool>>; 4] = std::array::from_fn(|_| vec![None; columns]);
    if columns == 0 {
        return out;
    }
    let start = app.now.saturating_sub(GAIT_WINDOW);
    let backwards = app.cpg.is_some_and(|c| c.amplitude < 0.0);
    let span = GAIT_WINDOW.as_secs_f64();
    let mut previous: Option<&[(f64, f64); 4]> = None;
    for (t, feet) in app.foot_history.since(start) {
        if let Some(prev) = previous {
            let f = (t.saturating_sub(start)).as_secs_f64() / span;
            let col = ((f * columns as f64) as usize).min(columns - 1);
            for leg in 0..4 {
                let dx = feet[leg].0 - prev[leg].0;
                let dx = if backwards { -dx } else { dx };
                out[leg][col] = Some(dx < STILL_M);
            }
        }
        previous = Some(feet);
    }
    // Columns that no sample fell into (arrival jitter) take the state before them.
    for row in &mut out {
        let last = row.iter().rposition(Option::is_some).unwrap_or(0);
        let mut carried = None;
        for cell in row.iter_mut().take(last) {
            match cell {
                Some(_) => carried = *cell,
                None => *cell = carried,
            }
        }
    }
    out
}

pub fn render_gait(app: &App, frame: &mut Frame, area: Rect) {
    let title = match &app.cpg {
        Some(c) => format!(
            "gait {}: footfalls, last {} s (omega {:.1} rad/s)",
            c.gait,
            GAIT_WINDOW.as_secs(),
            c.omega_rad_s
        ),
        None => "gait: footfalls (no cpg telemetry yet)".to_string(),
    };
    let block = block(title);
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let columns = usize::from(inner.width.saturating_sub(10));
    let falls = footfalls(app, columns);
    let mut lines: Vec<Line> = Vec::new();
    for (leg, row) in falls.iter().enumerate() {
        let bar: String = row
            .iter()
            .map(|c| match c {
                Some(true) => '█',
                Some(false) => '_',
                None => ' ',
            })
            .collect();
        let phase = app.cpg.map_or(String::new(), |c| {
            format!(" {:>4.0}d", c.phase_rad[leg].to_degrees())
        });
        lines.push(Line::from(vec![
            Span::raw(format!("{} ", Leg::ALL[leg].label())).bold(),
            Span::styled(bar, Style::new().fg(leg_color(leg))),
            Span::raw(phase),
        ]));
    }
    if inner.height > 4 && columns > 8 {
        let pad = columns.saturating_sub(7);
        lines.push(
            Line::from(format!(
                "   -{}s{:>pad$}   phase",
                GAIT_WINDOW.as_secs(),
                "now"
            ))
            .dark_gray(),
        );
    }
    if let (Some(c), true) = (&app.cpg, inner.height >= 9) {
        for (leg, name) in Leg::ALL.map(Leg::label).iter().enumerate() {
            let flags = match (c.reach_clamped[leg], c.speed_scaled[leg]) {
                (true, true) => "reach, speed",
                (true, false) => "reach",
                (false, true) => "speed",
                (false, false) => "",
            };
            lines.push(Line::from(format!(
                "{}  offset {:>3.0}d  turn {:.2}  foot {:+.3}, {:+.3} m  {flags}",
                name,
                c.offset_rad[leg].to_degrees(),
                c.turn_alpha[leg],
                c.foot_x_m[leg],
                c.foot_y_m[leg]
            )));
        }
    }
    frame.render_widget(Paragraph::new(lines), inner);
}

pub fn render_feet(app: &App, frame: &mut Frame, area: Rect) {
    let height = app.status.as_ref().map_or(0.20, |s| s.height_m);
    let trail_since = app.now.saturating_sub(Duration::from_millis(1500));
    let trails: [Vec<(f64, f64)>; 4] = std::array::from_fn(|leg| {
        app.foot_history
            .since(trail_since)
            .map(|(_, f)| (HIP_X[leg] + f[leg].0, f[leg].1))
            .collect()
    });
    let targets: Vec<(f64, f64)> = app
        .target_history
        .since(trail_since)
        .flat_map(|(_, f)| (0..4).map(move |leg| (HIP_X[leg] + f[leg].0, f[leg].1)))
        .collect();
    let sticks: Option<[Stick; 4]> = app.joints.map(|j| {
        std::array::from_fn(|leg| {
            let (hip, shank) = (
                j.joints[2 * leg].measured_rad,
                j.joints[2 * leg + 1].measured_rad,
            );
            stick(hip, shank)
        })
    });
    let canvas = Canvas::default()
        .block(block(
            "feet, side view, front right: L cyan, R magenta".to_string(),
        ))
        .marker(Marker::Braille)
        .x_bounds([-0.34, 0.34])
        .y_bounds([-0.26, 0.04])
        .paint(move |ctx| {
            ctx.draw(&Segment::new(
                -0.34,
                -height,
                0.34,
                -height,
                Color::DarkGray,
            ));
            ctx.draw(&Points::new(&targets, Color::DarkGray));
            ctx.layer();
            ctx.draw(&Segment::new(HIP_X[2], 0.0, HIP_X[0], 0.0, Color::White));
            for (leg, trail) in trails.iter().enumerate() {
                ctx.draw(&Points::new(trail, leg_color(leg)));
            }
            if let Some(sticks) = sticks {
                for (leg, (knee, foot)) in sticks.iter().enumerate() {
                    let hx = HIP_X[leg];
                    let c = leg_color(leg);
                    ctx.draw(&Segment::new(hx, 0.0, hx + knee.0, knee.1, c));
                    ctx.draw(&Segment::new(hx + knee.0, knee.1, hx + foot.0, foot.1, c));
                }
            }
        });
    frame.render_widget(canvas, area);
}

/// (min, max) of the values, padded, spanning at least `min_span`.
fn bounds<'a>(values: impl Iterator<Item = &'a f64>, min_span: f64) -> [f64; 2] {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(*v), hi.max(*v))
    });
    if !lo.is_finite() || !hi.is_finite() {
        return [-min_span / 2.0, min_span / 2.0];
    }
    let mid = (lo + hi) / 2.0;
    let half = ((hi - lo) / 2.0 * 1.1).max(min_span / 2.0);
    [mid - half, mid + half]
}

fn time_axis() -> Axis<'static> {
    Axis::default()
        .bounds([-HISTORY.as_secs_f64(), 0.0])
        .labels([format!("-{} s", HISTORY.as_secs()), "now".to_string()])
        .style(Style::new().dark_gray())
}

/// A time chart; the title names each series in its colour (the legend).
fn chart(title: String, series: &[Series]) -> Chart<'_> {
    let y = bounds(
        series.iter().flat_map(|(_, _, d)| d.iter().map(|(_, v)| v)),
        10.0,
    );
    let mut spans = vec![Span::raw(format!(" {title}:")).bold()];
    for (name, color, _) in series {
        spans.push(Span::styled(format!(" {name}"), Style::new().fg(*color)));
    }
    spans.push(Span::raw(" "));
    let datasets = series
        .iter()
        .map(|(_, color, data)| {
            Dataset::default()
                .marker(Marker::Braille)
                .graph_type(GraphType::Line)
                .style(Style::new().fg(*color))
                .data(data)
        })
        .collect();
    Chart::new(datasets)
        .block(Block::bordered().title(Line::from(spans)))
        .x_axis(time_axis())
        .y_axis(
            Axis::default()
                .bounds(y)
                .labels([format!("{:.0}", y[0]), format!("{:.0}", y[1])])
                .style(Style::new().dark_gray()),
        )
}

pub fn render_joints(app: &App, frame: &mut Frame, area: Rect) {
    let leg = app.leg.min(3);
    let since = app.now.saturating_sub(HISTORY);
    let t = |at: Duration| at.as_secs_f64() - app.now.as_secs_f64();
    let pick = |joint: usize, measured: bool| -> Vec<(f64, f64)> {
        app.joint_history
            .since(since)
            .map(|(at, (target, meas))| {
                let v = if measured { meas[joint] } else { target[joint] };
                (t(*at), v.to_degrees())
            })
            .collect()
    };
    let (hip, knee) = (2 * leg, 2 * leg + 1);
    let series = [
        ("hip target".to_string(), Color::Yellow, pick(hip, false)),
        ("meas.".to_string(), Color::LightRed, pick(hip, true)),
        ("knee target".to_string(), Color::Cyan, pick(knee, false)),
        ("meas.".to_string(), Color::LightBlue, pick(knee, true)),
    ];
    let title = format!("{} deg (Tab)", Leg::ALL[leg].label());
    frame.render_widget(chart(title, &series), area);
}

pub fn render_imu(app: &App, frame: &mut Frame, area: Rect) {
    let since = app.now.saturating_sub(HISTORY);
    let now = app.now.as_secs_f64();
    let pick = |i: usize| -> Vec<(f64, f64)> {
        app.imu_history
            .since(since)
            .map(|(at, rpy)| (at.as_secs_f64() - now, rpy[i].to_degrees()))
            .collect()
    };
    let now_deg = |f: fn(&stoch_protocol::ImuFrame) -> f64| {
        app.imu
            .as_ref()
            .map_or(String::new(), |i| format!(" {:+.1}", f(i).to_degrees()))
    };
    let series = [
        (
            format!("roll{}", now_deg(|i| i.roll_rad)),
            Color::Red,
            pick(0),
        ),
        (
            format!("pitch{}", now_deg(|i| i.pitch_rad)),
            Color::Green,
            pick(1),
        ),
        (
            format!("yaw{}", now_deg(|i| i.yaw_rad)),
            Color::Blue,
            pick(2),
        ),
    ];
    let title = match &app.imu {
        Some(i) if !i.valid => "IMU INVALID, deg",
        Some(_) => "IMU, deg",
        None => "IMU (no telemetry yet)",
    };
    frame.render_widget(chart(title.to_string(), &series), area);
}

/// Loop health as text; `full` adds compute time, bus errors and the IMU line is left out.
pub fn loop_lines(app: &App, full: bool) -> Vec<Line<'static>> {
    let Some(h) = &app.loop_health else {
        return vec![Line::from("no loop health yet").dark_gray()];
    };
    let warn = |n: u64| {
        if n == 0 {
            Style::new().green()
        } else {
            Style::new().yellow()
        }
    };
    let p99 = Span::raw(format!(
        "lateness  {:.0}/{:.0}/{:.0} us p50/p99/max",
        h.lateness_p50_us, h.lateness_p99_us, h.lateness_max_us
    ));
    let overruns = Line::from(vec![
        Span::raw("overruns  "),
        Span::styled(format!("{}", h.overruns), warn(h.overruns)),
        Span::raw(format!(" (missed ticks {})", h.missed_ticks)),
    ]);
    let drops = Line::from(vec![
        Span::raw("drops     telemetry "),
        Span::styled(format!("{}", h.telemetry_drops), warn(h.telemetry_drops)),
        Span::raw(format!(", dashboard {}", app.dropped)),
    ]);
    if !full {
        let imu = app.imu.map_or(String::new(), |i| {
            format!(
                "  imu {:+.0}/{:+.0}/{:+.0} deg",
                i.roll_rad.to_degrees(),
                i.pitch_rad.to_degrees(),
                i.yaw_rad.to_degrees()
            )
        });
        return vec![
            Line::from(format!(
                "loop p99 {:.0} us, overruns {}, drops {}",
                h.lateness_p99_us, h.overruns, h.telemetry_drops
            )),
            Line::from(format!("{:.0} Hz tick {}{imu}", h.rate_hz, h.tick)).dark_gray(),
        ];
    }
    vec![
        Line::from(format!("rate      {:.0} Hz, tick {}", h.rate_hz, h.tick)),
        Line::from(p99),
        Line::from(format!(
            "compute   {:.1}/{:.1} us p99/max",
            h.compute_p99_us, h.compute_max_us
        )),
        overruns,
        Line::from(format!(
            "errors    i2c {}, spi {}",
            h.i2c_errors, h.spi_errors
        )),
        drops,
    ]
}

pub fn render_loop(app: &App, frame: &mut Frame, area: Rect, full: bool) {
    frame.render_widget(
        Paragraph::new(loop_lines(app, full)).block(block("loop health".to_string())),
        area,
    );
}
