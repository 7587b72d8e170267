//! Restarts: the robot (peer to peer) and the router. The other side reconnects by itself:
//! a `stoch-operator watch` process receives telemetry again, and the heartbeats of a
//! `stoch-operator hold` process reach the robot again (watchdog ok for that operator).

use std::time::{Duration, Instant};

use serde_json::Value;
use stoch_tests::procs::Line;
use stoch_tests::{
    free_port, unique_id, OperatorProc, Proc, RobotNet, RobotProc, RobotSpec, Router, TIMEOUT,
};

use super::common::secs;

/// One line of `watch --json`: its topic and message.
fn parse(line: &Line) -> (String, Value) {
    let v: Value = serde_json::from_str(&line.text)
        .unwrap_or_else(|e| panic!("watch --json printed {:?}: {e}", line.text));
    (
        v["topic"].as_str().unwrap_or_default().to_string(),
        v["message"].clone(),
    )
}

/// `watch --json status loop` on the robot, and `hold` as a fresh operator.
fn watch_and_hold(net: RobotNet, robot: &str) -> (Proc, Proc, String) {
    let watch = OperatorProc::new(net, robot)
        .args(&["watch", "--json", "status", "loop"])
        .spawn();
    let operator = unique_id("op");
    let hold = OperatorProc::hold(net, robot, &operator, false);
    (watch, hold, operator)
}

/// The first status line that arrives after `after` and shows the watchdog ok for `operator`.
fn followed_after(watch: &Proc, after: Instant, operator: &str) -> Line {
    let what = format!("status with watchdog ok for {operator}");
    watch.line(TIMEOUT, &what, |line| {
        let (topic, m) = parse(line);
        line.at > after
            && topic == "status"
            && m["watchdog"] == "ok"
            && m["active_operator"] == operator
    })
}

/// The `ticks` of the next loop-health line.
fn next_ticks(watch: &Proc) -> u64 {
    let line = watch.line(TIMEOUT, "with loop health", |l| {
        parse(l).0 == "telemetry/loop"
    });
    parse(&line).1["ticks"]
        .as_u64()
        .expect("ticks is an integer")
}

#[test]
fn robot_restarted_operator_side_resumes_by_itself() {
    let spec = RobotSpec::peer(&unique_id("restart-robot"));
    let mut robot = RobotProc::start(spec.clone());
    let (watch, _hold, operator) = watch_and_hold(spec.net, &spec.id);
    followed_after(&watch, Instant::now() - TIMEOUT, &operator);
    let exit = robot.stop();
    assert!(exit.success(), "the robot exits 0 on SIGTERM: {exit}");
    let gone_at = Instant::now();
    let robot = RobotProc::start(spec);
    // Anything printed from now on comes from the new process on the same port.
    let back = followed_after(&watch, gone_at, &operator);
    eprintln!(
        "robot restart: followed again {:.1} s after",
        secs(gone_at, back.at)
    );
    next_ticks(&watch);
    drop(robot);
}

#[test]
fn router_restarted_robot_and_operators_reconnect_by_themselves() {
    let mut router = Router::open();
    let spec = RobotSpec::client(&unique_id("restart-router"), router.port());
    let mut robot = RobotProc::start(spec.clone());
    let (watch, _hold, operator) = watch_and_hold(spec.net, &spec.id);
    followed_after(&watch, Instant::now() - TIMEOUT, &operator);
    let ticks_before = next_ticks(&watch);
    router.close();
    let closed_at = Instant::now();
    // Everything went through the router: nothing arrives while it is down.
    let quiet_from = closed_at + Duration::from_millis(300);
    while let Some(line) = watch.next_line(closed_at + Duration::from_millis(1500)) {
        assert!(
            line.at < quiet_from,
            "with the router down, watch printed {}",
            line.text
        );
    }
    router.reopen();
    let reopened_at = Instant::now();
    let back = followed_after(&watch, reopened_at, &operator);
    eprintln!(
        "router restart: followed again {:.1} s after",
        secs(reopened_at, back.at)
    );
    let ticks_after = next_ticks(&watch);
    assert!(
        ticks_after > ticks_before,
        "the same robot went on: {ticks_before} → {ticks_after}"
    );
    assert!(
        robot.proc.running(),
        "the robot did not exit when the router went away"
    );
    let exit = robot.stop();
    assert!(exit.success(), "{exit}");
}

#[test]
fn a_client_robot_started_before_its_router_keeps_trying_then_connects() {
    let port = free_port();
    let spec = RobotSpec::client(&unique_id("router-late"), port);
    let mut robot = RobotProc::start(spec);
    let deadline = Instant::now() + TIMEOUT;
    while !robot
        .proc
        .stderr_text()
        .contains("cannot reach a zenoh router")
    {
        assert!(robot.proc.running(), "the robot exited instead of retrying");
        assert!(Instant::now() < deadline, "no retry line from the robot");
        std::thread::sleep(Duration::from_millis(50));
    }
    let _router = Router::open_on(port);
    // observe() waits for the robot's liveliness token through the router.
    let _session = robot.observe();
    assert!(robot
        .proc
        .stderr_text()
        .contains("reached the zenoh router"));
    assert!(
        robot.stop().success(),
        "SIGTERM: it sits, relaxes and exits 0"
    );
}

#[test]
fn a_client_robot_waiting_for_its_router_stops_cleanly_on_sigterm() {
    let spec = RobotSpec::client(&unique_id("router-never"), free_port());
    let mut robot = RobotProc::start(spec);
    let deadline = Instant::now() + TIMEOUT;
    while !robot
        .proc
        .stderr_text()
        .contains("cannot reach a zenoh router")
    {
        assert!(Instant::now() < deadline, "no retry line from the robot");
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(robot.stop().success(), "SIGTERM while it waits: exit 0");
    assert!(robot.proc.stderr_text().contains("while starting"));
}
