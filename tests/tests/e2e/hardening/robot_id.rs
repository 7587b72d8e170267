//! Two robots with one id: the second refuses to start and says why, or with
//! `--wait-if-id-taken` waits until the first has left and then takes its place.

use std::time::{Duration, Instant};

use stoch_tests::wait::TokenWatch;
use stoch_tests::{unique_id, RobotProc, RobotSpec, Router, TIMEOUT};

#[test]
fn a_second_robot_with_a_taken_id_refuses_to_start() {
    let router = Router::open();
    let id = unique_id("dup");
    let first = RobotProc::start(RobotSpec::client(&id, router.port()));
    let _seen = first.observe();
    let mut second = RobotProc::start(RobotSpec::client(&id, router.port()));
    let exit = second.proc.wait_exit(TIMEOUT);
    assert!(!exit.success(), "the second robot exited {exit}");
    let stderr = second.proc.stderr_text();
    assert!(
        stderr.contains(&format!(
            "another robot with id {id} is already on the network"
        )),
        "it says why: {stderr}"
    );
}

#[test]
fn with_wait_if_id_taken_it_waits_for_the_first_to_leave() {
    let router = Router::open();
    let id = unique_id("dup-wait");
    let mut first = RobotProc::start(RobotSpec::client(&id, router.port()));
    let session = first.observe();
    let alive = TokenWatch::new(&session, &first.keys.alive());
    alive.until(TIMEOUT, true);
    let mut second =
        RobotProc::start(RobotSpec::client(&id, router.port()).with_args(&["--wait-if-id-taken"]));
    let deadline = Instant::now() + TIMEOUT;
    while !second
        .proc
        .stderr_text()
        .contains("waiting for it to leave")
    {
        assert!(
            Instant::now() < deadline,
            "the second robot never said it waits"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(second.proc.running(), "the second robot waits");
    assert!(first.stop().success());
    alive.until(TIMEOUT, false);
    // The second one takes the id over.
    alive.until(TIMEOUT, true);
    assert!(second.proc.running());
    assert!(second.stop().success());
}
