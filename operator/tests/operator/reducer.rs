//! The state reducer on sequences of events.

use std::time::Duration;

use ratatui::crossterm::event::KeyCode;
use stoch_operator::tui::app::LogSource;
use stoch_operator::tui::drive::ONLY_ROBOT_SETTLE;
use stoch_operator::tui::{App, AppEvent, Effect};
use stoch_protocol::{Command, Event, EventKind, JointsFrame, Message};

use super::fixture::{message, presence, status};
use super::keys::key;

fn tick(app: &mut App, t: f64) -> Vec<Effect> {
    app.apply(AppEvent::Tick {
        now: Duration::from_secs_f64(t),
    })
}

/// Heartbeats waiting in the outbox.
fn heartbeats(app: &App) -> usize {
    app.outbox
        .queued()
        .filter(|o| matches!(o.command, Command::Heartbeat(_)))
        .count()
}

#[test]
fn with_two_robots_and_none_named_it_drives_neither_until_one_is_chosen() {
    let mut app = App::new("laptop", None);
    assert!(app.apply(presence("dog1", true, 0.1)).is_empty());
    assert!(app.apply(presence("dog2", true, 0.2)).is_empty());
    // Long after the only-robot settle time: still none driven, no heartbeat, no command.
    for i in 0..100 {
        assert!(tick(&mut app, 0.3 + f64::from(i) * 0.1).is_empty());
    }
    assert_eq!(app.robot, None);
    assert_eq!(app.outbox.queued().count(), 0);
    // The list is open, and keys that command say how to choose.
    assert_eq!(app.selector, Some(0));
    app.apply(AppEvent::Key(key(KeyCode::Char(' '))));
    assert_eq!(app.outbox.queued().count(), 0);
    let last = &app.log.last().expect("log").1.text;
    assert!(last.contains("no robot chosen yet"), "{last}");
    // Choose dog2 (robots are sorted: dog1, dog2).
    app.apply(AppEvent::Key(key(KeyCode::Down)));
    assert_eq!(
        app.apply(AppEvent::Key(key(KeyCode::Enter))),
        vec![Effect::SelectRobot("dog2".into())]
    );
    assert_eq!(app.robot.as_deref(), Some("dog2"));
    assert_eq!(app.selector, None);
    assert!(app.link.alive);
    tick(&mut app, 11.0);
    assert_eq!(heartbeats(&app), 1);
    assert!(app.outbox.queued().all(|o| o.robot == "dog2"));
}

#[test]
fn the_only_robot_is_driven_after_the_settle_time_and_the_log_says_so() {
    let mut app = App::new("laptop", None);
    app.apply(presence("dog1", true, 0.1));
    assert!(tick(&mut app, 0.5).is_empty(), "not before the settle time");
    assert_eq!(app.robot, None);
    let settled = 0.1 + ONLY_ROBOT_SETTLE.as_secs_f64();
    assert_eq!(
        tick(&mut app, settled),
        vec![Effect::SelectRobot("dog1".into())]
    );
    assert_eq!(app.robot.as_deref(), Some("dog1"));
    let last = &app.log.last().expect("log").1.text;
    assert!(last.contains("dog1 is the only robot present"), "{last}");
    // A second robot later is offered, not driven.
    assert!(app.apply(presence("dog2", true, 3.0)).is_empty());
    assert!(tick(&mut app, 5.0).is_empty());
    assert_eq!(app.robot.as_deref(), Some("dog1"));
}

#[test]
fn a_second_robot_within_the_settle_time_cancels_the_automatic_choice() {
    let mut app = App::new("laptop", None);
    app.apply(presence("dog1", true, 0.1));
    app.apply(presence("dog2", true, 0.6));
    // One goes away again: two were seen, so the operator still chooses.
    app.apply(presence("dog2", false, 0.7));
    assert!(tick(&mut app, 5.0).is_empty());
    assert_eq!(app.robot, None);
    assert_eq!(app.selector, Some(0));
}

#[test]
fn a_pinned_robot_is_not_replaced_and_its_loss_is_shown() {
    let mut app = App::new("laptop", Some("dog2".to_string()));
    assert!(app.apply(presence("dog1", true, 0.1)).is_empty());
    assert_eq!(app.robot.as_deref(), Some("dog2"));
    app.apply(presence("dog2", true, 0.2));
    assert!(app.link.alive);
    app.apply(presence("dog2", false, 3.0));
    assert!(!app.link.alive);
    let last = &app.log.last().expect("log").1;
    assert_eq!(last.text, "robot dog2 went away");
}

