//! The gamepad through the dashboard's reducer: the disconnection rule (a pad lost while the
//! robot walks sends `stand`), a silent pad, the e-stop button, the keyboard alongside, gait
//! buttons, and the stick rate limit on the dashboard clock.

use std::time::Duration;

use ratatui::crossterm::event::KeyCode;
use stoch_operator::gamepad::{Button, Buttons, PadState};
use stoch_operator::tui::outbox::Lane;
use stoch_operator::tui::render::{help_lines, help_lines_for};
use stoch_operator::tui::{App, AppEvent, Effect};
use stoch_protocol::{Command, Gait, Message, Mode, RobotMode};

use super::fixture::{message, status};
use super::keys::key;

fn pad(left_y: f32, right_x: f32, buttons: &[Button]) -> PadState {
    PadState {
        connected: true,
        left_y,
        right_x,
        buttons: Buttons::of(buttons),
        ..PadState::default()
    }
}

fn at(ms: u64) -> Duration {
    Duration::from_millis(ms)
}

/// The commands (heartbeats aside) the reducer queued, in the order they go out (the e-stop
/// lane first), each handed to its lane and reported published.
fn sent(app: &mut App, effects: Vec<Effect>) -> Vec<Command> {
    assert!(
        effects.iter().all(|e| !matches!(e, Effect::Quit)),
        "{effects:?}"
    );
    let now = app.now;
    let mut out = Vec::new();
    for lane in [Lane::Estop, Lane::Commands] {
        while let Some(item) = app.outbox.take(lane, now) {
            app.outbox.done(lane, item.id, None, now);
            if !matches!(item.command, Command::Heartbeat(_)) {
                out.push(item.command);
            }
        }
    }
    out
}

fn report(app: &mut App, state: PadState, ms: u64) -> Vec<Command> {
    let effects = app.apply(AppEvent::Gamepad { state, at: at(ms) });
    sent(app, effects)
}

fn tick(app: &mut App, ms: u64) -> Vec<Command> {
    let effects = app.apply(AppEvent::Tick { now: at(ms) });
    sent(app, effects)
}

/// A dashboard driving `dog1`, whose status says `mode`.
fn driving(mode: RobotMode) -> App {
    let mut app = App::new("laptop", Some("dog1".to_string()));
    let mut s = status(1);
    s.mode = mode;
    app.apply(message("dog1", Message::Status(s), 0.01));
    app
}

/// A walking robot driven by a pad held forward.
fn walking_on_the_stick() -> App {
    let mut app = driving(RobotMode::Stand);
    assert!(report(&mut app, pad(0.0, 0.0, &[]), 100).is_empty());
    assert_eq!(
        report(&mut app, pad(0.0, 0.0, &[Button::Start]), 150),
        vec![Command::Mode(Mode::Walk)]
    );
    let mut s = status(2);
    s.mode = RobotMode::Walk;
    app.apply(message("dog1", Message::Status(s), 0.2));
    let stick = report(&mut app, pad(1.0, 0.0, &[]), 250);
    assert_eq!(
        stick,
        vec![Command::Amplitude(1.0), Command::Frequency(2.5)]
    );
    app
}

#[test]
fn a_pad_unplugged_mid_walk_makes_the_robot_stand() {
    let mut app = walking_on_the_stick();
    assert_eq!(
        report(&mut app, PadState::DISCONNECTED, 300),
        vec![Command::Mode(Mode::Stand)]
    );
    let line = &app.log.last().expect("log").1;
    assert_eq!(
        line.text,
        "the gamepad disconnected while walking: sending stand"
    );
    // Nothing more: no stick setpoint, no second stand, on later ticks or reports.
    assert!(tick(&mut app, 400).is_empty());
    assert!(report(&mut app, PadState::DISCONNECTED, 450).is_empty());
    assert!(tick(&mut app, 5_000).is_empty());
    assert!(!app.gamepad.connected());
}

