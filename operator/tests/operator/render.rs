//! Rendering into `TestBackend` for a fixed state, compared against stored snapshots
//! (`snapshots/`, insta), and tiny terminals that must not panic.

use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::style::Color;
use ratatui::Terminal;
use stoch_operator::tui::plots::{footfalls, stick};
use stoch_operator::tui::{render, App};

use super::fixture::{dashboard_app, dashboard_app_with_body, presence};

/// The buffer as text, one line per row, trailing spaces cut.
fn text(buffer: &Buffer) -> String {
    let area = buffer.area;
    let mut out = String::new();
    for y in 0..area.height {
        let line: String = (0..area.width).map(|x| buffer[(x, y)].symbol()).collect();
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

pub fn draw(app: &App, width: u16, height: u16) -> String {
    let mut terminal = Terminal::new(TestBackend::new(width, height)).expect("test terminal");
    terminal.draw(|f| render(app, f)).expect("draw");
    text(terminal.backend().buffer())
}

#[test]
fn dashboard_120x40() {
    let screen = draw(&dashboard_app(), 120, 40);
    for expected in [
        "robot dog1",
        "* connected",
        "rtt 1.2 ms",
        "in force",
        "2.1 Hz",
        "stuck-joint:fr-knee",
        "out of range",
        "E-STOP",
    ] {
        assert!(
            screen.contains(expected),
            "missing {expected:?} in\n{screen}"
        );
    }
    insta::assert_snapshot!("dashboard_120x40", screen);
}

#[test]
fn dashboard_80x24() {
    let screen = draw(&dashboard_app(), 80, 24);
    assert!(screen.contains("robot dog1"), "{screen}");
    insta::assert_snapshot!("dashboard_80x24", screen);
}

#[test]
fn empty_dashboard_before_any_robot() {
    let screen = draw(&App::new("laptop", None), 100, 30);
    assert!(screen.contains("searching for robots"), "{screen}");
    insta::assert_snapshot!("empty_100x30", screen);
}

#[test]
fn robot_selector() {
    let mut app = dashboard_app();
    let at = app.now;
    let _ = app.apply(stoch_operator::tui::AppEvent::Presence {
        robot: "dog2".into(),
        alive: true,
        at,
    });
    let _ = app.apply(stoch_operator::tui::AppEvent::Key(super::keys::key(
        ratatui::crossterm::event::KeyCode::Char('o'),
    )));
    let screen = draw(&app, 120, 40);
    assert!(screen.contains("2 found, o: choose"), "{screen}");
    assert!(screen.contains("> dog1"), "{screen}");
    insta::assert_snapshot!("selector_120x40", screen);
}

#[test]
fn with_several_robots_and_none_chosen_the_list_is_open_and_the_header_asks() {
    let mut app = App::new("laptop", None);
    for (robot, t) in [("dog1", 0.1), ("dog2", 0.2)] {
        let _ = app.apply(presence(robot, true, t));
    }
    let screen = draw(&app, 120, 40);
    assert!(
        screen.contains("2 robots: choose one (o, Enter)"),
        "{screen}"
    );
    assert!(
        screen.contains("robots (Up/Down, Enter: drive, o: close)"),
        "{screen}"
    );
    assert!(
        screen.contains("2 robots present: choose one to drive"),
        "{screen}"
    );
    assert!(!screen.contains("> dog"), "none is driven: {screen}");
}

#[test]
fn small_terminals_show_a_message_and_never_panic() {
    let app = dashboard_app();
    let screen = draw(&app, 40, 10);
    assert!(screen.contains("Terminal too small"), "{screen}");
    insta::assert_snapshot!("too_small_40x10", screen);
    let screen = draw(&app, 10, 3);
    assert!(screen.contains("Terminal"), "{screen}");
    for (w, h) in [
        (1, 1),
        (0, 0),
        (0, 5),
        (5, 0),
        (59, 40),
        (200, 15),
        (60, 16),
        (2, 200),
    ] {
        let _ = draw(&app, w, h);
        let _ = draw(&App::new("x", None), w, h);
    }
}

#[test]
fn every_size_between_renders() {
    let app = dashboard_app();
    for w in (50..=130).step_by(7) {
        for h in (12..=45).step_by(3) {
            let _ = draw(&app, w, h);
        }
    }
}

/// The braille dots drawn in the track colours (cyan and dark grey) right of and below
/// `title`'s top-left corner, as (column, row) in dots.
fn track_dots(buffer: &Buffer, title: &str) -> Vec<(u32, u32)> {
    let area = buffer.area;
    let corner = (0..area.height).find_map(|y| {
        let row: String = (0..area.width).map(|x| buffer[(x, y)].symbol()).collect();
        row.find(title)
            .map(|byte| (row[..byte].chars().count() as u16 - 1, y))
    });
    let (left, top) = corner.expect("the panel's title");
    let mut dots = Vec::new();
    for y in top + 1..area.height {
        for x in left + 1..area.width {
            let cell = &buffer[(x, y)];
            if !matches!(cell.fg, Color::Cyan | Color::DarkGray) {
                continue;
            }
            let Some(c) = cell.symbol().chars().next() else {
                continue;
            };
            let bits = u32::from(c).wrapping_sub(0x2800);
            if bits == 0 || bits > 0xff {
                continue;
            }
            // Braille dot bits: (0,0) (0,1) (0,2) (1,0) (1,1) (1,2) (0,3) (1,3).
            const AT: [(u32, u32); 8] = [
                (0, 0),
                (0, 1),
                (0, 2),
                (1, 0),
                (1, 1),
                (1, 2),
                (0, 3),
                (1, 3),
            ];
            for (bit, (dx, dy)) in AT.iter().enumerate() {
                if bits & (1 << bit) != 0 {
                    dots.push((u32::from(x) * 2 + dx, u32::from(y) * 4 + dy));
                }
            }
        }
    }
    dots
}

#[test]
fn the_body_panel_shows_speed_heading_contacts_and_the_track_at_120x40() {
    let app = dashboard_app_with_body();
    let mut terminal = Terminal::new(TestBackend::new(120, 40)).expect("test terminal");
    terminal.draw(|f| render(&app, f)).expect("draw");
    let screen = text(terminal.backend().buffer());
    for expected in [
        "body (simulation)",
        "speed  0.25 m/s  fwd +0.25",
        "heading  -74.1 deg",
        "yaw rate +28.6 deg/s",
        "FL",
        "last 10 s",
        // What was there before stays.
        "gait trot",
        "IMU, deg",
        "FL deg (Tab)",
        "stuck-joint:fr-knee",
    ] {
        assert!(
            screen.contains(expected),
            "missing {expected:?} in\n{screen}"
        );
    }
    // A circle walked for 10 s spans its diameter across and up: with one scale for both axes
    // its dots span as many columns as rows.
    let dots = track_dots(terminal.backend().buffer(), " body (simulation) ");
    assert!(dots.len() > 40, "{} track dots", dots.len());
    let span = |f: fn(&(u32, u32)) -> u32| {
        let (lo, hi) = (dots.iter().map(f).min(), dots.iter().map(f).max());
        f64::from(hi.unwrap_or(0) - lo.unwrap_or(0))
    };
    let (across, up) = (span(|d| d.0), span(|d| d.1));
    assert!(
        (across / up - 1.0).abs() < 0.1,
        "the circle is {across} x {up} dots:\n{screen}"
    );
    insta::assert_snapshot!("dashboard_body_120x40", screen);
}

#[test]
fn the_body_panel_at_80x24_shows_the_numbers_without_a_track() {
    let screen = draw(&dashboard_app_with_body(), 80, 24);
    for expected in [
        "body (simulation)",
        "speed  0.25 m/s",
        "fwd   +0.25 m/s",
        "yaw rate",
        "gait trot",
    ] {
        assert!(
            screen.contains(expected),
            "missing {expected:?} in\n{screen}"
        );
    }
    insta::assert_snapshot!("dashboard_body_80x24", screen);
}

#[test]
fn without_body_telemetry_there_is_no_body_panel() {
    let app = dashboard_app();
    assert!(!app.body.present());
    for (w, h) in [(120, 40), (80, 24), (100, 30), (200, 24), (80, 40)] {
        let screen = draw(&app, w, h);
        assert!(!screen.contains("body"), "{w}x{h}:\n{screen}");
        assert!(!screen.contains("speed"), "{w}x{h}:\n{screen}");
    }
}

#[test]
fn the_body_panel_renders_at_every_size_and_with_hostile_numbers() {
    let mut app = dashboard_app_with_body();
    for w in (50..=130).step_by(7) {
        for h in (12..=45).step_by(3) {
            let _ = draw(&app, w, h);
        }
    }
    let mut frame = super::fixture::body_frame(600, 12.0);
    frame.yaw_rad = f64::NAN;
    frame.velocity_m_s = [f64::INFINITY, 0.0, 0.0];
    frame.position_m = [1e300, -1e300, 0.0];
    let _ = app.apply(super::fixture::message(
        "dog1",
        stoch_protocol::Message::Body(frame),
        10.3,
    ));
    for (w, h) in [(120, 40), (80, 24), (200, 60)] {
        let screen = draw(&app, w, h);
        assert!(screen.contains("body (simulation)"), "{screen}");
    }
}

#[test]
fn stick_figure_geometry() {
    // Standing at y = -0.20: q_h = -33.6 deg, q_s = +33.6 deg puts the foot under the hip.
    let q = 33.56_f64.to_radians();
    let (knee, foot) = stick(-q, q);
    assert!(knee.0 < 0.0, "knee back: {knee:?}");
    assert!(
        foot.0.abs() < 1e-3 && (foot.1 + 0.20).abs() < 1e-3,
        "{foot:?}"
    );
}

#[test]
fn footfalls_show_a_trot() {
    let app = dashboard_app();
    let rows = footfalls(&app, 60);
    let stance = |leg: usize| {
        rows[leg]
            .iter()
            .map(|c| c == &Some(true))
            .collect::<Vec<_>>()
    };
    // Diagonal pairs (FL+HR, FR+HL) step together; FL and FR alternate.
    assert_eq!(stance(0), stance(3));
    assert_eq!(stance(1), stance(2));
    assert_ne!(stance(0), stance(1));
    assert!(rows.iter().all(|r| r.iter().all(Option::is_some)));
}