#[test]
fn telemetry_from_other_robots_is_ignored() {
    let mut app = App::new("laptop", Some("dog1".to_string()));
    app.apply(message("dog9", Message::Status(status(1)), 0.1));
    assert!(app.status.is_none());
    app.apply(message("dog1", Message::Status(status(1)), 0.2));
    assert!(app.status.is_some());
}

#[test]
fn telemetry_updates_the_link_and_history_stays_bounded() {
    let mut app = App::new("laptop", Some("dog1".to_string()));
    for i in 0..5000u64 {
        let t = i as f64 * 0.02;
        let frame = JointsFrame {
            tick: i,
            ..JointsFrame::default()
        };
        app.apply(message("dog1", Message::Joints(frame), t));
    }
    assert_eq!(app.joints.map(|j| j.tick), Some(4999));
    assert!(app.joint_history.len() <= 700);
    let newest = app.joint_history.last().expect("history").0;
    assert_eq!(app.link.last_telemetry, Some(newest));
    // Samples closer together than the ring's gap are thinned, not all kept.
    let mut app = App::new("laptop", Some("dog1".to_string()));
    for i in 0..1000u64 {
        let t = i as f64 * 0.001;
        app.apply(message("dog1", Message::Joints(JointsFrame::default()), t));
    }
    assert!(app.joint_history.len() < 100);
}

#[test]
fn the_status_seeds_the_asked_values_only_once() {
    let mut app = App::new("laptop", Some("dog1".to_string()));
    app.apply(message("dog1", Message::Status(status(1)), 0.1));
    app.apply(AppEvent::Key(key(KeyCode::Up)));
    assert_eq!(app.asked.map(|s| s.frequency_hz), Some(2.1));
    // A later status with the old value does not undo what was asked.
    app.apply(message("dog1", Message::Status(status(2)), 0.2));
    assert_eq!(app.asked.map(|s| s.frequency_hz), Some(2.1));
    assert_eq!(app.status.as_ref().map(|s| s.frequency_hz), Some(2.0));
    assert_eq!(
        app.last_sent.as_ref().map(|(_, s)| s.as_str()),
        Some("cmd/frequency 2.1 Hz")
    );
}

#[test]
fn a_rejection_is_logged_and_the_asked_value_falls_back() {
    let mut app = App::new("laptop", Some("dog1".to_string()));
    app.apply(message("dog1", Message::Status(status(1)), 0.1));
    app.apply(AppEvent::Key(key(KeyCode::Up)));
    let mut e = Event::new(3, 0, EventKind::Rejected, "cmd/frequency: robot says no");
    e.key = Some("cmd/frequency".to_string());
    app.apply(message("dog1", Message::Event(e), 0.3));
    assert_eq!(app.asked.map(|s| s.frequency_hz), Some(2.0));
    let (_, line) = app.log.last().expect("log");
    assert_eq!(line.source, LogSource::Robot(EventKind::Rejected));
    assert_eq!(line.text, "cmd/frequency: robot says no");
}

#[test]
fn round_trips_and_the_clock() {
    let mut app = App::new("laptop", Some("dog1".to_string()));
    let rtt = Some(Duration::from_millis(3));
    app.apply(AppEvent::Rtt {
        robot: "dog1".into(),
        rtt,
        at: Duration::from_secs(1),
    });
    assert_eq!(app.link.rtt, rtt);
    app.apply(AppEvent::Rtt {
        robot: "dog1".into(),
        rtt: None,
        at: Duration::from_secs(2),
    });
    assert!(app.link.rtt_timed_out);
    assert_eq!(app.link.rtt, rtt, "the last good value is kept");
    app.apply(AppEvent::Tick {
        now: Duration::from_secs(5),
    });
    app.apply(AppEvent::Tick {
        now: Duration::from_secs(4),
    });
    assert_eq!(app.now, Duration::from_secs(5), "the clock never goes back");
}

#[test]
fn tab_cycles_the_joint_plot_leg() {
    let mut app = App::new("laptop", None);
    for expected in [1, 2, 3, 0] {
        app.apply(AppEvent::Key(key(KeyCode::Tab)));
        assert_eq!(app.leg, expected);
    }
}
