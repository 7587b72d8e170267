//! The robot list, a popup over the dashboard while it is open: every robot seen, present or
//! gone, the one driven marked and the one under the cursor reversed.

use ratatui::layout::{Constraint, Rect};
use ratatui::style::Style;
use ratatui::widgets::{Block, Clear, List, ListItem};
use ratatui::Frame;

use crate::tui::app::App;

pub(super) fn render_selector(app: &App, frame: &mut Frame, area: Rect) {
    let height = u16::try_from(app.robots.len())
        .unwrap_or(u16::MAX)
        .saturating_add(2);
    let popup = area.centered(
        Constraint::Length(46),
        Constraint::Length(height.min(area.height)),
    );
    let items: Vec<ListItem> = app
        .robots
        .iter()
        .enumerate()
        .map(|(i, (robot, alive))| {
            let mark = if app.robot.as_deref() == Some(robot.as_str()) {
                ">"
            } else {
                " "
            };
            let state = if *alive { "present" } else { "gone" };
            let line = format!("{mark} {robot:<24} {state}");
            let style = if app.selector == Some(i) {
                Style::new().reversed()
            } else {
                Style::new()
            };
            ListItem::new(line).style(style)
        })
        .collect();
    frame.render_widget(Clear, popup);
    let title = " robots (Up/Down, Enter: drive, o: close) ";
    frame.render_widget(
        List::new(items).block(Block::bordered().title(title)),
        popup,
    );
}
