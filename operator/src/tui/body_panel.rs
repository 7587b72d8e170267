//! The body panel: the simulated trunk's speed, heading, yaw rate and foot contacts, and a
//! top-down track of the last seconds with equal x and y scales (a turn draws as a circle).
//! Drawn only while [`super::body::BodyView::present`]: a real robot sends no body telemetry.

use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::canvas::{Canvas, Line as Segment, Points};
use ratatui::widgets::{Block, Paragraph};
use ratatui::Frame;
use stoch_protocol::{BodyFrame, Leg};

use super::app::App;
use super::body::{Motion, TRACK_WINDOW};

/// The track spans at least this much, m, so a robot standing still is not zoomed onto noise.
pub const MIN_SPAN_M: f64 = 0.6;
/// Room left round the track, as a fraction of its extent (the marker has room of its own).
const MARGIN: f64 = 0.05;
/// From this inner width on, speed and forward speed share a line.
const WIDE_TEXT: u16 = 26;
/// The text column when the track sits beside it.
const SIDE_TEXT: u16 = 21;
/// The smallest track worth drawing, cells.
const MIN_TRACK_COLS: u16 = 8;
const MIN_TRACK_ROWS: u16 = 4;
/// Track points older than this are drawn dim.
const RECENT_S: f64 = 5.0;
/// The robot's marker (a triangle pointing along its heading), dots from tip to tail.
const MARKER_DOTS: f64 = 8.0;
/// Grid spacings, m, one of which is chosen to give a few lines across the view.
const GRID_STEPS_M: [f64; 10] = [0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0];
/// At most this many grid spacings across the longer side.
const GRID_LINES: f64 = 5.0;

/// The world rectangle a track of `cols` x `rows` cells shows, with one scale for both axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackView {
    pub x_m: [f64; 2],
    pub y_m: [f64; 2],
    /// The length of one braille dot, m, the same across and up.
    pub m_per_dot: f64,
}

impl TrackView {
    /// Extents that follow `points` (world x, y, m): their box, a margin round it, at least
    /// [`MIN_SPAN_M`], a few dots more for the marker, widened along one axis so that a metre is
    /// as many dots across as up.
    pub fn fit(points: impl IntoIterator<Item = (f64, f64)>, cols: u16, rows: u16) -> TrackView {
        let (mut lo, mut hi) = (
            (f64::INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::NEG_INFINITY),
        );
        for (x, y) in points {
            lo = (lo.0.min(x), lo.1.min(y));
            hi = (hi.0.max(x), hi.1.max(y));
        }
        if !(lo.0.is_finite() && lo.1.is_finite() && hi.0.is_finite() && hi.1.is_finite()) {
            (lo, hi) = ((0.0, 0.0), (0.0, 0.0));
        }
        let centre = ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0);
        let span = |d: f64| (d * (1.0 + 2.0 * MARGIN)).max(MIN_SPAN_M);
        // The canvas maps a span onto (dots - 1) steps (ratatui's `Painter::get_point`).
        let steps_x = f64::from(cols.max(1)) * 2.0 - 1.0;
        let steps_y = f64::from(rows.max(1)) * 4.0 - 1.0;
        // Keep dots free at each edge for the marker, which reaches past the robot's position.
        let pad = (MARKER_DOTS / 2.0 + 1.0).min(steps_x.min(steps_y) / 4.0);
        let m_per_dot = (span(hi.0 - lo.0) / (steps_x - 2.0 * pad))
            .max(span(hi.1 - lo.1) / (steps_y - 2.0 * pad));
        let half = (m_per_dot * steps_x / 2.0, m_per_dot * steps_y / 2.0);
        TrackView {
            x_m: [centre.0 - half.0, centre.0 + half.0],
            y_m: [centre.1 - half.1, centre.1 + half.1],
            m_per_dot,
        }
    }

    /// The grid spacing, m: the smallest of `GRID_STEPS_M` with at most `GRID_LINES`
    /// spacings across the longer side; `None` for a view too large for any.
    pub fn grid_m(&self) -> Option<f64> {
        let longer = (self.x_m[1] - self.x_m[0]).max(self.y_m[1] - self.y_m[0]);
        GRID_STEPS_M
            .into_iter()
            .find(|step| longer / step <= GRID_LINES)
    }

    /// The world points where grid lines cross inside the view (a few dozen at most).
    pub fn grid_points(&self) -> Vec<(f64, f64)> {
        let Some(step) = self.grid_m() else {
            return Vec::new();
        };
        let lines = |[lo, hi]: [f64; 2]| {
            let first = (lo / step).ceil() as i64;
            let last = (hi / step).floor() as i64;
            (first..=last).map(move |i| i as f64 * step)
        };
        lines(self.x_m)
            .flat_map(|x| lines(self.y_m).map(move |y| (x, y)))
            .collect()
    }
}

