//! Pure rendering of an [`App`] into a ratatui `Frame`: here the layout (which panels a
//! terminal's size gets, and the room the body panel takes); each part is drawn by a child
//! module, so what it shares with this one (`block`) stays inside `render`: the status line in
//! `header`, the top panels in `setpoints` and `robot`, the log in `events`, the help bar in
//! `help`, the robot list in `selector`. The plots, the body and the velocity panels are
//! `tui/plots.rs`, `tui/body_panel.rs` and `tui/velocity_panel.rs`.

use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::Span;
use ratatui::widgets::{Block, Paragraph, Wrap};
use ratatui::Frame;

use super::app::App;
use super::body_panel;
use super::plots;

mod events;
mod header;
mod help;
mod robot;
mod selector;
mod setpoints;

pub use header::age;
pub use help::{help_lines, help_lines_for, help_lines_in};

/// Below this the dashboard shows only a "terminal too small" message.
pub const MIN_WIDTH: u16 = 60;
pub const MIN_HEIGHT: u16 = 16;
/// From this size on, the full layout (IMU and joint plots, three top panels).
pub const FULL_WIDTH: u16 = 110;
pub const FULL_HEIGHT: u16 = 34;
/// The body panel's width, cells: a quarter of the terminal within these.
const BODY_MIN_WIDTH: u16 = 23;
const BODY_MAX_WIDTH: u16 = 36;

/// Draws the whole dashboard.
pub fn render(app: &App, frame: &mut Frame) {
    let area = frame.area();
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        too_small(frame, area);
        return;
    }
    let full = area.width >= FULL_WIDTH && area.height >= FULL_HEIGHT;
    let help = help_lines_for(app, area.width);
    let charts = chart_height(area, full);
    let [header, top, middle, chart_row, log, help_area] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Length(9),
        Constraint::Min(6),
        Constraint::Length(charts),
        Constraint::Length(if full { 7 } else { 4 }),
        Constraint::Length(help.len() as u16),
    ])
    .areas(area);
    header::render_header(app, frame, header);
    let [middle, chart_row, log] = make_room_for_body(app, frame, [middle, chart_row, log]);
    render_top(app, frame, top, full);
    let [gait, feet] = Layout::horizontal([Constraint::Ratio(1, 2); 2]).areas(middle);
    plots::render_gait(app, frame, gait);
    plots::render_feet(app, frame, feet);
    if charts > 0 {
        render_charts(app, frame, chart_row, full);
    }
    events::render_log(app, frame, log);
    frame.render_widget(Paragraph::new(help), help_area);
    if app.selector.is_some() {
        selector::render_selector(app, frame, area);
    }
}

/// The chart row's height: joints and IMU in the full layout, joints alone from 30 rows, none
/// below.
fn chart_height(area: Rect, full: bool) -> u16 {
    if full {
        10
    } else if area.height >= 30 {
        8
    } else {
        0
    }
}

/// The top row: setpoints, robot and loop health side by side in the full layout; otherwise
/// setpoints, and the robot panel with the loop's health under it.
fn render_top(app: &App, frame: &mut Frame, top: Rect, full: bool) {
    if full {
        let [a, b, c] = Layout::horizontal([Constraint::Ratio(1, 3); 3]).areas(top);
        setpoints::render_setpoints(app, frame, a);
        robot::render_state(app, frame, b);
        plots::render_loop(app, frame, c, true);
    } else {
        let [a, b] = Layout::horizontal([Constraint::Ratio(1, 2); 2]).areas(top);
        setpoints::render_setpoints(app, frame, a);
        robot::render_state_and_loop(app, frame, b);
    }
}

/// The chart row: joints and IMU side by side in the full layout, joints alone otherwise.
fn render_charts(app: &App, frame: &mut Frame, chart_row: Rect, full: bool) {
    if full {
        let [j, i] = Layout::horizontal([Constraint::Ratio(1, 2); 2]).areas(chart_row);
        plots::render_joints(app, frame, j);
        plots::render_imu(app, frame, i);
    } else {
        plots::render_joints(app, frame, chart_row);
    }
}

/// Draws the body panel (simulation only) and returns what is left of the middle, chart and
/// log rows. With charts it takes the right of the chart and log rows (their plots and lines
/// shorten well, the footfall timeline and the feet keep their width); without, the right of the
/// middle row. Without body telemetry it takes no room at all.
fn make_room_for_body(app: &App, frame: &mut Frame, rows: [Rect; 3]) -> [Rect; 3] {
    let [middle, charts, log] = rows;
    if !app.body.present() {
        return rows;
    }
    let total = middle.width;
    let (column, width) = if charts.height > 0 {
        let column = Rect {
            height: charts.height + log.height,
            ..charts
        };
        (column, (total / 4).clamp(BODY_MIN_WIDTH, BODY_MAX_WIDTH))
    } else if total >= FULL_WIDTH {
        // No height for a track under the numbers: room for one beside them.
        (middle, total / 3)
    } else {
        (middle, BODY_MIN_WIDTH)
    };
    let [_, body] =
        Layout::horizontal([Constraint::Fill(1), Constraint::Length(width)]).areas(column);
    body_panel::render_body(app, frame, body);
    let beside = |r: Rect| {
        if r.y >= column.y && r.y < column.bottom() {
            Rect {
                width: r.width.saturating_sub(body.width),
                ..r
            }
        } else {
            r
        }
    };
    [beside(middle), beside(charts), beside(log)]
}

fn too_small(frame: &mut Frame, area: Rect) {
    let text = format!(
        "Terminal too small ({}x{}): the dashboard needs at least {MIN_WIDTH}x{MIN_HEIGHT}. \
         Enlarge it, or press q to quit.",
        area.width, area.height
    );
    let lines = u16::try_from(text.len() / usize::from(area.width.max(1)) + 1).unwrap_or(1);
    let [_, middle, _] = Layout::vertical([
        Constraint::Fill(1),
        Constraint::Length(lines),
        Constraint::Fill(1),
    ])
    .areas(area);
    let p = Paragraph::new(text)
        .style(Style::new().fg(Color::Yellow))
        .alignment(ratatui::layout::Alignment::Center)
        .wrap(Wrap { trim: true });
    frame.render_widget(p, middle);
}

/// A panel's box, its title bold.
fn block(title: &str) -> Block<'_> {
    Block::bordered().title(Span::raw(format!(" {title} ")).bold())
}
