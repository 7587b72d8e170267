//! The robot panel: what the robot reports of itself (e-stop, watchdog, faults, control,
//! commands, what the loop applies, pressed limit switches). On narrower terminals it shares
//! its box with the loop's health.

use ratatui::layout::Rect;
use ratatui::style::Stylize;
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;
use ratatui::Frame;
use stoch_protocol::Joint;

use super::block;
use crate::tui::app::App;
use crate::tui::plots;

fn state_lines(app: &App) -> Vec<Line<'static>> {
    let Some(s) = &app.status else {
        return vec![Line::from("no status yet").dark_gray()];
    };
    let faults: Vec<String> = s.faults.iter().map(ToString::to_string).collect();
    let faults = if faults.is_empty() {
        Span::raw("none").green()
    } else {
        Span::raw(faults.join(", ")).red().bold()
    };
    let watchdog = crate::watchdog_name(s.watchdog);
    let watchdog = if watchdog == "ok" {
        Span::raw(watchdog).green()
    } else {
        Span::raw(watchdog).yellow()
    };
    let pressed: Vec<&str> = app.limits.map_or(Vec::new(), |l| {
        Joint::ALL
            .iter()
            .zip(l.pressed)
            .filter(|(_, p)| *p)
            .map(|(j, _)| j.name())
            .collect()
    });
    let mut lines = vec![
        Line::from(vec![Span::raw("watchdog  "), watchdog]),
        Line::from(vec![Span::raw("faults    "), faults]),
        Line::from(format!(
            "control   {}",
            match (&s.controlled_by, app.holds_control()) {
                (Some(holder), true) => format!("{holder} (this dashboard)"),
                (Some(holder), false) => holder.clone(),
                (None, _) => "free".to_string(),
            }
        )),
        Line::from(format!(
            "commands  {} accepted, {} rejected",
            s.accepted_commands, s.rejected_commands
        )),
        applied_line(s),
    ];
    if !pressed.is_empty() {
        lines.push(Line::from(format!("limits    {}", pressed.join(" "))).red());
    }
    if s.estop_latched {
        lines.insert(0, Line::from("E-STOP LATCHED: R to reset").red().bold());
    }
    lines
}

/// What the loop applies now (during a watchdog stop frequency and amplitude are 0 while the
/// setpoints in force stay): yellow when it differs from what is in force.
fn applied_line(s: &stoch_protocol::Status) -> Line<'static> {
    let a = s.applied;
    let text = format!(
        "applied   {:.1} Hz amp {:+.1} turn {:+.1}",
        a.frequency_hz, a.amplitude, a.turn
    );
    if a == s.setpoints() {
        Line::from(text)
    } else {
        Line::from(text).yellow()
    }
}

pub(super) fn render_state(app: &App, frame: &mut Frame, area: Rect) {
    let p = Paragraph::new(state_lines(app)).block(block("robot"));
    frame.render_widget(p, area);
}

pub(super) fn render_state_and_loop(app: &App, frame: &mut Frame, area: Rect) {
    let mut lines = state_lines(app);
    lines.truncate(4);
    lines.extend(plots::loop_lines(app, false));
    let p = Paragraph::new(lines).block(block("robot"));
    frame.render_widget(p, area);
}
