//! `stoch-operator gen-certs`: the files, their permissions, no silent overwrite, and errors
//! that are sentences. (That the certificates work is what `mtls` proves.)

use clap::Parser;
use stoch_operator::certs::{gen_certs, FileKind, GenCertsArgs};
use stoch_operator::cli::{Cli, Cmd};

#[cfg(unix)]
fn mode(path: &std::path::Path) -> u32 {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(path)
        .expect("metadata")
        .permissions()
        .mode()
        & 0o777
}

#[test]
fn gen_certs_writes_a_ca_the_robot_and_one_file_pair_per_client() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let dir = tmp.path().join("certs");
    let args = GenCertsArgs {
        robot_hosts: vec!["stoch.local".into(), "192.168.1.42".into()],
        operators: vec!["laptop".into(), "base-station".into()],
        viewers: vec!["tablet".into()],
        days: 30,
        ..GenCertsArgs::new(&dir)
    };
    let made = gen_certs(&args).expect("gen-certs");
    let names: Vec<String> = made
        .files
        .iter()
        .map(|f| f.path.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "ca.pem",
            "ca.key",
            "robot.pem",
            "robot.key",
            "laptop.pem",
            "laptop.key",
            "base-station.pem",
            "base-station.key",
            "tablet.pem",
            "tablet.key"
        ]
    );
    for file in &made.files {
        let text = std::fs::read_to_string(&file.path).expect("read");
        let header = if file.kind.is_key() {
            "-----BEGIN PRIVATE KEY-----"
        } else {
            "-----BEGIN CERTIFICATE-----"
        };
        assert!(text.starts_with(header), "{}", file.path.display());
        #[cfg(unix)]
        assert_eq!(
            mode(&file.path),
            if file.kind.is_key() { 0o600 } else { 0o644 },
            "{}",
            file.path.display()
        );
    }
    #[cfg(unix)]
    assert_eq!(mode(&dir), 0o700, "the new directory holds the CA key");
    assert_eq!(
        made.path(FileKind::ClientCertificate { role: "viewer" }, None),
        Some(dir.join("tablet.pem").as_path())
    );
    let summary = made.summary();
    for needle in [
        "wrote 10 files",
        "stoch.local, 192.168.1.42",
        "CN operator (may command)",
        "CN viewer (may only read)",
        "valid for 30 days",
        "--connect tls/stoch.local:7447",
        "--tls-cert",
        "tcp/stoch.local:7448",
        "robot-mtls.json5",
    ] {
        assert!(
            summary.contains(needle),
            "{needle:?} missing from:\n{summary}"
        );
    }
}

#[test]
fn gen_certs_refuses_to_overwrite_without_force() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let args = GenCertsArgs::new(tmp.path());
    gen_certs(&args).expect("first run");
    let before = std::fs::read(tmp.path().join("ca.key")).expect("read");
    let err = gen_certs(&args).expect_err("second run");
    let text = err.to_string();
    assert!(
        text.contains("ca.pem") && text.contains("already exist; pass --force to overwrite them"),
        "{text}"
    );
    assert_eq!(
        std::fs::read(tmp.path().join("ca.key")).expect("read"),
        before
    );

    // One existing file is enough to stop it, and nothing else is written.
    let other = tmp.path().join("other");
    std::fs::create_dir(&other).expect("mkdir");
    std::fs::write(other.join("viewer.key"), "mine").expect("write");
    let err = gen_certs(&GenCertsArgs::new(&other)).expect_err("refused");
    assert!(
        err.to_string().ends_with(
            "viewer.key already exists; pass --force to overwrite it, or choose another directory"
        ),
        "{err}"
    );
    assert!(!other.join("ca.pem").exists());

    let forced = GenCertsArgs {
        force: true,
        ..args
    };
    gen_certs(&forced).expect("forced run");
    assert_ne!(
        std::fs::read(tmp.path().join("ca.key")).expect("read"),
        before
    );
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // An overwritten key that was readable by others is 0600 afterwards.
        let key = tmp.path().join("viewer.key");
        std::fs::set_permissions(&key, std::fs::Permissions::from_mode(0o644)).expect("chmod");
        gen_certs(&forced).expect("forced run");
        assert_eq!(mode(&key), 0o600);
    }
}

