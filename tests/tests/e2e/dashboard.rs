//! The dashboard as a person runs it: `stoch-operator` in a pseudo-terminal (keys written to
//! it, the screen's bytes drained so that it never blocks on output), against real robots.
//!
//! - A dashboard whose event loop is frozen (the test-only key `Z`, armed by
//!   `STOCH_OPERATOR_TEST_FREEZE=1`; the process, its zenoh session and its token live on)
//!   stops heartbeating, and the robot's watchdog stands the robot.
//! - With two robots present and none named, the dashboard drives neither (no operator token,
//!   no heartbeat to either) until one is chosen with the keys.
//!
//! Every wait is on state (a status, a token, bytes on the screen) with a deadline.

use std::fs::File;
use std::io::{Read, Write};
use std::os::fd::{FromRawFd, OwnedFd};
use std::os::unix::process::CommandExt;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use stoch_protocol::{decode, Command as Cmd, Keys, RobotMode, Watchdog};
use stoch_tests::net::{endpoint, listening_session};
use stoch_tests::wait::{Feed, TokenWatch};
use stoch_tests::{free_port, unique_id, RobotProc, RobotSpec, TIMEOUT};
use zenoh::Wait;

use super::common::{fast_safety, walking_for};

const NO_SCOUTING: &str =
    "{ scouting: { multicast: { enabled: false }, gossip: { enabled: false } } }";

/// `stoch-operator` on the slave side of a pseudo-terminal (120x40), killed when dropped.
struct PtyDashboard {
    child: Child,
    master: File,
    screen: Arc<Mutex<Vec<u8>>>,
    _files: Vec<tempfile::NamedTempFile>,
}

