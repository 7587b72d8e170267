//! Keys → actions → the command the dashboard publishes.

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use stoch_operator::tui::keys::step;
use stoch_operator::tui::{action_for, Action, App, AppEvent, Effect};
use stoch_protocol::{Command, Gait, Mode, Setpoints};

pub fn key(code: KeyCode) -> KeyEvent {
    KeyEvent::new(code, KeyModifiers::NONE)
}

fn shifted(c: char) -> KeyEvent {
    KeyEvent::new(KeyCode::Char(c), KeyModifiers::SHIFT)
}

/// A dashboard driving `dog1`, whose status (the defaults: trot, 2 Hz, amplitude 1, straight,
/// 0.20 m) has been seen.
fn driving() -> App {
    let mut app = App::new("laptop", Some("dog1".to_string()));
    let _ = app.apply(super::fixture::message(
        "dog1",
        stoch_protocol::Message::Status(super::fixture::status(1)),
        0.1,
    ));
    app
}

fn press(app: &mut App, k: KeyEvent) -> Vec<Effect> {
    app.apply(AppEvent::Key(k))
}

/// The one command `k` queued for publishing (the outbox is emptied first).
fn published(app: &mut App, k: KeyEvent) -> Command {
    app.outbox.clear();
    let effects = press(app, k);
    assert!(effects.is_empty(), "{effects:?}");
    let queued: Vec<Command> = app.outbox.queued().map(|o| o.command.clone()).collect();
    match queued.as_slice() {
        [c] => c.clone(),
        other => panic!("expected one command queued for {k:?}, got {other:?}"),
    }
}

#[test]
fn digits_choose_the_gaits_in_table_order() {
    let mut app = driving();
    for (i, gait) in Gait::ALL.iter().enumerate() {
        let c = char::from(b'1' + i as u8);
        assert_eq!(
            published(&mut app, key(KeyCode::Char(c))),
            Command::Gait(*gait)
        );
        assert_eq!(app.asked.map(|s| s.gait), Some(*gait));
    }
    assert_eq!(action_for(key(KeyCode::Char('9')), false), None);
}

#[test]
fn mode_keys() {
    let mut app = driving();
    let cases = [
        (key(KeyCode::Enter), Mode::Walk),
        (key(KeyCode::Char(' ')), Mode::Stand),
        (key(KeyCode::Char('s')), Mode::Sit),
        (key(KeyCode::Char('r')), Mode::Relax),
        (key(KeyCode::Esc), Mode::Estop),
        (key(KeyCode::Char('x')), Mode::Estop),
        (shifted('R'), Mode::Reset),
    ];
    for (k, mode) in cases {
        assert_eq!(published(&mut app, k), Command::Mode(mode), "{k:?}");
        assert_eq!(app.asked_mode, Some(mode));
    }
}

#[test]
fn frequency_steps_by_a_tenth_and_clamps_to_0_and_3() {
    let mut app = driving();
    assert_eq!(
        published(&mut app, key(KeyCode::Up)),
        Command::Frequency(2.1)
    );
    assert_eq!(
        published(&mut app, key(KeyCode::Up)),
        Command::Frequency(2.2)
    );
    for _ in 0..20 {
        press(&mut app, key(KeyCode::Up));
    }
    assert_eq!(
        published(&mut app, key(KeyCode::Up)),
        Command::Frequency(3.0)
    );
    for _ in 0..40 {
        press(&mut app, key(KeyCode::Down));
    }
    assert_eq!(
        published(&mut app, key(KeyCode::Down)),
        Command::Frequency(0.0)
    );
}

#[test]
fn turn_left_is_positive_and_clamps() {
    let mut app = driving();
    assert_eq!(published(&mut app, key(KeyCode::Left)), Command::Turn(0.1));
    assert_eq!(published(&mut app, key(KeyCode::Right)), Command::Turn(0.0));
    assert_eq!(
        published(&mut app, key(KeyCode::Right)),
        Command::Turn(-0.1)
    );
    for _ in 0..15 {
        press(&mut app, key(KeyCode::Right));
    }
    assert_eq!(
        published(&mut app, key(KeyCode::Right)),
        Command::Turn(-1.0)
    );
}