#[test]
fn a_pad_lost_while_a_walk_is_asked_but_not_yet_shown_also_stands() {
    let mut app = driving(RobotMode::Stand);
    report(&mut app, pad(0.0, 0.0, &[]), 100);
    report(&mut app, pad(0.0, 0.0, &[Button::Start]), 150);
    assert_eq!(
        report(&mut app, PadState::DISCONNECTED, 200),
        vec![Command::Mode(Mode::Stand)]
    );
}

#[test]
fn a_pad_lost_while_the_robot_sits_or_is_stopped_leaves_it_so() {
    for mode in [
        RobotMode::Sit,
        RobotMode::Relax,
        RobotMode::Estop,
        RobotMode::Stand,
    ] {
        let mut app = driving(mode);
        report(&mut app, pad(1.0, 0.0, &[]), 100);
        assert!(
            report(&mut app, PadState::DISCONNECTED, 200).is_empty(),
            "{mode:?}: a robot not walking is not made to stand up"
        );
    }
}

#[test]
fn a_silent_pad_counts_as_lost_and_the_robot_stands_once() {
    let mut app = walking_on_the_stick();
    // Reports every 50 ms keep it alive.
    for ms in (300..1_000).step_by(50) {
        assert!(report(&mut app, pad(1.0, 0.0, &[]), ms).is_empty());
        assert!(tick(&mut app, ms + 20).is_empty());
    }
    // The reader goes quiet after 950 ms: at 1450 ms it is not yet stale, past it it is.
    assert!(tick(&mut app, 1_450).is_empty());
    assert_eq!(tick(&mut app, 1_460), vec![Command::Mode(Mode::Stand)]);
    let line = &app.log.last().expect("log").1;
    assert_eq!(
        line.text,
        "the gamepad sent nothing for 500 ms while walking: sending stand"
    );
    assert!(tick(&mut app, 1_500).is_empty());
    assert!(!app.gamepad.connected());
}

#[test]
fn the_estop_button_sends_estop_alone() {
    let mut app = walking_on_the_stick();
    let everything = pad(-1.0, 1.0, &[Button::East, Button::Start, Button::South]);
    assert_eq!(
        report(&mut app, everything, 300),
        vec![Command::Mode(Mode::Estop)]
    );
}

#[test]
fn the_keyboard_keeps_working_beside_a_pad_at_rest() {
    let mut app = driving(RobotMode::Walk);
    report(&mut app, pad(0.05, -0.1, &[]), 100);
    let effects = app.apply(AppEvent::Key(key(KeyCode::Up)));
    assert_eq!(sent(&mut app, effects), vec![Command::Frequency(2.1)]);
    assert_eq!(app.asked.map(|s| s.frequency_hz), Some(2.1));
    // The pad at rest (inside its dead zone) does not undo it, however long it reports.
    for ms in (150..3_000).step_by(50) {
        assert!(report(&mut app, pad(0.05, -0.1, &[]), ms).is_empty());
        assert!(tick(&mut app, ms + 25).is_empty());
    }
    assert_eq!(app.asked.map(|s| s.frequency_hz), Some(2.1));
    // Keyboard e-stop still works with a pad connected.
    let effects = app.apply(AppEvent::Key(key(KeyCode::Esc)));
    assert_eq!(sent(&mut app, effects), vec![Command::Mode(Mode::Estop)]);
}

#[test]
fn the_bumpers_step_through_the_gait_table_and_wrap() {
    let mut app = driving(RobotMode::Stand);
    report(&mut app, pad(0.0, 0.0, &[]), 100);
    assert_eq!(
        report(&mut app, pad(0.0, 0.0, &[Button::LeftBumper]), 150),
        vec![Command::Gait(Gait::Pronk)]
    );
    report(&mut app, pad(0.0, 0.0, &[]), 200);
    assert_eq!(
        report(&mut app, pad(0.0, 0.0, &[Button::RightBumper]), 250),
        vec![Command::Gait(Gait::Trot)]
    );
    report(&mut app, pad(0.0, 0.0, &[]), 300);
    assert_eq!(
        report(&mut app, pad(0.0, 0.0, &[Button::RightBumper]), 350),
        vec![Command::Gait(Gait::Bound)]
    );
}

