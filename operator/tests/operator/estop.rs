//! The dashboard's e-stop is repeated until the robot reports it latched: in the reducer (on
//! the dashboard clock), in the header, and on the wire against a robot whose command
//! subscriber arrives only after the first e-stop went out (that one reaches nobody).

use std::time::Duration;

use ratatui::crossterm::event::KeyCode;
use stoch_operator::gamepad::PadState;
use stoch_operator::tui::outbox::Lane;
use stoch_operator::tui::{App, AppEvent, Effect};
use stoch_protocol::{decode_command_at, Command, CommandKind, Keys, Message, Mode, RobotMode};
use tokio::sync::mpsc;

use super::common::{free_endpoint, operator_session, spawn_lanes, unique_robot};
use super::fixture::{last_log, message, presence, status};
use super::keys::key;
use super::render::draw;

fn at(ms: u64) -> Duration {
    Duration::from_millis(ms)
}

/// A dashboard driving `robot`, walking.
fn driving(robot: &str) -> App {
    let mut app = App::new("laptop", Some(robot.to_string()));
    app.apply(message(robot, Message::Status(status(1)), 0.0));
    app
}

/// A dashboard driving `dog1` whose `x` has just sent its first e-stop (taken by its lane).
fn estopped() -> App {
    let mut app = driving("dog1");
    app.apply(AppEvent::Key(key(KeyCode::Char('x'))));
    assert_eq!(estops_out(&mut app), 1);
    app
}

/// The robots of the e-stops waiting in the outbox, each taken and reported sent (as a lane
/// would), in the order they go out.
fn estops_to(app: &mut App) -> Vec<String> {
    let mut robots = Vec::new();
    while let Some(item) = app.outbox.take(Lane::Estop, app.now) {
        app.outbox.done(Lane::Estop, item.id, None, app.now);
        assert_eq!(item.command, Command::Mode(Mode::Estop));
        robots.push(item.robot);
    }
    robots
}

/// How many e-stops were waiting ([`estops_to`]).
fn estops_out(app: &mut App) -> usize {
    estops_to(app).len()
}

fn tick(app: &mut App, ms: u64) {
    app.apply(AppEvent::Tick { now: at(ms) });
}

fn latched(tick: u64) -> stoch_protocol::Status {
    let mut s = status(tick);
    s.mode = RobotMode::Estop;
    s.estop_latched = true;
    s
}

#[test]
fn an_unconfirmed_estop_goes_out_again_every_quarter_second_until_a_status_shows_the_latch() {
    let mut app = estopped();
    tick(&mut app, 100);
    assert_eq!(estops_out(&mut app), 0, "not before the retry period");
    assert!(!draw(&app, 120, 40).contains("E-STOP NOT CONFIRMED"));
    // A status still walking (sent before the e-stop arrived, or the e-stop was lost).
    app.apply(message("dog1", Message::Status(status(2)), 0.2));
    tick(&mut app, 250);
    assert_eq!(estops_out(&mut app), 1);
    assert!(
        last_log(&app).contains("not confirmed by dog1"),
        "{}",
        last_log(&app)
    );
    let screen = draw(&app, 120, 40);
    assert!(screen.contains("E-STOP NOT CONFIRMED: sent 2x"), "{screen}");
    tick(&mut app, 400);
    assert_eq!(estops_out(&mut app), 0);
    tick(&mut app, 500);
    assert_eq!(estops_out(&mut app), 1);
    // Another robot's latch confirms nothing.
    app.apply(message("dog2", Message::Status(latched(3)), 0.55));
    assert!(app.estop.is_some());
    app.apply(message("dog1", Message::Status(latched(3)), 0.6));
    assert!(app.estop.is_none());
    let confirmed = last_log(&app);
    assert!(
        confirmed.contains(
            "e-stop confirmed: dog1 reports it latched 0.60 s after it was asked, sent 3 times"
        ),
        "{confirmed}"
    );
    assert!(!draw(&app, 120, 40).contains("NOT CONFIRMED"));
    for ms in [750, 1000, 5000] {
        tick(&mut app, ms);
        assert_eq!(estops_out(&mut app), 0, "confirmed: no more at {ms} ms");
    }
}

