//! Rendering into `TestBackend` for a fixed state, compared against stored snapshots
//! (`snapshots/`, insta), and tiny terminals that must not panic.

use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::Terminal;
use stoch_operator::tui::plots::{footfalls, stick};
use stoch_operator::tui::{render, App};

use super::fixture::dashboard_app;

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

fn draw(app: &App, width: u16, height: u16) -> String {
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
        let _ = app.apply(stoch_operator::tui::AppEvent::Presence {
            robot: robot.into(),
            alive: true,
            at: std::time::Duration::from_secs_f64(t),
        });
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
