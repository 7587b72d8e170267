//! `send` against the wire-level fake robot: accepted, rejected, no robot; and local checks.

use std::time::{Duration, Instant};

use stoch_operator::link::FindError;
use stoch_operator::send::{
    join_values, parse_request, send, Request, SendError, SendOptions, Setting,
};
use stoch_protocol::{Command, Gait, Mode, VelocityCommand};

use super::common::{free_endpoint, operator_session, unique_robot};
use super::fake_robot::FakeRobot;

fn options(endpoints: &[&str], robot: Option<&str>, setting: Setting, value: &str) -> SendOptions {
    SendOptions {
        session: operator_session(endpoints),
        robot: robot.map(str::to_string),
        setting,
        value: value.to_string(),
        timeout: Duration::from_secs(3),
        local_check: true,
        operator: None,
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn accepted_setpoints_are_confirmed_by_the_status() {
    let robot = FakeRobot::start(&unique_robot("send-ok")).await;
    let ep = robot.endpoint.clone();
    let line = send(&options(&[&ep], None, Setting::Frequency, "2.5"))
        .await
        .expect("accepted");
    assert!(line.contains("cmd/frequency 2.5 Hz in force"), "{line}");
    assert!(line.contains(&format!("robot {}", robot.id)), "{line}");
    let line = send(&options(&[&ep], Some(&robot.id), Setting::Gait, "bound"))
        .await
        .expect("gait");
    assert!(line.contains("gait bound"), "{line}");
    send(&options(&[&ep], None, Setting::Turn, "-0.5"))
        .await
        .expect("turn");
    send(&options(&[&ep], None, Setting::Mode, "walk"))
        .await
        .expect("mode");
    assert_eq!(
        robot.commands(),
        vec![
            Command::Frequency(2.5),
            Command::Gait(Gait::Bound),
            Command::Turn(-0.5),
            Command::Mode(Mode::Walk)
        ]
    );
    robot.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn out_of_range_is_rejected_by_the_robot_with_its_message() {
    let robot = FakeRobot::start(&unique_robot("send-rej")).await;
    let ep = robot.endpoint.clone();
    let mut opts = options(&[&ep], None, Setting::Frequency, "5");
    opts.local_check = false;
    let err = send(&opts).await.expect_err("rejected");
    assert_eq!(err.exit_code(), 1);
    assert!(matches!(err, SendError::Rejected { .. }), "{err:?}");
    assert_eq!(
        err.to_string(),
        format!(
            "robot {} rejected the command: cmd/frequency: 5.0 Hz is out of range; allowed 0.0 to 3.0 Hz",
            robot.id
        )
    );
    // A name that does not parse goes as text, and the robot says why.
    let mut opts = options(&[&ep], None, Setting::Gait, "moonwalk");
    opts.local_check = false;
    let err = send(&opts).await.expect_err("rejected");
    assert!(
        err.to_string().contains("unknown gait \"moonwalk\""),
        "{err}"
    );
    assert_eq!(robot.seen.lock().expect("seen").rejected, 2);
    robot.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn no_robot_answered() {
    let ep = free_endpoint();
    let mut opts = options(&[&ep], None, Setting::Gait, "trot");
    opts.timeout = Duration::from_millis(700);
    let started = Instant::now();
    let err = send(&opts).await.expect_err("nobody there");
    assert_eq!(err.exit_code(), 2);
    assert!(
        err.to_string()
            .starts_with("no robot answered within 0.7 s"),
        "{err}"
    );
    assert!(started.elapsed() < Duration::from_secs(5));
}

/// A robot whose presence token is up but whose command subscribers are not (a node still
/// starting): `send` waits for them, sends nothing, and says so with exit 2.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_robot_without_command_subscribers_gets_nothing_sent() {
    let ep = free_endpoint();
    let id = unique_robot("send-deaf");
    let config = stoch_test_support::zenoh_config("peer", std::slice::from_ref(&ep), &[]);
    let session = zenoh::open(config).await.expect("presence-only session");
    let keys = stoch_protocol::Keys::new(&id).expect("robot id");
    let _token = session
        .liveliness()
        .declare_token(keys.alive())
        .await
        .expect("alive token");
    let mut opts = options(&[&ep], Some(&id), Setting::Gait, "trot");
    opts.timeout = Duration::from_millis(700);
    let err = send(&opts).await.expect_err("nobody listens");
    assert!(matches!(err, SendError::NotListening { .. }), "{err:?}");
    assert_eq!(err.exit_code(), 2);
    assert_eq!(
        err.to_string(),
        format!(
            "robot {id} is present but its cmd/gait subscriber did not reach this session within \
             0.7 s, so nothing was sent (is its node still starting, or the link congested?)"
        )
    );
    session.close().await.expect("close");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_wrong_robot_id_or_several_robots() {
    let a = FakeRobot::start(&unique_robot("send-a")).await;
    let b = FakeRobot::start(&unique_robot("send-b")).await;
    let (ea, eb) = (a.endpoint.clone(), b.endpoint.clone());
    let mut opts = options(&[&ea], Some("nobody-here"), Setting::Gait, "trot");
    opts.timeout = Duration::from_millis(800);
    let err = send(&opts).await.expect_err("not found");
    assert_eq!(err.exit_code(), 2);
    assert!(
        err.to_string().contains(&a.id),
        "names the robot present: {err}"
    );
    let err = send(&options(&[&ea, &eb], None, Setting::Gait, "trot"))
        .await
        .expect_err("several");
    assert!(
        matches!(err, SendError::Find(FindError::Several(_))),
        "{err:?}"
    );
    assert_eq!(err.exit_code(), 1);
    assert!(err.to_string().contains("choose one with --robot"), "{err}");
    send(&options(&[&ea, &eb], Some(&b.id), Setting::Gait, "pace"))
        .await
        .expect("chosen");
    assert_eq!(b.commands(), vec![Command::Gait(Gait::Pace)]);
    assert!(a.commands().is_empty());
    a.stop().await;
    b.stop().await;
}

#[test]
fn local_checks_use_the_protocols_sentences() {
    let err = parse_request(Setting::Frequency, "5", true).expect_err("range");
    assert_eq!(
        err,
        "cmd/frequency: 5.0 Hz is out of range; allowed 0.0 to 3.0 Hz"
    );
    let err = parse_request(Setting::Height, "0.3", true).expect_err("range");
    assert_eq!(
        err,
        "cmd/height: 0.3 m is out of range; allowed 0.16 to 0.22 m"
    );
    let err = parse_request(Setting::Gait, "moonwalk", true).expect_err("name");
    assert!(
        err.starts_with("cmd/gait: unknown gait \"moonwalk\"; allowed: trot, bound"),
        "{err}"
    );
    let err = parse_request(Setting::Turn, "left", true).expect_err("number");
    assert_eq!(err, "cmd/turn: \"left\" is not a number");
    let err = parse_request(Setting::Amplitude, "nan", true).expect_err("nan");
    assert!(err.contains("not a finite number"), "{err}");
    assert_eq!(
        parse_request(Setting::Frequency, "5", false),
        Ok(Request::Command(Command::Frequency(5.0)))
    );
    assert_eq!(
        parse_request(Setting::Mode, "estop", true),
        Ok(Request::Command(Command::Mode(Mode::Estop)))
    );
}

fn velocity(forward_m_s: f64, yaw_rate_rad_s: f64) -> Command {
    Command::Velocity(VelocityCommand {
        forward_m_s,
        yaw_rate_rad_s,
    })
}

#[test]
fn velocity_takes_two_numbers_checked_like_the_robot() {
    assert_eq!(
        parse_request(Setting::Velocity, "0.3 -0.2", true),
        Ok(Request::Command(velocity(0.3, -0.2)))
    );
    let err = parse_request(Setting::Velocity, "0.9 0", true).expect_err("range");
    assert_eq!(
        err,
        "cmd/velocity: forward_m_s 0.9 m/s is out of range; allowed -0.6 to 0.6 m/s"
    );
    let err = parse_request(Setting::Velocity, "0 1.5", true).expect_err("range");
    assert_eq!(
        err,
        "cmd/velocity: yaw_rate_rad_s 1.5 rad/s is out of range; allowed -1.0 to 1.0 rad/s"
    );
    let err = parse_request(Setting::Velocity, "fast 0", true).expect_err("number");
    assert_eq!(err, "cmd/velocity: forward_m_s \"fast\" is not a number");
    let err = parse_request(Setting::Velocity, "0.3", true).expect_err("one number");
    assert!(err.starts_with("cmd/velocity: takes two numbers"), "{err}");
    // Out of range goes unchecked with --no-local-check, for the robot to refuse.
    assert_eq!(
        parse_request(Setting::Velocity, "0.9 0", false),
        Ok(Request::Command(velocity(0.9, 0.0)))
    );
    let v = |s: &[&str]| s.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    assert_eq!(
        join_values(Setting::Velocity, &v(&["0.3", "0.1"])),
        Ok("0.3 0.1".into())
    );
    let err = join_values(Setting::Velocity, &v(&["0.3"])).expect_err("arity");
    assert!(
        err.starts_with("cmd/velocity: takes two numbers") && err.ends_with("1 given"),
        "{err}"
    );
    let err = join_values(Setting::Frequency, &v(&["1", "2"])).expect_err("arity");
    assert_eq!(err, "cmd/frequency: takes one value; 2 given");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_velocity_is_confirmed_by_the_drive_mode_in_the_status() {
    let robot = FakeRobot::start(&unique_robot("send-vel")).await;
    let ep = robot.endpoint.clone();
    let line = send(&options(&[&ep], None, Setting::Velocity, "0.3 -0.2"))
        .await
        .expect("accepted");
    assert!(
        line.contains("cmd/velocity 0.3 m/s, -0.2 rad/s in force"),
        "{line}"
    );
    assert!(
        line.contains("velocity drive 0.30 m/s -0.20 rad/s"),
        "{line}"
    );
    // An explicit frequency puts the robot back in setpoints mode.
    let line = send(&options(&[&ep], None, Setting::Frequency, "1.5"))
        .await
        .expect("frequency");
    assert!(!line.contains("velocity drive"), "{line}");
    let mut opts = options(&[&ep], None, Setting::Velocity, "0.9 0");
    opts.local_check = false;
    let err = send(&opts).await.expect_err("rejected");
    assert_eq!(err.exit_code(), 1);
    assert!(
        err.to_string().ends_with(
            "cmd/velocity: forward_m_s 0.9 m/s is out of range; allowed -0.6 to 0.6 m/s"
        ),
        "{err}"
    );
    assert_eq!(
        robot.commands(),
        vec![velocity(0.3, -0.2), Command::Frequency(1.5)]
    );
    robot.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_local_error_sends_nothing() {
    let robot = FakeRobot::start(&unique_robot("send-local")).await;
    let err = send(&options(&[&robot.endpoint], None, Setting::Frequency, "5"))
        .await
        .expect_err("local");
    assert!(matches!(err, SendError::Invalid(_)));
    assert_eq!(err.exit_code(), 1);
    tokio::time::sleep(Duration::from_millis(200)).await;
    assert!(robot.commands().is_empty());
    assert_eq!(robot.seen.lock().expect("seen").rejected, 0);
    robot.stop().await;
}
