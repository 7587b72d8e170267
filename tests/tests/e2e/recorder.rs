//! The flight recorder across processes: `stoch-operator fetch-recording` gets the robot's last
//! minute and `stoch-robot replay` reproduces it bit for bit; an e-stop and SIGTERM each leave a
//! file in the robot's `--recorder-dir` that replays too.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use stoch_protocol::RobotMode;
use stoch_tests::wait::Feed;
use stoch_tests::{unique_id, OperatorProc, RobotProc, RobotSpec, TIMEOUT};

/// `stoch-robot replay FILE` exits 0 and says every output reproduced.
fn replays(file: &Path) {
    let out = Command::new(stoch_tests::bins::robot())
        .arg("replay")
        .arg(file)
        .output()
        .expect("stoch-robot replay runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && stdout.contains("every output reproduced bit for bit"),
        "replay {}: {out:?}",
        file.display()
    );
}

/// Waits until the robot's folder holds a recording whose name ends with `-<reason>.stochrec`.
fn wait_for_file(dir: &Path, reason: &str) -> PathBuf {
    let suffix = format!("-{reason}.stochrec");
    let deadline = Instant::now() + TIMEOUT;
    loop {
        let found = std::fs::read_dir(dir)
            .expect("the recorder folder")
            .map(|e| e.expect("an entry").path())
            .find(|p| p.to_string_lossy().ends_with(&suffix));
        if let Some(path) = found {
            return path;
        }
        assert!(
            Instant::now() < deadline,
            "no {reason} recording in {}",
            dir.display()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[test]
fn fetched_estop_and_shutdown_recordings_replay_bit_for_bit() {
    let mut robot = RobotProc::start(RobotSpec::peer(&unique_id("recorder")));
    let net = robot.spec.net;
    let session = robot.observe();
    let status = Feed::status(&session, &robot.keys);
    status.status_until(TIMEOUT, "a first status", |_| true);

    let out_dir = tempfile::tempdir().expect("a folder");
    let fetched = out_dir.path().join("fetched.stochrec");
    let fetch = OperatorProc::new(net, robot.id())
        .args(&["fetch-recording", "--out"])
        .args(&[&fetched.to_string_lossy()])
        .run(TIMEOUT);
    assert!(fetch.status.success(), "{fetch:?}");
    assert!(fetch.stdout.contains("flight recording"), "{fetch:?}");
    replays(&fetched);
    let kept = wait_for_file(robot.recordings.path(), "request");
    replays(&kept);

    let estop = OperatorProc::new(net, robot.id())
        .args(&["send", "mode", "estop", "--timeout", "10"])
        .run(TIMEOUT);
    assert!(estop.status.success(), "{estop:?}");
    status.status_until(TIMEOUT, "e-stopped", |s| s.mode == RobotMode::Estop);
    replays(&wait_for_file(robot.recordings.path(), "estop"));

    assert!(robot.stop().success(), "the robot exits 0 on SIGTERM");
    replays(&wait_for_file(robot.recordings.path(), "shutdown"));
}
