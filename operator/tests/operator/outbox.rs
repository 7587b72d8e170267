//! The dashboard's outbox through the reducer: commands queue instead of being published
//! inline, e-stop goes out ahead of anything queued (on its own lane), a command not out by
//! its deadline is dropped and the user told, and heartbeats are handed over only on the event
//! loop's ticks, one when the previous one went out.

use std::time::Duration;

use ratatui::crossterm::event::KeyCode;
use stoch_operator::tui::lane::Published;
use stoch_operator::tui::outbox::{Lane, Outgoing, PUBLISH_DEADLINE, QUEUE_CAPACITY};
use stoch_operator::tui::{App, AppEvent};
use stoch_protocol::{Command, Gait, Heartbeat, Message, Mode};

use super::fixture::{last_log, message, presence, status};
use super::keys::key;

fn at(t: f64) -> Duration {
    Duration::from_secs_f64(t)
}

/// A dashboard driving `dog1` at 10 Hz heartbeats, its status seen at `t` = 0.1 s.
fn driving() -> App {
    let mut app = App::new("laptop", Some("dog1".to_string()));
    app.apply(message("dog1", Message::Status(status(1)), 0.1));
    app
}

fn press(app: &mut App, code: KeyCode, t: f64) {
    app.apply(AppEvent::Tick { now: at(t) });
    let effects = app.apply(AppEvent::Key(key(code)));
    assert!(effects.is_empty(), "{effects:?}");
}

fn commands(app: &App) -> Vec<Command> {
    app.outbox
        .queued()
        .map(|o| o.command.clone())
        .filter(|c| !matches!(c, Command::Heartbeat(_)))
        .collect()
}

/// The lane takes its next item at `t`, as the shell's pump does.
fn take(app: &mut App, lane: Lane, t: f64) -> Option<Outgoing> {
    app.outbox.take(lane, at(t))
}

fn done(app: &mut App, item: &Outgoing, error: Option<&str>, t: f64) {
    app.apply(AppEvent::Published {
        done: Published {
            lane: lane_of(item),
            id: item.id,
            error: error.map(str::to_string),
        },
        at: at(t),
    });
}

fn lane_of(item: &Outgoing) -> Lane {
    if item.command == Command::Mode(Mode::Estop) {
        Lane::Estop
    } else {
        Lane::Commands
    }
}

#[test]
fn estop_goes_out_ahead_of_what_is_queued_even_while_a_publish_is_stuck() {
    let mut app = driving();
    press(&mut app, KeyCode::Char('3'), 0.2);
    // The commands lane takes the gait and never finishes it (a stalled link).
    let stuck = take(&mut app, Lane::Commands, 0.2).expect("the gait goes to the lane");
    assert_eq!(stuck.command, Command::Gait(Gait::ALL[2]));
    press(&mut app, KeyCode::Up, 0.3);
    press(&mut app, KeyCode::Char('R'), 0.35);
    press(&mut app, KeyCode::Esc, 0.4);
    // The reset and the frequency queued before the e-stop are discarded: a reset must never
    // follow an e-stop out.
    assert_eq!(commands(&app), vec![Command::Mode(Mode::Estop)]);
    assert!(
        last_log(&app).contains("e-stop goes first"),
        "{}",
        last_log(&app)
    );
    // The e-stop lane is free although the commands lane is stuck.
    let estop = take(&mut app, Lane::Estop, 0.4).expect("e-stop handed over at once");
    assert_eq!(estop.command, Command::Mode(Mode::Estop));
    assert!(take(&mut app, Lane::Commands, 0.4).is_none(), "still stuck");
    done(&mut app, &estop, None, 0.41);
    assert_eq!(app.outbox.in_flight(Lane::Estop), None);
}

#[test]
fn a_command_not_out_by_its_deadline_is_dropped_and_the_user_told() {
    let mut app = driving();
    press(&mut app, KeyCode::Char('3'), 0.2);
    let stuck = take(&mut app, Lane::Commands, 0.2).expect("handed over");
    press(&mut app, KeyCode::Up, 0.3);
    assert_eq!(commands(&app), vec![Command::Frequency(2.1)]);
    // Just before the frequency's deadline: still queued. The gait in flight is late by now.
    let late = 0.3 + PUBLISH_DEADLINE.as_secs_f64();
    app.apply(AppEvent::Tick {
        now: at(late - 0.01),
    });
    assert_eq!(commands(&app), vec![Command::Frequency(2.1)]);
    assert!(app.outbox.stalled(app.now));
    assert!(
        app.log
            .iter()
            .any(|(_, l)| l.text.contains("cmd/gait walk is not out after")),
        "the late publish is reported"
    );
    app.apply(AppEvent::Tick { now: at(late) });
    assert!(commands(&app).is_empty());
    assert_eq!(app.outbox.dropped, 1);
    assert!(
        last_log(&app).starts_with("cmd/frequency 2.1 Hz dropped: not sent within"),
        "{}",
        last_log(&app)
    );
    // The stuck publish finally returns: the user hears that it went out late.
    done(&mut app, &stuck, None, late + 1.0);
    assert!(
        last_log(&app).contains("went out after all"),
        "{}",
        last_log(&app)
    );
    assert!(!app.outbox.stalled(app.now));
}

