//! What hostile peers can make the robot allocate: a put far larger than any legal message, and
//! thousands of operator presence tokens coming and going, leave its resident memory within a
//! few MB, and the robot keeps working. Memory is the robot process's VmRSS from /proc.

use std::time::Duration;

use stoch_protocol::{Command, Mode, RobotMode};
use stoch_tests::wait::{put, send};
use stoch_tests::{unique_id, Feed, RobotProc, RobotSpec, TIMEOUT};
use zenoh::Wait;

/// Resident memory of a process, MB.
fn rss_mb(pid: i32) -> f64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status"))
        .unwrap_or_else(|e| panic!("/proc/{pid}/status: {e}"));
    let kb: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap_or_else(|| panic!("no VmRSS in /proc/{pid}/status"));
    kb / 1024.0
}

/// The robot obeys a command and reports it: it still works.
fn assert_still_obeys(robot: &RobotProc, session: &zenoh::Session) {
    let feed = Feed::status(session, &robot.keys);
    send(session, &robot.keys, &Command::Mode(Mode::Stand));
    send(session, &robot.keys, &Command::Frequency(1.35));
    feed.status_until(TIMEOUT, "stand and the new frequency", |s| {
        s.mode == RobotMode::Stand && s.frequency_hz == 1.35
    });
}

/// Waits until the robot has settled (telemetry flowing for a while), then reads its RSS.
fn settled_rss(robot: &RobotProc, session: &zenoh::Session) -> f64 {
    let feed = Feed::status(session, &robot.keys);
    for _ in 0..2 {
        feed.status_until(TIMEOUT, "a status", |_| true);
    }
    rss_mb(robot.proc.pid())
}

#[test]
fn a_far_oversized_put_leaves_memory_flat_and_the_robot_working() {
    let robot = RobotProc::start(RobotSpec::peer(&unique_id("oversized")));
    let session = robot.observe();
    let before = settled_rss(&robot, &session);
    let oversized = vec![b'x'; 96 * 1024 * 1024];
    put(
        &session,
        &robot.keys.cmd(stoch_protocol::CommandKind::Mode),
        Some("application/json"),
        oversized,
    );
    // The link may have been closed for the oversized message: reach the robot again.
    let session = robot.observe();
    let after = settled_rss(&robot, &session);
    eprintln!("robot RSS around a 96 MB put: {before:.1} MB before, {after:.1} MB after");
    assert!(
        after - before < 12.0,
        "the robot grew from {before:.1} MB to {after:.1} MB"
    );
    assert_still_obeys(&robot, &session);
}

/// Operator tokens on 4000 distinct keys from one session, the session then closed: the
/// robot's own state is bounded (see the robot crate's `operator_tokens` test), and zenoh keeps
/// a key-expression entry per distinct key a peer declared until that peer's session closes
/// (zenoh 1.10 never withdraws them; see the README's Security section). So repeated rounds
/// from new sessions reuse that memory: over five more rounds RSS grows by the allocator's and
/// zenoh's pool jumps only, well below what keeping the mappings would cost.
#[test]
fn churning_operator_tokens_leave_memory_flat() {
    let robot = RobotProc::start(RobotSpec::peer(&unique_id("tokens")));
    let observer = robot.observe();
    let round = |first: usize| {
        let hostile = robot.observe();
        for n in first..first + 4000 {
            // Every other id is not a valid operator id: it must be ignored, not stored.
            let id = if n % 2 == 0 {
                format!("op-{n}")
            } else {
                format!("BAD!{n}")
            };
            let token = hostile
                .liveliness()
                .declare_token(format!("stoch/{}/operators/{id}", robot.id()))
                .wait()
                .unwrap_or_else(|e| panic!("token {id}: {e}"));
            drop(token);
        }
        hostile.close().wait().expect("the hostile session closes");
        std::thread::sleep(Duration::from_millis(500));
        settled_rss(&robot, &observer)
    };
    // zenoh's pools and the allocator grow in jumps of 3 to 5 MB at random rounds, flat (under
    // 1 MB) in between (measured on a shared 2-core machine: 45.7, 46.5, 48.1, 52.0, 52.3, 52.7;
    // 42.1, 42.8, 46.1, 46.5, 49.7, 52.1; 42.1, 42.9, 43.3, 48.3, 48.5, 48.8 MB). A bar on two
    // rounds meets two jumps now and then (5.6 MB against 5), so the bar is on all five rounds
    // after the first: kept rather than reused, their mappings would be 5 x 4000 x 1.3 KB =
    // 26 MB, and the most the jumps added was 10.0 MB, so half of 26 separates the two.
    let rss_mb: Vec<f64> = (0..6).map(|k| round(4000 * k)).collect();
    eprintln!("robot RSS after each round of 4000 operator tokens: {rss_mb:.1?} MB");
    let (first, last) = (rss_mb[0], rss_mb[5]);
    let kept_mb = 5.0 * 4000.0 * 1.3 / 1000.0;
    assert!(
        last - first < 0.5 * kept_mb,
        "the robot kept growing: {rss_mb:.1?} MB (kept, the last five rounds' key mappings \
         would add about {kept_mb:.0} MB)"
    );
    assert_still_obeys(&robot, &observer);
}
