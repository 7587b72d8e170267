//! The help bar at the bottom: the keys (as velocity drive reads them while it is on) and, while
//! a gamepad is connected, its mapping, wrapped at whole entries to the terminal's width.

use ratatui::style::{Color, Style};
use ratatui::text::{Line, Span};

use crate::tui::app::App;
use crate::tui::keys::{HELP, HELP_VELOCITY_ARROWS};

/// The help bar, wrapped at whole entries to `width`.
pub fn help_lines(width: u16) -> Vec<Line<'static>> {
    help_lines_in(false, width)
}

/// The help bar in setpoints or (`velocity`) velocity mode, where the arrows set speed and yaw
/// rate and `v` goes back.
pub fn help_lines_in(velocity: bool, width: u16) -> Vec<Line<'static>> {
    let keys = HELP.map(|(k, w)| {
        let what = match HELP_VELOCITY_ARROWS.iter().find(|(vk, _)| *vk == k) {
            Some((_, vw)) if velocity => vw,
            _ if velocity && k == "v" => "setpoints mode",
            _ => w,
        };
        (k.to_string(), what.to_string())
    });
    let mut lines = Vec::new();
    wrap_entries(&mut lines, &keys, width);
    lines
}

/// The help bar of `app`: the keys, then, while a gamepad is connected, its mapping (from the
/// configuration) on lines of its own.
pub fn help_lines_for(app: &App, width: u16) -> Vec<Line<'static>> {
    let mut lines = help_lines_in(app.velocity.active, width);
    if app.gamepad.connected() {
        let mut entries = vec![("pad".to_string(), String::new())];
        entries.extend(app.gamepad.config.help());
        wrap_entries(&mut lines, &entries, width);
    }
    lines
}

fn wrap_entries(lines: &mut Vec<Line<'static>>, entries: &[(String, String)], width: u16) {
    let mut current: Vec<Span<'static>> = Vec::new();
    let mut used = 0;
    for (keys, what) in entries {
        let len = keys.len() + what.len() + 3;
        if used + len > usize::from(width) && !current.is_empty() {
            lines.push(Line::from(std::mem::take(&mut current)));
            used = 0;
        }
        let key_style = if what == "E-STOP" {
            Style::new().fg(Color::White).bg(Color::Red).bold()
        } else {
            Style::new().fg(Color::Black).bg(Color::Gray)
        };
        current.push(Span::raw(" "));
        current.push(Span::styled(keys.clone(), key_style));
        current.push(Span::raw(format!(" {what} ")));
        used += len;
    }
    if !current.is_empty() {
        lines.push(Line::from(current));
    }
}
