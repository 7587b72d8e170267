//! The setpoints panel in velocity drive: the velocity asked for, the one the robot tracks
//! (`status.velocity`), and its odometry's estimate side by side, so the operator sees command
//! against estimate. What the loop applies of frequency, amplitude and turn is on the robot
//! panel's `applied` line.

use ratatui::layout::{Constraint, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::Span;
use ratatui::widgets::{Block, Cell, Row, Table};
use ratatui::Frame;
use stoch_protocol::{DriveMode, VelocityCommand};

use super::app::App;
use super::velocity::estimate;

/// `+0.30`: m/s and rad/s alike, the unit is in the row's name.
fn number(v: f64) -> String {
    format!("{v:+.2}")
}

/// The panel's rows: (name, asked, in force, odometry).
pub fn rows(app: &App) -> Vec<[String; 4]> {
    let dash = || "-".to_string();
    let status = app.status.as_ref();
    let asked = app.velocity.active.then_some(app.velocity.asked);
    let tracked = status.and_then(|s| s.velocity);
    let odometry = app.odometry.as_ref().map(estimate);
    let speed = |v: Option<VelocityCommand>, f: fn(&VelocityCommand) -> f64| {
        v.as_ref().map_or_else(dash, |v| number(f(v)))
    };
    let on_off = |on: bool| if on { "on" } else { "off" }.to_string();
    let asked_sp = app.asked;
    let force_sp = status.map(|s| s.setpoints());
    vec![
        [
            "mode".to_string(),
            app.asked_mode.map_or_else(dash, |m| m.to_string()),
            status.map_or_else(dash, |s| s.mode.to_string()),
            String::new(),
        ],
        [
            "gait".to_string(),
            asked_sp.map_or_else(dash, |s| s.gait.to_string()),
            force_sp.map_or_else(dash, |s| s.gait.to_string()),
            String::new(),
        ],
        [
            "velocity".to_string(),
            on_off(app.velocity.active),
            status.map_or_else(dash, |s| on_off(s.drive_mode == DriveMode::Velocity)),
            String::new(),
        ],
        [
            "fwd m/s".to_string(),
            speed(asked, |v| v.forward_m_s),
            speed(tracked, |v| v.forward_m_s),
            speed(odometry, |v| v.forward_m_s),
        ],
        [
            "yaw rad/s".to_string(),
            speed(asked, |v| v.yaw_rate_rad_s),
            speed(tracked, |v| v.yaw_rate_rad_s),
            speed(odometry, |v| v.yaw_rate_rad_s),
        ],
        [
            "height".to_string(),
            asked_sp.map_or_else(dash, |s| format!("{:.3} m", s.height_m)),
            force_sp.map_or_else(dash, |s| format!("{:.3} m", s.height_m)),
            String::new(),
        ],
    ]
}

/// Draws the panel in place of the setpoints table.
pub fn render_velocity(app: &App, frame: &mut Frame, area: Rect) {
    let rows = rows(app).into_iter().map(|[name, asked, force, odometry]| {
        let differs = asked != "-" && force != "-" && asked != force;
        let style = if differs {
            Style::new().fg(Color::Yellow)
        } else {
            Style::new()
        };
        Row::new([
            Cell::from(name),
            Cell::from(asked),
            Cell::from(force),
            Cell::from(odometry).style(Style::new().fg(Color::Cyan)),
        ])
        .style(style)
    });
    let bold = Style::new().add_modifier(Modifier::BOLD);
    let table = Table::new(
        rows,
        [
            Constraint::Length(9),
            Constraint::Fill(1),
            Constraint::Fill(1),
            Constraint::Fill(1),
        ],
    )
    .header(Row::new(["", "asked", "in force", "odometry"]).style(bold))
    .block(Block::bordered().title(Span::styled(" velocity drive ", bold)));
    frame.render_widget(table, area);
}
