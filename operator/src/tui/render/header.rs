//! The status line at the top: who operates, which robot and who holds its control, and how
//! the link is (connection, telemetry age, round-trip time), with an e-stop not yet confirmed
//! first and the last command sent when the terminal is wide enough.

use std::time::Duration;

use ratatui::layout::Rect;
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;
use ratatui::Frame;

use crate::tui::app::{App, STALE_AFTER};

/// `0.02 s`, `1.3 s`, `2 min`.
pub fn age(d: Duration) -> String {
    let s = d.as_secs_f64();
    if s < 10.0 {
        format!("{s:.2} s")
    } else if s < 120.0 {
        format!("{s:.0} s")
    } else {
        format!("{:.0} min", s / 60.0)
    }
}

fn sep() -> Span<'static> {
    Span::raw(" | ").dark_gray()
}

pub(super) fn render_header(app: &App, frame: &mut Frame, area: Rect) {
    let wide = area.width >= 100;
    let mut spans = vec![Span::raw(" STOCH ").bold().reversed(), Span::raw(" ")];
    // First, so that a narrow terminal does not clip it.
    if let Some(watch) = app.estop.as_ref().filter(|w| w.overdue()) {
        spans.push(
            Span::raw(format!("E-STOP NOT CONFIRMED: sent {}x", watch.sends))
                .red()
                .bold()
                .reversed(),
        );
        spans.push(sep());
    }
    if wide {
        spans.push(Span::raw(format!("operator {}", app.operator)));
        spans.push(sep());
    }
    spans.extend(robot_spans(app));
    if app.outbox.stalled(app.now) {
        spans.push(sep());
        spans.push(Span::raw("LINK STALLED: heartbeats paused").red().bold());
    }
    spans.push(sep());
    spans.extend(link_spans(app, wide));
    if let (Some((_, sent)), true) = (&app.last_sent, wide) {
        spans.push(sep());
        spans.push(Span::raw(format!("sent {sent}")).dark_gray());
    }
    frame.render_widget(Paragraph::new(Line::from(spans)), area);
}

/// The robot driven, or the search for one, and while one is driven who holds its control.
fn robot_spans(app: &App) -> Vec<Span<'static>> {
    let mut spans = Vec::new();
    let alive_count = app.robots.values().filter(|a| **a).count();
    match &app.robot {
        None if alive_count == 0 => spans.push(Span::raw("searching for robots...").yellow()),
        None if alive_count == 1 => spans.push(Span::raw("one robot found...").yellow()),
        None => spans.push(
            Span::raw(format!("{alive_count} robots: choose one (o, Enter)"))
                .yellow()
                .bold(),
        ),
        Some(r) => {
            spans.push(Span::raw(format!("robot {r}")).bold());
            if alive_count > 1 {
                spans.push(Span::raw(format!(" ({alive_count} found, o: choose)")).cyan());
            }
            spans.push(sep());
            spans.push(control_span(app));
        }
    }
    spans
}

/// Whether this dashboard holds control, and who does otherwise.
fn control_span(app: &App) -> Span<'static> {
    let control = &app.control;
    match (&control.holder, app.holds_control(), control.known) {
        (_, _, false) => Span::raw("control ?").dark_gray(),
        (_, true, true) => Span::raw("IN CONTROL").green().bold(),
        (Some(holder), false, true) => {
            Span::raw(format!("controlled by {holder} (t: take control)"))
                .yellow()
                .bold()
        }
        (None, false, true) => Span::raw("control free").cyan(),
    }
}

/// The link: connected or not, how old the last telemetry is, and the round-trip time.
fn link_spans(app: &App, wide: bool) -> Vec<Span<'static>> {
    let mut spans = Vec::new();
    let link = &app.link;
    let telemetry_age = link.last_telemetry.map(|t| app.now.saturating_sub(t));
    let (text, color) = match (&app.robot, link.alive, telemetry_age) {
        (None, _, _) => ("not connected", Color::DarkGray),
        (Some(_), false, _) => ("o not connected", Color::Red),
        (Some(_), true, None) => ("* connected, no telemetry yet", Color::Yellow),
        (Some(_), true, Some(a)) if a > STALE_AFTER => {
            ("* connected, telemetry stale", Color::Yellow)
        }
        (Some(_), true, Some(_)) => ("* connected", Color::Green),
    };
    spans.push(Span::styled(text, Style::new().fg(color).bold()));
    if let Some(a) = telemetry_age {
        let label = if wide { "telemetry " } else { "" };
        spans.push(Span::raw(format!("  {label}{} ago", age(a))));
    }
    let rtt = match (link.rtt, link.rtt_timed_out) {
        (_, true) => "rtt timeout".to_string(),
        (Some(r), false) => format!("rtt {:.1} ms", r.as_secs_f64() * 1e3),
        (None, false) => "rtt -".to_string(),
    };
    spans.push(Span::raw(format!("  {rtt}")));
    spans
}
