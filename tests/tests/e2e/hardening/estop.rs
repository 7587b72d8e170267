//! `estop` followed by another mode command before the next tick, counted over many trials:
//! from one session, from two sessions at once, and inside a flood of `stand`.
//!
//! Each trial ends with a marker setpoint sent after the racing commands from the e-stop's own
//! session; the first status showing the marker was produced after the e-stop's tick, so its
//! mode says whether the e-stop took effect (it is latched until `reset`) with no time window.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use stoch_protocol::{Command, Keys, Mode, RobotMode, Status};
use stoch_tests::wait::send;
use stoch_tests::{unique_id, Feed, RobotProc, RobotSpec, TIMEOUT};
use zenoh::Session;

/// A distinct frequency per trial, so its status cannot be an older one.
fn marker(trial: usize) -> f64 {
    0.5 + (trial % 40) as f64 * 0.05
}

fn status_with_marker(feed: &Feed, trial: usize) -> Status {
    let frequency = marker(trial);
    feed.status_until(TIMEOUT, "the trial's marker in force", |s| {
        s.frequency_hz == frequency
    })
    .1
}

/// Resets and waits until the robot is relaxed again, with another marker.
fn reset(session: &Session, keys: &Keys, feed: &Feed, trial: usize) {
    send(session, keys, &Command::Mode(Mode::Reset));
    send(session, keys, &Command::Frequency(marker(trial + 1)));
    let status = status_with_marker(feed, trial + 1);
    // Relaxed, or standing again when a flood of `stand` follows the reset.
    assert_ne!(status.mode, RobotMode::Estop, "reset left {status:?}");
}

/// Runs `trials` races; `race` sends the racing commands; returns how many e-stops were lost.
fn count_lost(
    robot: &RobotProc,
    trials: usize,
    race: impl Fn(&Session, &Keys),
) -> (usize, Session) {
    let session = robot.observe();
    let feed = Feed::status(&session, &robot.keys);
    let mut lost = 0;
    for trial in (0..trials * 2).step_by(2) {
        race(&session, &robot.keys);
        send(&session, &robot.keys, &Command::Frequency(marker(trial)));
        let status = status_with_marker(&feed, trial);
        if status.mode == RobotMode::Estop {
            reset(&session, &robot.keys, &feed, trial);
        } else {
            lost += 1;
        }
    }
    (lost, session)
}

#[test]
fn estop_then_stand_from_one_session_is_never_lost() {
    let robot = RobotProc::start(RobotSpec::peer(&unique_id("estop-one")));
    let (lost, _) = count_lost(&robot, 20, |session, keys| {
        send(session, keys, &Command::Mode(Mode::Estop));
        send(session, keys, &Command::Mode(Mode::Stand));
    });
    eprintln!("e-stop then stand, one session: {lost} lost of 20");
    assert_eq!(lost, 0, "e-stops lost of 20");
}

#[test]
fn estop_and_stand_from_two_sessions_at_once_is_never_lost() {
    let robot = RobotProc::start(RobotSpec::peer(&unique_id("estop-two")));
    let other = robot.observe();
    let keys = robot.keys.clone();
    let (lost, _) = count_lost(&robot, 20, |session, keys_a| {
        std::thread::scope(|scope| {
            scope.spawn(|| send(&other, &keys, &Command::Mode(Mode::Stand)));
            send(session, keys_a, &Command::Mode(Mode::Estop));
        });
    });
    eprintln!("e-stop and stand from two sessions: {lost} lost of 20");
    assert_eq!(lost, 0, "e-stops lost of 20");
}

#[test]
fn an_estop_during_a_flood_of_stand_is_never_lost() {
    let robot = RobotProc::start(RobotSpec::peer(&unique_id("estop-flood")));
    let flooder = robot.observe();
    let keys = robot.keys.clone();
    let stop = Arc::new(AtomicBool::new(false));
    let flood_stop = stop.clone();
    let flood = std::thread::spawn(move || {
        let mut sent = 0u64;
        while !flood_stop.load(Ordering::Relaxed) {
            send(&flooder, &keys, &Command::Mode(Mode::Stand));
            sent += 1;
        }
        sent
    });
    std::thread::sleep(Duration::from_millis(100));
    let (lost, _) = count_lost(&robot, 10, |session, keys| {
        send(session, keys, &Command::Mode(Mode::Estop));
    });
    stop.store(true, Ordering::Relaxed);
    let sent = flood.join().expect("the flood thread");
    eprintln!("e-stop inside a flood of {sent} stand commands: {lost} lost of 10");
    assert_eq!(lost, 0, "e-stops lost of 10");
}
