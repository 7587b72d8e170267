//! The zenoh configuration built from the flags, and operator ids.

use stoch_operator::session::{sanitize_id, SessionMode, SessionOptions, DEFAULT_CONNECT};

fn get(config: &zenoh::Config, key: &str) -> serde_json::Value {
    serde_json::from_str(&config.get_json(key).expect(key)).expect("json")
}

#[test]
fn defaults_are_peer_mode_connecting_to_the_robots_default_listener() {
    let config = SessionOptions {
        gossip: true,
        ..SessionOptions::default()
    }
    .config()
    .expect("config");
    assert_eq!(get(&config, "mode"), "peer");
    assert_eq!(
        get(&config, "connect/endpoints"),
        serde_json::json!([DEFAULT_CONNECT])
    );
    assert_eq!(get(&config, "scouting/multicast/enabled"), false);
    // Left to zenoh (on) unless switched off.
    assert_ne!(get(&config, "scouting/gossip/enabled"), false);
}

#[test]
fn flags_set_mode_endpoints_and_credentials() {
    let options = SessionOptions {
        mode: Some(SessionMode::Client),
        connect: vec!["tcp/10.0.0.2:7447".into(), "tcp/10.0.0.3:7447".into()],
        listen: vec!["tcp/127.0.0.1:0".into()],
        user: Some("op".into()),
        password: Some("secret".into()),
        ..SessionOptions::default()
    };
    let config = options.config().expect("config");
    assert_eq!(get(&config, "mode"), "client");
    assert_eq!(
        get(&config, "connect/endpoints").as_array().map(Vec::len),
        Some(2)
    );
    assert_eq!(
        get(&config, "listen/endpoints"),
        serde_json::json!(["tcp/127.0.0.1:0"])
    );
    assert_eq!(get(&config, "transport/auth/usrpwd/user"), "op");
    assert_eq!(get(&config, "scouting/gossip/enabled"), false);
    let half = SessionOptions {
        user: Some("op".into()),
        ..SessionOptions::default()
    };
    let err = half.config().expect_err("user without password");
    assert!(err.to_string().contains("--user and --password"), "{err}");
}

#[test]
fn a_config_file_is_loaded_then_overridden_by_the_flags() {
    let path = std::env::temp_dir().join(format!("stoch-op-test-{}.json5", std::process::id()));
    std::fs::write(
        &path,
        r#"{ mode: "client", connect: { endpoints: ["tcp/192.0.2.1:7447"] } }"#,
    )
    .expect("write config");
    let from_file = SessionOptions {
        config_file: Some(path.clone()),
        ..SessionOptions::default()
    };
    let config = from_file.config().expect("config");
    assert_eq!(get(&config, "mode"), "client");
    assert_eq!(
        get(&config, "connect/endpoints"),
        serde_json::json!(["tcp/192.0.2.1:7447"])
    );
    let overridden = SessionOptions {
        mode: Some(SessionMode::Peer),
        connect: vec!["tcp/127.0.0.1:9".into()],
        ..from_file
    };
    let config = overridden.config().expect("config");
    assert_eq!(get(&config, "mode"), "peer");
    assert_eq!(
        get(&config, "connect/endpoints"),
        serde_json::json!(["tcp/127.0.0.1:9"])
    );
    std::fs::remove_file(&path).ok();
    let missing = SessionOptions {
        config_file: Some("/nonexistent/zenoh.json5".into()),
        ..SessionOptions::default()
    };
    let err = missing.config().expect_err("missing file");
    assert!(
        err.to_string()
            .contains("could not load the zenoh configuration"),
        "{err}"
    );
}

#[test]
fn operator_ids_from_hostnames() {
    assert_eq!(sanitize_id("My-Laptop.local"), "my-laptop-local");
    assert_eq!(sanitize_id("_pi_"), "pi");
    assert_eq!(sanitize_id(""), "operator");
    assert_eq!(sanitize_id("...."), "operator");
    assert_eq!(sanitize_id(&"a".repeat(40)).len(), 32);
    assert!(
        stoch_protocol::validate_operator_id(&stoch_operator::session::default_operator_id())
            .is_ok()
    );
}
