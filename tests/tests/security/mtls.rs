//! Variant (b): `deploy/zenoh/robot-mtls.json5`, mutual TLS for certified clients plus an
//! anonymous read-only TCP listener, with certificates made at test time by the code of
//! `stoch-operator gen-certs`.

use std::path::{Path, PathBuf};

use stoch_operator::certs::{gen_certs, GenCertsArgs};
use stoch_operator::session::SessionMode;
use stoch_operator::SessionOptions;
use stoch_protocol::Keys;
use stoch_robot::launch::RunningRobot;
use tempfile::TempDir;

use crate::roles::{assert_operator_commands, assert_reads_but_cannot_command};
use crate::support::{
    assert_refused, client, deploy_file, free_port, open, robot_config, sees_robot, start_robot,
    stop_robot, substituted_copy, unique_id, with_tls, TIMEOUT,
};

/// `gen-certs DIR` with its defaults: ca, robot (localhost, 127.0.0.1), operator, viewer.
pub fn make_certs(dir: &Path) -> PathBuf {
    gen_certs(&GenCertsArgs::new(dir)).expect("gen-certs");
    dir.to_path_buf()
}

pub struct Robot {
    pub robot: RunningRobot,
    pub keys: Keys,
    pub tls: String,
    pub tcp: String,
    /// The project's certificates (the robot's CA).
    pub certs: PathBuf,
    /// Certificates of another CA, with the same names and common names.
    pub other: PathBuf,
    _dir: TempDir,
}

/// The shipped configuration with the certificate directory and the ports substituted; the
/// robot's `[zenoh]` leaves `listen` out, as the README says, so the file's endpoints are used.
pub fn start(prefix: &str) -> Robot {
    let dir = tempfile::tempdir().expect("temp dir");
    let certs = make_certs(&dir.path().join("certs"));
    let other = make_certs(&dir.path().join("other-ca"));
    let (tls_port, tcp_port) = (free_port(), free_port());
    let file = substituted_copy(
        "robot-mtls.json5",
        dir.path(),
        &[
            ("/etc/stoch/certs/", format!("{}/", certs.display())),
            ("tls/0.0.0.0:7447", format!("tls/127.0.0.1:{tls_port}")),
            ("tcp/0.0.0.0:7448", format!("tcp/127.0.0.1:{tcp_port}")),
        ],
    );
    let id = unique_id(prefix);
    let robot = start_robot(&robot_config(&id, &file)).expect("the robot starts");
    Robot {
        robot,
        keys: Keys::new(&id).expect("id"),
        // The IP address SAN (127.0.0.1): `localhost` may resolve to ::1 first on some hosts.
        tls: format!("tls/127.0.0.1:{tls_port}"),
        tcp: format!("tcp/127.0.0.1:{tcp_port}"),
        certs,
        other,
        _dir: dir,
    }
}

impl Robot {
    fn certified(&self, name: &str, mode: SessionMode) -> SessionOptions {
        with_tls(
            client(&self.tls, mode),
            &self.certs.join("ca.pem"),
            Some((&self.certs, name)),
        )
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_operator_certificate_commands_in_peer_and_in_client_mode() {
    let r = start("sec-tls-op");
    assert_operator_commands(&r.certified("operator", SessionMode::Peer), &r.keys, "1.25").await;
    // The shipped operator-mtls.json5 (client mode), with the address and the files given by
    // the flags, as the README says.
    let from_file = SessionOptions {
        mode: None,
        config_file: Some(deploy_file("operator-mtls.json5")),
        ..r.certified("operator", SessionMode::Client)
    };
    assert_operator_commands(&from_file, &r.keys, "0.5").await;
    // A laptop added later with `gen-certs --reuse-ca` is an operator too.
    gen_certs(&GenCertsArgs {
        reuse_ca: true,
        operators: vec!["laptop".into()],
        ..GenCertsArgs::new(&r.certs)
    })
    .expect("gen-certs --reuse-ca");
    assert_operator_commands(&r.certified("laptop", SessionMode::Peer), &r.keys, "0.25").await;
    stop_robot(r.robot).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_viewer_certificate_or_an_anonymous_client_reads_but_cannot_command() {
    let r = start("sec-tls-view");
    assert_reads_but_cannot_command(
        "viewer certificate",
        &r.certified("viewer", SessionMode::Peer),
        &r.keys,
    )
    .await;
    assert_reads_but_cannot_command(
        "anonymous tcp (peer)",
        &client(&r.tcp, SessionMode::Peer),
        &r.keys,
    )
    .await;
    assert_reads_but_cannot_command(
        "anonymous tcp (client)",
        &client(&r.tcp, SessionMode::Client),
        &r.keys,
    )
    .await;
    // The same robot takes the operator's commands.
    assert_operator_commands(&r.certified("operator", SessionMode::Peer), &r.keys, "1.5").await;
    stop_robot(r.robot).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_or_missing_certificates_are_refused() {
    let r = start("sec-tls-refuse");
    let ca = r.certs.join("ca.pem");
    let tls = |mode| client(&r.tls, mode);
    for (what, options) in [
        (
            "an operator certificate from another CA",
            with_tls(tls(SessionMode::Peer), &ca, Some((&r.other, "operator"))),
        ),
        (
            "an operator certificate from another CA, client mode",
            with_tls(tls(SessionMode::Client), &ca, Some((&r.other, "operator"))),
        ),
        (
            "no certificate on the TLS port",
            with_tls(tls(SessionMode::Peer), &ca, None),
        ),
        (
            "no certificate on the TLS port, client mode",
            with_tls(tls(SessionMode::Client), &ca, None),
        ),
        (
            // The client checks the robot too: it does not trust a robot of another CA.
            "a client that trusts only another CA",
            with_tls(
                tls(SessionMode::Peer),
                &r.other.join("ca.pem"),
                Some((&r.other, "operator")),
            ),
        ),
        (
            "plain tcp on the TLS port",
            client(&r.tls.replace("tls/", "tcp/"), SessionMode::Peer),
        ),
    ] {
        assert_refused(what, &options, &r.keys).await;
    }
    // Control: the right certificate on the same port is linked and sees the robot.
    let session = open(&r.certified("operator", SessionMode::Peer))
        .await
        .expect("the operator's session opens");
    assert!(sees_robot(&session, &r.keys, TIMEOUT).await);
    session.close().await.expect("close");
    stop_robot(r.robot).await;
}