#[test]
fn a_prompt_confirmation_sends_the_estop_once_and_never_shows_a_warning() {
    let mut app = driving("dog1");
    app.apply(AppEvent::Key(key(KeyCode::Esc)));
    app.apply(message("dog1", Message::Status(latched(2)), 0.03));
    assert!(app.estop.is_none());
    tick(&mut app, 300);
    tick(&mut app, 600);
    assert_eq!(estops_out(&mut app), 1);
    let confirmed = last_log(&app);
    assert!(
        confirmed.contains("e-stop confirmed: dog1 reports it latched 0.03 s")
            && !confirmed.contains("sent"),
        "{confirmed}"
    );
}

#[test]
fn asking_for_reset_ends_the_repeats_and_says_the_estop_was_not_confirmed() {
    let mut app = estopped();
    tick(&mut app, 250);
    assert_eq!(estops_out(&mut app), 1);
    app.apply(AppEvent::Key(key(KeyCode::Char('R'))));
    assert!(app.estop.is_none());
    let said = app
        .log
        .iter()
        .map(|(_, l)| l.text.clone())
        .find(|t| t.contains("NOT confirmed"))
        .expect("the log says the e-stop went unconfirmed");
    assert!(
        said.contains("after 2 send(s)") && said.contains("reset was asked for"),
        "{said}"
    );
    tick(&mut app, 500);
    tick(&mut app, 750);
    assert_eq!(estops_out(&mut app), 0, "the reset is not undone");
}

#[test]
fn a_reset_drops_a_repeat_still_waiting_for_a_busy_lane() {
    let mut app = driving("dog1");
    app.apply(AppEvent::Key(key(KeyCode::Char('x'))));
    // The first e-stop is stuck in its lane's publish; the repeat waits behind it.
    let stuck = app.outbox.take(Lane::Estop, app.now).expect("handed over");
    tick(&mut app, 250);
    let waiting = |app: &App| {
        app.outbox
            .queued()
            .filter(|o| o.command == Command::Mode(Mode::Estop))
            .count()
    };
    assert_eq!(waiting(&app), 1, "the repeat waits");
    app.apply(AppEvent::Key(key(KeyCode::Char('R'))));
    app.outbox.done(Lane::Estop, stuck.id, None, at(300));
    assert_eq!(waiting(&app), 0, "no e-stop follows the reset out");
    assert!(app
        .outbox
        .queued()
        .any(|o| o.command == Command::Mode(Mode::Reset)));
}

#[test]
fn stand_or_walk_asked_meanwhile_leave_the_estop_repeating() {
    let mut app = estopped();
    app.apply(AppEvent::Key(key(KeyCode::Char(' '))));
    app.apply(AppEvent::Key(key(KeyCode::Enter)));
    assert!(app.estop.is_some());
    assert!(
        last_log(&app).contains("the e-stop is still repeated"),
        "{}",
        last_log(&app)
    );
    tick(&mut app, 250);
    assert_eq!(estops_out(&mut app), 1);
    // The repeat discards nothing: the stand and walk asked after the first e-stop go out.
    let queued: Vec<_> = app.outbox.queued().map(|o| o.command.clone()).collect();
    assert!(queued.contains(&Command::Mode(Mode::Stand)), "{queued:?}");
    assert!(queued.contains(&Command::Mode(Mode::Walk)), "{queued:?}");
}

#[test]
fn a_second_press_counts_as_a_send_and_keeps_the_watch() {
    let mut app = driving("dog1");
    app.apply(AppEvent::Key(key(KeyCode::Char('x'))));
    tick(&mut app, 250);
    app.apply(AppEvent::Key(key(KeyCode::Char('x'))));
    let watch = app.estop.as_ref().expect("still watched");
    assert_eq!((watch.sends, watch.asked_at), (3, at(0)));
    assert!(draw(&app, 120, 40).contains("E-STOP NOT CONFIRMED: sent 3x"));
}

