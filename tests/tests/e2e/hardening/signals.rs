//! The operator's long-running subcommands end cleanly on a signal: `watch` and `record` exit
//! 0 on SIGTERM and SIGHUP (a recording is finished, not cut off), as they do at `--count`.

use stoch_tests::{unique_id, OperatorProc, RobotProc, RobotSpec, TIMEOUT};

fn stops_with_exit_zero(signal: i32, name: &str) {
    let robot = RobotProc::start(RobotSpec::peer(&unique_id(name)));
    let _seen = robot.observe();
    let watch = OperatorProc::new(robot.spec.net, robot.id())
        .args(&["watch", "status"])
        .spawn();
    // A line printed means the subscription (and the signal handler before it) is in place.
    watch.line(TIMEOUT, "a status line", |l| l.text.contains("status"));
    watch.signal(signal);
    let mut watch = watch;
    let exit = watch.wait_exit(TIMEOUT);
    assert!(exit.success(), "watch after {name}: {exit}");

    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("run.mcap");
    let file_arg = file.to_string_lossy().into_owned();
    let mut record = OperatorProc::new(robot.spec.net, robot.id())
        .args(&["record", "--out", &file_arg])
        .spawn();
    let deadline = std::time::Instant::now() + TIMEOUT;
    while std::fs::metadata(&file).map_or(0, |m| m.len()) < 4096 {
        assert!(std::time::Instant::now() < deadline, "record wrote nothing");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    record.signal(signal);
    let exit = record.wait_exit(TIMEOUT);
    assert!(exit.success(), "record after {name}: {exit}");
    let bytes = std::fs::read(&file).expect("the recording");
    // A finished MCAP ends with its magic; a cut-off one does not.
    assert!(
        bytes.ends_with(b"\x89MCAP0\r\n"),
        "the recording is finished after {name}"
    );
}

#[test]
fn watch_and_record_exit_zero_on_sigterm() {
    stops_with_exit_zero(libc::SIGTERM, "op-sigterm");
}

#[test]
fn watch_and_record_exit_zero_on_sighup() {
    stops_with_exit_zero(libc::SIGHUP, "op-sighup");
}