impl PtyDashboard {
    /// Starts `stoch-operator <common flags> dashboard` with the test hook armed.
    fn spawn(connect: &[String], operator: &str, robot: Option<&str>) -> PtyDashboard {
        let config = tempfile::Builder::new()
            .suffix(".json5")
            .tempfile()
            .expect("a temporary zenoh configuration");
        std::fs::write(config.path(), NO_SCOUTING).expect("write the configuration");
        let log = tempfile::NamedTempFile::new().expect("a temporary log file");
        let mut args: Vec<String> = vec!["--zenoh-config".into()];
        args.push(config.path().to_string_lossy().into_owned());
        args.extend(["--mode".into(), "peer".into()]);
        for c in connect {
            args.extend(["--connect".into(), c.clone()]);
        }
        args.extend(["--operator".into(), operator.into()]);
        args.extend([
            "--log-file".into(),
            log.path().to_string_lossy().into_owned(),
        ]);
        if let Some(r) = robot {
            args.extend(["--robot".into(), r.into()]);
        }
        args.push("dashboard".into());
        let (master, slave) = open_pty(120, 40);
        let stdio = |fd: &OwnedFd| Stdio::from(fd.try_clone().expect("dup the pty slave"));
        let mut command = Command::new(stoch_tests::bins::operator());
        command
            .args(&args)
            .env("STOCH_OPERATOR_TEST_FREEZE", "1")
            .env("TERM", "xterm-256color")
            .stdin(stdio(&slave))
            .stdout(stdio(&slave))
            .stderr(stdio(&slave));
        // SAFETY: only async-signal-safe calls between fork and exec: a new session whose
        // controlling terminal is the pty (standard input), as a terminal emulator does.
        unsafe {
            command.pre_exec(|| {
                if libc::setsid() < 0 || libc::ioctl(0, libc::TIOCSCTTY, 0) < 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
        let child = command
            .spawn()
            .unwrap_or_else(|e| panic!("stoch-operator starts in a pty ({args:?}): {e}"));
        drop(slave);
        let master = File::from(master);
        let screen = Arc::new(Mutex::new(Vec::new()));
        let (mut reader, sink) = (
            master.try_clone().expect("dup the pty master"),
            screen.clone(),
        );
        std::thread::spawn(move || {
            let mut chunk = [0u8; 8192];
            while let Ok(n @ 1..) = reader.read(&mut chunk) {
                sink.lock().expect("screen").extend_from_slice(&chunk[..n]);
            }
        });
        PtyDashboard {
            child,
            master,
            screen,
            _files: vec![config, log],
        }
    }

    /// Types `bytes` (e.g. `b"\r"` for Enter, `b"\x1b[B"` for Down).
    fn keys(&mut self, bytes: &[u8]) {
        self.master.write_all(bytes).expect("write to the pty");
        self.master.flush().expect("flush the pty");
    }

    /// Waits until `text` has been drawn (it is drawn as one run: one style, one row).
    fn until_drawn(&self, text: &str) {
        let deadline = Instant::now() + TIMEOUT;
        loop {
            let screen = self.screen.lock().expect("screen");
            if String::from_utf8_lossy(&screen).contains(text) {
                return;
            }
            let shown = String::from_utf8_lossy(&screen).into_owned();
            drop(screen);
            assert!(
                Instant::now() < deadline,
                "the dashboard did not draw {text:?} within {TIMEOUT:?}; it drew:\n{shown}"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    fn running(&mut self) -> bool {
        matches!(self.child.try_wait(), Ok(None))
    }
}

impl Drop for PtyDashboard {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A pseudo-terminal of `cols` x `rows`: (master, slave).
fn open_pty(cols: u16, rows: u16) -> (OwnedFd, OwnedFd) {
    let (mut master, mut slave) = (-1, -1);
    let size = libc::winsize {
        ws_row: rows,
        ws_col: cols,
        ws_xpixel: 0,
        ws_ypixel: 0,
    };
    // SAFETY: openpty writes two descriptors, which are owned from here on.
    let rc = unsafe {
        libc::openpty(
            &mut master,
            &mut slave,
            std::ptr::null_mut(),
            std::ptr::null(),
            &size,
        )
    };
    assert_eq!(rc, 0, "openpty: {}", std::io::Error::last_os_error());
    // SAFETY: both are fresh descriptors from openpty, owned by nothing else.
    unsafe { (OwnedFd::from_raw_fd(master), OwnedFd::from_raw_fd(slave)) }
}

/// Heartbeats to any robot, as seen by a session the dashboard connects to directly.
fn heartbeats(
    session: &zenoh::Session,
) -> zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>> {
    session
        .declare_subscriber("stoch/*/cmd/heartbeat")
        .wait()
        .expect("heartbeat subscriber")
}

/// The robot id and operator of one received heartbeat.
fn heartbeat_of(sample: &zenoh::sample::Sample) -> (String, String) {
    let key = sample.key_expr().as_str();
    let encoding = sample.encoding().to_string();
    let robot = key.split('/').nth(1).unwrap_or_default().to_string();
    match decode(key, Some(&encoding), &sample.payload().to_bytes()) {
        Ok(stoch_protocol::Message::Command(Cmd::Heartbeat(h))) => (robot, h.operator),
        other => panic!("not a heartbeat on {key}: {other:?}"),
    }
}

#[test]
fn a_frozen_dashboard_loop_stops_its_heartbeats_and_the_robot_stands() {
    let robot =
        RobotProc::start(RobotSpec::peer(&unique_id("dash-freeze")).with_config(&fast_safety()));
    let session = robot.observe();
    let status = Feed::status(&session, &robot.keys);
    let operator = unique_id("dash-op");
    let port = free_port();
    let listener = listening_session(port);
    let token = TokenWatch::new(&listener, &robot.keys.operator(&operator).expect("id"));
    let connect = [robot.spec.net.endpoint(), endpoint(port)];
    let mut dashboard = PtyDashboard::spawn(&connect, &operator, Some(robot.id()));
    token.until(TIMEOUT, true);
    status.status_until(TIMEOUT, "following the dashboard", |s| {
        s.watchdog == Watchdog::Ok && s.active_operator.as_deref() == Some(operator.as_str())
    });
    dashboard.keys(b"\r");
    status.status_until(TIMEOUT, "walking for the dashboard", walking_for(&operator));
    let beats = heartbeats(&listener);
    beats
        .recv_timeout(TIMEOUT)
        .expect("subscriber open")
        .expect("a heartbeat while the loop turns");
    dashboard.keys(b"Z");
    let frozen_at = Instant::now();
    let (stand_at, _) = status.status_until(TIMEOUT, "the watchdog's stand stage", |s| {
        s.watchdog == Watchdog::OperatorLostStand
    });
    status.status_until(TIMEOUT, "standing", |s| s.mode == RobotMode::Stand);
    // The heartbeats stayed stopped: one arriving would have renewed the lease, and the robot
    // would not reach the sit stage, `sit_after_s` later.
    status.status_until(TIMEOUT, "the watchdog's sit stage", |s| {
        s.watchdog == Watchdog::OperatorLostSit
    });
    // Not the whole process: it still runs, and its token never went away.
    assert!(
        dashboard.running(),
        "the dashboard process is still running"
    );
    assert!(
        token.next(Instant::now()).is_none(),
        "the operator token stayed while the loop was frozen"
    );
    eprintln!(
        "frozen loop: stand stage {:.2} s after the freeze key",
        stand_at.saturating_duration_since(frozen_at).as_secs_f64()
    );
}

#[test]
fn with_two_robots_and_none_named_the_dashboard_drives_neither_until_one_is_chosen() {
    // Ids sort a before b, as the dashboard's robot list does.
    let a = RobotProc::start(RobotSpec::peer(&unique_id("dash-a")));
    let b = RobotProc::start(RobotSpec::peer(&unique_id("dash-b")));
    let (session_a, session_b) = (a.observe(), b.observe());
    let operator = unique_id("dash-op");
    let port = free_port();
    let listener = listening_session(port);
    let token_key = |keys: &Keys| keys.operator(&operator).expect("id");
    let token_a = TokenWatch::new(&listener, &token_key(&a.keys));
    let token_b = TokenWatch::new(&listener, &token_key(&b.keys));
    let beats = heartbeats(&listener);
    let connect = [a.spec.net.endpoint(), b.spec.net.endpoint(), endpoint(port)];
    let mut dashboard = PtyDashboard::spawn(&connect, &operator, None);
    // It has seen both and waits for a choice, with the list open.
    dashboard.until_drawn("2 robots: choose one");
    // Neither robot follows it: both show no operator in their status.
    for (session, robot) in [(&session_a, &a), (&session_b, &b)] {
        let status = Feed::status(session, &robot.keys);
        status.status_until(TIMEOUT, "a status with no operator", |s| {
            s.active_operator.is_none()
        });
    }
    // Choose the second robot in the list.
    dashboard.keys(b"\x1b[B");
    dashboard.keys(b"\r");
    token_b.until(TIMEOUT, true);
    let status_b = Feed::status(&session_b, &b.keys);
    status_b.status_until(TIMEOUT, "following the dashboard", |s| {
        s.active_operator.as_deref() == Some(operator.as_str())
    });
    // The token for b came over the same link as one for a would have, and after it: a never
    // had one, and every heartbeat went to b.
    assert!(
        token_a.next(Instant::now()).is_none(),
        "the dashboard never declared an operator token for {}",
        a.id()
    );
    // The heartbeats reach this session on their own link: wait for one, then every one that
    // came (a heartbeat to a would have come first) is for b.
    let first = beats
        .recv_timeout(TIMEOUT)
        .expect("subscriber open")
        .expect("a heartbeat to the chosen robot");
    for sample in
        std::iter::once(first).chain(std::iter::from_fn(|| beats.try_recv().ok().flatten()))
    {
        let (robot, from) = heartbeat_of(&sample);
        assert_eq!(from, operator);
        assert_eq!(robot, b.id(), "a heartbeat to a robot that was not chosen");
    }
    assert!(dashboard.running());
}
