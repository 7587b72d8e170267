//! The operator's `--tls-ca`, `--tls-cert` and `--tls-key`: parsed as global flags and mapped
//! to zenoh's client-side TLS settings.

use clap::Parser;
use serde_json::Value;
use stoch_operator::cli::Cli;
use stoch_operator::SessionOptions;

fn get(config: &zenoh::Config, key: &str) -> Value {
    serde_json::from_str(&config.get_json(key).expect(key)).expect("json")
}

#[test]
fn tls_flags_map_to_the_zenoh_client_tls_settings() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let [ca, cert, key] = ["ca.pem", "operator.pem", "operator.key"].map(|n| {
        let p = tmp.path().join(n);
        std::fs::write(&p, "pem").expect("write");
        p
    });
    let options = SessionOptions {
        connect: vec!["tls/stoch.local:7447".into()],
        tls_ca: Some(ca.clone()),
        tls_cert: Some(cert.clone()),
        tls_key: Some(key.clone()),
        ..SessionOptions::default()
    };
    let config = options.config().expect("config");
    let tls = "transport/link/tls";
    assert_eq!(
        get(&config, &format!("{tls}/root_ca_certificate")),
        ca.display().to_string()
    );
    assert_eq!(
        get(&config, &format!("{tls}/connect_certificate")),
        cert.display().to_string()
    );
    assert_eq!(
        get(&config, &format!("{tls}/connect_private_key")),
        key.display().to_string()
    );
    assert_eq!(get(&config, &format!("{tls}/enable_mtls")), true);
    assert_eq!(
        get(&config, "connect/endpoints"),
        serde_json::json!(["tls/stoch.local:7447"])
    );

    // --tls-ca alone checks the robot without presenting a certificate.
    let ca_only = SessionOptions {
        tls_cert: None,
        tls_key: None,
        ..options.clone()
    }
    .config()
    .expect("config");
    assert_ne!(get(&ca_only, &format!("{tls}/enable_mtls")), true);
    assert_eq!(
        get(&ca_only, &format!("{tls}/connect_certificate")),
        Value::Null
    );

    let half = SessionOptions {
        tls_key: None,
        ..options.clone()
    };
    let err = half.config().expect_err("cert without key");
    assert_eq!(
        err.to_string(),
        "--tls-cert and --tls-key go together; give both or neither"
    );
    let missing = SessionOptions {
        tls_key: Some(tmp.path().join("nope.key")),
        ..options
    };
    let err = missing.config().expect_err("missing key file");
    assert!(
        err.to_string().starts_with("--tls-key ")
            && err.to_string().ends_with("there is no such file"),
        "{err}"
    );
}

#[test]
fn tls_flags_are_global_and_reach_the_session_options() {
    let cli = Cli::try_parse_from([
        "stoch-operator",
        "send",
        "frequency",
        "1.5",
        "--connect",
        "tls/stoch.local:7447",
        "--tls-ca",
        "certs/ca.pem",
        "--tls-cert",
        "certs/operator.pem",
        "--tls-key",
        "certs/operator.key",
    ])
    .expect("parses");
    let session = cli.common.session();
    assert_eq!(session.tls_ca.as_deref(), Some("certs/ca.pem".as_ref()));
    assert_eq!(
        session.tls_cert.as_deref(),
        Some("certs/operator.pem".as_ref())
    );
    assert_eq!(
        session.tls_key.as_deref(),
        Some("certs/operator.key".as_ref())
    );
}
