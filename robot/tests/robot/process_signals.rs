//! The `stoch-robot` binary as a process: every catchable terminating signal (SIGTERM, SIGINT,
//! SIGHUP, SIGQUIT) makes it sit, relax and exit 0, leaving the flight recording of its last
//! minute in `--recorder-dir`.

use crate::zenoh_support::*;
use std::process::{Command as Process, Stdio};
use std::time::{Duration, Instant};
use stoch_protocol::status::{Event, EventKind, RobotMode, Status};
use stoch_protocol::{Command, Heartbeat, Keys, Mode, WireMessage};
use zenoh::Wait;

fn decode<T: WireMessage>(sample: &zenoh::sample::Sample) -> T {
    T::decode(
        Some(&sample.encoding().to_string()),
        &sample.payload().to_bytes(),
    )
    .expect("decodes")
}

#[test]
fn sigterm_sits_relaxes_and_exits_zero() {
    signal_sits_relaxes_and_exits_zero(libc::SIGTERM, "sigterm");
}

/// What an SSH logout sends to a robot started by hand.
#[test]
fn sighup_sits_relaxes_and_exits_zero() {
    signal_sits_relaxes_and_exits_zero(libc::SIGHUP, "sighup");
}

#[test]
fn sigquit_sits_relaxes_and_exits_zero() {
    signal_sits_relaxes_and_exits_zero(libc::SIGQUIT, "sigquit");
}

#[test]
fn sigint_sits_relaxes_and_exits_zero() {
    signal_sits_relaxes_and_exits_zero(libc::SIGINT, "sigint");
}

fn signal_sits_relaxes_and_exits_zero(signal: i32, name: &str) {
    let port = free_port();
    let id = unique_id(name);
    let recordings = tempfile::tempdir().expect("a folder");
    let mut child = Process::new(env!("CARGO_BIN_EXE_stoch-robot"))
        .args([
            "--sim",
            "--no-realtime",
            "--robot-id",
            &id,
            "--listen",
            &format!("tcp/127.0.0.1:{port}"),
            "--recorder-dir",
        ])
        .arg(recordings.path())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the robot binary starts");
    let session = client(port);
    let keys = Keys::new(&id).expect("id");
    wait_for_robot(&session, &keys);
    let status = session
        .declare_subscriber(keys.status())
        .wait()
        .expect("subscribe");
    let events = session
        .declare_subscriber(keys.events())
        .wait()
        .expect("subscribe");
    let heartbeat = |seq| {
        send(
            &session,
            &keys,
            &Command::Heartbeat(Heartbeat {
                operator: "test".into(),
                seq,
            }),
        )
    };
    heartbeat(0);
    send(&session, &keys, &Command::Mode(Mode::Stand));
    let deadline = Instant::now() + TIMEOUT;
    let mut seq = 1;
    loop {
        assert!(Instant::now() < deadline, "the robot never stood");
        heartbeat(seq);
        seq += 1;
        let sample = status.recv_timeout(TIMEOUT).expect("open").expect("status");
        if decode::<Status>(&sample).mode == RobotMode::Stand {
            break;
        }
    }
    // SAFETY: kill with a valid pid of our own child.
    unsafe { libc::kill(child.id() as i32, signal) };
    let mut modes = Vec::new();
    let deadline = Instant::now() + TIMEOUT;
    while Instant::now() < deadline && !modes.contains(&"relax".to_string()) {
        if let Ok(Some(sample)) = events.recv_timeout(Duration::from_millis(200)) {
            let event: Event = decode(&sample);
            if event.kind == EventKind::Mode {
                modes.push(
                    event
                        .message
                        .split(" → ")
                        .nth(1)
                        .and_then(|m| m.split(' ').next())
                        .unwrap_or("")
                        .to_string(),
                );
            }
        }
    }
    // (The stand event may still be in flight from before the signal.)
    assert!(
        modes.ends_with(&["sit".to_string(), "relax".to_string()]),
        "it sat down, then relaxed: {modes:?}"
    );
    let deadline = Instant::now() + TIMEOUT;
    let exit = loop {
        if let Some(exit) = child.try_wait().expect("wait") {
            break exit;
        }
        assert!(Instant::now() < deadline, "the robot did not exit");
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(exit.success(), "{name}: exit status {exit}");
    shutdown_recording_replays(recordings.path(), name);
}

/// The robot wrote one recording as it stopped, and it replays bit for bit, ending relaxed.
fn shutdown_recording_replays(dir: &std::path::Path, name: &str) {
    let files: Vec<_> = std::fs::read_dir(dir)
        .expect("the recorder folder")
        .map(|e| e.expect("an entry").path())
        .collect();
    assert_eq!(files.len(), 1, "{name}: {files:?}");
    assert!(files[0].to_string_lossy().ends_with("-shutdown.stochrec"));
    let bytes = std::fs::read(&files[0]).expect("reads");
    let recording = stoch_robot::recorder::format::decode(&bytes).expect("a recording");
    let last = recording.frames.last().expect("frames");
    assert_eq!(last.result.mode, RobotMode::Relax);
    assert!(
        !last.result.running,
        "the last tick is the one that ended the loop"
    );
    let report = stoch_robot::recorder::replay::replay(&recording).expect("replays");
    assert_eq!(report.difference, None, "{name}");
}