#[test]
fn quitting_with_an_unconfirmed_estop_asks_twice() {
    let mut app = driving("dog1");
    app.apply(AppEvent::Key(key(KeyCode::Char('x'))));
    assert!(app.apply(AppEvent::Key(key(KeyCode::Char('q')))).is_empty());
    assert!(!app.quit);
    assert!(
        last_log(&app).contains("press q again"),
        "{}",
        last_log(&app)
    );
    assert_eq!(
        app.apply(AppEvent::Key(key(KeyCode::Char('q')))),
        vec![Effect::Quit]
    );
    // The warning belongs to that e-stop: a later unconfirmed one warns again.
    let mut app = driving("dog1");
    app.apply(AppEvent::Key(key(KeyCode::Char('x'))));
    app.apply(AppEvent::Key(key(KeyCode::Char('q'))));
    app.apply(message("dog1", Message::Status(latched(2)), 0.05));
    app.apply(AppEvent::Key(key(KeyCode::Char('R'))));
    app.apply(AppEvent::Key(key(KeyCode::Char('x'))));
    assert!(app.apply(AppEvent::Key(key(KeyCode::Char('q')))).is_empty());
    assert!(!app.quit);
    // Once confirmed, one q is enough.
    let mut app = driving("dog1");
    app.apply(AppEvent::Key(key(KeyCode::Char('x'))));
    app.apply(message("dog1", Message::Status(latched(2)), 0.05));
    assert_eq!(
        app.apply(AppEvent::Key(key(KeyCode::Char('q')))),
        vec![Effect::Quit]
    );
}

#[test]
fn an_estop_before_the_only_robot_is_driven_drives_it_and_stops_it() {
    let mut app = App::new("laptop", None);
    app.apply(presence("dog1", true, 0.1));
    tick(&mut app, 200);
    assert_eq!(app.robot, None, "inside the settle time");
    let effects = app.apply(AppEvent::Key(key(KeyCode::Char('x'))));
    assert_eq!(effects, vec![Effect::SelectRobot("dog1".into())]);
    assert_eq!(app.robot.as_deref(), Some("dog1"));
    assert!(app.estop.is_some(), "repeated until confirmed");
    assert_eq!(estops_out(&mut app), 1);
}

#[test]
fn an_estop_with_several_robots_and_none_chosen_goes_to_each() {
    let mut app = App::new("laptop", None);
    app.apply(presence("dog1", true, 0.1));
    app.apply(presence("dog2", true, 0.12));
    app.apply(AppEvent::Key(key(KeyCode::Esc)));
    assert_eq!(
        estops_to(&mut app),
        vec!["dog1".to_string(), "dog2".to_string()]
    );
    assert!(
        last_log(&app).contains("cannot be confirmed here"),
        "{}",
        last_log(&app)
    );
}

#[test]
fn a_pad_lost_while_the_estop_is_repeated_sends_no_stand() {
    let mut app = driving("dog1");
    let pad = PadState {
        connected: true,
        ..PadState::default()
    };
    app.apply(AppEvent::Gamepad {
        state: pad,
        at: at(20),
    });
    app.apply(AppEvent::Key(key(KeyCode::Char('x'))));
    app.apply(AppEvent::Gamepad {
        state: PadState::DISCONNECTED,
        at: at(40),
    });
    assert!(app.estop.is_some(), "the e-stop is still repeated");
    assert!(
        app.outbox
            .queued()
            .all(|o| o.command != Command::Mode(Mode::Stand)),
        "no stand follows the e-stop"
    );
}

