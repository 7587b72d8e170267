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
/// A foot lower than its lowest point in the window plus this is on the ground.
const STANCE_BAND_M: f64 = 0.008;
const LEG_NAMES: [&str; 4] = ["FL", "FR", "HL", "HR"];

fn leg_color(leg: usize) -> Color {
    if leg % 2 == 0 {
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
pub fn stick(hip_rad: f64, shank_rad: f64) -> ((f64, f64), (f64, f64)) {
    let knee = (THIGH_M * hip_rad.sin(), -THIGH_M * hip_rad.cos());
    let foot = (
        knee.0 + SHANK_M * shank_rad.sin(),
        knee.1 - SHANK_M * shank_rad.cos(),
    );
    (knee, foot)
}

/// Per leg and per column of the timeline: `None` no data, `Some(true)` stance, `Some(false)`
/// swing. Columns run from `now - GAIT_WINDOW` to `now`.
pub fn footfalls(app: &App, columns: usize) -> [Vec<Option<bool>>; 4] {
    let mut out: [Vec<Option<bool>>; 4] = std::array::from_fn(|_| vec![None; columns]);
    if columns == 0 {
        return out;
    }
    let start = app.now.saturating_sub(GAIT_WINDOW);
    let mut lowest = [f64::INFINITY; 4];
    for (_, feet) in app.foot_history.since(app.now.saturating_sub(HISTORY)) {
        for (leg, (_, y)) in feet.iter().enumerate() {
            lowest[leg] = lowest[leg].min(*y);
        }
    }
    let span = GAIT_WINDOW.as_secs_f64();
    for (t, feet) in app.foot_history.since(start) {
        let f = (t.saturating_sub(start)).as_secs_f64() / span;
        let col = ((f * columns as f64) as usize).min(columns - 1);
        for (leg, (_, y)) in feet.iter().enumerate() {
            out[leg][col] = Some(*y < lowest[leg] + STANCE_BAND_M);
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
        None => "gait: footfalls".to_string(),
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
        let phase = app.cpg.map_or("    ".to_string(), |c| {
            format!("{:>4.0}", c.phase_rad[leg].to_degrees())
        });
        lines.push(Line::from(vec![
            Span::raw(format!("{} ", LEG_NAMES[leg])).bold(),
            Span::styled(bar, Style::new().fg(leg_color(leg))),
            Span::raw(format!(" {phase}d")),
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
    if app.foot_history.is_empty() {
        lines.push(Line::from("no cpg telemetry yet").dark_gray());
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
    let sticks: Option<[((f64, f64), (f64, f64)); 4]> = app.joints.map(|j| {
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
            "feet, side view (front to the right): left cyan, right magenta".to_string(),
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

fn chart<'a>(
    title: String,
    series: &'a [(String, Color, Vec<(f64, f64)>)],
    unit: &str,
) -> Chart<'a> {
    let y = bounds(
        series.iter().flat_map(|(_, _, d)| d.iter().map(|(_, v)| v)),
        10.0,
    );
    let datasets = series
        .iter()
        .map(|(name, color, data)| {
            Dataset::default()
                .name(name.clone())
                .marker(Marker::Braille)
                .graph_type(GraphType::Line)
                .style(Style::new().fg(*color))
                .data(data)
        })
        .collect();
    Chart::new(datasets)
        .block(block(title))
        .x_axis(time_axis())
        .y_axis(
            Axis::default()
                .bounds(y)
                .labels([format!("{:.0}{unit}", y[0]), format!("{:.0}{unit}", y[1])])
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
        ("hip measured".to_string(), Color::LightRed, pick(hip, true)),
        ("knee target".to_string(), Color::Cyan, pick(knee, false)),
        (
            "knee measured".to_string(),
            Color::LightBlue,
            pick(knee, true),
        ),
    ];
    let title = format!(
        "joints {}: target vs measured, deg (Tab: next leg)",
        Leg::ALL[leg].name().to_uppercase()
    );
    frame.render_widget(chart(title, &series, ""), area);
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
    let series = [
        ("roll".to_string(), Color::Red, pick(0)),
        ("pitch".to_string(), Color::Green, pick(1)),
        ("yaw".to_string(), Color::Blue, pick(2)),
    ];
    let title = match &app.imu {
        Some(i) => format!(
            "IMU deg: roll {:+.1} pitch {:+.1} yaw {:+.1}{}",
            i.roll_rad.to_degrees(),
            i.pitch_rad.to_degrees(),
            i.yaw_rad.to_degrees(),
            if i.valid { "" } else { " INVALID" }
        ),
        None => "IMU: no telemetry yet".to_string(),
    };
    frame.render_widget(chart(title, &series, ""), area);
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
        "lateness  p50 {:.0} / p99 {:.0} / max {:.0} us",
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
                "  imu r/p/y {:+.0}/{:+.0}/{:+.0} deg",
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
            "compute   p99 {:.1} / max {:.1} us",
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
