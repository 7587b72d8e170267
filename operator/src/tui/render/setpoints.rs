//! The setpoints panel: each setpoint as asked against as in force, a row yellow where the two
//! differ. In velocity drive the velocity panel (`tui/velocity_panel.rs`) takes its place.

use ratatui::layout::{Constraint, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::widgets::{Cell, Row, Table};
use ratatui::Frame;
use stoch_protocol::Setpoints;

use super::block;
use crate::tui::app::App;
use crate::tui::velocity_panel;

pub(super) fn render_setpoints(app: &App, frame: &mut Frame, area: Rect) {
    if app.shows_velocity() {
        velocity_panel::render_velocity(app, frame, area);
        return;
    }
    let force = app.status.as_ref().map(|s| s.setpoints());
    let asked = app.asked;
    let field = |f: fn(&Setpoints) -> String| -> (String, String) {
        let show = |s: Option<Setpoints>| s.as_ref().map_or("-".to_string(), f);
        (show(asked), show(force))
    };
    // A latched e-stop is shown large in the robot panel.
    let mode_force = app
        .status
        .as_ref()
        .map_or("-".to_string(), |s| s.mode.to_string());
    let mode_asked = app.asked_mode.map_or("-".to_string(), |m| m.to_string());
    let rows = [
        ("mode", (mode_asked, mode_force)),
        ("gait", field(|s| s.gait.to_string())),
        ("frequency", field(|s| format!("{:.1} Hz", s.frequency_hz))),
        ("amplitude", field(|s| format!("{:+.1}", s.amplitude))),
        ("turn", field(|s| format!("{:+.1}", s.turn))),
        ("height", field(|s| format!("{:.3} m", s.height_m))),
    ];
    let rows = rows.into_iter().map(|(name, (a, f))| {
        let differs = a != "-" && f != "-" && a != f;
        let style = if differs {
            Style::new().fg(Color::Yellow)
        } else {
            Style::new()
        };
        Row::new([Cell::from(name), Cell::from(a), Cell::from(f)]).style(style)
    });
    let table = Table::new(
        rows,
        [
            Constraint::Length(10),
            Constraint::Fill(1),
            Constraint::Fill(1),
        ],
    )
    .header(Row::new(["", "asked", "in force"]).style(Style::new().add_modifier(Modifier::BOLD)))
    .block(block("setpoints"));
    frame.render_widget(table, area);
}