#[test]
fn amplitude_and_height() {
    let mut app = driving();
    assert_eq!(
        published(&mut app, key(KeyCode::Char('-'))),
        Command::Amplitude(0.9)
    );
    assert_eq!(
        published(&mut app, key(KeyCode::Char('+'))),
        Command::Amplitude(1.0)
    );
    assert_eq!(
        published(&mut app, key(KeyCode::Char('='))),
        Command::Amplitude(1.0)
    );
    assert_eq!(
        published(&mut app, key(KeyCode::PageUp)),
        Command::Height(0.21)
    );
    assert_eq!(
        published(&mut app, key(KeyCode::PageUp)),
        Command::Height(0.22)
    );
    assert_eq!(
        published(&mut app, key(KeyCode::PageUp)),
        Command::Height(0.22)
    );
    for _ in 0..10 {
        press(&mut app, key(KeyCode::PageDown));
    }
    assert_eq!(
        published(&mut app, key(KeyCode::PageDown)),
        Command::Height(0.16)
    );
    // Every published value passes the protocol's own validation.
    for c in [
        Command::Height(0.16),
        Command::Height(0.22),
        Command::Amplitude(1.0),
    ] {
        assert!(c.validate().is_ok());
    }
}

#[test]
fn steps_stay_on_the_grid() {
    let mut v = 0.16;
    for _ in 0..6 {
        v = step(v, 1, 0.01, 0.16, 0.22);
    }
    assert_eq!(v, 0.22);
    assert_eq!(step(2.0, 1, 0.1, 0.0, 3.0), 2.1);
    assert_eq!(step(0.05, -1, 0.1, 0.0, 3.0), 0.0);
}

#[test]
fn quit_and_releases() {
    let mut app = driving();
    assert_eq!(press(&mut app, key(KeyCode::Char('q'))), vec![Effect::Quit]);
    assert!(app.quit);
    let ctrl_c = KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL);
    assert_eq!(action_for(ctrl_c, false), Some(Action::Quit));
    let mut release = key(KeyCode::Up);
    release.kind = KeyEventKind::Release;
    assert_eq!(action_for(release, false), None);
}

#[test]
fn asked_values_start_from_the_status_or_the_defaults() {
    let mut app = App::new("laptop", Some("dog1".to_string()));
    // Before any status: the protocol's defaults.
    assert_eq!(
        published(&mut app, key(KeyCode::Up)),
        Command::Frequency(2.1)
    );
    let mut app = App::new("laptop", Some("dog1".to_string()));
    let mut status = super::fixture::status(1);
    status.frequency_hz = 1.0;
    let _ = app.apply(super::fixture::message(
        "dog1",
        stoch_protocol::Message::Status(status),
        0.1,
    ));
    assert_eq!(app.asked.map(|s| s.frequency_hz), Some(1.0));
    assert_eq!(
        published(&mut app, key(KeyCode::Up)),
        Command::Frequency(1.1)
    );
    assert_eq!(
        app.asked,
        Some(Setpoints {
            frequency_hz: 1.1,
            ..Setpoints::default()
        })
    );
}

#[test]
fn without_a_robot_nothing_is_published() {
    let mut app = App::new("laptop", None);
    assert!(press(&mut app, key(KeyCode::Up)).is_empty());
    assert_eq!(app.outbox.queued().count(), 0);
    let last = super::fixture::last_log(&app);
    assert!(last.contains("no robot"), "{last}");
}

#[test]
fn estop_works_with_the_selector_open() {
    let mut app = driving();
    press(&mut app, key(KeyCode::Char('o')));
    assert!(app.selector.is_some());
    assert_eq!(
        published(&mut app, key(KeyCode::Esc)),
        Command::Mode(Mode::Estop)
    );
    // Up moves the selector instead of the frequency.
    assert!(press(&mut app, key(KeyCode::Up)).is_empty());
}
