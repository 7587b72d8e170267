//! The dashboard's velocity drive mode: keys, what goes out, what is shown.

use ratatui::backend::TestBackend;
use ratatui::crossterm::event::KeyCode;
use ratatui::Terminal;
use stoch_operator::tui::render::{help_lines, help_lines_in};
use stoch_operator::tui::velocity_panel;
use stoch_operator::tui::{action_for, render, Action, App, AppEvent};
use stoch_protocol::{
    Command, DriveMode, Event, EventKind, Message, OdometryFrame, RobotMode, Status,
    VelocityCommand,
};

use super::fixture::{dashboard_app, message, status};
use super::keys::key;

fn vel(forward_m_s: f64, yaw_rate_rad_s: f64) -> Command {
    Command::Velocity(VelocityCommand {
        forward_m_s,
        yaw_rate_rad_s,
    })
}

fn driving(status: Status) -> App {
    let mut app = App::new("laptop", Some("dog1".to_string()));
    let _ = app.apply(message("dog1", Message::Status(status), 0.1));
    app
}

/// What pressing `code` queued (the outbox emptied first).
fn sent(app: &mut App, code: KeyCode) -> Vec<Command> {
    app.outbox.clear();
    let effects = app.apply(AppEvent::Key(key(code)));
    assert!(effects.is_empty(), "{effects:?}");
    app.outbox.queued().map(|o| o.command.clone()).collect()
}

fn standing() -> Status {
    Status {
        mode: RobotMode::Stand,
        ..status(1)
    }
}

#[test]
fn v_toggles_and_the_arrows_step_speed_and_yaw_rate() {
    assert_eq!(
        action_for(key(KeyCode::Char('v')), false),
        Some(Action::ToggleVelocity)
    );
    let mut app = driving(standing());
    // Standing: velocity mode starts at rest.
    assert_eq!(sent(&mut app, KeyCode::Char('v')), [vel(0.0, 0.0)]);
    assert!(app.velocity.active);
    assert_eq!(sent(&mut app, KeyCode::Up), [vel(0.05, 0.0)]);
    assert_eq!(sent(&mut app, KeyCode::Up), [vel(0.1, 0.0)]);
    assert_eq!(sent(&mut app, KeyCode::Left), [vel(0.1, 0.1)]);
    assert_eq!(sent(&mut app, KeyCode::Right), [vel(0.1, 0.0)]);
    assert_eq!(sent(&mut app, KeyCode::Right), [vel(0.1, -0.1)]);
    assert_eq!(sent(&mut app, KeyCode::Down), [vel(0.05, -0.1)]);
    // The explicit setpoints did not move.
    assert_eq!(app.asked.map(|s| s.frequency_hz), Some(2.0));
    // Leaving sends the explicit frequency and turn: the robot is back in setpoints drive.
    assert_eq!(
        sent(&mut app, KeyCode::Char('v')),
        [Command::Frequency(2.0), Command::Turn(0.0)]
    );
    assert!(!app.velocity.active);
    assert_eq!(sent(&mut app, KeyCode::Up), [Command::Frequency(2.1)]);
}

#[test]
fn without_a_robot_velocity_mode_stays_off() {
    let mut app = App::new("laptop", None);
    assert!(sent(&mut app, KeyCode::Char('v')).is_empty());
    assert!(!app.velocity.active);
    assert!(app.log.iter().any(|(_, l)| l.text.contains("no robot")));
}

#[test]
fn steps_stop_at_the_wire_ranges() {
    let mut app = driving(standing());
    sent(&mut app, KeyCode::Char('v'));
    for _ in 0..20 {
        sent(&mut app, KeyCode::Up);
        sent(&mut app, KeyCode::Left);
    }
    assert_eq!(app.velocity.asked.forward_m_s, 0.6);
    assert_eq!(app.velocity.asked.yaw_rate_rad_s, 1.0);
    for _ in 0..40 {
        sent(&mut app, KeyCode::Down);
        sent(&mut app, KeyCode::Right);
    }
    assert_eq!(sent(&mut app, KeyCode::Down), [vel(-0.6, -1.0)]);
    for c in app.outbox.queued() {
        assert!(c.command.validate().is_ok(), "{:?}", c.command);
    }
}

#[test]
fn entering_while_walking_starts_from_the_odometry_or_the_robots_velocity() {
    let mut app = driving(status(1));
    let odometry = OdometryFrame {
        velocity_m_s: [0.312, 0.02],
        yaw_rate_rad_s: -0.26,
        ..OdometryFrame::default()
    };
    let _ = app.apply(message("dog1", Message::Odometry(odometry), 0.2));
    assert_eq!(sent(&mut app, KeyCode::Char('v')), [vel(0.3, -0.3)]);

    // A robot already in velocity drive keeps the velocity it tracks.
    let mut app = driving(Status {
        drive_mode: DriveMode::Velocity,
        velocity: Some(VelocityCommand {
            forward_m_s: 0.2,
            yaw_rate_rad_s: 0.4,
        }),
        ..status(1)
    });
    let _ = app.apply(message("dog1", Message::Odometry(odometry), 0.2));
    assert_eq!(sent(&mut app, KeyCode::Char('v')), [vel(0.2, 0.4)]);
}

