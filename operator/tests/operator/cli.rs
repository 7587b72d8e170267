//! The command line: flag parsing, and the binary's exit codes and messages.

use std::process::Command;
use std::time::Duration;

use clap::Parser;
use stoch_operator::cli::{Cli, Cmd};

use super::common::{free_endpoint, unique_robot};
use super::fake_robot::FakeRobot;

#[test]
fn flags_parse_in_any_position() {
    let cli = Cli::try_parse_from([
        "stoch-operator",
        "send",
        "turn",
        "-0.5",
        "--robot",
        "dog1",
        "--connect",
        "tcp/a:1",
        "--connect",
        "tcp/b:2",
        "--timeout",
        "1.5",
    ])
    .expect("parse");
    assert_eq!(cli.common.connect, ["tcp/a:1", "tcp/b:2"]);
    assert_eq!(cli.common.robot.as_deref(), Some("dog1"));
    match cli.command {
        Some(Cmd::Send { value, timeout, .. }) => {
            assert_eq!(value, ["-0.5"]);
            assert_eq!(timeout, 1.5);
        }
        other => panic!("{other:?}"),
    }
    let cli = Cli::try_parse_from(["stoch-operator", "--mode", "client"]).expect("dashboard");
    assert!(cli.command.is_none());
    let cli = Cli::try_parse_from([
        "stoch-operator",
        "watch",
        "--json",
        "joints",
        "telemetry/imu",
    ])
    .expect("watch");
    assert!(
        matches!(cli.command, Some(Cmd::Watch { json: true, ref topics, .. }) if topics.len() == 2)
    );
    assert!(Cli::try_parse_from(["stoch-operator", "send", "speed", "2"]).is_err());
    assert!(
        Cli::try_parse_from(["stoch-operator", "record"]).is_err(),
        "--out is required"
    );
}

fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_stoch-operator"))
        .args(args)
        .output()
        .expect("run stoch-operator");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn exit_codes_without_a_robot() {
    let (code, _, err) = run(&["send", "frequency", "5"]);
    assert_eq!(code, Some(1));
    assert_eq!(
        err.trim(),
        "error: cmd/frequency: 5.0 Hz is out of range; allowed 0.0 to 3.0 Hz"
    );
    let ep = free_endpoint();
    let (code, _, err) = run(&["send", "gait", "trot", "--timeout", "0.5", "--connect", &ep]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("no robot answered within 0.5 s"), "{err}");
    let (code, _, err) = run(&["send", "gait", "trot", "--robot", "Bad_Id"]);
    assert_eq!(code, Some(1));
    assert!(
        err.contains("--robot: robot id \"Bad_Id\" is invalid"),
        "{err}"
    );
    let (code, _, err) = run(&["send", "velocity", "0.9", "0"]);
    assert_eq!(code, Some(1));
    assert_eq!(
        err.trim(),
        "error: cmd/velocity: forward_m_s 0.9 m/s is out of range; allowed -0.6 to 0.6 m/s"
    );
    let (code, _, err) = run(&["send", "velocity", "0.3"]);
    assert_eq!(code, Some(1));
    assert!(
        err.starts_with("error: cmd/velocity: takes two numbers"),
        "{err}"
    );
    let (code, _, err) = run(&[
        "send",
        "velocity",
        "0.2",
        "-0.5",
        "--timeout",
        "0.5",
        "--connect",
        &ep,
    ]);
    assert_eq!(code, Some(2), "{err}");
    let (code, _, err) = run(&["watch", "jionts", "--connect", &ep]);
    assert_eq!(code, Some(1));
    assert!(err.contains("unknown topic"), "{err}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn exit_code_zero_when_in_force() {
    let robot = FakeRobot::start(&unique_robot("cli")).await;
    let ep = robot.endpoint.clone();
    let (code, out, err) =
        tokio::task::spawn_blocking(move || run(&["send", "amplitude", "-0.3", "--connect", &ep]))
            .await
            .expect("join");
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("cmd/amplitude -0.3 in force"), "{out}");
    tokio::time::sleep(Duration::from_millis(50)).await;
    robot.stop().await;
}