#[test]
fn a_stick_value_held_back_by_the_rate_limit_goes_out_on_a_later_frame() {
    let mut app = walking_on_the_stick();
    // 250 ms: amplitude 1 sent. 260 ms: half travel, held back (100 ms per setpoint).
    assert!(report(&mut app, pad(0.575, 0.0, &[]), 260).is_empty());
    assert!(tick(&mut app, 300).is_empty());
    // No new report: the frame at 350 ms sends it.
    assert_eq!(
        tick(&mut app, 350),
        vec![Command::Amplitude(0.5), Command::Frequency(1.75)]
    );
    assert_eq!(app.asked.map(|s| s.amplitude), Some(0.5));
}

#[test]
fn the_help_line_shows_the_pad_mapping_only_while_one_is_connected() {
    let mut app = driving(RobotMode::Stand);
    assert_eq!(help_lines_for(&app, 110), help_lines(110));
    report(&mut app, pad(0.0, 0.0, &[]), 100);
    let lines = help_lines_for(&app, 110);
    assert!(lines.len() > help_lines(110).len());
    let text: String = lines
        .iter()
        .flat_map(|l| l.spans.iter().map(|s| s.content.to_string()))
        .collect();
    for expected in [
        "pad",
        "LS fwd/back",
        "RS left/right",
        "B",
        "E-STOP",
        "Start",
        "walk",
    ] {
        assert!(text.contains(expected), "{expected} missing from {text}");
    }
    report(&mut app, PadState::DISCONNECTED, 200);
    assert_eq!(help_lines_for(&app, 110), help_lines(110));
}

#[test]
fn without_a_pad_the_dashboard_sends_and_logs_nothing_for_it() {
    let mut app = driving(RobotMode::Walk);
    let log_before = app.log.len();
    for ms in (0..10_000).step_by(40) {
        assert!(tick(&mut app, ms).is_empty());
    }
    assert_eq!(app.log.len(), log_before);
}

#[test]
fn stick_setpoints_wait_while_the_link_is_stalled_and_the_last_one_goes_out_after() {
    let mut app = walking_on_the_stick();
    // The commands lane takes the next command and its publish hangs.
    app.apply(AppEvent::Gamepad {
        state: pad(0.575, 0.0, &[]),
        at: at(400),
    });
    let stuck = app
        .outbox
        .take(Lane::Commands, at(400))
        .expect("a command to publish");
    let queued = |app: &App| app.outbox.queued().filter(|o| !is_heartbeat(o)).count();
    let before = queued(&app);
    // Past its deadline (1 s) the link is stalled: the stick's moves queue nothing more.
    for ms in (1_500..2_000).step_by(50) {
        app.apply(AppEvent::Gamepad {
            state: pad(-1.0, 1.0, &[]),
            at: at(ms),
        });
        assert_eq!(queued(&app), before, "at {ms} ms");
    }
    // The e-stop button still goes out, on its own lane.
    let effects = app.apply(AppEvent::Gamepad {
        state: pad(-1.0, 1.0, &[Button::East]),
        at: at(2_000),
    });
    assert_eq!(sent(&mut app, effects), vec![Command::Mode(Mode::Estop)]);
    // The publish returns: the stick's last position goes out on the next frame.
    app.outbox.done(Lane::Commands, stuck.id, None, at(2_050));
    let later = tick(&mut app, 2_100);
    assert_eq!(
        later,
        vec![
            Command::Amplitude(-1.0),
            Command::Frequency(2.5),
            Command::Turn(-1.0)
        ]
    );
}

fn is_heartbeat(o: &stoch_operator::tui::outbox::Outgoing) -> bool {
    matches!(o.command, Command::Heartbeat(_))
}
