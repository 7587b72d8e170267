//! Variant (a): `deploy/zenoh/robot-usrpwd-acl.json5`, user/password authentication plus the
//! access-control list, with a dictionary made at test time from `credentials.example`.

use std::path::{Path, PathBuf};

use stoch_operator::session::SessionMode;
use stoch_operator::SessionOptions;
use stoch_protocol::Keys;
use stoch_robot::launch::RunningRobot;
use tempfile::TempDir;

use crate::roles::{assert_operator_commands, assert_reads_but_cannot_command};
use crate::support::{
    assert_refused, client, deploy_file, free_port, open, robot_config, sees_robot, start_robot,
    stop_robot, substituted_copy, unique_id, with_user, TIMEOUT,
};

/// A password nobody could guess or reuse: random per process and call.
pub fn random_password(role: &str) -> String {
    use std::hash::{BuildHasher, Hasher};
    let mut hasher = std::collections::hash_map::RandomState::new().build_hasher();
    hasher.write(role.as_bytes());
    format!("{role}-{:016x}", hasher.finish())
}

/// The shipped example with its comment lines deleted and every password replaced, as the
/// example tells the user to do; written with mode 0600.
pub fn credentials_from_example(dir: &Path, operator: &str, viewer: &str) -> PathBuf {
    let example = std::fs::read_to_string(deploy_file("credentials.example")).expect("the example");
    let mut lines = Vec::new();
    for line in example.lines() {
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let (user, _) = line.split_once(':').expect("user:password");
        let password = match user {
            "operator" => operator,
            "viewer" => viewer,
            other => panic!("credentials.example has an unexpected user {other:?}"),
        };
        lines.push(format!("{user}:{password}"));
    }
    assert_eq!(lines.len(), 2, "the example lists operator and viewer");
    let path = dir.join("credentials");
    std::fs::write(&path, lines.join("\n") + "\n").expect("write credentials");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o600)).expect("chmod");
    }
    path
}

pub struct Robot {
    pub robot: RunningRobot,
    pub keys: Keys,
    pub endpoint: String,
    pub operator_password: String,
    pub viewer_password: String,
    _dir: TempDir,
}

/// The shipped configuration with the dictionary path and the port substituted; the robot's
/// `[zenoh]` leaves `listen` out, as the README says, so the file's endpoint is the one used.
pub fn start(prefix: &str) -> Robot {
    let dir = tempfile::tempdir().expect("temp dir");
    let operator_password = random_password("operator");
    let viewer_password = random_password("viewer");
    let credentials = credentials_from_example(dir.path(), &operator_password, &viewer_password);
    let port = free_port();
    let file = substituted_copy(
        "robot-usrpwd-acl.json5",
        dir.path(),
        &[
            (
                "/etc/stoch/zenoh/credentials",
                credentials.display().to_string(),
            ),
            ("tcp/0.0.0.0:7447", format!("tcp/127.0.0.1:{port}")),
        ],
    );
    let id = unique_id(prefix);
    let robot = start_robot(&robot_config(&id, &file)).expect("the robot starts");
    Robot {
        robot,
        keys: Keys::new(&id).expect("id"),
        endpoint: format!("tcp/127.0.0.1:{port}"),
        operator_password,
        viewer_password,
        _dir: dir,
    }
}

impl Robot {
    fn operator(&self, mode: SessionMode) -> SessionOptions {
        with_user(
            client(&self.endpoint, mode),
            "operator",
            &self.operator_password,
        )
    }

    fn viewer(&self, mode: SessionMode) -> SessionOptions {
        with_user(
            client(&self.endpoint, mode),
            "viewer",
            &self.viewer_password,
        )
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_operator_commands_in_peer_and_in_client_mode() {
    let r = start("sec-pw-op");
    assert_operator_commands(&r.operator(SessionMode::Peer), &r.keys, "1.25").await;
    // The shipped operator-usrpwd.json5 (client mode), with the address and the password
    // given by the flags, as the README says.
    let from_file = SessionOptions {
        mode: None,
        config_file: Some(deploy_file("operator-usrpwd.json5")),
        ..r.operator(SessionMode::Client)
    };
    assert_operator_commands(&from_file, &r.keys, "0.5").await;
    stop_robot(r.robot).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_viewer_reads_telemetry_but_its_commands_take_no_effect() {
    let r = start("sec-pw-view");
    assert_reads_but_cannot_command("viewer (peer)", &r.viewer(SessionMode::Peer), &r.keys).await;
    assert_reads_but_cannot_command("viewer (client)", &r.viewer(SessionMode::Client), &r.keys)
        .await;
    // The same robot takes the operator's commands.
    assert_operator_commands(&r.operator(SessionMode::Peer), &r.keys, "1.5").await;
    stop_robot(r.robot).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn wrong_or_missing_credentials_are_refused() {
    let r = start("sec-pw-refuse");
    let peer = || client(&r.endpoint, SessionMode::Peer);
    for (what, options) in [
        (
            "wrong password",
            with_user(peer(), "operator", "not-the-password"),
        ),
        (
            "the viewer's password for operator",
            with_user(peer(), "operator", &r.viewer_password),
        ),
        (
            "unknown user",
            with_user(peer(), "intruder", &r.operator_password),
        ),
        ("no credentials", peer()),
        (
            "no credentials, client mode",
            client(&r.endpoint, SessionMode::Client),
        ),
        (
            "wrong password, client mode",
            with_user(
                client(&r.endpoint, SessionMode::Client),
                "viewer",
                "not-the-password",
            ),
        ),
    ] {
        assert_refused(what, &options, &r.keys).await;
    }
    // Control: the same endpoint with the right credentials is linked and sees the robot.
    let session = open(&r.operator(SessionMode::Peer))
        .await
        .expect("the operator's session opens");
    assert!(sees_robot(&session, &r.keys, TIMEOUT).await);
    session.close().await.expect("close");
    stop_robot(r.robot).await;
}

/// `stoch-operator send` with a wrong password prints one sentence that says what to check,
/// not zenoh's multi-line transport dump.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_wrong_password_in_send_is_one_sentence() {
    let r = start("sec-pw-sentence");
    let (endpoint, robot) = (r.endpoint.clone(), r.keys.robot_id().to_string());
    let output = tokio::task::spawn_blocking(move || {
        std::process::Command::new(stoch_tests::bins::operator())
            .args([
                "--connect",
                &endpoint,
                "--robot",
                &robot,
                "--user",
                "operator",
                "--password",
                "not-the-password",
                "send",
                "mode",
                "stand",
                "--timeout",
                "2",
            ])
            .stdin(std::process::Stdio::null())
            .output()
    })
    .await
    .expect("the blocking task")
    .expect("the operator binary runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "exit code; stderr: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {stderr}");
    assert!(
        lines[0].starts_with("error: ") && lines[0].contains("--password"),
        "it says what to check: {stderr}"
    );
    stop_robot(r.robot).await;
}
