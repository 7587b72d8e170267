//! Control authority on the dashboard: whether it holds control, who does otherwise (status and
//! `control` events), the take-control key, and refusals naming the holder.

use std::time::Duration;

use ratatui::crossterm::event::KeyCode;
use stoch_operator::tui::{App, AppEvent};
use stoch_protocol::{
    Command, ControlCause, Event, EventDetail, EventKind, Message, RejectReason, Status,
};

use super::fixture::{message, status};
use super::keys::key;

fn controlled_by(holder: Option<&str>, tick: u64) -> Message {
    Message::Status(Status {
        controlled_by: holder.map(str::to_string),
        ..status(tick)
    })
}

fn control_event(from: Option<&str>, to: Option<&str>, cause: ControlCause) -> Message {
    let detail = EventDetail::Control {
        from: from.map(str::to_string),
        to: to.map(str::to_string),
        cause,
    };
    Message::Event(Event::with_detail(
        9,
        0,
        EventKind::Control,
        format!("control: {from:?} -> {to:?}"),
        detail,
    ))
}

fn not_in_control(sender: &str, holder: &str) -> Message {
    Message::Event(Event::rejection(
        10,
        0,
        "cmd/frequency",
        RejectReason::NotInControl,
        (Some(sender), Some(holder)),
        format!("dog1 is controlled by {holder}; take control to drive it"),
    ))
}

fn queued(app: &App) -> Vec<Command> {
    app.outbox
        .queued()
        .map(|o| o.command.clone())
        .filter(|c| !matches!(c, Command::Heartbeat(_)))
        .collect()
}

fn draw(app: &App) -> String {
    let mut terminal =
        ratatui::Terminal::new(ratatui::backend::TestBackend::new(120, 40)).expect("test terminal");
    terminal
        .draw(|f| stoch_operator::tui::render(app, f))
        .expect("draw");
    let buffer = terminal.backend().buffer();
    (0..buffer.area.height)
        .map(|y| {
            (0..buffer.area.width)
                .map(|x| buffer[(x, y)].symbol())
                .collect::<String>()
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_header_says_who_holds_control() {
    let mut app = App::new("laptop", Some("dog1".to_string()));
    assert!(draw(&app).contains("control ?"));
    app.apply(message("dog1", controlled_by(Some("laptop"), 1), 0.1));
    assert!(app.holds_control());
    assert!(draw(&app).contains("IN CONTROL"));
    app.apply(message("dog1", controlled_by(Some("laptop-b"), 2), 0.2));
    assert!(!app.holds_control());
    assert!(draw(&app).contains("controlled by laptop-b (t: take control)"));
    app.apply(message("dog1", controlled_by(None, 3), 0.3));
    assert!(draw(&app).contains("control free"));
}

#[test]
fn a_control_event_is_shown_before_the_next_status() {
    let mut app = App::new("laptop", Some("dog1".to_string()));
    app.apply(message("dog1", controlled_by(Some("laptop"), 1), 0.1));
    let taken = control_event(Some("laptop"), Some("laptop-b"), ControlCause::TakeControl);
    app.apply(message("dog1", taken, 0.2));
    assert_eq!(app.control.holder.as_deref(), Some("laptop-b"));
    assert!(draw(&app).contains("controlled by laptop-b"));
    let (_, line) = app.log.last().expect("logged");
    assert_eq!(
        line.source,
        stoch_operator::tui::app::LogSource::Robot(EventKind::Control)
    );
}

#[test]
fn t_takes_control_with_this_operators_id() {
    let mut app = App::new("laptop", Some("dog1".to_string()));
    app.apply(message("dog1", controlled_by(Some("laptop-b"), 1), 0.1));
    assert!(app.apply(AppEvent::Key(key(KeyCode::Char('t')))).is_empty());
    assert_eq!(queued(&app), vec![Command::TakeControl("laptop".into())]);
    let (_, line) = app.log.last().expect("logged");
    assert_eq!(line.text, "taking control from laptop-b");
    // Without a robot nothing is sent.
    let mut none = App::new("laptop", None);
    none.apply(AppEvent::Key(key(KeyCode::Char('t'))));
    assert!(queued(&none).is_empty());
}

#[test]
fn a_refusal_names_the_holder_and_only_our_own_refusals_undo_what_we_asked() {
    let mut app = App::new("laptop", Some("dog1".to_string()));
    app.apply(message("dog1", controlled_by(Some("laptop"), 1), 0.1));
    app.apply(AppEvent::Key(key(KeyCode::Up)));
    assert_eq!(app.asked.map(|s| s.frequency_hz), Some(2.1));
    // Another operator's refused command is logged, and changes nothing here.
    app.apply(message("dog1", not_in_control("laptop-c", "laptop"), 0.2));
    assert_eq!(app.asked.map(|s| s.frequency_hz), Some(2.1));
    assert!(app.holds_control());
    assert_eq!(app.control.refused, None);
    // Ours, refused because laptop-b took control: the holder is named, the asked value falls
    // back to the one in force.
    app.apply(message("dog1", not_in_control("laptop", "laptop-b"), 0.3));
    assert_eq!(app.asked.map(|s| s.frequency_hz), Some(2.0));
    assert_eq!(app.control.holder.as_deref(), Some("laptop-b"));
    let refused = app.control.refused.clone().expect("refusal kept");
    assert!(refused.contains("controlled by laptop-b"), "{refused}");
    let screen = draw(&app);
    assert!(screen.contains("controlled by laptop-b"), "{screen}");
    // Taking control back clears the refusal once the robot says so.
    let back = control_event(Some("laptop-b"), Some("laptop"), ControlCause::TakeControl);
    app.apply(message("dog1", back, 0.4));
    assert!(app.holds_control());
    assert_eq!(app.control.refused, None);
}

#[test]
fn status_alone_fills_the_control_line_of_the_robot_panel() {
    let mut app = App::new("laptop", Some("dog1".to_string()));
    app.apply(message("dog1", controlled_by(Some("laptop"), 1), 0.1));
    app.apply(AppEvent::Tick {
        now: Duration::from_millis(200),
    });
    assert!(draw(&app).contains("control   laptop (this dashboard)"));
}

#[test]
fn the_robot_panel_shows_what_the_loop_applies_beside_what_is_in_force() {
    let mut app = App::new("laptop", Some("dog1".to_string()));
    let mut stopped = status(1);
    // A watchdog stop: the asked 2 Hz stays in force, the loop applies 0.
    stopped.applied = stoch_protocol::Setpoints {
        frequency_hz: 0.0,
        amplitude: 0.0,
        ..stopped.setpoints()
    };
    app.apply(message("dog1", Message::Status(stopped), 0.1));
    let screen = draw(&app);
    assert!(
        screen.contains("applied   0.0 Hz amp +0.0 turn +0.0"),
        "{screen}"
    );
    assert!(screen.contains("2.0 Hz"), "{screen}");
}