#[test]
fn switching_robots_keeps_the_pending_estop_and_says_it_went_unconfirmed() {
    let mut app = driving("dog1");
    app.apply(AppEvent::Key(key(KeyCode::Char('x'))));
    app.apply(presence("dog2", true, 0.05));
    app.apply(AppEvent::Key(key(KeyCode::Char('o'))));
    app.apply(AppEvent::Key(key(KeyCode::Down)));
    app.apply(AppEvent::Key(key(KeyCode::Enter)));
    assert_eq!(app.robot.as_deref(), Some("dog2"));
    assert!(app.estop.is_none());
    // dog2's e-stop waits beside dog1's, which it does not replace.
    app.apply(AppEvent::Key(key(KeyCode::Char('x'))));
    let pending: Vec<_> = app.outbox.queued().collect();
    let estops: Vec<&str> = pending
        .iter()
        .filter(|o| o.command == Command::Mode(Mode::Estop))
        .map(|o| o.robot.as_str())
        .collect();
    assert_eq!(estops, vec!["dog1", "dog2"], "{pending:?}");
    assert!(
        app.log
            .iter()
            .any(|(_, l)| l.text.contains("e-stop of dog1 NOT confirmed")
                && l.text.contains("robot dog2 is driven now")),
        "the log says so"
    );
}

/// The race the repeats cover: the robot's command subscriber reaches the dashboard's session
/// only after the first e-stop went out, which zenoh then delivers to nobody and reports as sent.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_estop_put_before_the_robot_listens_is_repeated_and_arrives() {
    let robot_id = unique_robot("estop-late");
    let keys = Keys::new(&robot_id).expect("robot id");
    let endpoint = free_endpoint();
    let robot_config =
        stoch_test_support::zenoh_config("peer", std::slice::from_ref(&endpoint), &[]);
    let robot = zenoh::open(robot_config).await.expect("robot session");
    let _token = robot
        .liveliness()
        .declare_token(keys.alive())
        .await
        .expect("token");
    let session = operator_session(&[&endpoint])
        .open()
        .await
        .expect("operator session");
    stoch_operator::link::find_robot(
        &session,
        Some(&robot_id),
        Duration::from_secs(10),
        Duration::ZERO,
    )
    .await
    .expect("the robot's token is seen");

    let (lanes, mut reports) = spawn_lanes(&session, "laptop");
    let mut app = driving(&robot_id);
    app.apply(AppEvent::Key(key(KeyCode::Char('x'))));
    lanes.pump(&mut app.outbox, app.now);
    let done = tokio::time::timeout(Duration::from_secs(10), reports.recv())
        .await
        .expect("the lane reports within 10 s")
        .expect("lane open");
    assert_eq!(
        (done.lane, done.error.as_deref()),
        (Lane::Estop, None),
        "zenoh says sent"
    );
    app.apply(AppEvent::Published { done, at: at(5) });

    // Only now does the robot listen; wait until the dashboard's session knows it.
    let (tx, mut rx) = mpsc::unbounded_channel();
    let mode_key = keys.cmd(CommandKind::Mode);
    let _subscriber = robot
        .declare_subscriber(mode_key.clone())
        .callback(move |sample| {
            let enc = sample.encoding().to_string();
            let bytes = sample.payload().to_bytes();
            let key = sample.key_expr().as_str().to_string();
            let _ = tx.send(decode_command_at(&key, Some(&enc), &bytes));
        })
        .await
        .expect("subscriber");
    let deadline = tokio::time::Instant::now() + Duration::from_secs(10);
    let matched = stoch_operator::link::wait_for_subscriber(&session, &mode_key, deadline)
        .await
        .expect("matching");
    assert!(
        matched.is_some(),
        "the robot's subscriber reaches the session"
    );
    assert!(rx.try_recv().is_err(), "the first e-stop reached nobody");

    tick(&mut app, 250);
    lanes.pump(&mut app.outbox, app.now);
    let got = tokio::time::timeout(Duration::from_secs(10), rx.recv())
        .await
        .expect("the repeated e-stop arrives within 10 s")
        .expect("subscriber open");
    assert_eq!(got.expect("decodes"), Command::Mode(Mode::Estop));
    app.apply(message(&robot_id, Message::Status(latched(9)), 0.3));
    assert!(app.estop.is_none(), "the latch confirms it");

    drop(lanes);
    let _ = session.close().await;
    let _ = robot.close().await;
}
