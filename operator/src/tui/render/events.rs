//! The events panel: the newest lines of the log that fit, the robot's events colored by kind
//! and the dashboard's own lines in gray.

use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{List, ListItem};
use ratatui::Frame;
use stoch_protocol::EventKind;

use super::block;
use crate::tui::app::{App, LogSource};

fn log_style(source: LogSource) -> (Style, &'static str) {
    match source {
        LogSource::Robot(k) => {
            let color = match k {
                EventKind::Rejected | EventKind::Fault => Color::Red,
                EventKind::FaultCleared => Color::Green,
                EventKind::Mode => Color::Cyan,
                EventKind::Watchdog => Color::Yellow,
                EventKind::Operator => Color::Blue,
                EventKind::Notice => Color::Gray,
                EventKind::Control => Color::Magenta,
            };
            (Style::new().fg(color), crate::event_kind_name(k))
        }
        LogSource::Local => (Style::new().fg(Color::DarkGray), "operator"),
    }
}

pub(super) fn render_log(app: &App, frame: &mut Frame, area: Rect) {
    let rows = usize::from(area.height.saturating_sub(2));
    let lines: Vec<_> = app.log.iter().rev().take(rows).collect();
    let items: Vec<ListItem> = lines
        .into_iter()
        .rev()
        .map(|(_, l)| {
            let (style, kind) = log_style(l.source);
            ListItem::new(Line::from(vec![
                Span::raw(format!("{:>7.1} s ", l.at.as_secs_f64())).dark_gray(),
                Span::styled(format!("{kind:<13} "), style.add_modifier(Modifier::BOLD)),
                Span::styled(l.text.clone(), style),
            ]))
        })
        .collect();
    frame.render_widget(List::new(items).block(block("events")), area);
}