#[test]
fn a_failed_publish_is_reported_and_a_full_queue_refuses_more() {
    let mut app = driving();
    press(&mut app, KeyCode::Char('1'), 0.2);
    let item = take(&mut app, Lane::Commands, 0.2).expect("handed over");
    done(&mut app, &item, Some("the session is closed"), 0.25);
    assert_eq!(
        last_log(&app),
        "cmd/gait trot not sent: the session is closed"
    );
    for _ in 0..QUEUE_CAPACITY {
        press(&mut app, KeyCode::Up, 0.3);
    }
    assert_eq!(commands(&app).len(), QUEUE_CAPACITY);
    press(&mut app, KeyCode::Up, 0.3);
    assert_eq!(commands(&app).len(), QUEUE_CAPACITY);
    assert!(
        last_log(&app).contains("already waiting"),
        "{}",
        last_log(&app)
    );
}

#[test]
fn heartbeats_come_only_from_the_loops_ticks_one_after_the_other() {
    let mut app = driving();
    // No ticks, no heartbeats: messages and keys do not make them.
    for i in 0..50 {
        app.apply(message(
            "dog1",
            Message::Status(status(i)),
            0.1 + f64::from(i as u32) * 0.1,
        ));
    }
    assert!(app.outbox.queued().next().is_none());
    // The loop turns at 100 Hz for 1 s of dashboard time and the lane sends at once: a 10 Hz
    // heartbeat, seq 0, 1, 2, ...
    let mut seqs = Vec::new();
    for i in 0..100 {
        let t = 6.0 + f64::from(i) * 0.01;
        app.apply(AppEvent::Tick { now: at(t) });
        if let Some(item) = take(&mut app, Lane::Commands, t) {
            if let Command::Heartbeat(Heartbeat { operator, seq }) = &item.command {
                assert_eq!(operator, "laptop");
                seqs.push(*seq);
            }
            done(&mut app, &item, None, t);
        }
    }
    assert_eq!(seqs, (0..10).collect::<Vec<u64>>());
}

#[test]
fn a_stalled_publish_stops_the_heartbeats() {
    let mut app = driving();
    app.apply(AppEvent::Tick { now: at(1.0) });
    let first = take(&mut app, Lane::Commands, 1.0).expect("the first heartbeat");
    assert!(matches!(
        first.command,
        Command::Heartbeat(Heartbeat { seq: 0, .. })
    ));
    // It never finishes: however long the loop turns, no other heartbeat is handed over.
    for i in 1..300 {
        let t = 1.0 + f64::from(i) * 0.01;
        app.apply(AppEvent::Tick { now: at(t) });
        assert!(take(&mut app, Lane::Commands, t).is_none());
    }
    assert_eq!(app.heartbeat.seq, 1, "no heartbeat after the stuck one");
    // Once it is out, heartbeats resume with the next seq.
    done(&mut app, &first, None, 4.0);
    app.apply(AppEvent::Tick { now: at(4.0) });
    let next = take(&mut app, Lane::Commands, 4.0).expect("heartbeats resume");
    assert!(matches!(
        next.command,
        Command::Heartbeat(Heartbeat { seq: 1, .. })
    ));
}

#[test]
fn switching_robots_drops_what_was_queued_for_the_old_one() {
    let mut app = App::new("laptop", Some("dog1".to_string()));
    for (robot, t) in [("dog1", 0.1), ("dog2", 0.2)] {
        app.apply(presence(robot, true, t));
    }
    press(&mut app, KeyCode::Up, 0.3);
    press(&mut app, KeyCode::Char('o'), 0.3);
    press(&mut app, KeyCode::Down, 0.3);
    app.apply(AppEvent::Key(key(KeyCode::Enter)));
    assert_eq!(app.robot.as_deref(), Some("dog2"));
    assert!(commands(&app).is_empty());
    app.apply(AppEvent::Tick { now: at(0.4) });
    assert!(app.outbox.queued().all(|o| o.robot == "dog2"));
}
