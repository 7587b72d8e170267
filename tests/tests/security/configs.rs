//! The shipped deploy/zenoh files themselves: they load, deny by default, and grant commands
//! to the operator role only; the copies the other tests run differ from them only in paths
//! and ports; and the example dictionary is refused until its comments are deleted.

use serde_json::{json, Value};

use crate::support::{
    deploy_file, free_port, robot_config, start_robot, substituted_copy, unique_id,
};
use crate::usrpwd::{credentials_from_example, random_password};

fn load(name: &str) -> zenoh::Config {
    zenoh::Config::from_file(deploy_file(name))
        .unwrap_or_else(|e| panic!("deploy/zenoh/{name} does not load: {e}"))
}

fn get(config: &zenoh::Config, key: &str) -> Value {
    serde_json::from_str(&config.get_json(key).expect(key)).expect("json")
}

fn ids(list: &Value) -> Vec<String> {
    list.as_array()
        .expect("a list")
        .iter()
        .map(|v| v.as_str().expect("an id").to_string())
        .collect()
}

/// Every rule that lets anything into the robot other than read requests (a put, a token, a
/// queryable, a reply...) is granted only to `operators`, whose subject is `expected`.
fn assert_only_operators_may_write(name: &str, expected: Value) {
    let config = load(name);
    let acl = get(&config, "access_control");
    assert_eq!(acl["enabled"], true, "{name}");
    assert_eq!(acl["default_permission"], "deny", "{name}");
    let rules = acl["rules"].as_array().expect("rules");
    let reads = [
        "declare_subscriber",
        "query",
        "declare_liveliness_subscriber",
        "liveliness_query",
    ];
    let writes: Vec<String> = rules
        .iter()
        .filter(|r| {
            assert_eq!(r["permission"], "allow", "{name}: {r}");
            let ingress = r["flows"]
                .as_array()
                .is_none_or(|f| f.contains(&json!("ingress")));
            let messages = ids(&r["messages"]);
            ingress && messages.iter().any(|m| !reads.contains(&m.as_str()))
        })
        .map(|r| r["id"].as_str().expect("id").to_string())
        .collect();
    assert_eq!(writes, ["commands", "operator-presence"], "{name}");
    let commands = rules
        .iter()
        .find(|r| r["id"] == "commands")
        .expect("commands");
    assert_eq!(commands["key_exprs"], json!(["stoch/*/cmd/**"]), "{name}");
    assert_eq!(commands["messages"], json!(["put"]), "{name}");
    for policy in acl["policies"].as_array().expect("policies") {
        let rules = ids(&policy["rules"]);
        if rules.iter().any(|r| writes.contains(r)) {
            assert_eq!(ids(&policy["subjects"]), ["operators"], "{name}: {policy}");
            assert!(rules.iter().all(|r| writes.contains(r)), "{name}: {policy}");
        }
    }
    let subjects = acl["subjects"].as_array().expect("subjects");
    let operators = subjects
        .iter()
        .find(|s| s["id"] == "operators")
        .expect("operators");
    let set: serde_json::Map<String, Value> = operators
        .as_object()
        .expect("a subject")
        .iter()
        .filter(|(_, v)| !v.is_null())
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect();
    assert_eq!(Value::Object(set), expected, "{name}");
}

#[test]
fn the_robot_configs_grant_commands_to_the_operator_role_only() {
    assert_only_operators_may_write(
        "robot-usrpwd-acl.json5",
        json!({"id": "operators", "usernames": ["operator"]}),
    );
    assert_only_operators_may_write(
        "robot-mtls.json5",
        json!({"id": "operators", "link_protocols": ["tls"], "cert_common_names": ["operator"]}),
    );
}

#[test]
fn the_shipped_configs_load_with_their_security_settings() {
    let usrpwd = load("robot-usrpwd-acl.json5");
    assert_eq!(
        get(&usrpwd, "transport/auth/usrpwd/dictionary_file"),
        "/etc/stoch/zenoh/credentials"
    );
    assert_eq!(
        get(&usrpwd, "listen/endpoints"),
        json!(["tcp/0.0.0.0:7447"])
    );
    assert_eq!(get(&usrpwd, "scouting/gossip/enabled"), false);

    let mtls = load("robot-mtls.json5");
    assert_eq!(get(&mtls, "transport/link/tls/enable_mtls"), true);
    assert_eq!(
        get(&mtls, "transport/link/tls/root_ca_certificate"),
        "/etc/stoch/certs/ca.pem"
    );
    assert_eq!(
        get(&mtls, "listen/endpoints"),
        json!(["tls/0.0.0.0:7447", "tcp/0.0.0.0:7448"])
    );
    // No user/password on this variant: the TCP listener is the anonymous one.
    assert_eq!(
        get(&mtls, "transport/auth/usrpwd/dictionary_file"),
        Value::Null
    );

    let operator = load("operator-usrpwd.json5");
    assert_eq!(get(&operator, "transport/auth/usrpwd/user"), "operator");
    let operator = load("operator-mtls.json5");
    assert_eq!(get(&operator, "transport/link/tls/enable_mtls"), true);
    assert!(get(&operator, "connect/endpoints")[0]
        .as_str()
        .expect("endpoint")
        .starts_with("tls/"));
}

/// The copies the tests run differ from the shipped files only in the substituted values.
#[test]
fn the_tested_copies_keep_the_shipped_access_control() {
    let dir = tempfile::tempdir().expect("temp dir");
    for (name, from) in [
        ("robot-usrpwd-acl.json5", "/etc/stoch/zenoh/credentials"),
        ("robot-mtls.json5", "/etc/stoch/certs/"),
    ] {
        let copy = substituted_copy(name, dir.path(), &[(from, "/tmp/x/".into())]);
        let copy = zenoh::Config::from_file(&copy).expect("the copy loads");
        let shipped = load(name);
        for key in [
            "access_control",
            "mode",
            "scouting",
            "transport/link/tls/enable_mtls",
        ] {
            assert_eq!(get(&copy, key), get(&shipped, key), "{name}: {key}");
        }
    }
}

#[test]
fn the_credentials_example_is_refused_until_its_comments_are_deleted() {
    let dir = tempfile::tempdir().expect("temp dir");
    let port = free_port();
    let with_dictionary = |dictionary: &std::path::Path| {
        substituted_copy(
            "robot-usrpwd-acl.json5",
            dir.path(),
            &[
                (
                    "/etc/stoch/zenoh/credentials",
                    dictionary.display().to_string(),
                ),
                ("tcp/0.0.0.0:7447", format!("tcp/127.0.0.1:{port}")),
            ],
        )
    };
    let file = with_dictionary(&deploy_file("credentials.example"));
    let err = match start_robot(&robot_config(&unique_id("sec-example"), &file)) {
        Ok(_) => panic!("a robot started with the example dictionary as it is"),
        Err(e) => e,
    };
    assert!(
        format!("{err:#}").contains("dictionary"),
        "the refusal should name the dictionary: {err:#}"
    );
    let edited = credentials_from_example(
        dir.path(),
        &random_password("operator"),
        &random_password("viewer"),
    );
    let file = with_dictionary(&edited);
    let robot = start_robot(&robot_config(&unique_id("sec-example"), &file))
        .expect("the edited dictionary is accepted");
    robot.stop().expect("stops");
}