/// Drops the points less than `step` from the last one kept (the last point is always kept):
/// no more segments than the panel has dots to draw them with.
pub fn decimate(points: &[(f64, f64)], step: f64) -> Vec<(f64, f64)> {
    let mut kept: Vec<(f64, f64)> = Vec::new();
    for (i, &(x, y)) in points.iter().enumerate() {
        let far = kept
            .last()
            .is_none_or(|&(kx, ky)| (x - kx).hypot(y - ky) >= step);
        if far || i + 1 == points.len() {
            kept.push((x, y));
        }
    }
    kept
}

/// The panel's text for an inner width of `width` cells.
pub fn body_lines(body: &BodyFrame, width: u16) -> Vec<Line<'static>> {
    let m = Motion::of(body);
    let speed = format!("speed  {:.2} m/s", m.horizontal_m_s);
    let forward = format!("fwd {:+.2}", m.forward_m_s);
    let mut lines = if width >= WIDE_TEXT {
        vec![Line::from(format!("{speed}  {forward}"))]
    } else {
        vec![
            Line::from(speed),
            Line::from(format!("fwd   {:+.2} m/s", m.forward_m_s)),
        ]
    };
    lines.push(Line::from(format!("heading  {:+.1} deg", m.heading_deg)));
    lines.push(Line::from(format!(
        "yaw rate {:+.1} deg/s",
        m.yaw_rate_deg_s
    )));
    lines.push(contacts_line(body.contacts));
    lines
}

/// `FL● FR○ HL○ HR●`: a filled dot for a foot on the ground.
fn contacts_line(contacts: [bool; 4]) -> Line<'static> {
    let mut spans = vec![Span::raw("feet ")];
    for (leg, on) in Leg::ALL.iter().zip(contacts) {
        let (mark, style) = if on {
            ("●", Style::new().green().bold())
        } else {
            ("○", Style::new().dark_gray())
        };
        spans.push(Span::styled(format!(" {}{mark}", leg.label()), style));
    }
    Line::from(spans)
}

/// Draws the panel into `area`: text over the track when there is height, beside it when
/// there is width, text alone otherwise. Draws nothing without body telemetry.
pub fn render_body(app: &App, frame: &mut Frame, area: Rect) {
    let Some(body) = app.body.last.as_ref() else {
        return;
    };
    let block = Block::bordered().title(Span::raw(" body (simulation) ").bold());
    let (text, track, lines) = arrange(body, block.inner(area));
    let Some(c) = track else {
        frame.render_widget(block, area);
        frame.render_widget(Paragraph::new(lines), text);
        return;
    };
    let aged = aged_track(app, body);
    let view = TrackView::fit(aged.iter().map(|(_, p)| *p), c.width, c.height);
    let caption = match view.grid_m() {
        Some(step) => format!(" last {} s, grid {step} m ", TRACK_WINDOW.as_secs()),
        None => format!(" last {} s ", TRACK_WINDOW.as_secs()),
    };
    frame.render_widget(block.title_bottom(Line::from(caption).dark_gray()), area);
    frame.render_widget(Paragraph::new(lines), text);
    render_track(&aged, body.yaw_rad, view, frame, c);
}

