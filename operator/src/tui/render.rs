//! Pure rendering of an [`App`] into a ratatui `Frame`: layout, header, tables, log, help.

use std::time::Duration;

use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Cell, Clear, List, ListItem, Paragraph, Row, Table, Wrap};
use ratatui::Frame;
use stoch_protocol::{EventKind, Joint, Setpoints};

use super::app::{App, LogSource, STALE_AFTER};
use super::body_panel;
use super::keys::{HELP, HELP_VELOCITY_ARROWS};
use super::plots;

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
    let charts = if full {
        10
    } else if area.height >= 30 {
        8
    } else {
        0
    };
    let [header, top, middle, chart_row, log, help_area] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Length(9),
        Constraint::Min(6),
        Constraint::Length(charts),
        Constraint::Length(if full { 7 } else { 4 }),
        Constraint::Length(help.len() as u16),
    ])
    .areas(area);
    render_header(app, frame, header);
    let [middle, chart_row, log] = make_room_for_body(app, frame, [middle, chart_row, log]);
    if full {
        let [a, b, c] = Layout::horizontal([Constraint::Ratio(1, 3); 3]).areas(top);
        render_setpoints(app, frame, a);
        render_state(app, frame, b);
        plots::render_loop(app, frame, c, true);
    } else {
        let [a, b] = Layout::horizontal([Constraint::Ratio(1, 2); 2]).areas(top);
        render_setpoints(app, frame, a);
        render_state_and_loop(app, frame, b);
    }
    let [gait, feet] = Layout::horizontal([Constraint::Ratio(1, 2); 2]).areas(middle);
    plots::render_gait(app, frame, gait);
    plots::render_feet(app, frame, feet);
    if charts > 0 {
        if full {
            let [j, i] = Layout::horizontal([Constraint::Ratio(1, 2); 2]).areas(chart_row);
            plots::render_joints(app, frame, j);
            plots::render_imu(app, frame, i);
        } else {
            plots::render_joints(app, frame, chart_row);
        }
    }
    render_log(app, frame, log);
    frame.render_widget(Paragraph::new(help), help_area);
    if app.selector.is_some() {
        render_selector(app, frame, area);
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

fn render_header(app: &App, frame: &mut Frame, area: Rect) {
    let sep = || Span::raw(" | ").dark_gray();
    let wide = area.width >= 100;
    let mut spans = vec![Span::raw(" STOCH ").bold().reversed(), Span::raw(" ")];
    if wide {
        spans.push(Span::raw(format!("operator {}", app.operator)));
        spans.push(sep());
    }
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
    if app.outbox.stalled(app.now) {
        spans.push(sep());
        spans.push(Span::raw("LINK STALLED: heartbeats paused").red().bold());
    }
    spans.push(sep());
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
    if let (Some((_, sent)), true) = (&app.last_sent, wide) {
        spans.push(sep());
        spans.push(Span::raw(format!("sent {sent}")).dark_gray());
    }
    frame.render_widget(Paragraph::new(Line::from(spans)), area);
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

fn block(title: &str) -> Block<'_> {
    Block::bordered().title(Span::raw(format!(" {title} ")).bold())
}

fn render_setpoints(app: &App, frame: &mut Frame, area: Rect) {
    if app.shows_velocity() {
        super::velocity_panel::render_velocity(app, frame, area);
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

fn render_state(app: &App, frame: &mut Frame, area: Rect) {
    let p = Paragraph::new(state_lines(app)).block(block("robot"));
    frame.render_widget(p, area);
}

fn render_state_and_loop(app: &App, frame: &mut Frame, area: Rect) {
    let mut lines = state_lines(app);
    lines.truncate(4);
    lines.extend(plots::loop_lines(app, false));
    let p = Paragraph::new(lines).block(block("robot"));
    frame.render_widget(p, area);
}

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

fn render_log(app: &App, frame: &mut Frame, area: Rect) {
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

fn render_selector(app: &App, frame: &mut Frame, area: Rect) {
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