#[test]
fn gen_certs_reuse_ca_adds_clients_without_touching_the_ca() {
    let tmp = tempfile::tempdir().expect("temp dir");
    gen_certs(&GenCertsArgs::new(tmp.path())).expect("first run");
    let read = |name: &str| std::fs::read(tmp.path().join(name)).expect(name);
    let (ca, ca_key, robot) = (read("ca.pem"), read("ca.key"), read("robot.pem"));
    let more = GenCertsArgs {
        reuse_ca: true,
        operators: vec!["laptop".into()],
        ..GenCertsArgs::new(tmp.path())
    };
    let made = gen_certs(&more).expect("reuse");
    let names: Vec<_> = made.files.iter().map(|f| f.path.clone()).collect();
    assert_eq!(
        names,
        [tmp.path().join("laptop.pem"), tmp.path().join("laptop.key")]
    );
    assert_eq!(
        (read("ca.pem"), read("ca.key"), read("robot.pem")),
        (ca, ca_key, robot)
    );
    assert!(
        made.summary().contains("Operator with laptop.pem"),
        "{}",
        made.summary()
    );

    let err = gen_certs(&GenCertsArgs {
        reuse_ca: true,
        ..GenCertsArgs::new(tmp.path().join("empty"))
    })
    .expect_err("no CA to reuse");
    assert!(
        err.to_string().starts_with("--reuse-ca: could not read ")
            && err.to_string().contains("ca.pem"),
        "{err}"
    );
}

#[test]
fn gen_certs_errors_are_sentences() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let base = || GenCertsArgs::new(tmp.path().join("x"));
    for (args, expected) in [
        (
            GenCertsArgs {
                days: 0,
                ..base()
            },
            "--days 0 is out of range; allowed 1 to 10000",
        ),
        (
            GenCertsArgs {
                robot_hosts: vec!["my robot".into()],
                ..base()
            },
            "--robot-host \"my robot\" is neither an IP address nor a host name",
        ),
        (
            GenCertsArgs {
                operators: vec!["Laptop".into()],
                ..base()
            },
            "--operator-cert \"Laptop\" is not a valid certificate name",
        ),
        (
            GenCertsArgs {
                viewers: vec!["robot".into()],
                ..base()
            },
            "--viewer-cert \"robot\" is not a valid certificate name: robot.pem is the robot's certificate",
        ),
        (
            GenCertsArgs {
                operators: vec!["same".into()],
                viewers: vec!["same".into()],
                ..base()
            },
            "the certificate name \"same\" is given twice",
        ),
    ] {
        let err = gen_certs(&args).expect_err(expected).to_string();
        assert!(err.starts_with(expected), "{err}");
        assert!(!err.contains('\n'), "{err}");
    }
    assert!(!tmp.path().join("x").exists(), "nothing written on errors");
}

#[test]
fn the_gen_certs_subcommand_parses_its_flags() {
    let cli = Cli::try_parse_from([
        "stoch-operator",
        "gen-certs",
        "out",
        "--robot-host",
        "stoch.local",
        "--robot-host",
        "10.0.0.2",
        "--operator-cert",
        "laptop",
        "--viewer-cert",
        "tablet",
        "--days",
        "90",
        "--reuse-ca",
        "--force",
    ])
    .expect("parses");
    let Some(Cmd::GenCerts(args)) = cli.command else {
        panic!("not gen-certs: {:?}", cli.command);
    };
    assert_eq!(
        args,
        GenCertsArgs {
            robot_hosts: vec!["stoch.local".into(), "10.0.0.2".into()],
            operators: vec!["laptop".into()],
            viewers: vec!["tablet".into()],
            days: 90,
            reuse_ca: true,
            force: true,
            ..GenCertsArgs::new("out")
        }
    );
}