/// Where the text and the track go inside the panel, and the text laid out for its room.
fn arrange(body: &BodyFrame, inner: Rect) -> (Rect, Option<Rect>, Vec<Line<'static>>) {
    let stacked = body_lines(body, inner.width);
    let text_rows = stacked.len() as u16;
    if inner.height >= text_rows + MIN_TRACK_ROWS && inner.width >= MIN_TRACK_COLS {
        let [t, c] =
            Layout::vertical([Constraint::Length(text_rows), Constraint::Fill(1)]).areas(inner);
        return (t, Some(c), stacked);
    }
    if inner.width >= SIDE_TEXT + 1 + MIN_TRACK_COLS && inner.height >= MIN_TRACK_ROWS {
        let [t, _, c] = Layout::horizontal([
            Constraint::Length(SIDE_TEXT),
            Constraint::Length(1),
            Constraint::Fill(1),
        ])
        .areas(inner);
        return (t, Some(c), body_lines(body, SIDE_TEXT));
    }
    (inner, None, stacked)
}

/// The track of the last [`TRACK_WINDOW`], oldest first, as (age s, (x, y) m), ending where the
/// robot is now (the ring keeps only one point per gap).
fn aged_track(app: &App, body: &BodyFrame) -> Vec<(f64, (f64, f64))> {
    let now_s = app.now.as_secs_f64();
    let mut aged: Vec<(f64, (f64, f64))> = app
        .body
        .track
        .since(app.now.saturating_sub(TRACK_WINDOW))
        .map(|(at, p)| (now_s - at.as_secs_f64(), *p))
        .collect();
    let [x, y, _] = body.position_m;
    if x.is_finite() && y.is_finite() {
        aged.push((0.0, (x, y)));
    }
    aged
}

fn render_track(
    aged: &[(f64, (f64, f64))],
    yaw_rad: f64,
    view: TrackView,
    frame: &mut Frame,
    area: Rect,
) {
    let points: Vec<(f64, f64)> = aged.iter().map(|(_, p)| *p).collect();
    let split = aged.partition_point(|(age, _)| *age > RECENT_S);
    // The dim part ends where the bright part starts, so the track has no gap.
    let old = decimate(&points[..(split + 1).min(points.len())], view.m_per_dot);
    let new = decimate(&points[split..], view.m_per_dot);
    let marker = points
        .last()
        .filter(|_| yaw_rad.is_finite())
        .map(|p| marker(*p, yaw_rad, view.m_per_dot * MARKER_DOTS));
    let grid = view.grid_points();
    let canvas = Canvas::default()
        .marker(Marker::Braille)
        .x_bounds(view.x_m)
        .y_bounds(view.y_m)
        .paint(move |ctx| {
            // The world grid: the scale, and what shows the robot moving while the extents
            // follow it.
            ctx.draw(&Points::new(&grid, Color::Gray));
            ctx.layer();
            for (path, color) in [(&old, Color::DarkGray), (&new, Color::Cyan)] {
                for w in path.windows(2) {
                    ctx.draw(&Segment::new(w[0].0, w[0].1, w[1].0, w[1].1, color));
                }
            }
            ctx.layer();
            if let Some(corners) = &marker {
                for i in 0..3 {
                    let (a, b) = (corners[i], corners[(i + 1) % 3]);
                    ctx.draw(&Segment::new(a.0, a.1, b.0, b.1, Color::Yellow));
                }
            }
        });
    frame.render_widget(canvas, area);
}

/// A triangle centred on `at` pointing along `yaw_rad`, `length_m` from tip to tail.
fn marker(at: (f64, f64), yaw_rad: f64, length_m: f64) -> [(f64, f64); 3] {
    let (sin, cos) = yaw_rad.sin_cos();
    let along = |d: f64, side: f64| (at.0 + d * cos - side * sin, at.1 + d * sin + side * cos);
    let half = length_m / 2.0;
    [
        along(half, 0.0),
        along(-half, half * 0.8),
        along(-half, -half * 0.8),
    ]
}