#[test]
fn an_explicit_amplitude_or_a_refusal_ends_velocity_mode() {
    let mut app = driving(standing());
    sent(&mut app, KeyCode::Char('v'));
    assert_eq!(
        sent(&mut app, KeyCode::Char('-')),
        [Command::Amplitude(0.9)]
    );
    assert!(!app.velocity.active);
    assert_eq!(sent(&mut app, KeyCode::Up), [Command::Frequency(2.1)]);

    sent(&mut app, KeyCode::Char('v'));
    let mut refused = Event::new(
        2,
        0,
        EventKind::Rejected,
        "cmd/velocity: the bound gait has no velocity map; use cmd/frequency",
    );
    refused.key = Some("cmd/velocity".to_string());
    let _ = app.apply(message("dog1", Message::Event(refused), 0.3));
    assert!(!app.velocity.active);
    assert!(app
        .log
        .iter()
        .any(|(_, l)| l.text.contains("velocity mode off")));
}

#[test]
fn the_panel_shows_asked_tracked_and_estimated_velocity() {
    let mut app = driving(standing());
    sent(&mut app, KeyCode::Char('v'));
    sent(&mut app, KeyCode::Up);
    sent(&mut app, KeyCode::Left);
    let tracking = Status {
        drive_mode: DriveMode::Velocity,
        velocity: Some(VelocityCommand {
            forward_m_s: 0.05,
            yaw_rate_rad_s: 0.1,
        }),
        ..status(2)
    };
    let _ = app.apply(message("dog1", Message::Status(tracking), 0.4));
    let odometry = OdometryFrame {
        velocity_m_s: [0.043, 0.0],
        yaw_rate_rad_s: 0.08,
        ..OdometryFrame::default()
    };
    let _ = app.apply(message("dog1", Message::Odometry(odometry), 0.5));
    let rows = velocity_panel::rows(&app);
    let row = |name: &str| {
        rows.iter()
            .find(|r| r[0] == name)
            .cloned()
            .unwrap_or_else(|| panic!("no row {name}: {rows:?}"))
    };
    assert_eq!(row("velocity")[1..3], ["on", "on"]);
    assert_eq!(row("fwd m/s")[1..], ["+0.05", "+0.05", "+0.04"]);
    assert_eq!(row("yaw rad/s")[1..], ["+0.10", "+0.10", "+0.08"]);

    let mut terminal = Terminal::new(TestBackend::new(120, 40)).expect("terminal");
    terminal.draw(|f| render(&app, f)).expect("draw");
    let buffer = terminal.backend().buffer();
    let screen: String = (0..40)
        .map(|y| {
            (0..120)
                .map(|x| buffer[(x, y)].symbol())
                .collect::<String>()
                + "\n"
        })
        .collect();
    for expected in [
        "velocity drive",
        "odometry",
        "fwd m/s",
        "+0.04",
        "Up/Down speed",
    ] {
        assert!(
            screen.contains(expected),
            "missing {expected:?} in\n{screen}"
        );
    }
    assert!(!screen.contains("frequency"), "{screen}");
    let trimmed: String = screen
        .lines()
        .map(|l| l.trim_end().to_string() + "\n")
        .collect();
    insta::assert_snapshot!("velocity_120x40", trimmed);
}

#[test]
fn a_robot_in_velocity_drive_shows_the_panel_even_when_this_dashboard_is_not() {
    let app = driving(Status {
        drive_mode: DriveMode::Velocity,
        velocity: Some(VelocityCommand {
            forward_m_s: 0.3,
            yaw_rate_rad_s: 0.0,
        }),
        ..status(1)
    });
    assert!(app.shows_velocity());
    let rows = velocity_panel::rows(&app);
    assert_eq!(rows[2][1..3], ["off", "on"]);
    assert_eq!(rows[3][1..3], ["-", "+0.30"]);
    // The snapshot fixture stays in setpoints drive.
    assert!(!dashboard_app().shows_velocity());
}

#[test]
fn the_help_line_names_the_arrows_of_the_mode() {
    let text = |lines: Vec<ratatui::text::Line>| {
        lines
            .iter()
            .map(|l| l.to_string())
            .collect::<Vec<_>>()
            .join("\n")
    };
    let setpoints = text(help_lines(200));
    assert!(setpoints.contains("Up/Down freq") && setpoints.contains("v velocity mode"));
    let velocity = text(help_lines_in(true, 200));
    assert!(
        velocity.contains("Up/Down speed")
            && velocity.contains("Left/Right yaw")
            && velocity.contains("v setpoints mode"),
        "{velocity}"
    );
}
